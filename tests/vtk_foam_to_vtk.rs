//! Interoperability: a time directory written by rarefoam (volScalarField, volVectorField, a
//! cloud of 50 parcels) is converted by Debian's OpenFOAM v1912 `foamToVTK`, and the VTK files
//! hold the values we wrote, parcel by parcel and cell by cell, with no warning from OpenFOAM.

#[path = "common/fields.rs"]
mod fields_common;

use fields_common::*;
use rarefoam::foam::case::{
    write_time_dict, RunTime, StartFrom, StopAt, TimeFormat, TimeWriter, WriteControl, WriteFormat,
    WriteOptions,
};
use rarefoam::foam::cloud_io::{Cloud, CloudFieldData};
use rarefoam::foam::field_io::{FieldData, PatchField, VolField};
use rarefoam::foam::mesh_io::{PolyMesh, Vec3};
use rarefoam::mesh::geometry::MeshGeometry;
use std::fs;

const N_PARCELS: usize = 50;

struct Written {
    t: Vec<f64>,
    u: Vec<[f64; 3]>,
    cloud: Cloud,
}

fn control() -> rarefoam::foam::case::ControlDict {
    rarefoam::foam::case::ControlDict {
        path: "system/controlDict".into(),
        application: Some("rarefoam".into()),
        start_from: StartFrom::StartTime,
        start_time: 0.0,
        stop_at: StopAt::EndTime,
        end_time: 0.5,
        delta_t: 0.05,
        write_control: WriteControl::TimeStep,
        write_interval: 10.0,
        purge_write: 0,
        write_format: WriteFormat::Ascii,
        write_precision: 6,
        write_compression: false,
        time_format: TimeFormat::General,
        time_precision: 6,
        run_time_modifiable: true,
        adjust_time_step: false,
        max_co: None,
        max_delta_t: None,
        seed: 1,
        warnings: vec![],
    }
}

fn write_case(
    case: &std::path::Path,
    opts: &WriteOptions,
    mesh: Option<(&PolyMesh, &[Vec3])>,
) -> (Written, String) {
    let n_cells = NX * NY * NZ;
    let t: Vec<f64> = (0..n_cells).map(|c| 300.0 + 1.5 * c as f64).collect();
    let u: Vec<[f64; 3]> = (0..n_cells)
        .map(|c| [0.25 * c as f64, -0.5 * c as f64, 1.0 + c as f64])
        .collect();
    let mut tf = VolField::scalar("T", [0., 0., 0., 1., 0., 0., 0.], t.clone());
    tf.boundary = vec![
        PatchField::with_value("inlet", "fixedValue", FieldData::uniform_scalar(350.0)),
        PatchField::new("outlet", "zeroGradient"),
        PatchField::with_value("walls", "calculated", FieldData::uniform_scalar(0.0)),
    ];
    let mut uf = VolField::vector("U", [0., 1., -1., 0., 0., 0., 0.], &u);
    uf.boundary = vec![
        PatchField::with_value(
            "inlet",
            "fixedValue",
            FieldData::uniform_vector([1.0, 0.0, 0.0]),
        ),
        PatchField::new("outlet", "zeroGradient"),
        PatchField::new("walls", "noSlip"),
    ];

    // 50 parcels, each well inside its cell, with distinct values.
    let mut cloud = Cloud::new("solidCloud", "Cloud<basicKinematicMPPICParcel>");
    for p in 0..N_PARCELS {
        let c = (p * 7) % n_cells;
        let (i, j, k) = (c % NX, (c / NX) % NY, c / (NX * NY));
        let (idx, centre) = box_cell(i, j, k);
        assert_eq!(idx, c);
        let off = [
            0.01 * ((p % 5) as f64 - 2.0),
            0.01 * ((p % 3) as f64 - 1.0),
            0.005 * ((p % 7) as f64 - 3.0),
        ];
        cloud.positions.push(Vec3::new(
            centre[0] + off[0],
            centre[1] + off[1],
            centre[2] + off[2],
        ));
        cloud.cells.push(c as i64);
    }
    let pu: Vec<[f64; 3]> = (0..N_PARCELS)
        .map(|p| [0.125 * p as f64 - 3.0, 0.5 * p as f64, -(p as f64)])
        .collect();
    let d: Vec<f64> = (0..N_PARCELS).map(|p| 1e-4 + 2e-6 * p as f64).collect();
    let np: Vec<f64> = (0..N_PARCELS).map(|p| 1000.0 + 10.0 * p as f64).collect();
    let type_id: Vec<i64> = (0..N_PARCELS).map(|p| (p % 4) as i64).collect();
    cloud.set_field("U", CloudFieldData::Vector(pu)).unwrap();
    cloud.set_field("d", CloudFieldData::Scalar(d)).unwrap();
    cloud
        .set_field("nParticle", CloudFieldData::Scalar(np))
        .unwrap();
    cloud
        .set_field("typeId", CloudFieldData::Label(type_id))
        .unwrap();

    // The time loop decides the time name, index and deltaT as OpenFOAM would.
    let mut rt = RunTime::new(&control(), 0.0, 0);
    while rt.running() {
        rt.advance();
    }
    assert!(rt.is_write_time());
    let w = TimeWriter::begin(case, rt.name()).unwrap();
    tf.write(&w, opts).unwrap();
    uf.write(&w, opts).unwrap();
    match mesh {
        Some((m, c)) => cloud.write_with_mesh(&w, opts, m, c).unwrap(),
        None => cloud.write(&w, opts).unwrap(),
    }
    write_time_dict(&w, &rt, opts.precision).unwrap();
    w.commit().unwrap();
    (Written { t, u, cloud }, rt.name().to_string())
}

fn check_vtk(case: &std::path::Path, w: &Written, time: &str) {
    let log = run_tool(case, "foamToVTK", &["-ascii", "-legacy", "-time", time]);
    let lower = log.to_lowercase();
    assert!(
        !lower.contains("warning") && !lower.contains("error"),
        "foamToVTK reported a problem:\n{log}"
    );
    assert!(log.contains("Lagrangian:"), "no cloud converted:\n{log}");
    assert!(log.contains("label: typeId"), "{log}");
    assert!(log.contains("scalar: d nParticle"), "{log}");

    // The internal mesh: VTK/<case>_<index>.vtk (index 10 from uniform/time).
    let vtk_dir = case.join("VTK");
    let internal = fs::read_dir(&vtk_dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|e| e == "vtk"))
        .expect("internal mesh .vtk");
    assert!(
        internal.to_string_lossy().ends_with("_10.vtk"),
        "time index from uniform/time: {}",
        internal.display()
    );
    let text = fs::read_to_string(&internal).unwrap();
    let arrays = vtk_legacy_arrays(&text, "CELL_DATA");
    let get = |n: &str| {
        arrays
            .iter()
            .find(|a| a.0 == n)
            .unwrap_or_else(|| panic!("no cell array {n}"))
    };
    let (_, nc, tv) = get("T");
    assert_eq!((*nc, tv.len()), (1, w.t.len()));
    for (c, (a, b)) in tv.iter().zip(&w.t).enumerate() {
        assert!(close(*a, *b, 2e-6), "T of cell {c}: VTK {a}, written {b}");
    }
    let (_, nc, uv) = get("U");
    assert_eq!((*nc, uv.len()), (3, 3 * w.u.len()));
    for (c, u) in w.u.iter().enumerate() {
        for k in 0..3 {
            let a = uv[3 * c + k];
            assert!(
                close(a, u[k], 2e-6) || (a - u[k]).abs() < 1e-12,
                "U[{k}] of cell {c}: VTK {a}, written {}",
                u[k]
            );
        }
    }

    // The cloud: VTK/lagrangian/<cloud>/<cloud>_<index>.vtp.
    let vtp = vtk_dir.join("lagrangian/solidCloud/solidCloud_10.vtp");
    let text = fs::read_to_string(&vtp).unwrap_or_else(|e| panic!("{}: {e}", vtp.display()));
    assert!(text.contains(&format!("NumberOfPoints='{N_PARCELS}'")));
    let arrays = vtk_xml_arrays(&text);
    let get = |n: &str| {
        arrays
            .iter()
            .find(|a| a.0 == n)
            .unwrap_or_else(|| panic!("no parcel array {n} in {}", vtp.display()))
    };
    let (_, _, pts) = get("Points");
    assert_eq!(pts.len(), 3 * N_PARCELS);
    for (p, x) in w.cloud.positions.iter().enumerate() {
        for k in 0..3 {
            assert!(
                close(pts[3 * p + k], x[k], 2e-6),
                "position[{k}] of parcel {p}: VTK {}, written {}",
                pts[3 * p + k],
                x[k]
            );
        }
    }
    for name in ["d", "nParticle"] {
        let (_, nc, v) = get(name);
        let want = match w.cloud.field(name).unwrap() {
            CloudFieldData::Scalar(s) => s,
            _ => unreachable!(),
        };
        assert_eq!((*nc, v.len()), (1, N_PARCELS));
        for (p, (a, b)) in v.iter().zip(want).enumerate() {
            assert!(
                close(*a, *b, 2e-6),
                "{name} of parcel {p}: VTK {a}, written {b}"
            );
        }
    }
    let (_, nc, v) = get("U");
    let want = match w.cloud.field("U").unwrap() {
        CloudFieldData::Vector(s) => s,
        _ => unreachable!(),
    };
    assert_eq!((*nc, v.len()), (3, 3 * N_PARCELS));
    for (p, u) in want.iter().enumerate() {
        for k in 0..3 {
            let a = v[3 * p + k];
            assert!(
                close(a, u[k], 2e-6) || (a - u[k]).abs() < 1e-12,
                "U[{k}] of parcel {p}: VTK {a}, written {}",
                u[k]
            );
        }
    }
    let (_, _, v) = get("typeId");
    let want = match w.cloud.field("typeId").unwrap() {
        CloudFieldData::Label(s) => s,
        _ => unreachable!(),
    };
    assert_eq!(v.iter().map(|x| *x as i64).collect::<Vec<_>>(), *want);
}

fn run(opts: WriteOptions, coordinates: bool) {
    if !openfoam_tool("foamToVTK") || !openfoam_tool("blockMesh") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let case = dir.path().join("box");
    write_box_case(&case, "");
    run_tool(&case, "blockMesh", &[]);
    let (w, time) = if coordinates {
        let mesh = PolyMesh::read(&case.join("constant/polyMesh")).unwrap();
        let geo = MeshGeometry::new(&mesh);
        let r = write_case(&case, &opts, Some((&mesh, &geo.cell_centres)));
        let props =
            fs::read_to_string(case.join("0.5/uniform/lagrangian/solidCloud/cloudProperties"))
                .unwrap();
        assert!(props.contains("geometry        coordinates;"), "{props}");
        assert!(case.join("0.5/lagrangian/solidCloud/coordinates").is_file());
        r
    } else {
        write_case(&case, &opts, None)
    };
    assert_eq!(time, "0.5");
    check_vtk(&case, &w, &time);
}

#[test]
fn foam_to_vtk_reads_our_ascii_time() {
    run(
        WriteOptions {
            format: WriteFormat::Ascii,
            precision: 6,
            compress: false,
        },
        false,
    );
}

#[test]
fn foam_to_vtk_reads_our_binary_time() {
    run(
        WriteOptions {
            format: WriteFormat::Binary,
            precision: 6,
            compress: false,
        },
        false,
    );
}

#[test]
fn foam_to_vtk_reads_our_compressed_time() {
    run(
        WriteOptions {
            format: WriteFormat::Ascii,
            precision: 6,
            compress: true,
        },
        false,
    );
}

/// The cloud as v1912 writes it by default: barycentric `coordinates` in the tets of our
/// decomposition, `geometry coordinates;`. foamToVTK then takes the coordinates, not the
/// positions, and must find the same places.
#[test]
fn foam_to_vtk_reads_our_barycentric_cloud() {
    run(
        WriteOptions {
            format: WriteFormat::Ascii,
            precision: 12,
            compress: false,
        },
        true,
    );
    run(
        WriteOptions {
            format: WriteFormat::Binary,
            precision: 6,
            compress: false,
        },
        true,
    );
}
