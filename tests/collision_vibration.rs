//! physics.md 8 row 3: the equilibrium end state of H2O with three quantised harmonic modes.
use rarefoam::verification::dsmc::collision_box::*;
use rarefoam::verification::dsmc::vibrational_equilibrium::*;

/// From T_tr 3000 K, T_rot = T_vib = 300 K, the box must end at the T_eq of its energy
/// (1390.18 K for theta = 2294, 5262, 5404 K, physics.md 8 row 3), with T_rot = T_tr and every mode's level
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

/// Excitation of a vibrational mode (theta 2294 K) from the ground state in one collision with a
/// bath molecule at T (omega 1, so E_t of a colliding pair is Gamma(3/2, kT)), as the model does it
/// in `collide_cell`: the measured mean level after one collision against the LB transition
/// probabilities integrated over E_t by quadrature: `P(relax) E[i']`, with `P(relax)` = 1/Z_v
/// (constant) or 1/Z_v(T_coll) of Bird (2010), written out here independently of the code.
/// Each step is an independent experiment: cells of one vibrating and one bath molecule, fresh
/// Maxwellian velocities and ground-state levels, at most one candidate per cell. Tolerance: 4
/// standard errors of the mean level per collision.
fn excitation_rate(extra: &str, coeffs: &str, t: f64, cells: usize, steps: u64) -> (f64, f64) {
    use rand_distr::{Distribution, StandardNormal};
    use rarefoam::dsmc::species::BOLTZMANN;
    use rarefoam::rng::{stream, Purpose};
    let v = format!("V {{ mass 29.9e-27; diameter 5.78e-10; internalDegreesOfFreedom 0; omega 1; vibrationalTemperatures (2294); {extra} }}");
    let b = "B { mass 29.9e-27; diameter 5.78e-10; internalDegreesOfFreedom 0; omega 1; }";
    let (table, model) = build(&properties_text(
        &[&v, b],
        "LarsenBorgnakkeVariableHardSphere",
        coeffs,
    ))
    .unwrap();
    let sigma = model.sigma_tc_r(0, 1, 1.0); // constant for omega = 1
    let pop = Population {
        fractions: &[0.5, 0.5],
        cells,
        ppc: 2,
        n: 1e21,
    };
    let temps = Temperatures {
        tr: t,
        rot: 0.0,
        vib: 0.0,
    };
    let mut bx = Box0D::new(table, model, &pop, temps, 3);
    bx.shuffle = false;
    let dt = 0.5 / (bx.weight_over_volume * sigma);
    let (mut s1, mut s2, mut events) = (0.0, 0.0, 0u64);
    for step in 1..=steps {
        let mut rng = stream(3, step, Purpose::Other, 99);
        for i in 0..bx.len() {
            let sd = (BOLTZMANN * t / bx.table.species[bx.species[i] as usize].mass).sqrt();
            bx.velocity[i] = Vec3Like::from_fn(|_, _| StandardNormal.sample(&mut rng)) * sd;
        }
        bx.vib.iter_mut().for_each(|l| *l = 0);
        bx.state.iter_mut().for_each(|s| s.sigma_tc_r_max = sigma);
        events += bx.step(dt, step);
        for &l in &bx.vib {
            s1 += l as f64;
            s2 += (l as f64).powi(2);
        }
    }
    let n = events as f64;
    let mean = s1 / n;
    (mean, ((s2 / n - mean * mean) / n).sqrt())
}

type Vec3Like = rarefoam::dsmc::collision::Vec3;

/// P(relax | i_max) E[i' | E_c] averaged over E_t = x kT, x ~ Gamma(3/2) (Simpson on 0..60).
fn excitation_quadrature(t: f64, p_relax: &dyn Fn(u32) -> f64) -> f64 {
    let theta = 2294.0;
    let f = |x: f64| -> f64 {
        if x <= 0.0 {
            return 0.0;
        }
        let ec = x * t; // in K
        let i_max = (ec / theta).floor() as u32;
        if i_max == 0 {
            return 0.0;
        }
        let (mut sw, mut swi) = (0.0, 0.0);
        for i in 0..=i_max {
            let w = (1.0 - i as f64 * theta / ec).max(0.0).sqrt(); // exponent 3/2 - omega
            sw += w;
            swi += w * i as f64;
        }
        let pdf = 2.0 * (x / std::f64::consts::PI).sqrt() * (-x).exp();
        p_relax(i_max) * swi / sw * pdf
    };
    let n = 240_000;
    let h = 60.0 / n as f64;
    let mut s = f(0.0) + f(60.0);
    for k in 1..n {
        s += f(k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0
}

#[test]
fn vibrational_excitation_per_collision() {
    let t = 3000.0;
    for zv in [1.0, 5.0] {
        let coeffs = format!("Tref 273; relaxationCollisionNumber 1; vibrationalRelaxation constant; vibrationalRelaxationCollisionNumber {zv};");
        let (m, s) = excitation_rate("", &coeffs, t, 20_000, 20);
        let q = excitation_quadrature(t, &|_| 1.0 / zv);
        eprintln!("Z_v {zv}: mean level per collision {m:.5} +- {s:.5}, quadrature {q:.5}");
        assert!((m - q).abs() < 4.0 * s, "Z_v {zv}: {m} +- {s} vs {q}");
    }
    // Bird 2010: theta_d 60000 K, Z_ref 20 at 2294 K; omega_pq = 1, T_coll = i_max theta / 2.5.
    let (td, zref, tref) = (60000.0f64, 20.0f64, 2294.0f64);
    let p_bird = |i_max: u32| {
        let tc = i_max as f64 * 2294.0 / 2.5;
        let e = ((td / tc).cbrt() - 1.0) / ((td / tref).cbrt() - 1.0);
        let zv = (td / tc) * (zref * (td / tref).powf(-1.0)).powf(e);
        1.0 / zv.max(1.0)
    };
    let (m, s) = excitation_rate(
        "dissociationTemperature 60000; Zref (20); TrefZv (2294);",
        "Tref 273; relaxationCollisionNumber 1; vibrationalRelaxation Bird2010;",
        t,
        40_000,
        20,
    );
    let q = excitation_quadrature(t, &p_bird);
    eprintln!("Bird 2010: mean level per collision {m:.5} +- {s:.5}, quadrature {q:.5}");
    assert!((m - q).abs() < 4.0 * s, "Bird 2010: {m} +- {s} vs {q}");
}
