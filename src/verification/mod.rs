//! `rarefoam verify`: the verification suite. Every case reports its error against the work it was
//! given (a ladder of runs of growing size), with the tolerance derived from the run's statistical
//! error, as one JSON object per case ([`report`]).
//!
//! The cases call the engines as `rarefoam run` does (case directories written into temporary
//! folders, or the engines' phases stepped in memory); the engines know nothing of them. By
//! engine: [`dsmc`] (collision models, axisymmetric weighting, inflow, free-molecular walls),
//! [`solid`] (solid collisions and the gas-parcel coupling), [`mppic`] (the settling column).

pub mod case_files;
pub mod dsmc;
pub mod mppic;
pub mod report;
pub mod solid;

use crate::scene::RunResult;
use report::CaseReport;
use std::io::Write;

/// A verification case: `quick` runs a shorter ladder (CI).
pub type VerifyFn = fn(quick: bool) -> RunResult<Vec<CaseReport>>;

/// Every registered case: (name, one-line description, function).
pub fn registry() -> Vec<(&'static str, &'static str, VerifyFn)> {
    vec![
        ("collisionRate", "equilibrium NTC collision rate, VHS/VSS/mixture vs kinetic theory (physics.md 6.1)", dsmc::collision_rate::collision_rate),
        ("rotationalRelaxation", "Larsen-Borgnakke rotational relaxation rate, zeta 3, omega 1, Z 5 (physics.md 8 row 2)", dsmc::rotational_relaxation::rotational_relaxation),
        ("vibrationalEquilibrium", "H2O equilibrium with three quantised vibrational modes (physics.md 8 row 3)", dsmc::vibrational_equilibrium::vibrational_equilibrium),
        ("axisymCollisionRate", "NTC collision rate with radial weighting factor 10 in the axisymmetric mode vs kinetic theory (physics.md 6.1, 7.2)", dsmc::axisym_collision_rate::axisym_collision_rate),
        ("axisymUniform", "a stationary gas in an axisymmetric cylinder with radial weighting stays uniform per unit volume of revolution", dsmc::axisym_uniform::axisym_uniform),
        ("haff-e09", "granular cooling under stochastic hard-sphere collisions vs Haff's law, e = 0.9", solid::haff::haff_e09),
        ("haff-e05", "granular cooling under stochastic hard-sphere collisions vs Haff's law, e = 0.5", solid::haff::haff_e05),
        ("two-way-balance", "closed periodic gas + parcels: gas momentum/energy loss = parcels' gain, twoWayIndirect and twoWayDirect", solid::two_way_balance::two_way_balance),
        ("stiff-drag", "parcels with a relaxation time 1000x shorter than the step relax to the gas velocity without overshoot", solid::stiff_drag::stiff_drag),
        ("elastic-collision-rate", "e = 1 equilibrium collision rate of the stochastic solid collisions vs kinetic theory", solid::elastic_collision_rate::elastic_collision_rate),
        ("fm-drag-sphere", "free-molecular drag on a fixed sphere in a drifting DSMC gas vs physics.md 1.3, s = 0.1-10", solid::free_molecular_sphere::fm_drag_sphere),
        ("fm-heat-sphere", "free-molecular heat to a fixed sphere in a drifting DSMC gas vs physics.md 1.3, s = 0.1-10", solid::free_molecular_sphere::fm_heat_sphere),
        ("inflowFlux", "FreeStream inflow keeps an open box at the free-stream density", dsmc::inflow_flux::inflow_flux),
        ("couette-fm", "free-molecular Couette shear stress between diffuse plates (physics.md 8 row 5)", dsmc::free_molecular_plates::couette_fm),
        ("fourier-fm", "free-molecular Fourier heat flux between diffuse plates (physics.md 8 row 6)", dsmc::free_molecular_plates::fourier_fm),
        ("nozzleInflowFlux", "NozzleInflow number and normal-momentum flux per face and species vs the drifting Maxwellian", dsmc::nozzle_inflow::nozzle_inflow_flux),
        ("sedimentation", "MPPIC settling column in vacuum (Snider 2001): bed top, kinematic fronts, max alpha, restitution", mppic::sedimentation::sedimentation),
    ]
}

/// `rarefoam verify [NAME...]`: with `list`, one `name: description` line per registered case;
/// otherwise the named cases (every case when none is named), in the registry's order, one JSON
/// report per line on `out`, errors on `err`. Returns whether every report passed; an unknown
/// name (reported with the valid ones), a case that fails to run or a report that cannot be
/// written is a failure.
pub fn command(
    names: &[String],
    quick: bool,
    list: bool,
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> bool {
    let reg = registry();
    if list {
        return reg
            .iter()
            .all(|(n, d, _)| writeln!(out, "{n}: {d}").is_ok());
    }
    for n in names {
        if !reg.iter().any(|(r, _, _)| r == n) {
            let _ = writeln!(
                err,
                "rarefoam verify: unknown case '{n}'; valid cases: {}",
                reg.iter().map(|r| r.0).collect::<Vec<_>>().join(", ")
            );
            return false;
        }
    }
    let mut ok = true;
    for (n, _, f) in &reg {
        if names.is_empty() || names.iter().any(|x| x == n) {
            ok &= run_case(n, *f, quick, out, err);
        }
    }
    ok
}

/// Run one case and print its reports; whether they all passed.
fn run_case(
    name: &str,
    f: VerifyFn,
    quick: bool,
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> bool {
    let reports = match f(quick) {
        Ok(r) => r,
        Err(e) => {
            let _ = writeln!(err, "rarefoam verify: {name}: error: {e}");
            return false;
        }
    };
    let mut ok = true;
    for r in reports {
        ok &= r.pass;
        let written = serde_json::to_string(&r)
            .map_err(|e| e.to_string())
            .and_then(|s| writeln!(out, "{s}").map_err(|e| e.to_string()));
        if let Err(e) = written {
            let _ = writeln!(err, "rarefoam verify: {name}: {e}");
            ok = false;
        }
    }
    ok
}
