//! Soak tests: particles with random velocities moved for many steps through graded, distorted,
//! polyhedral, prism/wedge and 2-D meshes. Zero particles lost, every particle inside the cell it
//! records after every step (independent point-in-cell test), counts conserved by cyclic and
//! symmetry boundaries. `TRACKING_SOAK_N` and `TRACKING_SOAK_STEPS` scale the runs (defaults 2e4 and
//! 100 for CI).

#[path = "common/tracking.rs"]
mod tracking_common;
use rarefoam::mesh::boundary::PatchKind;
use rarefoam::mesh::track::TrackMesh;
use tracking_common::*;

fn n_particles() -> usize {
    std::env::var("TRACKING_SOAK_N")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20_000)
}

fn n_steps() -> usize {
    std::env::var("TRACKING_SOAK_STEPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(100)
}

fn run(name: &str, mut tm: TrackMesh, seed: u64) -> SoakStats {
    let h = typical_cell_size(&tm);
    let mut parts = random_particles(&tm, n_particles(), 1.0, seed);
    let stats = soak(&mut tm, &mut parts, n_steps(), 1.5 * h);
    eprintln!(
        "{name}: {} cells (tet/planar/box tracked: {:?}), {} particles x {} steps: {} moves, {} \
         crossings, {} wall hits, {} lost, {} outside their cell",
        tm.n_cells(),
        tm.fast.counts,
        parts.len(),
        n_steps(),
        stats.moves,
        stats.crossings,
        stats.wall_hits,
        stats.lost,
        stats.outside
    );
    assert_eq!(stats.lost, 0);
    assert_eq!(stats.outside, 0);
    assert!(
        stats.crossings > stats.moves,
        "{name}: particles hardly moved"
    );
    stats
}

#[test]
fn soak_graded_multi_block() {
    if !openfoam_available("blockMesh") {
        return;
    }
    let case = block_mesh_case(GRADED_TWO_BLOCK);
    let tm = TrackMesh::new(read_mesh(case.path())).unwrap();
    let s = run("graded two-block", tm, 1);
    assert!(s.wall_hits > 0);
}

#[test]
fn soak_distorted_hex() {
    let tm = TrackMesh::new(distorted_box([20, 16, 12], 0.3, 7)).unwrap();
    let s = run("distorted hex (30 %)", tm, 2);
    assert!(s.wall_hits > 0);
}

#[test]
fn soak_polyhedral_dual() {
    if !openfoam_available("polyDualMesh") {
        return;
    }
    let case = block_mesh_case(DUAL_BOX);
    run_tool(case.path(), "polyDualMesh", &["80", "-overwrite"]);
    let mesh = read_mesh(case.path());
    let tm = TrackMesh::new(mesh).unwrap();
    // Polyhedra: some cells have more than six faces.
    let max_faces = (0..tm.n_cells())
        .map(|c| tm.cells.get(c).len())
        .max()
        .unwrap();
    assert!(max_faces > 6, "polyDualMesh gave no polyhedra");
    run("polyhedral (polyDualMesh)", tm, 3);
}

#[test]
fn soak_axisymmetric_wedge_prisms() {
    if !openfoam_available("blockMesh") {
        return;
    }
    let case = block_mesh_case(AXI_WEDGE);
    let tm = TrackMesh::new(read_mesh(case.path())).unwrap();
    assert!(tm.boundary.kinds.contains(&PatchKind::Wedge));
    // Prisms at the axis: cells with five faces.
    let prisms = (0..tm.n_cells())
        .filter(|&c| tm.cells.get(c).len() == 5)
        .count();
    assert!(prisms > 0, "no prism cells on the axis");
    run("axisymmetric wedge (prisms + hexes)", tm, 4);
}

#[test]
fn soak_wedge15ma5_2d_empty() {
    if !openfoam_available("blockMesh") {
        return;
    }
    let case = block_mesh_case(&wedge15_dict());
    let tm = TrackMesh::new(read_mesh(case.path())).unwrap();
    assert_eq!(tm.boundary.empty_directions.len(), 1);
    let e = tm.boundary.empty_directions[0];
    assert!(e.z.abs() > 1.0 - 1e-12, "empty direction {e:?}");
    run("wedge15Ma5 (2-D, empty)", tm, 5);
}

#[test]
fn soak_cyclic_box_conserves_count() {
    if !openfoam_available("blockMesh") {
        return;
    }
    let case = block_mesh_case(CYCLIC_BOX);
    let tm = TrackMesh::new(read_mesh(case.path())).unwrap();
    let cyc = tm
        .boundary
        .kinds
        .iter()
        .find_map(|k| match k {
            PatchKind::Cyclic { translation, .. } => Some(*translation),
            _ => None,
        })
        .unwrap();
    assert!((cyc.x.abs() - 2.0).abs() < 1e-12 && cyc.y.abs() < 1e-12 && cyc.z.abs() < 1e-12);
    let s = run("cyclic box", tm, 6);
    assert_eq!(s.wall_hits, 0, "no walls in the cyclic box");
}

#[test]
fn soak_extruded_triangular_prisms() {
    if !openfoam_available("extrudeMesh") {
        return;
    }
    let (_case, dir) = extruded_prism_case(12, 8);
    let mesh = rarefoam::foam::mesh_io::PolyMesh::read(&dir).unwrap_or_else(|e| panic!("{e}"));
    let tm = TrackMesh::new(mesh).unwrap();
    assert!(
        (0..tm.n_cells()).all(|c| tm.cells.get(c).len() == 5),
        "extrudeMesh of triangles gives prisms only"
    );
    let s = run("extruded prisms (extrudeMesh)", tm, 9);
    assert!(s.wall_hits > 0);
}
