//! Geometry: the same bits for any number of threads; exact values on simple shapes.

use rarefoam::foam::mesh_io::{Faces, PolyMesh, Vec3};
use rarefoam::mesh::generate::hex_box;
use rarefoam::mesh::geometry::MeshGeometry;

/// A box with its interior points moved (so faces are warped and sums are not exact).
fn distorted_box() -> PolyMesh {
    let mut m = hex_box([23, 17, 11], Vec3::zeros(), Vec3::new(2.3, 1.7, 1.1));
    for (i, p) in m.points.iter_mut().enumerate() {
        let on_boundary = p.x == 0.0
            || p.y == 0.0
            || p.z == 0.0
            || (p.x - 2.3).abs() < 1e-12
            || (p.y - 1.7).abs() < 1e-12
            || (p.z - 1.1).abs() < 1e-12;
        if !on_boundary {
            let s = (i as f64 * 0.7).sin() * 0.03;
            *p += Vec3::new(s, -0.5 * s, 0.25 * s);
        }
    }
    m
}

fn geometry_with_threads(mesh: &PolyMesh, n: usize) -> MeshGeometry {
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .unwrap()
        .install(|| MeshGeometry::new(mesh))
}

#[test]
fn geometry_is_bit_identical_for_any_thread_count() {
    let m = distorted_box();
    let one = geometry_with_threads(&m, 1);
    for n in [2, 3, 8] {
        let g = geometry_with_threads(&m, n);
        assert!(g == one, "{n} threads give different bits from 1 thread");
    }
    let report1 = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| rarefoam::apps::check_mesh::report(&m, 17));
    let report4 = rayon::ThreadPoolBuilder::new()
        .num_threads(4)
        .build()
        .unwrap()
        .install(|| rarefoam::apps::check_mesh::report(&m, 17));
    assert_eq!(report1, report4);
}

#[test]
fn volumes_add_up_and_centres_are_right_on_a_distorted_box() {
    let m = distorted_box();
    let g = MeshGeometry::new(&m);
    let total: f64 = g.cell_volumes.iter().sum();
    assert!(
        (total - 2.3 * 1.7 * 1.1).abs() < 1e-12,
        "total volume {total}"
    );
    // The volume-weighted centre of all cells is the box centre: exactly for planar faces; the
    // pyramid centre 3/4 fc + 1/4 cEst is an approximation on these warped faces (about 1e-7).
    let mut c = Vec3::zeros();
    for (x, v) in g.cell_centres.iter().zip(&g.cell_volumes) {
        c += x * *v;
    }
    c /= total;
    assert!(
        (c - Vec3::new(1.15, 0.85, 0.55)).norm() < 1e-6,
        "centroid {c:?}"
    );
    let flat = hex_box([5, 4, 3], Vec3::zeros(), Vec3::new(2.3, 1.7, 1.1));
    let gf = MeshGeometry::new(&flat);
    let mut c = Vec3::zeros();
    for (x, v) in gf.cell_centres.iter().zip(&gf.cell_volumes) {
        c += x * *v;
    }
    c /= gf.cell_volumes.iter().sum::<f64>();
    assert!(
        (c - Vec3::new(1.15, 0.85, 0.55)).norm() < 1e-14,
        "centroid {c:?}"
    );
    assert!(g.cell_volumes.iter().all(|&v| v > 0.0));
}

#[test]
fn a_tetrahedron_and_its_triangle_faces() {
    // One tetrahedron (0,0,0) (1,0,0) (0,1,0) (0,0,1): volume 1/6, centroid (1/4, 1/4, 1/4).
    let points = vec![
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
        Vec3::new(0.0, 0.0, 1.0),
    ];
    let mut faces = Faces::new();
    for f in [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]] {
        faces.push(&f);
    }
    let m = PolyMesh {
        points,
        faces,
        owner: vec![0; 4],
        neighbour: vec![],
        patches: vec![rarefoam::foam::mesh_io::Patch {
            name: "walls".into(),
            patch_type: "wall".into(),
            n_faces: 4,
            start_face: 0,
            in_groups: vec![],
            physical_type: None,
            neighbour_patch: None,
            extra: vec![],
        }],
        ..Default::default()
    };
    let g = MeshGeometry::new(&m);
    assert!((g.cell_volumes[0] - 1.0 / 6.0).abs() < 1e-15);
    assert!((g.cell_centres[0] - Vec3::new(0.25, 0.25, 0.25)).norm() < 1e-15);
    assert!((g.face_areas[3] - Vec3::new(0.5, 0.5, 0.5)).norm() < 1e-15);
    let r = rarefoam::apps::check_mesh::report(&m, 6);
    assert!(r.contains("tetrahedra:    1"), "{r}");
    assert!(r.contains("Mesh OK."), "{r}");
}

#[test]
fn an_inconsistent_mesh_is_reported_not_a_panic() {
    let mut m = hex_box([2, 2, 2], Vec3::zeros(), Vec3::new(1.0, 1.0, 1.0));
    m.faces.labels[3] = 1000;
    let r = rarefoam::apps::check_mesh::report(&m, 6);
    assert!(r.contains("face 0 uses point 1000"), "{r}");
    assert!(r.contains("Failed 1 mesh checks."), "{r}");
}
