//! `transitionCorrection Loth` in a run: the free-molecular force on the parcels scaled by
//! C_Loth/C_FM (physics.md 1.5) at the cell's Kn_p and Mach number.

use rarefoam::foam::mesh_io::Vec3;
use rarefoam::scene::StepContext;
use rarefoam::solid::gallis::{c_fm, loth_cd, reynolds_from_knudsen, K_B};
use rarefoam::verification::case_files::TempCase;
use rarefoam::verification::solid::periodic_box::*;

/// Velocities of the parcels after one step, and the gas's mean velocity and temperature.
fn one_step(extra: &str, d: f64) -> (Vec<Vec3>, f64, f64) {
    let tmp = TempCase::new("loth");
    let dt = 2e-6;
    let o = PeriodicBox {
        cells: 5,
        size: 0.05,
        simulators: 32000.0,
        velocity: Vec3::new(300.0, 0.0, 0.0),
        dt,
        steps: 1,
        cloud: Some((
            coupled_cloud("oneWay", 1.0, d, 3000.0, extra),
            cell_centres(5, 0.05),
        )),
        seed: 3,
    };
    let (_c, mut scene) = periodic_scene(&tmp.0, &o).unwrap();
    let ctx = StepContext {
        seed: 3,
        step: 1,
        time: 0.0,
        dt,
    };
    scene.step(&ctx).unwrap();
    let g = scene.gas.as_ref().unwrap();
    let n = g.p.len() as f64;
    let u = g.p.velocity.iter().fold(Vec3::zeros(), |a, v| a + v) / n;
    let t =
        g.p.velocity
            .iter()
            .map(|v| (v - u).norm_squared())
            .sum::<f64>()
            * AR_MASS
            / (3.0 * K_B * n);
    let s = scene.cloud.as_ref().unwrap();
    (s.parcels.velocity.clone(), u.x, t)
}

#[test]
fn loth_scales_the_free_molecular_force_by_the_expected_ratio() {
    // 3 mm parcels in argon at 1e20 m^-3: Kn_p = lambda/d ~ 4.3, Mach ~ 0.93 (parcels at rest,
    // 300 m/s drift, 300 K). The gas is the same in both runs (oneWay, same seed).
    let d = 3e-3;
    let (v_fm, u, t) = one_step("", d);
    let (v_l, u2, _) = one_step("transitionCorrection Loth;", d);
    assert_eq!(u, u2, "the same gas");
    let ratios: Vec<f64> = v_l.iter().zip(&v_fm).map(|(a, b)| a.x / b.x).collect();
    let k = ratios.len() as f64;
    let mean = ratios.iter().sum::<f64>() / k;
    let se = (ratios.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / (k - 1.0) / k).sqrt();
    // Expected at the box's mean state: lambda = 1/(sqrt 2 pi d_ref^2 n), gamma 5/3.
    let lambda = 1.0 / (2f64.sqrt() * std::f64::consts::PI * 4.17e-10f64.powi(2) * 1e20);
    let kn = lambda / d;
    let gamma = 5.0 / 3.0;
    let mach = u / (gamma * K_B * t / AR_MASS).sqrt();
    let s = mach * (gamma / 2.0).sqrt();
    let re = reynolds_from_knudsen(kn, mach, gamma);
    let expected = loth_cd(re, mach, gamma, 150.0 / t) / c_fm(s, 150.0 / t);
    eprintln!("Loth/FM force ratio {mean:.5} +- {se:.5}, expected {expected:.5} (Kn {kn:.2}, M {mach:.3})");
    assert!(expected < 0.97, "the correction matters here: {expected}");
    // 4.5 standard errors of the per-cell ratios (each cell's own Kn_p, Mach and T scatter
    // with its simulator count), plus the curvature bias of averaging a ratio over that
    // scatter, bounded by the scatter's variance.
    let sd = se * k.sqrt();
    let tol = 4.5 * se + sd * sd;
    assert!(
        (mean - expected).abs() < tol,
        "{mean} vs {expected} +- {tol}"
    );
    // Without the keyword nothing changes: the same run twice gives the same parcels.
    let (v_fm2, _, _) = one_step("transitionCorrection none;", d);
    assert_eq!(v_fm, v_fm2);
}
