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
    vec![(
        "inflow-flux",
        "FreeStream inflow keeps an open box at the free-stream density",
        crate::dsmc::verify::inflow_flux,
    )]
}
