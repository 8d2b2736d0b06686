//! The `rarefoam verify` cases of the solid phase, quick ladders: each must pass with its
//! statistical tolerance and be registered under the name.

use rarefoam::verify::{registry, CaseReport};

fn check(name: &str, reports: &[CaseReport]) {
    assert!(
        registry().iter().any(|(n, _, _)| *n == name),
        "{name} registered"
    );
    assert!(!reports.is_empty());
    for r in reports {
        assert_eq!(r.case, name);
        for rung in &r.rungs {
            eprintln!(
                "{name}: {} {}: value {:.6} (expected {:.3}) error {:.2e} tol {:.2e}",
                r.quantity, rung.label, rung.value, r.expected, rung.error, rung.tolerance
            );
            assert!(rung.error <= rung.tolerance, "{}: {rung:?}", r.quantity);
            assert!(rung.value.is_finite());
        }
        assert!(r.pass, "{}", r.quantity);
    }
}

#[test]
fn fm_drag_sphere_quick() {
    check(
        "fm-drag-sphere",
        &rarefoam::solid::verify_gas::fm_drag_sphere(true).unwrap(),
    );
}

#[test]
fn fm_heat_sphere_quick() {
    check(
        "fm-heat-sphere",
        &rarefoam::solid::verify_gas::fm_heat_sphere(true).unwrap(),
    );
}
