//! Free-molecular check: a uniform gas of non-colliding particles in a closed box with specular
//! (symmetryPlane) walls stays uniform. The cell counts are compared with the expected counts
//! (particles times the cell's share of the volume) by a chi-square test at significance p = 1e-3,
//! the threshold computed from the chi-square distribution with (cells - 1) degrees of freedom.

#[path = "common/tracking.rs"]
mod tracking_common;
use nalgebra::Matrix3;
use rarefoam::mesh::track::{Outcome, TrackMesh};
use tracking_common::*;

/// Volume of each cell as the union of its tets (cell centre, face centre, edge), computed here
/// independently of the geometry module's pyramid volumes.
fn tet_volumes(tm: &TrackMesh) -> Vec<f64> {
    (0..tm.n_cells())
        .map(|c| {
            let cc = tm.geom.cell_centres[c];
            let mut v = 0.0;
            for &f in tm.cells.get(c) {
                let fc = tm.geom.face_centres[f as usize];
                let pts = tm.mesh.faces.get(f as usize);
                for i in 0..pts.len() {
                    let a = tm.mesh.points[pts[i] as usize];
                    let b = tm.mesh.points[pts[(i + 1) % pts.len()] as usize];
                    v += Matrix3::from_columns(&[fc - cc, a - cc, b - cc])
                        .determinant()
                        .abs()
                        / 6.0;
                }
            }
            v
        })
        .collect()
}

fn chi2(tm: &TrackMesh, cells: impl Iterator<Item = u32>, n: usize, vols: &[f64]) -> f64 {
    let total: f64 = vols.iter().sum();
    let mut counts = vec![0usize; tm.n_cells()];
    for c in cells {
        counts[c as usize] += 1;
    }
    counts
        .iter()
        .zip(vols)
        .map(|(&o, &v)| {
            let e = n as f64 * v / total;
            (o as f64 - e).powi(2) / e
        })
        .sum()
}

#[test]
fn chi2_quantile_matches_tables() {
    // Tabulated upper quantiles: chi2(0.001; 1) = 10.828, chi2(0.001; 10) = 29.588,
    // chi2(0.05; 100) = 124.342.
    assert!((chi2_quantile_upper(1.0, 1e-3) - 10.828).abs() < 1e-3);
    assert!((chi2_quantile_upper(10.0, 1e-3) - 29.588).abs() < 1e-3);
    assert!((chi2_quantile_upper(100.0, 0.05) - 124.342).abs() < 1e-3);
}

#[test]
fn uniform_gas_stays_uniform_in_specular_box() {
    let mut mesh = distorted_box([10, 8, 6], 0.3, 11);
    for p in mesh.patches.iter_mut() {
        p.patch_type = "symmetryPlane".to_string();
    }
    let tm = TrackMesh::new(mesh).unwrap();
    let n = 200_000;
    let mut parts = random_particles(&tm, n, 1.0, 12);
    let vols = tet_volumes(&tm);
    let dof = (tm.n_cells() - 1) as f64;
    let p = 1e-3;
    let threshold = chi2_quantile_upper(dof, p);
    let c0 = chi2(&tm, parts.tet.iter().map(|t| t.cell), n, &vols);
    let h = typical_cell_size(&tm);
    let dt = 1.3 * h;
    let mut outcome = vec![Outcome::Done; n];
    let mut crossings = 0;
    for _ in 0..60 {
        crossings += tm.move_all(&mut parts, dt, &mut outcome).unwrap();
        assert!(outcome.iter().all(|o| *o == Outcome::Done));
    }
    assert_eq!(parts.len(), n);
    let c1 = chi2(&tm, parts.tet.iter().map(|t| t.cell), n, &vols);
    // The recorded cells agree with the point-in-cell test.
    let c1_located = chi2(
        &tm,
        parts.position.iter().map(|x| tm.locate(x).unwrap().cell),
        n,
        &vols,
    );
    eprintln!(
        "{} cells, {n} particles, 60 steps, {crossings} crossings: chi2 initial {c0:.1}, after \
         {c1:.1} (located {c1_located:.1}); threshold at p = {p} with {dof} dof: {threshold:.1}",
        tm.n_cells()
    );
    assert!(
        c0 < threshold,
        "initial sample not uniform: {c0} >= {threshold}"
    );
    assert!(
        c1 < threshold,
        "not uniform after the moves: {c1} >= {threshold}"
    );
    assert!(c1_located < threshold);
    // The test is able to fail: the same particles counted against the wrong volumes (all cells
    // equal) are far from the threshold on this distorted mesh.
    let equal = vec![1.0; tm.n_cells()];
    let c_wrong = chi2(&tm, parts.tet.iter().map(|t| t.cell), n, &equal);
    assert!(c_wrong > threshold, "{c_wrong}");
}
