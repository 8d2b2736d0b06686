//! Point location: the bin-grid index against the analytic cell of a regular box and against a
//! brute-force search over all cells of a distorted mesh; points outside.

#[path = "common/tracking.rs"]
mod tracking_common;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use rarefoam::foam::mesh_io::Vec3;
use rarefoam::mesh::generate::hex_box;
use rarefoam::mesh::locate::{point_in_cell, Locator};
use rarefoam::mesh::track::TrackMesh;
use tracking_common::*;

#[test]
fn regular_box_cells_match_the_analytic_index() {
    let n = [13usize, 11, 7];
    let hi = Vec3::new(1.3, 0.55, 0.7);
    let tm = TrackMesh::new(hex_box(n, Vec3::zeros(), hi)).unwrap();
    let mut rng = Pcg64::seed_from_u64(1);
    let mut checked = 0;
    for _ in 0..100_000 {
        let x = Vec3::new(
            rng.gen_range(0.0..hi.x),
            rng.gen_range(0.0..hi.y),
            rng.gen_range(0.0..hi.z),
        );
        let idx: Vec<f64> = (0..3).map(|d| x[d] / hi[d] * n[d] as f64).collect();
        // Skip points within 1e-6 of a cell face (either cell is right there).
        if idx.iter().any(|v| (v - v.round()).abs() < 1e-6) {
            continue;
        }
        let (i, j, k) = (idx[0] as usize, idx[1] as usize, idx[2] as usize);
        let t = tm.locate(&x).unwrap();
        assert_eq!(t.cell as usize, i + n[0] * (j + n[1] * k), "{x:?}");
        checked += 1;
    }
    assert!(checked > 99_000);
}

#[test]
fn distorted_mesh_matches_brute_force() {
    let mesh = distorted_box([9, 8, 7], 0.3, 21);
    let tm = TrackMesh::new(mesh).unwrap();
    let mut rng = Pcg64::seed_from_u64(2);
    for _ in 0..3000 {
        let x = Vec3::new(
            rng.gen_range(0.0..1.0),
            rng.gen_range(0.0..0.8),
            rng.gen_range(0.0..0.6),
        );
        let t = tm.locate(&x).unwrap_or_else(|e| panic!("{e}"));
        let all: Vec<usize> = (0..tm.n_cells())
            .filter(|&c| point_in_cell(&tm.mesh, &tm.cells, &tm.geom, c, &x).is_some())
            .collect();
        assert!(
            all.contains(&(t.cell as usize)),
            "{x:?}: {} not in {all:?}",
            t.cell
        );
        assert!(!all.is_empty() && all.len() <= 2, "{x:?} in {all:?}");
    }
}

#[test]
fn points_outside_are_not_located() {
    let tm = TrackMesh::new(hex_box([3, 3, 3], Vec3::zeros(), Vec3::repeat(1.0))).unwrap();
    let loc = Locator::new(&tm.mesh, &tm.cells);
    for x in [
        Vec3::new(-0.01, 0.5, 0.5),
        Vec3::new(0.5, 1.0 + 1e-6, 0.5),
        Vec3::new(2.0, 2.0, 2.0),
        Vec3::new(f64::NAN, 0.5, 0.5),
        Vec3::new(f64::INFINITY, 0.5, 0.5),
    ] {
        assert!(
            loc.locate(&tm.mesh, &tm.cells, &tm.geom, &x).is_none(),
            "{x:?}"
        );
    }
    // On the boundary (within the tolerance) is inside.
    assert!(tm.locate(&Vec3::new(1.0, 0.5, 0.0)).is_ok());
}

#[test]
fn polyhedral_mesh_locates_every_cell_centre() {
    if !openfoam_available("polyDualMesh") {
        return;
    }
    let case = block_mesh_case(DUAL_BOX);
    run_tool(case.path(), "polyDualMesh", &["80", "-overwrite"]);
    let tm = TrackMesh::new(read_mesh(case.path())).unwrap();
    for c in 0..tm.n_cells() {
        let t = tm.locate(&tm.geom.cell_centres[c]).unwrap();
        assert_eq!(t.cell as usize, c);
    }
}
