//! Free-molecular Couette shear stress and Fourier heat flux between diffuse plates (physics.md 8
//! rows 5 and 6; src/verification/dsmc/free_molecular_plates.rs), and the wall velocities the
//! wall model accepts.
//!
//! Tolerance: 4 standard errors of the mean wall flux, estimated from 20 batch means of the
//! per-step flux (each batch 40 steps, about four times the crossing time L / c_bar); see
//! src/verification/dsmc/free_molecular_plates.rs.
use rarefoam::verification::dsmc::free_molecular_plates::{
    run_plates, wall_velocities, write_plates, Plates,
};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_rarefoam");

fn check(p: Plates, np: f64) {
    let d = tempfile::tempdir().unwrap();
    let r = run_plates(&d.path().join("c"), p, np, 800).unwrap();
    let z = (r.measured - r.expected) / r.sigma;
    eprintln!(
        "{p:?}: {} particles: measured {:.6e}, expected {:.6e}, rel. error {:.2e}, sigma {:.2e} (z {z:.2})",
        r.particles,
        r.measured,
        r.expected,
        r.measured / r.expected - 1.0,
        r.sigma / r.expected.abs()
    );
    // A test that can fail: the error bars must be small enough to see a 3 % error.
    assert!(r.sigma / r.expected.abs() < 0.01, "too noisy: {r:?}");
    assert!(z.abs() < 4.0, "{r:?}");
}

#[test]
fn couette_shear_stress_is_rho_cbar_u_over_4() {
    check(Plates::Couette { t: 300.0, u: 200.0 }, 2e4);
}

#[test]
fn fourier_heat_flux_matches_the_two_stream_closed_form() {
    check(
        Plates::Fourier {
            t1: 200.0,
            t2: 400.0,
        },
        2e4,
    );
}

#[test]
fn a_wall_may_slide_but_not_move_along_its_normal() {
    let d = tempfile::tempdir().unwrap();
    let c = d.path().join("c");
    let p = Plates::Couette { t: 300.0, u: 200.0 };
    let run = |args: &[&str]| {
        let o = Command::new(BIN)
            .args(args)
            .arg("-case")
            .arg(&c)
            .output()
            .unwrap();
        (
            o.status.success(),
            format!(
                "{}{}",
                String::from_utf8_lossy(&o.stdout),
                String::from_utf8_lossy(&o.stderr)
            ),
        )
    };
    // Sliding in x and in z (both tangential to the y walls) is accepted.
    write_plates(&c, p, 5e10, 10, [[-100.0, 0.0, 30.0], [100.0, 0.0, -30.0]]).unwrap();
    let (ok, t) = run(&["blockMesh"]);
    assert!(ok, "{t}");
    let (ok, t) = run(&["check"]);
    assert!(ok, "{t}");
    // A velocity with a component along the wall normal (y) is refused, naming the file, the
    // patch and the component.
    write_plates(&c, p, 5e10, 10, [wall_velocities(p)[0], [100.0, 5.0, 0.0]]).unwrap();
    let (ok, t) = run(&["check"]);
    assert!(!ok, "{t}");
    assert!(
        t.contains("boundaryU")
            && t.contains("patch 'upper' is a wall")
            && t.contains("along the face normal"),
        "{t}"
    );
    assert!(!t.contains("panicked"), "{t}");
}
