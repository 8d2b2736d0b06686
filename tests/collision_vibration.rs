//! physics.md 8 row 3: the equilibrium end state of H2O with three quantised harmonic modes.
use rarefoam::dsmc::collision::verify::*;

/// From T_tr 3000 K, T_rot = T_vib = 300 K, the box must end at the T_eq of its energy
/// (1390.2 K for theta = 2294, 5262, 5404 K; physics.md quotes 1395.5 K, which its own run
/// (T_tr 1390.5 K) and the energy balance contradict), with T_rot = T_tr and every mode's level
/// populations Boltzmann, (1 - x) x^i, x = exp(-theta/T_eq).
///
/// Tolerances: 4 sigma. T_tr and T_rot: one snapshot has sigma T sqrt(2/(f N)) (f = 3 or zeta,
/// canonical); level populations p_i: binomial sqrt(p(1-p)/N) per snapshot; the 10 snapshots are
/// 10 collisions per molecule apart, correlated by at most rho = (1 - 1/Z_v)^10 = 0.11 for the
/// levels, so sigma of their mean is inflated by sqrt((1 + rho)/(1 - rho)) = 1.12.
#[test]
fn h2o_quantised_vibration_equilibrium() {
    let r = vibrational_equilibrium_run(30_000, 7).unwrap();
    eprintln!("{r:?}");
    let theta = [2294.0f64, 5262.0, 5404.0];
    let e0: f64 = 1.5 * 3000.0
        + 1.5 * 300.0
        + theta
            .iter()
            .map(|t| t / (t / 300.0f64).exp_m1())
            .sum::<f64>();
    let t_nominal = equilibrium_temperature(3.0, &theta, e0);
    assert!((t_nominal - 1390.18).abs() < 0.01, "T_eq {t_nominal}");
    // The box's own energy (a finite sample) sets its T_eq. Its sigma is that of the initial
    // translational energy per molecule, 4500 K sqrt(2/(3N)), over the heat capacity per molecule
    // (3 + the vibrational part, > 3): at most 1500 K sqrt(2/(3N)); 3000/2 K below is that bound.
    assert!(
        (r.t_eq - t_nominal).abs() < 4.0 * 3000.0 * (2.0 / (3.0 * 30_000.0f64)).sqrt() / 2.0,
        "T_eq {}",
        r.t_eq
    );
    assert!(
        r.energy_drift.abs() < 1e-12,
        "energy drift {}",
        r.energy_drift
    );
    let n = r.samples;
    let infl = ((1.0 + 0.11) / (1.0 - 0.11f64)).sqrt();
    let s_tr = r.t_eq * (2.0 / (3.0 * n)).sqrt();
    let s_rot = r.t_eq * (2.0 / (3.0 * n)).sqrt();
    assert!(
        (r.t_tr - r.t_eq).abs() < 4.0 * s_tr * infl,
        "T_tr {} vs {}",
        r.t_tr,
        r.t_eq
    );
    assert!(
        (r.t_rot - r.t_eq).abs() < 4.0 * s_rot * infl,
        "T_rot {} vs {}",
        r.t_rot,
        r.t_eq
    );
    for (m, theta) in [2294.0f64, 5262.0, 5404.0].iter().enumerate() {
        let x = (-theta / r.t_eq).exp();
        for i in 0..3 {
            let p = (1.0 - x) * x.powi(i as i32);
            let s = (p * (1.0 - p) / n).sqrt() * infl;
            let got = r.populations[m][i];
            assert!(
                (got - p).abs() < 4.0 * s + 1e-12,
                "mode {m} level {i}: {got} vs {p} (sigma {s})"
            );
        }
        let mean = x / (1.0 - x);
        let s = x.sqrt() / (1.0 - x) / n.sqrt() * infl;
        assert!(
            (r.mean_levels[m] - mean).abs() < 4.0 * s,
            "mode {m}: mean level {} vs {mean}",
            r.mean_levels[m]
        );
    }
}
