//! The fast tracking paths (axis-aligned boxes by their bounds, convex planar cells by their face
//! planes) against the tet walk on the same meshes and particles: same end cells, positions equal
//! to round-off, the same wall hits (patch, face, fraction) in the same order, the same reflected
//! velocities; on meshes of one kind and on meshes that mix fast and tet-tracked cells, so that
//! particles go from one kind to the other and back.

#[path = "common/tracking.rs"]
mod tracking_common;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use rarefoam::foam::mesh_io::{PolyMesh, Vec3};
use rarefoam::mesh::boundary::PatchKind;
use rarefoam::mesh::generate::hex_box;
use rarefoam::mesh::locate::Tet;
use rarefoam::mesh::track::fast::{CellKind, FastPath};
use rarefoam::mesh::track::{Outcome, Particles, TrackMesh};
use tracking_common::*;

#[allow(clippy::needless_range_loop)]
/// One step of every particle with the soak's specular wall model; returns, per particle, the
/// wall hits (patch, face, fraction) in order and the number of crossings.
fn step(tm: &TrackMesh, p: &mut Particles, dt: f64, hits: &mut [Vec<(u32, u32, f64)>]) -> u64 {
    let mut crossings = 0;
    for i in 0..p.len() {
        hits[i].clear();
        let mut fraction = 1.0;
        loop {
            let (o, c) = tm
                .track(
                    &mut p.position[i],
                    &mut p.velocity[i],
                    &mut p.tet[i],
                    dt,
                    fraction,
                    i,
                )
                .unwrap_or_else(|e| panic!("{e}"));
            crossings += c as u64;
            match o {
                Outcome::Done => break,
                Outcome::Wall {
                    patch,
                    face,
                    fraction: f,
                } => {
                    hits[i].push((patch, face, f));
                    assert!(
                        hits[i].len() < 100,
                        "particle {i}: 100 wall hits in one step"
                    );
                    let a = tm.geom.face_areas[face as usize];
                    let n = a / a.norm();
                    let u = &mut p.velocity[i];
                    *u -= n * (2.0 * n.dot(u));
                    fraction = f;
                }
                Outcome::Left { .. } => panic!("no outflow patches here"),
            }
        }
    }
    crossings
}

/// Track the same particles with the fast paths (`Auto`) and with tets only (`Off`) for `steps`
/// steps and compare after every step. Tolerances: positions to `1e-9` of the cell size, wall
/// fractions to 1e-9 (the two paths differ only by round-off, ~1e-16 relative per operation,
/// over a few hundred operations per particle).
fn compare(name: &str, mesh: PolyMesh, n: usize, steps: usize, cells_per_step: f64) -> [usize; 3] {
    compare_with(name, mesh, n, steps, cells_per_step, |_| {})
}

/// [`compare`], with the particles changed by `modify` before the first step.
fn compare_with(
    name: &str,
    mesh: PolyMesh,
    n: usize,
    steps: usize,
    cells_per_step: f64,
    modify: impl Fn(&mut Particles),
) -> [usize; 3] {
    let mut fast = TrackMesh::new(mesh).unwrap();
    let mut tets = fast.clone();
    tets.set_fast_path(FastPath::Off);
    assert_eq!(tets.fast.counts[0], tets.n_cells());
    for tm in [&mut fast, &mut tets] {
        for k in tm.boundary.kinds.iter_mut() {
            if *k == PatchKind::Outflow {
                *k = PatchKind::Wall;
            }
        }
    }
    let counts = fast.fast.counts;
    let h = typical_cell_size(&fast);
    let dt = cells_per_step * h;
    let mut a = random_particles(&fast, n, 1.0, 17);
    modify(&mut a);
    let mut b = a.clone();
    let mut ha = vec![Vec::new(); n];
    let mut hb = vec![Vec::new(); n];
    let (mut ca, mut cb, mut wall_hits, mut kind_changes) = (0u64, 0u64, 0usize, 0usize);
    for s in 0..steps {
        let before: Vec<CellKind> = a
            .tet
            .iter()
            .map(|t| fast.fast.kind(t.cell as usize))
            .collect();
        ca += step(&fast, &mut a, dt, &mut ha);
        cb += step(&tets, &mut b, dt, &mut hb);
        for i in 0..n {
            let ctx = || {
                format!(
                    "{name}, step {s}, particle {i}: fast {:?} in cell {} (hits {:?}), tets {:?} \
                     in cell {} (hits {:?})",
                    a.position[i], a.tet[i].cell, ha[i], b.position[i], b.tet[i].cell, hb[i]
                )
            };
            assert!(
                (a.position[i] - b.position[i]).norm() < 1e-9 * h,
                "{}",
                ctx()
            );
            assert!((a.velocity[i] - b.velocity[i]).norm() < 1e-9, "{}", ctx());
            assert_eq!(a.tet[i].cell, b.tet[i].cell, "{}", ctx());
            assert_eq!(ha[i].len(), hb[i].len(), "{}", ctx());
            for (x, y) in ha[i].iter().zip(&hb[i]) {
                assert_eq!((x.0, x.1), (y.0, y.1), "{}", ctx());
                assert!((x.2 - y.2).abs() < 1e-9, "{}", ctx());
            }
            wall_hits += ha[i].len();
            // The fast state is cell-only in fast cells, a resolved tet in tet cells.
            let k = fast.fast.kind(a.tet[i].cell as usize);
            assert_eq!(k == CellKind::Tet, a.tet[i].is_resolved(), "{}", ctx());
            assert!(
                fast.is_in_cell(a.tet[i].cell as usize, &a.position[i]),
                "{}",
                ctx()
            );
            if (before[i] == CellKind::Tet) != (k == CellKind::Tet) {
                kind_changes += 1;
            }
        }
    }
    eprintln!(
        "{name}: tet/planar/box cells {counts:?}; {n} particles x {steps} steps: {ca} crossings \
         fast, {cb} tet crossings, {wall_hits} wall hits, {kind_changes} moves ending in a cell of \
         the other kind (tet vs fast) than they started in"
    );
    assert!(wall_hits > 0, "{name}: no wall hits");
    if counts[0] > 0 && counts[0] < fast.n_cells() {
        assert!(
            kind_changes > n / 10,
            "{name}: few moves between fast and tet cells"
        );
    }
    counts
}

fn box_mesh(n: [usize; 3], types: &[(&str, &str)]) -> PolyMesh {
    let mut m = hex_box(n, Vec3::zeros(), Vec3::new(1.0, 0.8, 0.6));
    for p in m.patches.iter_mut() {
        p.patch_type = "wall".into();
        for (name, t) in types {
            if p.name == *name {
                p.patch_type = t.to_string();
            }
        }
    }
    m
}

#[test]
fn axis_aligned_boxes_match_the_tet_walk() {
    let m = box_mesh(
        [9, 7, 6],
        &[("yMin", "symmetryPlane"), ("zMax", "symmetry")],
    );
    let tm = TrackMesh::new(m.clone()).unwrap();
    let l = tm.fast.lattice.as_ref().expect("one block: a lattice");
    assert_eq!(l.n, [9, 7, 6]);
    assert!(l.cell.is_empty(), "blockMesh order: cell = lattice index");
    let counts = compare("axis-aligned box", m, 3000, 15, 1.5);
    assert_eq!(counts, [0, 0, 9 * 7 * 6]);
}

/// The structured-lattice path (end cell from the end point's lattice indices, no walk) on a
/// graded lattice and on one whose cells are not numbered in lattice order (the box turned by
/// 180 degrees about z), at 0.4 cell sizes per step (most moves end within one cell of the start
/// along each axis: the lattice path) and at 2.5 (most take the box walk).
#[test]
fn graded_and_renumbered_lattices_match_the_tet_walk() {
    let mut graded = box_mesh([9, 7, 6], &[("xMin", "symmetryPlane")]);
    for p in graded.points.iter_mut() {
        p.x *= 0.4 + 0.6 * p.x;
        p.z *= 0.5 + p.z;
    }
    let mut turned = box_mesh([8, 6, 5], &[("yMax", "symmetry")]);
    for p in turned.points.iter_mut() {
        (p.x, p.y) = (-p.x, -p.y);
    }
    for (name, m, affine) in [
        ("graded lattice", graded, true),
        ("turned lattice", turned, false),
    ] {
        let tm = TrackMesh::new(m.clone()).unwrap();
        let l = tm.fast.lattice.as_ref().expect("a lattice");
        assert_eq!(l.cell.is_empty(), affine, "{name}");
        for c in 0..tm.n_cells() {
            let [i, j, k] = l.indices(c);
            let b = &tm.fast.boxes[c].b;
            for (a, idx) in [i, j, k].into_iter().enumerate() {
                assert!((l.lines[a][idx + 1] - b[a]).abs() < 1e-12, "{name}");
                assert!((l.lines[a][idx + 2] - b[a + 3]).abs() < 1e-12, "{name}");
            }
        }
        for cells_per_step in [0.4, 2.5] {
            let counts = compare(name, m.clone(), 3000, 12, cells_per_step);
            assert_eq!(counts[2], tm.n_cells());
        }
    }
    // Boxes that are not one lattice: none.
    let mut m = box_mesh([10, 7, 6], &[]);
    for p in m.points.iter_mut() {
        if p.x > 0.5 - 1e-9 {
            p.x += 0.3 * p.y;
        }
    }
    assert!(TrackMesh::new(m).unwrap().fast.lattice.is_none());
}

#[test]
fn rotated_planar_cells_match_the_tet_walk() {
    let mut m = box_mesh([8, 7, 6], &[("xMax", "symmetryPlane")]);
    let r = nalgebra::Rotation3::from_axis_angle(
        &nalgebra::Unit::new_normalize(Vec3::new(1.0, -2.0, 0.5)),
        0.9,
    );
    for p in m.points.iter_mut() {
        *p = r * *p;
    }
    let counts = compare("rotated box (planar cells)", m, 3000, 15, 1.5);
    assert_eq!(counts, [0, 8 * 7 * 6, 0]);
}

/// A box whose right half (x >= 0.5) is sheared, `x += 0.3 y`: boxes on the left, planar
/// (not axis-aligned) hexahedra on the right and at the interface, so that walks go from box
/// cells to planar cells and back within one move.
#[test]
fn sheared_half_mixes_box_and_planar_cells() {
    let mut m = box_mesh([10, 7, 6], &[("yMin", "symmetryPlane")]);
    for p in m.points.iter_mut() {
        if p.x > 0.5 - 1e-9 {
            p.x += 0.3 * p.y;
        }
    }
    let counts = compare("sheared half box (boxes, planar)", m, 3000, 15, 2.5);
    // Columns 0-3 are boxes; column 4 has its right face sheared: planar, as are 5-9.
    assert_eq!(counts, [0, 6 * 7 * 6, 4 * 7 * 6]);
}

/// Velocities with a component exactly zero (they take the general path, not the box and
/// hexahedron walks, which assume none is zero), on boxes and on planar cells.
#[test]
fn zero_velocity_components_match_the_tet_walk() {
    let zero_some = |p: &mut Particles| {
        for (i, u) in p.velocity.iter_mut().enumerate() {
            match i % 4 {
                0 => u.x = 0.0,
                1 => u.y = 0.0,
                2 => {
                    u.z = 0.0;
                    u.x = 0.0;
                }
                _ => {}
            }
        }
    };
    let m = box_mesh([6, 5, 4], &[]);
    compare_with("box, zero velocity components", m, 2000, 10, 1.5, zero_some);
    let mut m = box_mesh([6, 5, 4], &[]);
    let r = nalgebra::Rotation3::from_axis_angle(
        &nalgebra::Unit::new_normalize(Vec3::new(1.0, 2.0, 3.0)),
        0.7,
    );
    for p in m.points.iter_mut() {
        *p = r * *p;
    }
    compare_with(
        "rotated, zero velocity components",
        m,
        2000,
        10,
        1.5,
        zero_some,
    );
}

/// A box whose points with x > 0.45 (internal ones) are moved randomly by up to 25 % of the cell
/// size: warped cells there (tet walk), boxes elsewhere.
fn half_distorted(n: [usize; 3], seed: u64) -> PolyMesh {
    let mut m = box_mesh(n, &[("zMin", "symmetryPlane")]);
    let h = 0.6 / n[2] as f64;
    let mut rng = Pcg64::seed_from_u64(seed);
    for p in m.points.iter_mut() {
        let inner = p.x > 0.45
            && p.x < 1.0 - 1e-12
            && p.y > 1e-12
            && p.y < 0.8 - 1e-12
            && p.z > 1e-12
            && p.z < 0.6 - 1e-12;
        if inner {
            *p += Vec3::new(
                rng.gen_range(-1.0..1.0),
                rng.gen_range(-1.0..1.0),
                rng.gen_range(-1.0..1.0),
            ) * (0.25 * h / 3f64.sqrt());
        }
    }
    m
}

#[test]
fn mixed_fast_and_tet_cells_match_the_tet_walk() {
    let counts = compare(
        "half-distorted box (boxes, planar, tets)",
        half_distorted([10, 8, 6], 3),
        3000,
        20,
        1.5,
    );
    assert!(counts[0] > 0 && counts[2] > 0, "{counts:?}");
}

#[test]
fn cyclic_box_matches_the_tet_walk() {
    let mut m = box_mesh([8, 5, 4], &[("xMin", "cyclic"), ("xMax", "cyclic")]);
    m.patches[0].neighbour_patch = Some("xMax".into());
    m.patches[1].neighbour_patch = Some("xMin".into());
    compare("cyclic box", m, 2000, 15, 2.0);
}

#[test]
fn mixed_cyclic_box_matches_the_tet_walk() {
    // Cyclic in x, warped cells on the xMax side: particles wrap from tet cells into boxes.
    let mut m = half_distorted([8, 5, 4], 5);
    m.patches[0].patch_type = "cyclic".into();
    m.patches[1].patch_type = "cyclic".into();
    m.patches[0].neighbour_patch = Some("xMax".into());
    m.patches[1].neighbour_patch = Some("xMin".into());
    compare("half-distorted cyclic box", m, 2000, 15, 2.0);
}

#[test]
fn polyhedral_dual_mesh_matches_the_tet_walk() {
    if !openfoam_available("polyDualMesh") {
        return;
    }
    let case = block_mesh_case(DUAL_BOX);
    run_tool(case.path(), "polyDualMesh", &["80", "-overwrite"]);
    let counts = compare("polyDualMesh", read_mesh(case.path()), 2000, 15, 1.5);
    // The boundary polyhedra have their wall faces cut in coplanar pieces: tet walk; the
    // interior cells are boxes.
    assert!(counts[0] > 0 && counts[2] > 0, "{counts:?}");
}

#[test]
fn two_d_empty_mesh_matches_the_tet_walk() {
    if !openfoam_available("blockMesh") {
        return;
    }
    let case = block_mesh_case(&wedge15_dict());
    compare("wedge15Ma5 (2-D)", read_mesh(case.path()), 2000, 15, 1.5);
}

#[test]
fn classification_tolerance_and_state() {
    // Exact boxes: all axis-aligned; the Planar mode makes them planar cells; Off, tets.
    let m = box_mesh([3, 3, 3], &[]);
    let mut tm = TrackMesh::new(m.clone()).unwrap();
    assert_eq!(tm.fast.counts, [0, 0, 27]);
    tm.set_fast_path(FastPath::Planar);
    assert_eq!(tm.fast.counts, [0, 27, 0]);
    tm.set_fast_path(FastPath::Off);
    assert_eq!(tm.fast.counts, [27, 0, 0]);
    // The central point moved by 1e-13 of the cell size (round-off): still fast; by 1e-6: the
    // eight cells round it have warped faces and go to the tet walk.
    let centre = m
        .points
        .iter()
        .position(|p| (p - Vec3::new(1.0 / 3.0, 0.8 / 3.0, 0.2)).norm() < 1e-12)
        .unwrap();
    for (shift, tet_cells) in [(1e-13, 0), (1e-6, 8)] {
        let mut m2 = m.clone();
        m2.points[centre] += Vec3::new(0.7, 0.5, 0.3) * (shift * 0.2);
        let tm = TrackMesh::new(m2).unwrap();
        assert_eq!(
            tm.fast.counts[0], tet_cells,
            "shift {shift}: {:?}",
            tm.fast.counts
        );
    }
    // A cell-only state in a tet cell is resolved on the next move.
    let mut tm = TrackMesh::new(half_distorted([6, 5, 4], 1)).unwrap();
    for k in tm.boundary.kinds.iter_mut() {
        *k = PatchKind::Symmetry;
    }
    let c = (0..tm.n_cells())
        .find(|&c| tm.fast.kind(c) == CellKind::Tet)
        .unwrap();
    let mut x = tm.geom.cell_centres[c];
    let mut u = Vec3::new(0.01, 0.02, -0.01);
    let mut t = Tet::in_cell(c as u32);
    let (o, _) = tm.track(&mut x, &mut u, &mut t, 1.0, 1.0, 0).unwrap();
    assert_eq!(o, Outcome::Done);
    assert!(t.is_resolved() && tm.is_in_cell(t.cell as usize, &x));
}
