//! Axisymmetric geometry: the 2-D (x, r) mode against the exact 3-D straight line, a uniform 3-D
//! gas staying uniform per unit volume of revolution (without and with radial weighting), the
//! clone/delete rule conserving mass, momentum and energy on average, the soak (no particle lost
//! or outside its cell), volumes of revolution (Pappus), and the bad-input errors.

#![allow(clippy::needless_range_loop)]

#[path = "common/tracking.rs"]
mod tracking_common;
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, StandardNormal};
use rand_pcg::Pcg64;
use rarefoam::foam::mesh_io::{PolyMesh, Vec3};
use rarefoam::mesh::axisym::{copies, RadialWeighting};
use rarefoam::mesh::generate::hex_box;
use rarefoam::mesh::track::{Outcome, Particles, TrackError, TrackMesh};
use rarefoam::rng::{stream, Purpose};
use tracking_common::*;

const R: f64 = 0.5;

/// A 2-D axisymmetric mesh: x in [0, 1] (axis), y in [0, R] (radius), one cell thick in z with
/// empty front and back; the axis patch (yMin) and the other sides symmetryPlane. Internal points
/// are moved in x-y by up to `frac` of the cell size (the same for both z layers, so the cells stay
/// extruded prisms with straight edges).
fn axi_mesh(n: [usize; 2], frac: f64, seed: u64) -> PolyMesh {
    let mut m = hex_box(
        [n[0], n[1], 1],
        Vec3::new(0.0, 0.0, -0.01),
        Vec3::new(1.0, R, 0.01),
    );
    let (px, py) = (n[0] + 1, n[1] + 1);
    let h = (1.0 / n[0] as f64).min(R / n[1] as f64);
    let mut rng = Pcg64::seed_from_u64(seed);
    let shifts: Vec<(f64, f64)> = (0..px * py)
        .map(|_| {
            (
                rng.gen_range(-1.0..1.0) * frac * h * 0.7,
                rng.gen_range(-1.0..1.0) * frac * h * 0.7,
            )
        })
        .collect();
    for k in 0..2 {
        for j in 1..py - 1 {
            for i in 1..px - 1 {
                let p = &mut m.points[i + px * (j + py * k)];
                p.x += shifts[i + px * j].0;
                p.y += shifts[i + px * j].1;
            }
        }
    }
    for p in m.patches.iter_mut() {
        p.patch_type = if p.name.starts_with('z') {
            "empty"
        } else {
            "symmetryPlane"
        }
        .into();
    }
    m
}

fn axi_track_mesh(n: [usize; 2], frac: f64, seed: u64) -> TrackMesh {
    let mut tm = TrackMesh::new(axi_mesh(n, frac, seed)).unwrap();
    tm.set_axisymmetric().unwrap();
    tm
}

#[test]
fn move_follows_the_3d_straight_line() {
    let tm = axi_track_mesh([12, 8], 0.25, 1);
    let mut rng = Pcg64::seed_from_u64(2);
    for _ in 0..2000 {
        // Start anywhere; a 3-D velocity; a time short enough to stay inside the cylinder.
        let x0 = Vec3::new(rng.gen_range(0.2..0.8), rng.gen_range(0.0..0.3), 0.0);
        let u0 = Vec3::new(
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
        );
        let t = 0.15;
        let y1 = x0.y + u0.y * t;
        let z1 = u0.z * t;
        let r1 = (y1 * y1 + z1 * z1).sqrt();
        let mut x = x0;
        let mut u = u0;
        let mut tet = tm.locate(&x).unwrap();
        let (o, _) = tm.track(&mut x, &mut u, &mut tet, t, 1.0, 0).unwrap();
        assert_eq!(o, Outcome::Done);
        assert!(
            (x.x - (x0.x + u0.x * t)).abs() < 1e-13 && (x.y - r1).abs() < 1e-13,
            "{x:?}"
        );
        assert_eq!(x.z, 0.0);
        // Velocity rotated into the new meridional plane: v_x kept, |v| kept, the radial component
        // is the 3-D velocity's component along the new radial direction.
        assert_eq!(u.x, u0.x);
        assert!((u.norm() - u0.norm()).abs() < 1e-13);
        assert!((u.y - (u0.y * y1 + u0.z * z1) / r1).abs() < 1e-13);
        assert!(
            tm.is_in_cell(tet.cell as usize, &x),
            "{x:?} not in cell {}",
            tet.cell
        );
    }
}

#[test]
fn volumes_of_revolution_are_exact() {
    // Pappus on straight-edged cells: the sum is the cylinder's volume, and each cell's volume is
    // the integral of 2 pi r over its polygon, computed here by the shoelace-type formula
    // V = (2 pi / 6) sum (x_i y_{i+1} - x_{i+1} y_i)(y_i + y_{i+1}) (orientation-signed).
    let tm = axi_track_mesh([10, 7], 0.3, 3);
    let v = tm.revolution_volumes().unwrap();
    let total: f64 = v.iter().sum();
    let cyl = std::f64::consts::PI * R * R * 1.0;
    assert!((total - cyl).abs() < 1e-12 * cyl, "{total} vs {cyl}");
    for c in 0..tm.n_cells() {
        // The cell's front face (z = -0.01).
        let f = *tm
            .cells
            .get(c)
            .iter()
            .find(|&&f| {
                let a = tm.geom.face_areas[f as usize];
                a.z.abs() > 0.9 * a.norm() && tm.geom.face_centres[f as usize].z < 0.0
            })
            .unwrap();
        let pts: Vec<Vec3> = tm
            .mesh
            .faces
            .get(f as usize)
            .iter()
            .map(|&l| tm.mesh.points[l as usize])
            .collect();
        let mut s = 0.0;
        for i in 0..pts.len() {
            let (a, b) = (pts[i], pts[(i + 1) % pts.len()]);
            s += (a.x * b.y - b.x * a.y) * (a.y + b.y);
        }
        let exact = (2.0 * std::f64::consts::PI / 6.0 * s).abs();
        assert!(
            (v[c] - exact).abs() < 1e-12 * exact,
            "cell {c}: {} vs {exact}",
            v[c]
        );
    }
}

/// Uniform 3-D gas in the cylinder: x uniform, r with density 2r/R^2, isotropic Gaussian velocity
/// (per particle, the meridional frame is the particle's own).
fn uniform_gas(tm: &TrackMesh, n: usize, seed: u64) -> Particles {
    let mut rng = Pcg64::seed_from_u64(seed);
    let mut pos = Vec::with_capacity(n);
    let mut vel = Vec::with_capacity(n);
    for _ in 0..n {
        let x = rng.gen_range(0.0..1.0);
        let r = R * rng.gen::<f64>().sqrt();
        pos.push(Vec3::new(x, r, 0.0));
        let g = |r: &mut Pcg64| -> f64 { StandardNormal.sample(r) };
        vel.push(Vec3::new(g(&mut rng), g(&mut rng), g(&mut rng)));
    }
    let mut p = Particles::default();
    tm.place(&mut p, &pos, &vel).unwrap();
    p
}

fn counts(tm: &TrackMesh, p: &Particles) -> Vec<f64> {
    let mut c = vec![0.0; tm.n_cells()];
    for t in &p.tet {
        c[t.cell as usize] += 1.0;
    }
    c
}

fn chi2(obs: &[f64], expected_share: &[f64]) -> f64 {
    let n: f64 = obs.iter().sum();
    let tot: f64 = expected_share.iter().sum();
    obs.iter()
        .zip(expected_share)
        .map(|(&o, &e)| {
            let e = n * e / tot;
            (o - e).powi(2) / e
        })
        .sum()
}

fn step_specular(tm: &TrackMesh, p: &mut Particles, dt: f64) {
    let mut o = vec![Outcome::Done; p.len()];
    tm.move_all(p, dt, &mut o).unwrap();
    for (i, oi) in o.iter().enumerate() {
        assert_eq!(*oi, Outcome::Done, "particle {i}: symmetry planes only");
    }
}

#[test]
fn uniform_gas_stays_uniform_per_volume_of_revolution() {
    let tm = axi_track_mesh([16, 10], 0.25, 4);
    let n = 100_000;
    let mut p = uniform_gas(&tm, n, 5);
    let v = tm.revolution_volumes().unwrap();
    // Threshold: the chi-square quantile at p = 1e-3 with cells - 1 degrees of freedom (the counts
    // are multinomial with the cells' shares of the volume).
    let limit = chi2_quantile_upper((tm.n_cells() - 1) as f64, 1e-3);
    let c0 = chi2(&counts(&tm, &p), &v);
    for _ in 0..40 {
        // About one cell size per step at the mean speed.
        step_specular(&tm, &mut p, 0.04);
    }
    let c = counts(&tm, &p);
    let c1 = chi2(&c, &v);
    // The same counts against the 2-D areas (the classic mistake) must fail: the test can fail.
    let areas: Vec<f64> = (0..tm.n_cells()).map(|i| tm.geom.cell_volumes[i]).collect();
    let c_area = chi2(&c, &areas);
    eprintln!(
        "axisymmetric uniform gas: chi2 {c0:.1} at the start, {c1:.1} after 40 steps (limit \
         {limit:.1} at p = 1e-3, {} dof); against 2-D areas {c_area:.1}",
        tm.n_cells() - 1
    );
    assert!(c0 < limit && c1 < limit);
    assert!(c_area > 10.0 * limit);
}

/// Upper quantile of Student's t with `nu` degrees of freedom at two-sided probability `p`
/// (Simpson integration of the density, bisection).
fn t_quantile_two_sided(nu: f64, p: f64) -> f64 {
    let lnc =
        ln_gamma((nu + 1.0) / 2.0) - ln_gamma(nu / 2.0) - 0.5 * (nu * std::f64::consts::PI).ln();
    let pdf = |t: f64| (lnc - (nu + 1.0) / 2.0 * (1.0 + t * t / nu).ln()).exp();
    let tail = |t: f64| {
        // Integral from t to 200 (the rest is negligible for nu >= 5 at these p).
        let (a, b, m) = (t, 200.0, 20_000);
        let h = (b - a) / m as f64;
        let mut s = pdf(a) + pdf(b);
        for i in 1..m {
            s += pdf(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
        }
        2.0 * s * h / 3.0
    };
    let (mut lo, mut hi) = (0.0, 50.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if tail(mid) > p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn t_quantile_matches_tables() {
    // Two-sided 5 % and 0.1 % points: t(10) = 2.228, 4.587; t(20) = 2.086, 3.850.
    assert!((t_quantile_two_sided(10.0, 0.05) - 2.228).abs() < 2e-3);
    assert!((t_quantile_two_sided(10.0, 1e-3) - 4.587).abs() < 2e-3);
    assert!((t_quantile_two_sided(20.0, 0.05) - 2.086).abs() < 2e-3);
    assert!((t_quantile_two_sided(20.0, 1e-3) - 3.850).abs() < 2e-3);
}

/// One replica of the weighted gas: the share of simulator particles in each radial row of cells
/// after `steps` steps with clone/delete on every weight change.
fn weighted_replica(
    tm: &TrackMesh,
    rw: &RadialWeighting,
    rows: &[usize],
    n: usize,
    seed: u64,
    steps: usize,
) -> Vec<f64> {
    let w = rw.cell_weights(&tm.cell_radii().unwrap());
    // Start: uniform in volume, kept with probability 1 / w (w >= 1): simulator density 1 / w.
    let all = uniform_gas(tm, n, seed);
    let mut rng = stream(seed, 0, Purpose::Initialise, 0);
    let mut p = Particles::default();
    for i in 0..all.len() {
        if rng.gen::<f64>() < 1.0 / w[all.tet[i].cell as usize] {
            p.position.push(all.position[i]);
            p.velocity.push(all.velocity[i]);
            p.tet.push(all.tet[i]);
        }
    }
    for s in 0..steps {
        let before: Vec<u32> = p.tet.iter().map(|t| t.cell).collect();
        step_specular(tm, &mut p, 0.04);
        let mut rng = stream(seed, s as u64 + 1, Purpose::RadialWeighting, 0);
        let mut q = Particles::default();
        for i in 0..p.len() {
            let ratio = w[before[i] as usize] / w[p.tet[i].cell as usize];
            let k = if before[i] == p.tet[i].cell {
                1
            } else {
                copies(ratio, rng.gen())
            };
            for _ in 0..k {
                q.position.push(p.position[i]);
                q.velocity.push(p.velocity[i]);
                q.tet.push(p.tet[i]);
            }
        }
        p = q;
    }
    let mut share = vec![0.0; rows.iter().max().unwrap() + 1];
    for t in &p.tet {
        share[rows[t.cell as usize]] += 1.0;
    }
    let tot: f64 = share.iter().sum();
    share.iter().map(|s| s / tot).collect()
}

#[test]
fn weighted_uniform_gas_stays_uniform() {
    // maxRadialWeightingFactor 4: weights 1 (axis) to 5 (outer radius).
    let tm = axi_track_mesh([12, 8], 0.0, 6);
    let radii = tm.cell_radii().unwrap();
    let rw = RadialWeighting {
        max_factor: 4.0,
        r_max: R,
    };
    let w = rw.cell_weights(&radii);
    let v = tm.revolution_volumes().unwrap();
    // Radial rows of the (undistorted) mesh: cell index / 12.
    let rows: Vec<usize> = (0..tm.n_cells()).map(|c| c / 12).collect();
    let n_rows = 8;
    let mut expected = vec![0.0; n_rows];
    for c in 0..tm.n_cells() {
        expected[rows[c]] += v[c] / w[c];
    }
    let tot: f64 = expected.iter().sum();
    let expected: Vec<f64> = expected.iter().map(|e| e / tot).collect();
    // Replicas (independent seeds): clones travel with their originals (no collisions), so the
    // counts are over-dispersed; the spread across replicas gives each row's standard error, and
    // each row's mean share is tested against the expected share with Student's t at two-sided
    // p = 1e-3 / rows (Bonferroni over the rows).
    let n_rep = 12;
    let shares: Vec<Vec<f64>> = (0..n_rep)
        .map(|r| weighted_replica(&tm, &rw, &rows, 30_000, 100 + r as u64, 30))
        .collect();
    let tcrit = t_quantile_two_sided((n_rep - 1) as f64, 1e-3 / n_rows as f64);
    let mut worst: f64 = 0.0;
    let mut unweighted_worst: f64 = 0.0;
    // Without the weights (shares proportional to the volumes): must be rejected.
    let mut vshare = vec![0.0; n_rows];
    for c in 0..tm.n_cells() {
        vshare[rows[c]] += v[c];
    }
    let vt: f64 = vshare.iter().sum();
    for j in 0..n_rows {
        let m = shares.iter().map(|s| s[j]).sum::<f64>() / n_rep as f64;
        let var = shares.iter().map(|s| (s[j] - m).powi(2)).sum::<f64>() / (n_rep - 1) as f64;
        let se = (var / n_rep as f64).sqrt();
        let t = (m - expected[j]) / se;
        worst = worst.max(t.abs());
        unweighted_worst = unweighted_worst.max(((m - vshare[j] / vt) / se).abs());
        eprintln!(
            "row {j}: share {m:.5} +- {se:.5}, expected {:.5}, t = {t:.2}",
            expected[j]
        );
    }
    eprintln!("weighted gas: max |t| {worst:.2} (limit {tcrit:.2}); against unweighted shares {unweighted_worst:.1}");
    assert!(worst < tcrit);
    assert!(unweighted_worst > 3.0 * tcrit);
}

#[test]
fn clone_and_delete_conserve_mass_momentum_energy_on_average() {
    let mut rng = stream(9, 0, Purpose::RadialWeighting, 0);
    let n = 200_000;
    for ratio in [0.27, 0.5, 0.83, 1.0, 1.37, 2.0, 2.61, 4.5] {
        let (w_old, w_new) = (3.0 * ratio, 3.0);
        // Sums of the real-molecule totals before (w_old per particle) and after (copies x w_new),
        // and of their squared differences per particle (for the standard error).
        let mut d = [0.0f64; 5];
        let mut d2 = [0.0f64; 5];
        let mut mean_copies = 0.0;
        for _ in 0..n {
            let u = Vec3::new(
                StandardNormal.sample(&mut rng),
                StandardNormal.sample(&mut rng),
                {
                    let z: f64 = StandardNormal.sample(&mut rng);
                    z + 0.5
                },
            );
            let k = copies(ratio, rng.gen());
            mean_copies += k as f64;
            let q = [1.0, u.x, u.y, u.z, 0.5 * u.norm_squared()];
            for j in 0..5 {
                let diff = (k as f64 * w_new - w_old) * q[j];
                d[j] += diff;
                d2[j] += diff * diff;
            }
        }
        mean_copies /= n as f64;
        // The mean number of copies is the ratio; each total agrees within 5 standard errors
        // (a 5-sigma two-sided normal bound: p < 6e-7 per check).
        assert!(
            (mean_copies - ratio).abs() < 5.0 * (ratio.max(1e-3) / n as f64).sqrt() + 1e-12,
            "ratio {ratio}: {mean_copies}"
        );
        for j in 0..5 {
            let se = (d2[j] - d[j] * d[j] / n as f64).max(0.0).sqrt();
            assert!(
                d[j].abs() <= 5.0 * se + 1e-9,
                "ratio {ratio}, moment {j}: difference {} vs standard error {se}",
                d[j]
            );
        }
        if ratio == 1.0 {
            assert!(d.iter().all(|x| *x == 0.0));
        }
    }
    // Whole ratios clone deterministically.
    assert_eq!(copies(3.0, 0.999), 3);
    assert_eq!(copies(2.5, 0.49), 3);
    assert_eq!(copies(2.5, 0.51), 2);
    assert_eq!(copies(0.3, 0.29), 1);
    assert_eq!(copies(0.3, 0.31), 0);
}

#[test]
fn soak_axisymmetric_mesh() {
    let mut tm = axi_track_mesh([24, 14], 0.3, 7);
    for p in tm.mesh.patches.clone().iter().enumerate() {
        if p.1.name == "xMin" || p.1.name == "xMax" || p.1.name == "yMax" {
            tm.boundary.kinds[p.0] = rarefoam::mesh::boundary::PatchKind::Wall;
        }
    }
    let h = typical_cell_size(&tm);
    let n = std::env::var("TRACKING_SOAK_N")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20_000);
    let steps = std::env::var("TRACKING_SOAK_STEPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(100);
    let mut parts = random_particles(&tm, n, 1.0, 8);
    let s = soak(&mut tm, &mut parts, steps, 1.5 * h);
    eprintln!(
        "axisymmetric 2-D mesh: {} cells, {} particles x {steps} steps: {} crossings, {} wall \
         hits, {} lost, {} outside their cell",
        tm.n_cells(),
        parts.len(),
        s.crossings,
        s.wall_hits,
        s.lost,
        s.outside
    );
    assert_eq!((s.lost, s.outside), (0, 0));
    assert!(s.wall_hits > 0 && s.crossings > s.moves);
}

#[test]
fn bad_axisymmetric_input_is_refused_naming_it() {
    // A point below the axis.
    let mut m = axi_mesh([6, 4], 0.0, 1);
    let i = m
        .points
        .iter()
        .position(|p| p.y == 0.0 && p.x > 0.4)
        .unwrap();
    m.points[i].y = -0.01;
    let mut tm = TrackMesh::new(m).unwrap();
    let e = tm.set_axisymmetric().unwrap_err();
    let s = e.to_string();
    assert!(matches!(e, TrackError::Axisymmetric(_)), "{s}");
    assert!(
        s.contains(&format!("point {i} ")) && s.contains("y < 0") && s.contains("cell"),
        "{s}"
    );
    // A 3-D mesh (no empty patches).
    let mut tm = TrackMesh::new(hex_box([3, 3, 3], Vec3::zeros(), Vec3::repeat(1.0))).unwrap();
    let s = tm.set_axisymmetric().unwrap_err().to_string();
    assert!(
        s.contains("one cell thick in z") && s.contains("empty"),
        "{s}"
    );
    // A non-convex cell: an internal point pushed across its neighbours' diagonal.
    let mut m = axi_mesh([6, 4], 0.0, 1);
    for p in m.points.iter_mut() {
        if (p.x - 0.5).abs() < 1e-9 && (p.y - 0.25).abs() < 1e-9 {
            p.x += 0.17;
        }
    }
    let mut tm = TrackMesh::new(m).unwrap();
    let s = tm.set_axisymmetric().unwrap_err().to_string();
    assert!(s.contains("is not convex") && s.contains("cell "), "{s}");
}

#[test]
fn wedge_meshes_are_checked_and_give_volumes_of_revolution() {
    if !openfoam_available("blockMesh") {
        return;
    }
    let case = block_mesh_case(AXI_WEDGE);
    let mesh = read_mesh(case.path());
    let mut tm = TrackMesh::new(mesh.clone()).unwrap();
    let angle = tm.wedge_angle.unwrap();
    // The blockMesh points of the outer edge: (y, +-z) = (0.49809735, +-0.04357787), about 5 deg.
    let (y, z) = (0.49809735f64, 0.04357787f64);
    let half = (z / y).atan();
    assert!((angle - 2.0 * half).abs() < 1e-12, "{angle}");
    // The wedge's cross-section is the triangle (axis, outer edge) of area y z per unit length;
    // its volume of revolution is that times 2 pi / angle (length 1).
    let v: f64 = tm.revolution_volumes().unwrap().iter().sum();
    let exact = y * z * std::f64::consts::PI / half;
    assert!((v - exact).abs() < 1e-12 * exact, "{v} vs {exact}");
    // 2-D mode refuses a wedge mesh.
    let s = tm.set_axisymmetric().unwrap_err().to_string();
    assert!(s.contains("wedge"), "{s}");
    // An asymmetric wedge: tilt the front plane (move its off-axis points in z).
    let mut m = mesh;
    let front = m.patches.iter().position(|p| p.name == "front").unwrap();
    let p = m.patches[front].clone();
    let mut on_front = std::collections::BTreeSet::new();
    for f in p.start_face..p.start_face + p.n_faces {
        for &l in m.faces.get(f) {
            on_front.insert(l as usize);
        }
    }
    for l in on_front {
        if m.points[l].y > 1e-9 {
            m.points[l].z *= 1.5;
        }
    }
    let e = TrackMesh::new(m).unwrap_err().to_string();
    assert!(
        e.contains("'front'") && e.contains("not the mirror image")
            || e.contains("wedge patch 'front'"),
        "{e}"
    );
}
