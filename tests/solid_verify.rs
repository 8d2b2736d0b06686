//! The `rarefoam verify` cases of the solid phase, quick ladders: each must pass with its
//! statistical tolerance and be registered under the name.

use rarefoam::verification::registry;
use rarefoam::verification::report::CaseReport;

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
        &rarefoam::verification::solid::free_molecular_sphere::fm_drag_sphere(true).unwrap(),
    );
}

#[test]
fn fm_heat_sphere_quick() {
    check(
        "fm-heat-sphere",
        &rarefoam::verification::solid::free_molecular_sphere::fm_heat_sphere(true).unwrap(),
    );
}

#[test]
fn two_way_balance_quick() {
    check(
        "two-way-balance",
        &rarefoam::verification::solid::two_way_balance::two_way_balance(true).unwrap(),
    );
}

/// twoWayDirect: every step's exchange is exact (round-off), and its mean force on the parcels
/// agrees with the Gallis cell sum that oneWay/twoWayIndirect apply (the Green's functions'
/// expectation), within the direct scheme's sampling error.
#[test]
fn two_way_direct_is_exact_per_step_and_matches_the_gallis_force() {
    use rarefoam::verification::solid::two_way_balance::balance_run;
    let d = balance_run("twoWayDirect", 16000.0, 60, 1e5, 7).unwrap();
    let i = balance_run("twoWayIndirect", 16000.0, 60, 1e5, 7).unwrap();
    // Exact per step: a few ulps of the gas's total momentum and energy.
    assert!(
        d.worst_step_p < 1e-12 * d.gas_p,
        "{} vs {}",
        d.worst_step_p,
        d.gas_p
    );
    assert!(
        d.worst_step_e < 1e-12 * d.gas_e,
        "{} vs {}",
        d.worst_step_e,
        d.gas_e
    );
    // And over the run the total (gas + parcels) is conserved to round-off.
    assert!(d.total_dp.abs() < 1e-11 * d.gas_p, "{}", d.total_dp);
    assert!(d.total_de.abs() < 1e-11 * d.gas_e, "{}", d.total_de);
    assert!(d.deflections > 3000);
    // Same seed, same gas start: the parcels' momentum from the deflections vs from the cell
    // sums; 4.5 sigma of the direct scheme's sampled sum (the cell sums' own noise is smaller).
    let tol = 4.5 * d.sigma_p;
    assert!(
        (d.gain_p - i.gain_p).abs() < tol,
        "direct {} vs Gallis {} +- {tol}",
        d.gain_p,
        i.gain_p
    );
    assert!(
        i.gain_p > 10.0 * d.sigma_p,
        "resolved: {} vs {}",
        i.gain_p,
        d.sigma_p
    );
}

#[test]
fn stiff_drag_quick() {
    check(
        "stiff-drag",
        &rarefoam::verification::solid::stiff_drag::stiff_drag(true).unwrap(),
    );
}
