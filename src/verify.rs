//! `rarefoam verify`: the verification suite. Every case reports its error against the work it was
//! given (a ladder of runs of growing size), with the tolerance derived from the run's statistical
//! error, as one JSON object per case.

use crate::scene::RunResult;
use serde::Serialize;

/// One run of a ladder.
#[derive(Clone, Debug, Serialize)]
pub struct Rung {
    /// What was varied, e.g. "parcels=20000 steps=600".
    pub label: String,
    /// Particle-steps (or parcel-steps) of work in the run.
    pub work: f64,
    /// Wall time of the run, s.
    pub run_time_s: f64,
    /// Measured value.
    pub value: f64,
    /// |value - expected| (or the case's own error measure).
    pub error: f64,
    /// Allowed error for this rung (statistical: k sigma, or a stated discretisation bound).
    pub tolerance: f64,
}

/// The result of one verification case.
#[derive(Clone, Debug, Serialize)]
pub struct CaseReport {
    pub case: String,
    pub quantity: String,
    pub expected: f64,
    pub unit: String,
    pub rungs: Vec<Rung>,
    pub pass: bool,
    pub notes: Vec<String>,
}

/// A verification case: `quick` runs a shorter ladder (CI).
pub type VerifyFn = fn(quick: bool) -> RunResult<Vec<CaseReport>>;

/// Every registered case: (name, one-line description, function).
pub fn registry() -> Vec<(&'static str, &'static str, VerifyFn)> {
    vec![
        ("collisionRate", "equilibrium NTC collision rate, VHS/VSS/mixture vs kinetic theory (physics.md 6.1)", crate::dsmc::collision::verify::collision_rate),
        ("rotationalRelaxation", "Larsen-Borgnakke rotational relaxation rate, zeta 3, omega 1, Z 5 (physics.md 8 row 2)", crate::dsmc::collision::verify::rotational_relaxation),
        ("vibrationalEquilibrium", "H2O equilibrium with three quantised vibrational modes (physics.md 8 row 3)", crate::dsmc::collision::verify::vibrational_equilibrium),
        ("axisymCollisionRate", "NTC collision rate with radial weighting factor 10 in the axisymmetric mode vs kinetic theory (physics.md 6.1, 7.2)", crate::dsmc::verify_axisym::verify_collision_rate),
        ("axisymUniform", "a stationary gas in an axisymmetric cylinder with radial weighting stays uniform per unit volume of revolution", crate::dsmc::verify_axisym::verify_uniform),
        ("haff-e09", "granular cooling under stochastic hard-sphere collisions vs Haff's law, e = 0.9", crate::solid::verify::haff_e09),
        ("haff-e05", "granular cooling under stochastic hard-sphere collisions vs Haff's law, e = 0.5", crate::solid::verify::haff_e05),
        ("two-way-balance", "closed periodic gas + parcels: gas momentum/energy loss = parcels' gain, twoWayIndirect and twoWayDirect", crate::solid::verify_gas::two_way_balance),
        ("stiff-drag", "parcels with a relaxation time 1000x shorter than the step relax to the gas velocity without overshoot", crate::solid::verify_gas::stiff_drag),
        ("elastic-collision-rate", "e = 1 equilibrium collision rate of the stochastic solid collisions vs kinetic theory", crate::solid::verify::elastic_collision_rate),
        ("fm-drag-sphere", "free-molecular drag on a fixed sphere in a drifting DSMC gas vs physics.md 1.3, s = 0.1-10", crate::solid::verify_gas::fm_drag_sphere),
        ("fm-heat-sphere", "free-molecular heat to a fixed sphere in a drifting DSMC gas vs physics.md 1.3, s = 0.1-10", crate::solid::verify_gas::fm_heat_sphere),
        ("inflowFlux", "FreeStream inflow keeps an open box at the free-stream density", crate::dsmc::verify::inflow_flux),
        ("couette-fm", "free-molecular Couette shear stress between diffuse plates (physics.md 8 row 5)", crate::dsmc::verify_fm::couette_fm),
        ("fourier-fm", "free-molecular Fourier heat flux between diffuse plates (physics.md 8 row 6)", crate::dsmc::verify_fm::fourier_fm),
        ("nozzleInflowFlux", "NozzleInflow number and normal-momentum flux per face and species vs the drifting Maxwellian", crate::dsmc::verify_inflow::nozzle_inflow_flux),
        ("sedimentation", "MPPIC settling column in vacuum (Snider 2001): bed top, kinematic fronts, max alpha, restitution", crate::solid::mppic::verify::verify),
    ]
}
