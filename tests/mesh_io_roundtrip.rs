//! Round trips: read Debian's blockMesh output (ascii, binary, gzipped), write ours, compare byte
//! for byte with Debian's; binary write -> read gives the same mesh.

#[path = "common/meshio.rs"]
mod meshio;
use meshio::*;
use rarefoam::foam::mesh_io::{Format, PolyMesh, Vec3, WriteOptions};
use rarefoam::mesh::generate::hex_box;
use std::fs;
use std::path::Path;

fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn assert_same_dirs(ours: &Path, debian: &Path, what: &str) {
    assert_eq!(files(ours), files(debian), "{what}: file names");
    for n in files(debian) {
        let a = fs::read(ours.join(&n)).unwrap();
        let b = fs::read(debian.join(&n)).unwrap();
        if a != b {
            let at = a
                .iter()
                .zip(&b)
                .position(|(x, y)| x != y)
                .unwrap_or(a.len().min(b.len()));
            panic!(
                "{what}: {n} differs from Debian's at byte {at} (ours {} bytes, Debian's {}):\n\
                 ours:   {:?}\nDebian: {:?}",
                a.len(),
                b.len(),
                String::from_utf8_lossy(&a[at.saturating_sub(80)..(at + 80).min(a.len())]),
                String::from_utf8_lossy(&b[at.saturating_sub(80)..(at + 80).min(b.len())]),
            );
        }
    }
}

/// Two blocks, one in a cellZone: blockMesh writes a cellZones file.
const ZONED: &str = r"convertToMeters 0.1;
vertices ( (0 0 0) (1 0 0) (2 0 0) (0 1 0) (1 1 0) (2 1 0)
           (0 0 0.1) (1 0 0.1) (2 0 0.1) (0 1 0.1) (1 1 0.1) (2 1 0.1) );
blocks ( hex (0 1 4 3 6 7 10 9) heater (5 4 1) simpleGrading (2 1 1)
         hex (1 2 5 4 7 8 11 10) (6 4 1) simpleGrading (0.5 1 1) );
edges ();
boundary
(
    inlet { type patch; faces ( (0 6 9 3) ); }
    outlet { type patch; faces ( (2 5 11 8) ); }
    walls { type wall; faces ( (0 1 7 6) (1 2 8 7) (3 9 10 4) (4 10 11 5) ); }
    frontAndBack { type empty; faces ( (0 3 4 1) (1 4 5 2) (6 7 10 9) (7 8 11 10) ); }
);";

/// Debian's meshes (ascii): read, write ours, compare; then the same mesh written by Debian in
/// binary and gzipped reads to the same mesh, and our binary output equals Debian's.
#[test]
fn debian_meshes_round_trip_byte_for_byte() {
    if !openfoam_available("blockMesh") {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let mut cases = vec![
        ("incompressible/icoFoam/cavity/cavity", "cavity"),
        ("incompressible/simpleFoam/pitzDaily", "pitzDaily"),
        (
            "discreteMethods/dsmcFoam/freeSpacePeriodic",
            "freeSpacePeriodic",
        ),
        ("compressible/rhoCentralFoam/wedge15Ma5", "wedge15Ma5"),
        ("lagrangian/reactingParcelFoam/cylinder", "cylinder"),
        ("incompressible/simpleFoam/pipeCyclic", "pipeCyclic"),
    ]
    .into_iter()
    .map(|(rel, name)| (Some(rel), name))
    .collect::<Vec<_>>();
    cases.push((None, "zoned"));
    for (rel, name) in cases {
        for (fmt, compress) in [("ascii", false), ("binary", false), ("ascii", true)] {
            let tag = format!("{name}-{fmt}{}", if compress { "-gz" } else { "" });
            let case = match rel {
                Some(rel) => {
                    let case = tmp.path().join(&tag);
                    copy_case(&Path::new(TUTORIALS).join(rel), &case);
                    case
                }
                None => block_case(tmp.path(), &tag, ZONED, "writePrecision 6;"),
            };
            set_control(&case, "writeFormat", fmt);
            set_control(
                &case,
                "writeCompression",
                if compress { "on" } else { "off" },
            );
            run_tool(&case, "blockMesh", &[]);
            let debian = case.join("constant/polyMesh");
            let mesh = PolyMesh::read(&debian).unwrap_or_else(|e| panic!("{tag}: {e}"));
            let p = case_write_precision(&case);
            let opts = WriteOptions::block_mesh(
                if fmt == "binary" {
                    Format::Binary
                } else {
                    Format::Ascii
                },
                p,
                false,
            );
            let ours = tmp.path().join(format!("{tag}-ours/polyMesh"));
            mesh.write(&ours, &opts).unwrap();
            if compress {
                // gzip streams depend on the compressor: compare with the ascii reading instead.
                let plain =
                    PolyMesh::read(&tmp.path().join(format!("{name}-ascii/constant/polyMesh")))
                        .unwrap();
                assert!(mesh == plain, "{tag}: the .gz mesh reads as the plain one");
                assert!(
                    debian.join("faces.gz").is_file(),
                    "{tag}: Debian wrote faces.gz"
                );
            } else {
                assert_same_dirs(&ours, &debian, &tag);
            }
            if fmt == "binary" {
                let ascii =
                    PolyMesh::read(&tmp.path().join(format!("{name}-ascii/constant/polyMesh")))
                        .unwrap();
                assert_eq!(ascii.faces, mesh.faces, "{tag}: faces");
                assert_eq!(ascii.owner, mesh.owner, "{tag}: owner");
                assert_eq!(ascii.neighbour, mesh.neighbour, "{tag}: neighbour");
                assert_eq!(ascii.patches, mesh.patches, "{tag}: patches");
                assert_eq!(ascii.cell_zones, mesh.cell_zones, "{tag}: cellZones");
                // ascii points carry max(10, writePrecision) digits.
                let digits = p.max(10) as i32;
                for (a, b) in ascii.points.iter().zip(&mesh.points) {
                    for k in 0..3 {
                        assert!(
                            (a[k] - b[k]).abs() <= 10f64.powi(1 - digits) * b[k].abs().max(1e-300),
                            "{tag}: point {a:?} vs {b:?}"
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn binary_and_gzip_writes_read_back_equal() {
    let tmp = tempfile::tempdir().unwrap();
    let mut mesh = hex_box(
        [7, 5, 3],
        Vec3::new(-1.0, 0.1, 0.0),
        Vec3::new(1.0 / 3.0, 2.0, 0.7),
    );
    mesh.cell_zones.push(rarefoam::foam::mesh_io::Zone {
        name: "left".into(),
        labels: (0..40).collect(),
        flip_map: None,
    });
    mesh.face_zones.push(rarefoam::foam::mesh_io::Zone {
        name: "cut".into(),
        labels: vec![3, 4, 9],
        flip_map: Some(vec![false, true, false]),
    });
    mesh.point_zones.push(rarefoam::foam::mesh_io::Zone {
        name: "corner".into(),
        labels: vec![0],
        flip_map: None,
    });
    mesh.patches[1].patch_type = "cyclic".into();
    mesh.patches[1].neighbour_patch = Some("xMin".into());
    // In the order OpenFOAM writes them (coupledPolyPatch, then cyclicPolyPatch).
    mesh.patches[1].extra = vec![
        ("matchTolerance".into(), "0.0001".into()),
        ("transform".into(), "translational".into()),
        ("separationVector".into(), "(1 0 0)".into()),
    ];
    for (name, opts) in [
        ("binary", WriteOptions::binary()),
        (
            "binary-gz",
            WriteOptions {
                compress: true,
                ..WriteOptions::binary()
            },
        ),
        (
            "ascii-gz",
            WriteOptions {
                compress: true,
                precision: 17,
                ..WriteOptions::ascii()
            },
        ),
    ] {
        let dir = tmp.path().join(name).join("polyMesh");
        mesh.write(&dir, &opts).unwrap();
        if opts.compress {
            assert!(dir.join("points.gz").is_file() && dir.join("boundary").is_file());
        }
        let back = PolyMesh::read(&dir).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(back.points == mesh.points, "{name}: points");
        assert!(back.faces == mesh.faces, "{name}: faces");
        assert!(
            back.owner == mesh.owner && back.neighbour == mesh.neighbour,
            "{name}: cells"
        );
        assert_eq!(back.patches, mesh.patches, "{name}");
        assert_eq!(back.cell_zones, mesh.cell_zones, "{name}");
        assert_eq!(back.face_zones, mesh.face_zones, "{name}");
        assert_eq!(back.point_zones, mesh.point_zones, "{name}");
    }
}

/// `faces` may also be an ascii faceCompactList (offsets, then vertex labels).
#[test]
fn ascii_face_compact_list_reads() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("polyMesh");
    let mesh = hex_box([3, 2, 1], Vec3::zeros(), Vec3::new(3.0, 2.0, 1.0));
    mesh.write(&dir, &WriteOptions::ascii()).unwrap();
    let list = |v: &[u32]| {
        let body: Vec<String> = v.iter().map(|x| x.to_string()).collect();
        format!("\n{}\n(\n{}\n)\n", v.len(), body.join("\n"))
    };
    let text = format!(
        "FoamFile\n{{\n    version     2.0;\n    format      ascii;\n    class       faceCompactList;\n    \
         location    \"constant/polyMesh\";\n    object      faces;\n}}\n\n{}{}\n",
        list(&mesh.faces.offsets),
        list(&mesh.faces.labels)
    );
    fs::write(dir.join("faces"), text).unwrap();
    let back = PolyMesh::read(&dir).unwrap();
    assert!(back == mesh);
    // A compact list whose offsets do not end at the number of labels is refused.
    let mut bad = mesh.faces.offsets.clone();
    *bad.last_mut().unwrap() += 1;
    let text = format!(
        "FoamFile {{ version 2.0; format ascii; class faceCompactList; object faces; }}\n{}{}\n",
        list(&bad),
        list(&mesh.faces.labels)
    );
    fs::write(dir.join("faces"), text).unwrap();
    let err = PolyMesh::read(&dir).unwrap_err().to_string();
    assert!(
        err.contains("polyMesh/faces") && err.contains("offsets"),
        "{err}"
    );
}

/// Zone files written by Debian's topoSet (cellZone, faceZone with flipMap, pointZone) read and
/// are written back byte for byte.
#[test]
fn topo_set_zones_round_trip() {
    if !openfoam_available("topoSet") {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let case = cavity_with_zones(tmp.path(), "cavityZones");
    let debian = case.join("constant/polyMesh");
    let mesh = PolyMesh::read(&debian).unwrap();
    assert_eq!(mesh.cell_zones.len(), 1);
    assert_eq!(mesh.face_zones.len(), 1);
    assert_eq!(mesh.point_zones.len(), 1);
    assert!(mesh.face_zones[0]
        .flip_map
        .as_ref()
        .is_some_and(|f| f.len() == 327));
    let ours = tmp.path().join("ours/polyMesh");
    mesh.write(&ours, &WriteOptions::ascii()).unwrap();
    // topoSet also leaves a sets/ directory, which is not part of the mesh.
    fs::remove_dir_all(debian.join("sets")).unwrap();
    assert_same_dirs(&ours, &debian, "cavityZones");
}

/// Debian's foamFormatConvert output (binary; it writes `inGroups 1 ( wall );`) reads as the mesh.
#[test]
fn foam_format_convert_output_reads() {
    if !openfoam_available("foamFormatConvert") {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let case = tutorial_with_mesh(
        tmp.path(),
        "incompressible/simpleFoam/pitzDaily",
        "pitzDaily",
    );
    let ascii = PolyMesh::read(&case.join("constant/polyMesh")).unwrap();
    set_control(&case, "writeFormat", "binary");
    run_tool(&case, "foamFormatConvert", &["-constant"]);
    let text = fs::read(case.join("constant/polyMesh/boundary")).unwrap();
    assert!(
        String::from_utf8_lossy(&text).contains("inGroups        1 ( wall );"),
        "the spaced count form is what this test is about"
    );
    let binary = PolyMesh::read(&case.join("constant/polyMesh")).unwrap();
    assert_eq!(binary.patches, ascii.patches);
    assert!(binary.faces == ascii.faces && binary.owner == ascii.owner);
    // Debian parsed the ascii points through long double: at most one ulp from ours.
    for (a, b) in ascii.points.iter().zip(&binary.points) {
        for k in 0..3 {
            let d = (a[k].to_bits() as i64 - b[k].to_bits() as i64).abs();
            assert!(d <= 1, "{a:?} vs {b:?}");
        }
    }
}
