//! The numerical watchdog (issue 7): a cell whose collision count explodes (a time step thousands
//! of times the mean collision time) stops the run with the phase, the cell and the likely cause,
//! and leaves the last complete time directory exactly as it was.
#[path = "common/dsmc.rs"]
mod dsmc_common;
use dsmc_common::*;
use std::fs;

#[test]
fn exploding_collisions_stop_the_run_and_keep_the_last_time() {
    let d = tempfile::tempdir().unwrap();
    let c = d.path().join("c");
    // Argon at 1e24 m^-3: mean collision time ~2e-10 s, against a 2e-6 s step.
    box_case(
        &c,
        &BoxCase {
            density: 1e24,
            n_eq: 2e18,
            end_steps: 4,
            write_steps: 2,
            inflow: false,
            velocity: [0.0, 0.0, 0.0],
            ..Default::default()
        },
    );
    prepare(&c);
    let before: Vec<(std::path::PathBuf, Vec<u8>)> = files(&c.join("0"))
        .into_iter()
        .map(|f| {
            let b = fs::read(c.join("0").join(&f)).unwrap();
            (f, b)
        })
        .collect();
    let err = rarefoam_fails(&c, &["run", "--threads", "2"]);
    assert!(err.contains("gas phase stopped"), "{err}");
    assert!(err.contains("collisions among its"), "{err}");
    assert!(
        err.contains("deltaT is far longer than the mean collision time"),
        "{err}"
    );
    assert!(
        err.contains("last complete time directory is left untouched"),
        "{err}"
    );
    // Nothing written past the failure, and the start time untouched byte for byte.
    let times: Vec<String> = fs::read_dir(&c)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().to_string())
        .filter(|n| n.parse::<f64>().is_ok() || n.starts_with('.'))
        .collect();
    assert_eq!(times, ["0"], "{times:?}");
    for (f, b) in before {
        assert!(
            fs::read(c.join("0").join(&f)).unwrap() == b,
            "0/{} changed",
            f.display()
        );
    }
}
