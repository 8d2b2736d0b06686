//! physics.md 8 row 2: Larsen-Borgnakke rotational relaxation at constant Z.
use rarefoam::verification::dsmc::rotational_relaxation::*;
use rarefoam::verification::report::mean_se;

/// zeta = 3, omega = 1, Z = 5. The independent-relaxation rate is -0.200 (physics.md 8 row 2); dsmcFoam's
/// serial procedure (the second molecule relaxes against what the first left) has the exact rate
/// -0.190 for Maxwell molecules (docs/collisions.md). The mean slope of 6 replicas must lie within
/// 4 standard errors of the replica mean of the serial rate, and so within ~5 % of -0.200.
#[test]
fn rotational_relaxation_rate_zeta3() {
    let slopes: Vec<f64> = (0..6)
        .map(|r| {
            rotational_relaxation_run(3.0, 1.0, 5.0, 20_000, 40 + r)
                .unwrap()
                .slope
        })
        .collect();
    let (m, sem) = mean_se(&slopes);
    let serial = lb_rate_serial(3.0, 1.0, 5.0);
    let indep = lb_rate_independent(3.0, 1.0, 5.0);
    eprintln!("slope {m:.5} +- {sem:.5}; serial {serial:.5}, independent {indep:.5}; {slopes:?}");
    assert!((indep + 0.2).abs() < 1e-12);
    assert!(
        (m - serial).abs() < 4.0 * sem,
        "slope {m} +- {sem} vs {serial}"
    );
}

/// zeta = 2 (the exponential branch), omega = 0.75, Z = 3: the serial prediction is exact only
/// for omega = 1; for omega = 0.75 it holds to first order in the deviation from Maxwellian
/// (checked to the same 4 standard errors).
#[test]
fn rotational_relaxation_rate_zeta2() {
    let slopes: Vec<f64> = (0..6)
        .map(|r| {
            rotational_relaxation_run(2.0, 0.75, 3.0, 20_000, 60 + r)
                .unwrap()
                .slope
        })
        .collect();
    let (m, sem) = mean_se(&slopes);
    let serial = lb_rate_serial(2.0, 0.75, 3.0);
    eprintln!(
        "slope {m:.5} +- {sem:.5}; serial {serial:.5}, independent {:.5}",
        lb_rate_independent(2.0, 0.75, 3.0)
    );
    assert!(
        (m - serial).abs() < 4.0 * sem,
        "slope {m} +- {sem} vs {serial}"
    );
}
