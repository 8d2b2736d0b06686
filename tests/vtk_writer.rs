//! Our legacy VTK writer (`rarefoam toVTK`) against Debian's `foamToVTK -legacy -ascii` on the
//! same case: an axisymmetric mesh with hexahedra and prisms (the LadenburgJet60psi tutorial's
//! blockMesh), a scalar and a vector field with a distinct value per cell, and a cloud.

#[path = "common/fields.rs"]
mod fields_common;

use fields_common::*;
use rarefoam::foam::case::{TimeWriter, WriteFormat, WriteOptions};
use rarefoam::foam::cloud_io::{Cloud, CloudFieldData};
use rarefoam::foam::field_io::{FieldData, PatchField, VolField};
use rarefoam::foam::mesh_io::{PolyMesh, Vec3};
use rarefoam::mesh::geometry::MeshGeometry;
use std::fs;
use std::path::Path;

const TUTORIAL: &str =
    "/usr/share/doc/openfoam-examples/examples/compressible/rhoCentralFoam/LadenburgJet60psi";

/// Orientation as VTK wants it: hexahedron and pyramid bases point to the top/apex, the
/// wedge's first triangle points away from the second.
fn vtk_oriented(t: u8, v: &[u32], pts: &[[f64; 3]]) -> bool {
    let p = |i: usize| Vec3::from(pts[v[i] as usize]);
    match t {
        12 => {
            let c_bot = (p(0) + p(1) + p(2) + p(3)) / 4.0;
            let c_top = (p(4) + p(5) + p(6) + p(7)) / 4.0;
            let n = (p(2) - p(0)).cross(&(p(3) - p(1)));
            n.dot(&(c_top - c_bot)) > 0.0
        }
        13 => {
            let c_bot = (p(0) + p(1) + p(2)) / 3.0;
            let c_top = (p(3) + p(4) + p(5)) / 3.0;
            let n = (p(1) - p(0)).cross(&(p(2) - p(0)));
            n.dot(&(c_top - c_bot)) < 0.0
        }
        _ => panic!("unexpected VTK cell type {t}"),
    }
}

#[test]
fn our_vtk_matches_foam_to_vtk_on_hexes_and_prisms() {
    if !openfoam_tool("foamToVTK") || !openfoam_tool("blockMesh") {
        return;
    }
    if !Path::new(TUTORIAL).is_dir() {
        assert!(std::env::var_os("CI").is_none(), "CI: {TUTORIAL} missing");
        eprintln!("skipping: {TUTORIAL} not installed");
        return;
    }
    let d = tempfile::tempdir().unwrap();
    let case = d.path().join("jet");
    copy_dir(Path::new(TUTORIAL), &case);
    for t in ["0", "0.orig"] {
        let _ = fs::remove_dir_all(case.join(t));
    }
    run_tool(&case, "blockMesh", &[]);
    let mesh = PolyMesh::read(&case.join("constant/polyMesh")).unwrap();
    let geo = MeshGeometry::new(&mesh);
    let n = mesh.n_cells();

    let t: Vec<f64> = (0..n).map(|c| 1000.0 + c as f64).collect();
    let u: Vec<[f64; 3]> = (0..n)
        .map(|c| [c as f64 * 0.5, -(c as f64), 0.25 * (c % 7) as f64])
        .collect();
    let mut tf = VolField::scalar("T", [0., 0., 0., 1., 0., 0., 0.], t.clone());
    let mut uf = VolField::vector("U", [0., 1., -1., 0., 0., 0., 0.], &u);
    for p in &mesh.patches {
        let constraint = matches!(p.patch_type.as_str(), "wedge" | "empty");
        let ty = if constraint {
            p.patch_type.as_str()
        } else {
            "zeroGradient"
        };
        tf.boundary.push(PatchField::new(&p.name, ty));
        uf.boundary.push(if constraint {
            PatchField::new(&p.name, ty)
        } else {
            PatchField::with_value(&p.name, "fixedValue", FieldData::uniform_vector([0.0; 3]))
        });
    }
    let mut cloud = Cloud::new("jetCloud", "Cloud<basicKinematicParcel>");
    for c in (0..n).step_by(97) {
        cloud.positions.push(geo.cell_centres[c]);
        cloud.cells.push(c as i64);
    }
    let np = cloud.len();
    cloud
        .set_field(
            "d",
            CloudFieldData::Scalar((0..np).map(|i| 1e-5 * (1 + i) as f64).collect()),
        )
        .unwrap();
    let opts = WriteOptions {
        format: WriteFormat::Ascii,
        precision: 10,
        compress: false,
    };
    let w = TimeWriter::begin(&case, "1").unwrap();
    tf.write(&w, &opts).unwrap();
    uf.write(&w, &opts).unwrap();
    cloud.write(&w, &opts).unwrap();
    w.commit().unwrap();

    // Theirs, then move it aside; ours.
    let log = run_tool(&case, "foamToVTK", &["-ascii", "-legacy", "-time", "1"]);
    assert!(!log.to_lowercase().contains("warning"), "{log}");
    fs::rename(case.join("VTK"), case.join("VTK.debian")).unwrap();
    let report = rarefoam::apps::to_vtk::command(&case).unwrap_or_else(|e| panic!("{e}"));
    assert!(report.contains("cloud jetCloud"), "{report}");

    let find = |dir: &Path| {
        fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .find(|p| p.extension().is_some_and(|e| e == "vtk"))
            .unwrap()
    };
    let theirs = fs::read_to_string(find(&case.join("VTK.debian"))).unwrap();
    // Ours: time index 1 from the directory order (no uniform/time written here).
    let ours = fs::read_to_string(case.join("VTK/jet_0.vtk")).unwrap();
    let (tp, tc, tt) = vtk_legacy_grid(&theirs);
    let (op, oc, ot) = vtk_legacy_grid(&ours);
    assert_eq!(op.len(), mesh.n_points());
    for (a, b) in op.iter().zip(&tp) {
        for k in 0..3 {
            assert!(
                (a[k] - b[k]).abs() <= 1e-6 * (1.0 + a[k].abs()),
                "{a:?} vs {b:?}"
            );
        }
    }
    assert_eq!(ot, tt, "cell types");
    assert_eq!(ot.iter().filter(|t| **t == 13).count(), 60, "the 60 prisms");
    for c in 0..n {
        let mut a = oc[c].clone();
        let mut b = tc[c].clone();
        assert!(
            vtk_oriented(ot[c], &oc[c], &op),
            "ours, cell {c}: {:?}",
            oc[c]
        );
        assert!(
            vtk_oriented(tt[c], &tc[c], &tp),
            "foamToVTK, cell {c}: {:?}",
            tc[c]
        );
        a.sort_unstable();
        b.sort_unstable();
        assert_eq!(a, b, "vertices of cell {c}");
    }
    let oa = vtk_legacy_arrays(&ours, "CELL_DATA");
    let ta = vtk_legacy_arrays(&theirs, "CELL_DATA");
    for name in ["T", "U"] {
        let o = &oa.iter().find(|a| a.0 == name).unwrap().2;
        let t = &ta.iter().find(|a| a.0 == name).unwrap().2;
        assert_eq!(o.len(), t.len());
        for (x, y) in o.iter().zip(t) {
            assert!(
                close(*x, *y, 2e-6) || (x - y).abs() < 1e-12,
                "{name}: {x} vs {y}"
            );
        }
    }
    // The cloud: positions and d as in the files (written with 10 digits), exactly.
    let cloud = Cloud::read(&case.join("1"), "jetCloud", None).unwrap();
    let cv = fs::read_to_string(case.join("VTK/lagrangian/jetCloud/jetCloud_0.vtk")).unwrap();
    let toks: Vec<&str> = cv.split_whitespace().collect();
    let i = toks.iter().position(|t| *t == "POINTS").unwrap();
    assert_eq!(toks[i + 1].parse::<usize>().unwrap(), np);
    for (p, x) in cloud.positions.iter().enumerate() {
        for k in 0..3 {
            let v: f64 = toks[i + 3 + 3 * p + k].parse().unwrap();
            assert_eq!(v, x[k], "parcel {p}");
        }
    }
    let pd = vtk_legacy_arrays(&cv, "POINT_DATA");
    let dv = &pd.iter().find(|a| a.0 == "d").unwrap().2;
    assert_eq!(Some(&CloudFieldData::Scalar(dv.clone())), cloud.field("d"));
}
