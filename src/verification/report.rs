//! What a verification case reports: a ladder of runs of growing size ([`Rung`]), each with its
//! error and the tolerance derived from its statistical error, gathered into one [`CaseReport`]
//! per measured quantity (one JSON object per line of `rarefoam verify`), and the statistics the
//! cases share.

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

impl Rung {
    /// A rung from its fields in the order they are reported.
    pub fn new(
        label: String,
        work: f64,
        run_time_s: f64,
        value: f64,
        error: f64,
        tol: f64,
    ) -> Rung {
        Rung {
            label,
            work,
            run_time_s,
            value,
            error,
            tolerance: tol,
        }
    }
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

/// Whether every rung's error is within its tolerance.
pub fn all_within(rungs: &[Rung]) -> bool {
    rungs.iter().all(|r| r.error <= r.tolerance)
}

/// Mean and standard error of the mean of independent samples (replicas).
pub fn mean_se(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let v = x.iter().map(|a| (a - m) * (a - m)).sum::<f64>() / (n - 1.0).max(1.0);
    (m, (v / n).sqrt())
}
