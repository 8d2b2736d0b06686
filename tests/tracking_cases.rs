//! Tracking cases with known answers: wall hits, outflow, specular symmetry, cyclic wrap, 2-D
//! (empty) constraint; degenerate starts (on a face, an edge, a vertex), zero displacement,
//! displacement along a face; thread-count independence; bad input.

#[path = "common/tracking.rs"]
mod tracking_common;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use rarefoam::foam::mesh_io::{PolyMesh, Vec3};
use rarefoam::mesh::boundary::BoundaryError;
use rarefoam::mesh::generate::hex_box;
use rarefoam::mesh::track::{Outcome, Particles, TrackError, TrackMesh};
use tracking_common::*;

fn unit_box(types: &[(&str, &str)]) -> PolyMesh {
    let mut m = hex_box([4, 4, 4], Vec3::zeros(), Vec3::repeat(1.0));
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

fn one(tm: &TrackMesh, x: Vec3, u: Vec3, dt: f64) -> (Vec3, Vec3, Outcome, u32) {
    let mut x = x;
    let mut u = u;
    let mut t = tm.locate(&x).unwrap();
    let (o, _) = tm.track(&mut x, &mut u, &mut t, dt, 1.0, 0).unwrap();
    assert!(
        tm.is_in_cell(t.cell as usize, &x),
        "{x:?} not in its cell {}",
        t.cell
    );
    (x, u, o, t.cell)
}

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).norm() < 1e-13
}

#[test]
fn wall_hit_reports_patch_face_position_and_fraction() {
    let tm = TrackMesh::new(unit_box(&[])).unwrap();
    let (x, u, o, cell) = one(&tm, Vec3::new(0.5, 0.4, 0.6), Vec3::new(1.0, 0.1, 0.0), 1.0);
    let xmax = tm
        .mesh
        .patches
        .iter()
        .position(|p| p.name == "xMax")
        .unwrap();
    match o {
        Outcome::Wall {
            patch,
            face,
            fraction,
        } => {
            assert_eq!(patch as usize, xmax);
            let p = &tm.mesh.patches[xmax];
            assert!((p.start_face..p.start_face + p.n_faces).contains(&(face as usize)));
            assert_eq!(tm.mesh.owner[face as usize], cell);
            assert!((fraction - 0.5).abs() < 1e-14, "{fraction}");
        }
        o => panic!("{o:?}"),
    }
    assert!(close(x, Vec3::new(1.0, 0.45, 0.6)), "{x:?}");
    assert_eq!(u, Vec3::new(1.0, 0.1, 0.0));
}

#[test]
fn outflow_patch_reports_leaving() {
    let tm = TrackMesh::new(unit_box(&[("yMin", "patch")])).unwrap();
    let (x, _, o, _) = one(
        &tm,
        Vec3::new(0.3, 0.2, 0.7),
        Vec3::new(0.0, -0.8, 0.0),
        1.0,
    );
    assert!(matches!(o, Outcome::Left { fraction, .. } if (fraction - 0.75).abs() < 1e-14));
    assert!(close(x, Vec3::new(0.3, 0.0, 0.7)));
}

#[test]
fn symmetry_reflects_specularly_and_continues() {
    let tm = TrackMesh::new(unit_box(&[("xMax", "symmetryPlane"), ("yMax", "symmetry")])).unwrap();
    let (x, u, o, cell) = one(&tm, Vec3::new(0.5, 0.5, 0.5), Vec3::new(1.0, 0.9, 0.1), 1.0);
    assert_eq!(o, Outcome::Done);
    assert!(close(x, Vec3::new(0.5, 0.6, 0.6)), "{x:?}");
    assert!(close(u, Vec3::new(-1.0, -0.9, 0.1)), "{u:?}");
    // x = 0.5 is the face between two cells: either may record it (`one` checks that the recorded
    // cell contains x by the point-in-cell test); it must be one of the two.
    let xs: Vec<u32> = [-1e-9, 1e-9]
        .iter()
        .map(|dx| tm.locate(&(x + Vec3::new(*dx, 0.0, 0.0))).unwrap().cell)
        .collect();
    assert!(xs.contains(&cell), "cell {cell}, cells beside x: {xs:?}");
}

#[test]
fn cyclic_wraps_by_the_patch_translation() {
    let mut m = unit_box(&[("xMin", "cyclic"), ("xMax", "cyclic")]);
    m.patches[0].neighbour_patch = Some("xMax".into());
    m.patches[1].neighbour_patch = Some("xMin".into());
    let tm = TrackMesh::new(m).unwrap();
    let (x, u, o, _) = one(
        &tm,
        Vec3::new(0.9, 0.5, 0.3),
        Vec3::new(0.3, 0.05, 0.0),
        1.0,
    );
    assert_eq!(o, Outcome::Done);
    assert!(close(x, Vec3::new(0.2, 0.55, 0.3)), "{x:?}");
    // Several wraps in one move, both ways.
    let (x, _, _, _) = one(
        &tm,
        Vec3::new(0.1, 0.5, 0.3),
        Vec3::new(-2.35, 0.0, 0.0),
        1.0,
    );
    assert!(close(x, Vec3::new(0.75, 0.5, 0.3)), "{x:?}");
    assert_eq!(u, Vec3::new(0.3, 0.05, 0.0));
}

#[test]
fn empty_direction_is_not_tracked() {
    let mut m = hex_box([5, 4, 1], Vec3::zeros(), Vec3::new(1.0, 1.0, 0.1));
    for p in m.patches.iter_mut() {
        p.patch_type = if p.name.starts_with('z') {
            "empty"
        } else {
            "wall"
        }
        .into();
    }
    let tm = TrackMesh::new(m).unwrap();
    assert_eq!(tm.boundary.empty_directions.len(), 1);
    let (x, u, o, _) = one(
        &tm,
        Vec3::new(0.2, 0.3, 0.05),
        Vec3::new(0.5, 0.4, 7.0),
        1.0,
    );
    assert_eq!(o, Outcome::Done);
    assert!(close(x, Vec3::new(0.7, 0.7, 0.05)), "{x:?}");
    assert_eq!(u.z, 7.0, "the velocity keeps its empty component");
}

#[test]
fn degenerate_starts_zero_and_in_plane_displacements() {
    let tm = TrackMesh::new(unit_box(&[])).unwrap();
    let mut rng = Pcg64::seed_from_u64(3);
    let starts = [
        Vec3::new(0.5, 0.5, 0.5),       // vertex shared by 8 cells
        Vec3::new(0.5, 0.5, 0.3),       // edge
        Vec3::new(0.5, 0.3, 0.3),       // face
        Vec3::new(0.25, 0.75, 0.5),     // vertex
        Vec3::new(0.375, 0.375, 0.375), // cell centre (a tet vertex of every tet)
        Vec3::new(0.5, 0.375, 0.375),   // face centre
    ];
    for x0 in starts {
        for k in 0..200 {
            let u = Vec3::new(
                rng.gen_range(-1.0..1.0),
                rng.gen_range(-1.0..1.0),
                rng.gen_range(-1.0..1.0),
            ) * if k % 2 == 0 { 0.2 } else { 1e-9 };
            let (x, _, o, _) = one(&tm, x0, u, 1.0);
            assert_eq!(o, Outcome::Done);
            assert!(close(x, x0 + u), "{x0:?} + {u:?} gave {x:?}");
        }
        // Axis-aligned moves from the start: along the faces and edges through it.
        for d in 0..3 {
            for s in [-0.2, 0.2] {
                let mut u = Vec3::zeros();
                u[d] = s;
                let (x, _, o, _) = one(&tm, x0, u, 1.0);
                assert_eq!(o, Outcome::Done);
                assert!(close(x, x0 + u));
            }
        }
        // Zero displacement: no crossing, nothing changes.
        let mut x = x0;
        let mut u = Vec3::new(1.0, 2.0, 3.0);
        let mut t = tm.locate(&x).unwrap();
        let t0 = t;
        let (o, c) = tm.track(&mut x, &mut u, &mut t, 0.0, 1.0, 0).unwrap();
        assert_eq!((o, c, x, t), (Outcome::Done, 0, x0, t0));
    }
    // Along an internal face for several cells, then along the wall face.
    let (x, _, o, _) = one(&tm, Vec3::new(0.5, 0.1, 0.3), Vec3::new(0.0, 0.8, 0.0), 1.0);
    assert_eq!(o, Outcome::Done);
    assert!(close(x, Vec3::new(0.5, 0.9, 0.3)));
    let (x, _, o, _) = one(&tm, Vec3::new(1.0, 0.1, 0.3), Vec3::new(0.0, 0.8, 0.1), 1.0);
    assert_eq!(o, Outcome::Done);
    assert!(close(x, Vec3::new(1.0, 0.9, 0.4)));
}

#[test]
fn identical_results_for_any_thread_count() {
    let tm = TrackMesh::new(distorted_box([12, 10, 8], 0.3, 5)).unwrap();
    let mut tm = tm;
    for k in tm.boundary.kinds.iter_mut() {
        *k = rarefoam::mesh::boundary::PatchKind::Symmetry;
    }
    let base = random_particles(&tm, 20_000, 1.0, 9);
    let run = |threads: usize| -> Particles {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut p = base.clone();
        let mut o = vec![Outcome::Done; p.len()];
        pool.install(|| {
            for _ in 0..20 {
                tm.move_all(&mut p, 0.2, &mut o).unwrap();
            }
        });
        p
    };
    let a = run(1);
    let b = run(2);
    let c = run(3);
    assert_eq!(a.position, b.position);
    assert_eq!(a.tet, b.tet);
    assert_eq!(a.velocity, c.velocity);
    assert_eq!(a.position, c.position);
}

#[test]
fn point_outside_the_mesh_is_an_error_naming_it() {
    let tm = TrackMesh::new(unit_box(&[])).unwrap();
    let e = tm.locate(&Vec3::new(1.5, 0.5, 0.5)).unwrap_err();
    assert!(
        e.to_string().contains("(1.5 0.5 0.5) is outside the mesh"),
        "{e}"
    );
    let mut p = Particles::default();
    let e = tm
        .place(
            &mut p,
            &[Vec3::new(0.5, 0.5, 0.5), Vec3::new(0.5, -1e-3, 0.5)],
            &[Vec3::zeros(); 2],
        )
        .unwrap_err();
    assert!(e.to_string().contains("(particle 1)"), "{e}");
}

#[test]
fn inconsistent_faces_are_refused_naming_the_cell() {
    let mut m = unit_box(&[]);
    // Face 0 (internal, cell 0 | cell 1): move one vertex label so the face no longer closes
    // cell 0.
    let i = m.faces.offsets[0] as usize;
    let other = m.faces.labels[i] + 7;
    m.faces.labels[i] = other;
    let e = TrackMesh::new(m).unwrap_err();
    assert!(matches!(e, TrackError::OpenCell { .. }), "{e}");
    assert!(e.to_string().contains("cell"), "{e}");
    assert!(e.to_string().contains("not closed"), "{e}");
}

#[test]
fn unsupported_and_rotational_patches_are_refused() {
    let e = TrackMesh::new(unit_box(&[("xMin", "processor")])).unwrap_err();
    let s = e.to_string();
    assert!(
        s.contains("'xMin'") && s.contains("processor") && s.contains("symmetryPlane"),
        "{s}"
    );
    let mut m = unit_box(&[("xMin", "cyclic"), ("yMax", "cyclic")]);
    m.patches[0].neighbour_patch = Some("yMax".into());
    m.patches[3].neighbour_patch = Some("xMin".into());
    let e = TrackMesh::new(m).unwrap_err();
    assert!(
        matches!(e, TrackError::Boundary(BoundaryError::Cyclic { .. })),
        "{e}"
    );
    assert!(e.to_string().contains("rotational"), "{e}");
    let mut m = unit_box(&[("xMin", "cyclic")]);
    m.patches[0].neighbour_patch = Some("nowhere".into());
    let e = TrackMesh::new(m).unwrap_err();
    assert!(e.to_string().contains("'nowhere'"), "{e}");
}

#[test]
fn crossing_limit_is_an_error_naming_particle_and_cell() {
    let mut tm = TrackMesh::new(unit_box(&[("xMax", "symmetry"), ("xMin", "symmetry")])).unwrap();
    tm.max_crossings = 50;
    let mut x = Vec3::new(0.1, 0.5, 0.5);
    // 400 cell widths: beyond the limit on the fast (face) path and on the tet path.
    let mut u = Vec3::new(100.0, 0.0, 0.0);
    let mut t = tm.locate(&x).unwrap();
    let e = tm.track(&mut x, &mut u, &mut t, 1.0, 1.0, 42).unwrap_err();
    let s = e.to_string();
    assert!(
        s.contains("particle 42 in cell") && s.contains("limit 50"),
        "{s}"
    );
}

#[test]
fn outflow_removes_particles_and_accounts_for_every_one() {
    let mut m = distorted_box([8, 7, 6], 0.3, 13);
    for p in m.patches.iter_mut() {
        p.patch_type = "patch".into();
    }
    let tm = TrackMesh::new(m).unwrap();
    let mut parts = random_particles(&tm, 5000, 1.0, 14);
    let n0 = parts.len();
    let mut left = 0;
    let mut outcome = vec![Outcome::Done; parts.len()];
    for _ in 0..40 {
        outcome.resize(parts.len(), Outcome::Done);
        tm.move_all(&mut parts, 0.05, &mut outcome).unwrap();
        let mut i = 0;
        while i < parts.len() {
            if let Outcome::Left { face, fraction, .. } = outcome[i] {
                // On the boundary face it left through (the box faces are planes).
                let x = parts.position[i];
                let fc = tm.geom.face_centres[face as usize];
                let a = tm.geom.face_areas[face as usize];
                assert!(((x - fc).dot(&a) / a.norm()).abs() < 1e-12);
                assert!((0.0..=1.0).contains(&fraction));
                parts.swap_remove(i);
                outcome.swap_remove(i);
                left += 1;
            } else {
                assert!(tm.is_in_cell(parts.tet[i].cell as usize, &parts.position[i]));
                i += 1;
            }
        }
    }
    assert_eq!(left + parts.len(), n0);
    assert!(left > n0 / 2, "only {left} of {n0} left in 40 steps");
}
