//! Clouds against Debian's OpenFOAM v1912 dsmcFoam (freeSpacePeriodic, one step, 64098
//! parcels): our reader reads what dsmcFoam writes (ascii and binary), and our writer writes the
//! same data back byte for byte (positions and every per-parcel field file).

#[path = "common/fields.rs"]
mod fields_common;

use fields_common::*;
use rarefoam::foam::case::{WriteFormat, WriteOptions};
use rarefoam::foam::cloud_io::{Cloud, CloudFieldData, CloudGeometry};
use std::fs;
use std::path::Path;

fn same_bytes(ours: &[u8], path: &Path) {
    let theirs = fs::read(path).unwrap();
    if ours != theirs.as_slice() {
        let at = ours
            .iter()
            .zip(&theirs)
            .position(|(a, b)| a != b)
            .unwrap_or(ours.len().min(theirs.len()));
        let ctx = |b: &[u8]| {
            String::from_utf8_lossy(&b[at.saturating_sub(60)..(at + 60).min(b.len())]).to_string()
        };
        panic!(
            "{}: differs at byte {at} (ours {} bytes, OpenFOAM {}):\n ours: {:?}\n   OF: {:?}",
            path.display(),
            ours.len(),
            theirs.len(),
            ctx(ours),
            ctx(&theirs)
        );
    }
}

fn rewrite_identical(format: &str, wf: WriteFormat) {
    let Some((_d, case)) = dsmc_one_step(format) else {
        return;
    };
    let t = case.join("1e-06");
    let cloud = Cloud::read_geometry(&t, "dsmc", Some(CloudGeometry::Positions), None)
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(cloud.len(), 64098);
    assert_eq!(cloud.class, "Cloud<dsmcParcel>");
    assert_eq!(cloud.particle_count, Some(64098));
    let names: Vec<&str> = cloud.fields.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, ["Ei", "U", "origId", "origProcId", "typeId"]);
    assert!(matches!(cloud.field("U"), Some(CloudFieldData::Vector(_))));
    assert!(matches!(
        cloud.field("typeId"),
        Some(CloudFieldData::Label(_))
    ));
    // Every parcel sits in a cell of the 5120-cell mesh.
    assert!(cloud.cells.iter().all(|c| (0..5120).contains(c)));
    let opts = WriteOptions {
        format: wf,
        precision: 10,
        compress: false,
    };
    let dir = t.join("lagrangian/dsmc");
    // v1912 says `geometry coordinates;`: without a mesh the reader says what it needs.
    let e = Cloud::read(&t, "dsmc", None).unwrap_err().to_string();
    assert!(
        e.contains("coordinates") && e.contains("needs the mesh"),
        "{e}"
    );
    same_bytes(
        &cloud.positions_bytes("1e-06", &opts),
        &dir.join("positions"),
    );
    for f in &cloud.fields {
        same_bytes(&cloud.field_bytes(f, "1e-06", &opts), &dir.join(&f.name));
    }
}

#[test]
fn dsmc_foam_ascii_cloud_rewrites_byte_identical() {
    rewrite_identical("ascii", WriteFormat::Ascii);
}

#[test]
fn dsmc_foam_binary_cloud_rewrites_byte_identical() {
    rewrite_identical("binary", WriteFormat::Binary);
}

const MPPIC: &str = "/usr/share/doc/openfoam-examples/examples/lagrangian/MPPICFoam/column";

/// MPPICFoam's column tutorial, two steps: the solid-phase cloud files (2873 parcels) read,
/// rewrite byte-identical, and their coordinates agree with their positions.
#[test]
fn mppic_foam_cloud_reads_and_rewrites_byte_identical() {
    if !openfoam_tool("MPPICFoam") || !openfoam_tool("blockMesh") {
        return;
    }
    if !Path::new(MPPIC).is_dir() {
        assert!(std::env::var_os("CI").is_none(), "CI: {MPPIC} missing");
        eprintln!("skipping: {MPPIC} not installed");
        return;
    }
    let d = tempfile::tempdir().unwrap();
    let case = d.path().join("column");
    copy_dir(Path::new(MPPIC), &case);
    let gz = case.join("constant/kinematicCloudPositions.gz");
    let mut text = String::new();
    use std::io::Read;
    flate2::read::GzDecoder::new(fs::File::open(&gz).unwrap())
        .read_to_string(&mut text)
        .unwrap();
    fs::write(case.join("constant/kinematicCloudPositions"), text).unwrap();
    fs::remove_file(gz).unwrap();
    let cd = case.join("system/controlDict");
    let text: String = fs::read_to_string(&cd)
        .unwrap()
        .lines()
        .map(|l| match l.split_whitespace().next() {
            Some("endTime") => "endTime 4e-4;".to_string(),
            Some("writeInterval") => "writeInterval 4e-4;".to_string(),
            _ => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n");
    fs::write(&cd, text).unwrap();
    run_tool(&case, "blockMesh", &[]);
    run_tool(&case, "MPPICFoam", &[]);
    let t = case.join("0.0004");
    let mesh = rarefoam::foam::mesh_io::PolyMesh::read(&case.join("constant/polyMesh")).unwrap();
    let geo = rarefoam::mesh::geometry::MeshGeometry::new(&mesh);
    let cloud = Cloud::read(&t, "kinematicCloud", Some((&mesh, &geo.cell_centres)))
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(cloud.len(), 2873);
    assert_eq!(cloud.class, "Cloud<basicKinematicMPPICParcel>");
    let names: Vec<&str> = cloud.fields.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "U",
            "UCorrect",
            "UTurb",
            "active",
            "age",
            "d",
            "dTarget",
            "nParticle",
            "origId",
            "origProcId",
            "rho",
            "tTurb",
            "typeId"
        ]
    );
    assert_eq!(
        cloud.field("rho"),
        Some(&CloudFieldData::Scalar(vec![2526.0; 2873]))
    );
    let pos =
        Cloud::read_geometry(&t, "kinematicCloud", Some(CloudGeometry::Positions), None).unwrap();
    let worst = cloud
        .positions
        .iter()
        .zip(&pos.positions)
        .map(|(a, b)| (a - b).abs().max())
        .fold(0.0, f64::max);
    // 8 significant digits (writePrecision 8) in a column 0.15 m across and 1 m tall.
    assert!(worst < 1e-8, "{worst:e}");
    let opts = WriteOptions {
        format: WriteFormat::Ascii,
        precision: 8,
        compress: false,
    };
    let dir = t.join("lagrangian/kinematicCloud");
    same_bytes(
        &pos.positions_bytes("0.0004", &opts),
        &dir.join("positions"),
    );
    for f in &cloud.fields {
        // Not `age`: its 2873 values differ only beyond the 8 digits written, so they read back
        // equal and are (rightly) written as `2873{0.0006}`.
        if f.name != "age" {
            same_bytes(&cloud.field_bytes(f, "0.0004", &opts), &dir.join(&f.name));
        }
    }
    assert_eq!(
        cloud.field("age"),
        Some(&CloudFieldData::Scalar(vec![0.0006; 2873]))
    );
}
