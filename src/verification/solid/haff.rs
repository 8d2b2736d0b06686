//! `rarefoam verify haff-e09` and `haff-e05`: homogeneous cooling of a granular gas under the
//! stochastic hard-sphere collisions (physics.md 3.2 and 8 #8): one cell of N parcels, Maxwellian
//! start at theta0, the granular temperature against Haff's law theta0/(1 + t/tau)^2. A ladder of
//! parcel counts gives the error against run time.

use crate::foam::mesh_io::Vec3;
use crate::rng::{stream, Purpose};
use crate::scene::RunResult;
use crate::solid::collide::{
    collide_cell, granular_temperature, haff_tau, CellParcels, CollideCounts, Collision,
};
use crate::verification::report::{CaseReport, Rung};
use rand_distr::{Distribution, StandardNormal};
use std::time::Instant;

/// The measured theta/theta0 at the requested t/tau of one 0-D run.
#[derive(Clone, Debug)]
pub struct HaffRun {
    pub theta: Vec<f64>,
    pub counts: CollideCounts,
    pub steps: u64,
    pub wall_s: f64,
}

/// Haff cooling in one cell: `n` parcels of one grain each (diameter 1 mm, density 1000 kg/m3),
/// theta0 = 1 m2/s2, the volume chosen so that tau = 1 s. The time step keeps the collision
/// probability per parcel and step at 1 % of the initial rate (physics.md 8 #8: dt much shorter
/// than the collision time).
pub fn haff_run(n: usize, e: f64, t_over_tau: &[f64], seed: u64) -> HaffRun {
    let clock = Instant::now();
    let d = 1e-3;
    let theta0: f64 = 1.0;
    let pi = std::f64::consts::PI;
    let number_density = 1.0 / (4.0 / 3.0 * pi.sqrt() * d * d * (1.0 - e * e) * theta0.sqrt());
    let volume = n as f64 / number_density;
    let tau = haff_tau(number_density, d, e, theta0);
    let nu0 = 4.0 * pi.sqrt() * number_density * d * d * theta0.sqrt();
    let dt = 0.01 / nu0;
    let mut rng = stream(seed, 0, Purpose::Initialise, 0);
    let mut u: Vec<Vec3> = (0..n)
        .map(|_| {
            Vec3::new(
                StandardNormal.sample(&mut rng),
                StandardNormal.sample(&mut rng),
                StandardNormal.sample(&mut rng),
            )
        })
        .collect();
    // Zero mean and exactly theta0: the run starts from the state the law assumes.
    let mean = u.iter().fold(Vec3::zeros(), |a, b| a + b) / n as f64;
    u.iter_mut().for_each(|v| *v -= mean);
    let s = (theta0 / granular_temperature(&u)).sqrt();
    u.iter_mut().for_each(|v| *v *= s);
    let mut temp = vec![0.0; n];
    let dd = vec![d; n];
    let rho = vec![1000.0; n];
    let cp = vec![1000.0; n];
    let mut smax = pi * d * d * 8.0 * theta0.sqrt();
    let mut out = Vec::with_capacity(t_over_tau.len());
    let mut counts = CollideCounts::default();
    let mut step = 0u64;
    for &target in t_over_tau {
        while (step as f64) * dt < target * tau {
            step += 1;
            let mut r = stream(seed, step, Purpose::SolidCollide, 0);
            counts = counts
                + collide_cell(
                    CellParcels {
                        u: &mut u,
                        temperature: &mut temp,
                        d: &dd,
                        rho: &rho,
                        cp: &cp,
                    },
                    &Collision { weight: 1.0, dt, e },
                    volume,
                    &mut smax,
                    &mut r,
                );
        }
        // Haff's law at the time actually reached (a fraction of a step past the target).
        let t = step as f64 * dt / tau;
        let law = 1.0 / (1.0 + t).powi(2);
        let law_target = 1.0 / (1.0 + target).powi(2);
        out.push(granular_temperature(&u) / theta0 * law_target / law);
    }
    HaffRun {
        theta: out,
        counts,
        steps: step,
        wall_s: clock.elapsed().as_secs_f64(),
    }
}

/// Departure of the isotropic-restitution model from Haff's law (which assumes a Maxwellian
/// velocity distribution), as measured by the reference runs of physics.md 8 #8 at e = 0.9:
/// +0.8 % at t/tau = 1 (0.252 vs 0.250), +1.8 % at t/tau = 2 (0.113 vs 0.111).
pub fn haff_model_departure(t_over_tau: f64) -> f64 {
    if t_over_tau <= 1.0 {
        0.008
    } else {
        0.018
    }
}

/// Relative standard deviation of the granular-temperature estimate of n parcels
/// (per-component variance of 3n Gaussian samples: sqrt(2/(3n))).
pub fn theta_rel_sigma(n: usize) -> f64 {
    (2.0 / (3.0 * n as f64)).sqrt()
}

/// Haff's law case at restitution `e`: theta(2 tau)/theta0 against 1/9, with the model's
/// documented departure `departure` (relative) from the Maxwellian law.
fn haff_case(
    quick: bool,
    name: &str,
    e: f64,
    departure: f64,
    source: &str,
) -> RunResult<Vec<CaseReport>> {
    let ladder: &[usize] = if quick {
        &[2000, 8000]
    } else {
        &[2000, 8000, 32000, 128000]
    };
    let t = 2.0;
    let expected = 1.0 / 9.0;
    let mut rungs = Vec::new();
    let mut pass = true;
    for (k, &n) in ladder.iter().enumerate() {
        let r = haff_run(n, e, &[t], 1000 + k as u64);
        let value = r.theta[0];
        let error = (value - expected).abs();
        // 3 sigma of the estimate (its fluctuation about the run's own mean path is of the same
        // order; the factor 2 covers it) plus the model's documented departure from the law.
        let tolerance = expected * (2.0 * 3.0 * theta_rel_sigma(n) + departure);
        pass &= error <= tolerance;
        rungs.push(Rung {
            label: format!("parcels={n} steps={}", r.steps),
            work: n as f64 * r.steps as f64,
            run_time_s: r.wall_s,
            value,
            error,
            tolerance,
        });
    }
    Ok(vec![CaseReport {
        case: name.into(),
        quantity: format!("theta(2 tau)/theta0, stochastic hard spheres, e = {e}"),
        expected,
        unit: "1".into(),
        rungs,
        pass,
        notes: vec![
            format!(
                "Haff's law theta0/(1+t/tau)^2, 1/tau = (4/3) sqrt(pi) n d^2 (1-e^2) sqrt(theta0) \
                 (physics.md 8 #8); tolerance = 6 sqrt(2/(3N)) + the isotropic model's departure \
                 from the Maxwellian law, {source}"
            ),
            "dt = 1 % of the initial collision time; 0-D (one cell), parcels of one grain".into(),
        ],
    }])
}

/// The `haff-e09` case: e = 0.9.
pub fn haff_e09(quick: bool) -> RunResult<Vec<CaseReport>> {
    haff_case(
        quick,
        "haff-e09",
        0.9,
        haff_model_departure(2.0),
        "measured by physics.md 8 #8's reference runs (+1.8 % at t/tau = 2)",
    )
}

/// The `haff-e05` case: e = 0.5.
pub fn haff_e05(quick: bool) -> RunResult<Vec<CaseReport>> {
    haff_case(
        quick,
        "haff-e05",
        0.5,
        HAFF_E05_DEPARTURE,
        "-2 to -4 % at e = 0.5 by physics.md 8 #8's reference runs (4 % allowed)",
    )
}

/// physics.md 8 #8: at e = 0.5 the isotropic-restitution model runs 2 to 4 % below Haff's law.
pub const HAFF_E05_DEPARTURE: f64 = 0.04;
