//! Stochastic solid-solid collisions: exact energy and momentum conservation, the elastic
//! collision rate against kinetic theory, Haff cooling.

use rand::Rng;
use rand_distr::{Distribution, StandardNormal};
use rarefoam::foam::mesh_io::Vec3;
use rarefoam::rng::{seeded, stream, Purpose};
use rarefoam::solid::collide::{collide_cell, granular_temperature, CellParcels, Collision};
use rarefoam::verification::solid::elastic_collision_rate::{elastic_collisions, ElasticCell};
use rarefoam::verification::solid::haff::{haff_model_departure, haff_run, theta_rel_sigma};

#[test]
fn kinetic_plus_thermal_energy_and_momentum_are_conserved_exactly() {
    let n = 400;
    let mut r = seeded(3);
    let mut u: Vec<Vec3> = (0..n)
        .map(|_| {
            Vec3::new(
                r.gen::<f64>() - 0.5,
                r.gen::<f64>() * 3.0,
                r.gen::<f64>() - 0.2,
            ) * 10.0
        })
        .collect();
    let d: Vec<f64> = (0..n).map(|_| 1e-4 * (1.0 + r.gen::<f64>())).collect();
    let rho: Vec<f64> = (0..n).map(|_| 2000.0 + 2000.0 * r.gen::<f64>()).collect();
    let cp: Vec<f64> = (0..n).map(|_| 700.0 + 1500.0 * r.gen::<f64>()).collect();
    let mut t: Vec<f64> = (0..n).map(|_| 200.0 + 100.0 * r.gen::<f64>()).collect();
    let m: Vec<f64> = (0..n)
        .map(|i| rho[i] * std::f64::consts::PI * d[i].powi(3) / 6.0)
        .collect();
    let energy = |u: &[Vec3], t: &[f64]| -> (f64, f64) {
        let ke: f64 = (0..n).map(|i| 0.5 * m[i] * u[i].norm_squared()).sum();
        let th: f64 = (0..n).map(|i| m[i] * cp[i] * t[i]).sum();
        (ke, th)
    };
    let mom = |u: &[Vec3]| (0..n).fold(Vec3::zeros(), |a, i| a + u[i] * m[i]);
    let (ke0, th0) = energy(&u, &t);
    let p0 = mom(&u);
    let mut smax = 1e-9;
    let mut total = 0;
    for step in 0..50 {
        let mut rng = stream(1, step, Purpose::SolidCollide, 0);
        let c = collide_cell(
            CellParcels {
                u: &mut u,
                temperature: &mut t,
                d: &d,
                rho: &rho,
                cp: &cp,
            },
            &Collision {
                weight: 5.0,
                dt: 1e-3,
                e: 0.6,
            },
            1e-7,
            &mut smax,
            &mut rng,
        );
        total += c.collisions;
    }
    let (ke1, th1) = energy(&u, &t);
    assert!(total > 3000, "{total} collisions");
    assert!(ke1 < 0.9 * ke0, "kinetic energy is lost: {ke1} of {ke0}");
    // Round-off only: a few ulps of the total per collision.
    let rel = ((ke1 + th1) - (ke0 + th0)).abs() / (ke0 + th0);
    assert!(rel < 1e-12, "energy drift {rel}");
    let dp = (mom(&u) - p0).norm() / p0.norm();
    assert!(dp < 1e-12, "momentum drift {dp}");
}

#[test]
fn elastic_collision_rate_matches_kinetic_theory() {
    // e = 1, Maxwellian theta = 1: parcel collisions per step = N (N-1)/2 W pi d^2 <c_r> dt / V
    // with <c_r> = 4 sqrt(theta/pi) (relative speed of two Maxwellian grains).
    let n = 3000;
    let (d, w, vol, dt, theta) = (1e-3, 2.0, 1.0, 1e-3, 1.0);
    let mut rng = seeded(9);
    let mut u: Vec<Vec3> = (0..n)
        .map(|_| {
            Vec3::new(
                StandardNormal.sample(&mut rng),
                StandardNormal.sample(&mut rng),
                StandardNormal.sample(&mut rng),
            )
        })
        .collect();
    let steps = 400;
    let smax = std::f64::consts::PI * d * d * 12.0;
    let coll = elastic_collisions(
        &mut u,
        &ElasticCell {
            d,
            w,
            vol,
            dt,
            smax,
        },
        2,
        0..steps,
    );
    let nf = n as f64;
    let cr = 4.0 * (theta / std::f64::consts::PI).sqrt();
    let expected =
        steps as f64 * 0.5 * nf * (nf - 1.0) * w * std::f64::consts::PI * d * d * cr * dt / vol;
    // Poisson count (4 sigma) plus the sampling error of theta itself (<c_r> ~ sqrt(theta)).
    let tol = 4.0 * expected.sqrt() + expected * 2.0 * theta_rel_sigma(n);
    assert!(
        (coll as f64 - expected).abs() < tol,
        "{coll} vs {expected} +- {tol}"
    );
    // Elastic: the granular temperature stays.
    assert!((granular_temperature(&u) - theta).abs() < 5.0 * theta_rel_sigma(n));
}

#[test]
fn haff_cooling_e09() {
    // Four replicas of 20000 parcels; tolerance: 3 sigma of the mean of the replicas (the larger
    // of the replicas' own scatter and the estimator's sqrt(2/(3N))) plus the model's departure
    // from the Maxwellian law documented by the reference runs (physics.md 8 #8).
    let n = 20000;
    let times = [1.0, 2.0];
    let runs: Vec<_> = (0..4).map(|k| haff_run(n, 0.9, &times, 77 + k)).collect();
    for (j, &t) in times.iter().enumerate() {
        let v: Vec<f64> = runs.iter().map(|r| r.theta[j]).collect();
        let mean = v.iter().sum::<f64>() / 4.0;
        let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 3.0).sqrt();
        let law = 1.0 / (1.0 + t).powi(2);
        let sigma = (sd / 2.0).max(law * theta_rel_sigma(n) / 2.0);
        let tol = 3.0 * sigma + law * haff_model_departure(t);
        assert!(
            (mean - law).abs() < tol,
            "t/tau {t}: {mean} vs {law} +- {tol} ({v:?})"
        );
    }
}

#[test]
fn haff_and_collision_rate_verify_cases_quick_ladders_pass() {
    use rarefoam::verification::solid::elastic_collision_rate::elastic_collision_rate;
    use rarefoam::verification::solid::haff::{haff_e05, haff_e09};
    for (name, r) in [
        ("haff-e09", haff_e09(true).unwrap()),
        ("haff-e05", haff_e05(true).unwrap()),
        (
            "elastic-collision-rate",
            elastic_collision_rate(true).unwrap(),
        ),
    ] {
        assert_eq!(r[0].case, name);
        for rung in &r[0].rungs {
            eprintln!("{name}: {rung:?}");
            assert!(rung.error <= rung.tolerance, "{name}: {rung:?}");
        }
        assert!(r[0].pass);
        assert!(rarefoam::verification::registry()
            .iter()
            .any(|(n, _, _)| *n == name));
    }
}
