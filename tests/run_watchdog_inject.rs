//! The numerical watchdog end to end (issue 7): a particle corrupted in the middle of a run (a NaN
//! velocity or temperature, injected through the run loop's test hook after a step) stops the run
//! at the next step with the phase, the cell, the particle and the likely cause named, and every
//! time directory written before it is exactly what an uncorrupted run writes (nothing is written
//! from the corrupted state).
//!
//! The readers refuse non-finite values, so a case cannot carry a NaN into a run; the hook stands
//! for the fault (a model bug, a bit flip) that the watchdog exists to catch.
#[path = "common/dsmc.rs"]
mod dsmc_common;
use dsmc_common::*;
use rarefoam::dsmc::gas::Gas;
use rarefoam::run::{run_case_with_hook, RunOptions, StepHook};
use rarefoam::scene::{RunError, Scene};
use rarefoam::solid::cloud::SolidCloud;
use std::fs;
use std::path::Path;

/// The step after which the fault is injected (the writes are every 5 steps).
const FAULT_STEP: u64 = 7;

/// An argon box with walls, and 10-um parcels at the centres of the interior cells.
fn gas_and_parcels(dir: &Path) {
    let o = BoxCase {
        end_steps: 12,
        write_steps: 5,
        inflow: false,
        velocity: [0.0, 0.0, 0.0],
        ..Default::default()
    };
    box_case(dir, &o);
    write_cloud(dir, "oneWay", 1e6);
    write_positions(dir, &o);
    prepare(dir);
}

/// Time directories and hidden entries of the case (sorted by time).
fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().to_string())
        .filter(|n| n.parse::<f64>().is_ok() || n.starts_with('.'))
        .collect();
    v.sort_by(|a, b| {
        let f = |s: &str| s.parse::<f64>().unwrap_or(f64::INFINITY);
        f(a).total_cmp(&f(b))
    });
    v
}

fn run(dir: &Path, hook: Option<StepHook>) -> Result<(), RunError> {
    let opts = RunOptions {
        threads: Some(2),
        quiet: true,
    };
    run_case_with_hook(dir, &opts, &mut std::io::sink(), hook).map(|_| ())
}

fn gas(scene: &mut Scene) -> &mut Gas {
    scene.gas.as_mut().expect("the case has a gas phase")
}

fn solid(scene: &mut Scene) -> &mut SolidCloud {
    scene.cloud.as_mut().expect("the case has a solid phase")
}

fn nan_gas_velocity(scene: &mut Scene, step: u64) {
    if step == FAULT_STEP {
        gas(scene).p.velocity[3].y = f64::NAN;
    }
}

fn inf_gas_rotational_energy(scene: &mut Scene, step: u64) {
    if step == FAULT_STEP {
        gas(scene).p.erot[5] = f64::INFINITY;
    }
}

fn nan_parcel_velocity(scene: &mut Scene, step: u64) {
    if step == FAULT_STEP {
        solid(scene).parcels.velocity[2].x = f64::NAN;
    }
}

fn nan_parcel_temperature(scene: &mut Scene, step: u64) {
    if step == FAULT_STEP {
        solid(scene).parcels.temperature[4] = f64::NAN;
    }
}

/// Run the reference once, then each fault on a fresh copy of the prepared case; check the message
/// and that what was written before the fault is byte-identical to the reference.
#[test]
fn a_corrupted_particle_stops_the_run_at_the_next_step_and_nothing_corrupt_is_written() {
    let d = tempfile::tempdir().unwrap();
    let base = d.path().join("base");
    gas_and_parcels(&base);
    let reference = d.path().join("reference");
    copy_dir(&base, &reference);
    run(&reference, None).expect("the uncorrupted run completes");
    let all_times = entries(&reference);
    assert_eq!(all_times.len(), 3, "0, 5 and 10 steps: {all_times:?}");

    let faults: [(&str, StepHook, &str, &str); 4] = [
        ("gas velocity NaN", nan_gas_velocity, "gas", "particle 3"),
        (
            "gas rotational energy inf",
            inf_gas_rotational_energy,
            "gas",
            "particle 5",
        ),
        (
            "parcel velocity NaN",
            nan_parcel_velocity,
            "solid",
            "parcel 2",
        ),
        (
            "parcel temperature NaN",
            nan_parcel_temperature,
            "solid",
            "temperature NaN",
        ),
    ];
    for (what, hook, phase, names) in faults {
        let c = d.path().join(what.replace(' ', "_"));
        copy_dir(&base, &c);
        let err = run(&c, Some(hook)).expect_err(what);
        let msg = err.to_string();
        match &err {
            RunError::Watchdog { phase: p, step, .. } => {
                assert_eq!(*p, phase, "{what}: {msg}");
                assert_eq!(
                    *step,
                    FAULT_STEP + 1,
                    "{what}: stopped at the next step: {msg}"
                );
            }
            other => panic!("{what}: expected a watchdog stop, got: {other}"),
        }
        assert!(msg.contains(names), "{what}: names the {names}: {msg}");
        assert!(msg.contains("cell"), "{what}: names the cell: {msg}");
        assert!(msg.contains("likely cause"), "{what}: {msg}");
        // Written before the fault: the start time and step 5, as in the reference; no later
        // time, no staging directory.
        let times = entries(&c);
        assert_eq!(times, all_times[..2], "{what}: {times:?}");
        for t in &times {
            for f in files(&reference.join(t)) {
                assert!(
                    fs::read(c.join(t).join(&f)).unwrap()
                        == fs::read(reference.join(t).join(&f)).unwrap(),
                    "{what}: {t}/{} differs from the uncorrupted run",
                    f.display()
                );
            }
        }
    }
}
