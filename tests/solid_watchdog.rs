//! The solid phase's numerical watchdog (issue 7): a non-finite parcel temperature or an
//! exploding stochastic-collision pair count stops the run with `RunError::Watchdog` naming the
//! phase, the cell and the parcel.

#[path = "common/solid.rs"]
mod solid_common;
use rarefoam::scene::RunError;
use solid_common::*;

fn collision_cloud(dir: &std::path::Path, constant: &str, initial_speed: f64) {
    let body = format!(
        "injectionModels {{ fill {{ type regionFill; parcelBasisType fixed; nParticle 50; SOI 0; \
         U0 (0.3 0.1 0); numberDensity 2e9; region {{ type box; min (0 0 0); max (0.01 0.01 \
         0.01); }} sizeDistribution {{ type fixedValue; fixedValueDistribution {{ value 1e-4; }} \
         }} }} }} {} stochasticCollisionModel stochasticHardSphere; stochasticHardSphereCoeffs \
         {{ e 0.5; initialRelativeSpeed {initial_speed}; }}",
        rebound_all(0.9, 0.0)
    );
    write_constant(
        dir,
        &[("kinematicCloudProperties", &cloud_text(constant, &body))],
    );
}

/// A legitimate but absurd thermal input: grains with T0 = 1e308 K and a (subnormal, positive)
/// specific heat of 1e-310 J/(kg K). The first inelastic collisions heat them by ~1e308 K: the
/// temperature overflows to infinity and the watchdog stops the run naming the parcel and cell.
#[test]
fn an_infinite_parcel_temperature_stops_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = box_mesh([1, 1, 1], [0.0; 3], [0.01; 3], "wall");
    collision_cloud(dir.path(), "rho0 3100; T0 1e308; Cp0 1e-310;", 10.0);
    let mut c = cloud(dir.path(), &mesh);
    let dt = 1e-3;
    let mut err = None;
    for s in 1..200 {
        if let Err(e) = c.advance(&ctx(s, dt)) {
            err = Some((s, e));
            break;
        }
    }
    let (s, e) = err.expect("the watchdog stops the run");
    match e {
        RunError::Watchdog {
            phase,
            step,
            message,
            cause,
            ..
        } => {
            assert_eq!(phase, "solid");
            assert_eq!(step, s);
            assert!(message.contains("temperature inf"), "{message}");
            assert!(message.contains("in cell 0"), "{message}");
            assert!(message.contains("origId"), "{message}");
            assert!(cause.contains("Cp0"), "{cause}");
        }
        other => panic!("expected the watchdog, got {other}"),
    }
}

#[test]
fn the_check_catches_nan_temperature_and_velocity_directly() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = box_mesh([2, 2, 2], [0.0; 3], [0.01; 3], "wall");
    collision_cloud(dir.path(), "rho0 3100; T0 200; Cp0 2180;", 1.0);
    let mut c = cloud(dir.path(), &mesh);
    c.advance(&ctx(1, 1e-4)).unwrap();
    assert!(c.parcels.len() > 10);
    assert!(c.parcels.first_non_finite().is_none());
    c.parcels.temperature[7] = f64::NAN;
    let (m, cause) = c.parcels.first_non_finite().unwrap();
    assert!(m.starts_with("parcel 7 "), "{m}");
    assert!(m.contains("non-finite temperature"), "{m}");
    assert!(cause.contains("heat"), "{cause}");
    c.parcels.velocity[3].y = f64::INFINITY;
    let (m, _) = c.parcels.first_non_finite().unwrap();
    assert!(
        m.starts_with("parcel 3 ") && m.contains("non-finite velocity"),
        "{m}"
    );
    // And through the step.
    let e = c.advance(&ctx(2, 1e-4)).unwrap_err();
    assert!(
        matches!(e, RunError::Watchdog { phase: "solid", .. }),
        "{e}"
    );
}

/// A legitimate extreme input: initialRelativeSpeed 1e30 m/s makes the initial (sigma c_r)max so
/// large that the NTC count asks for ~1e25 candidate pairs in the first step; without the
/// watchdog the step would never end.
#[test]
fn an_exploding_pair_count_stops_the_run_naming_cell_and_parcel() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = box_mesh([3, 3, 3], [0.0; 3], [0.01; 3], "wall");
    collision_cloud(dir.path(), "rho0 3100; T0 200; Cp0 2180;", 1e30);
    let mut c = cloud(dir.path(), &mesh);
    let e = c.advance(&ctx(1, 1e-3)).unwrap_err();
    match e {
        RunError::Watchdog {
            phase,
            step,
            message,
            cause,
            ..
        } => {
            assert_eq!((phase, step), ("solid", 1));
            assert!(message.starts_with("cell "), "{message}");
            assert!(message.contains("candidate pairs"), "{message}");
            assert!(message.contains("origId"), "{message}");
            assert!(cause.contains("initialRelativeSpeed"), "{cause}");
        }
        other => panic!("expected the watchdog, got {other}"),
    }
    // The check itself: the limit per parcel.
    use rarefoam::solid::collide::{pair_count_exploded, MAX_CANDIDATES_PER_PARCEL};
    assert!(!pair_count_exploded(MAX_CANDIDATES_PER_PARCEL * 10.0, 10));
    assert!(pair_count_exploded(
        MAX_CANDIDATES_PER_PARCEL * 10.0 + 1.0,
        10
    ));
    assert!(pair_count_exploded(f64::NAN, 10));
    assert!(pair_count_exploded(f64::INFINITY, 10));
}
