//! What every engine shares with the scene that steps it: the step being taken, where a time
//! directory is being written, and the error a run stops with.
//!
//! This module sits below the engines (`dsmc`, `solid`, `coupling`) and the scene (`scene`), so
//! that an engine never imports the scene that holds it.

use crate::foam::case::{RunTime, TimeWriter, WriteOptions};
use crate::foam::error::FoamError;

/// Errors while running: case errors, and numerical failures caught by the watchdog.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Foam(#[from] FoamError),
    #[error("{0}")]
    Track(#[from] crate::mesh::track::TrackError),
    /// The watchdog: a NaN/inf, a particle outside its cell, an exploding pair count...
    #[error(
        "{phase} phase stopped at time {time} (step {step}): {message}\n  likely cause: {cause}\n  \
         the last complete time directory is left untouched"
    )]
    Watchdog {
        phase: &'static str,
        time: f64,
        step: u64,
        message: String,
        cause: String,
    },
    #[error("{0}")]
    Other(String),
}

pub type RunResult<T> = std::result::Result<T, RunError>;

/// What a phase needs to advance one step.
#[derive(Clone, Copy, Debug)]
pub struct StepContext {
    /// Run seed (system/controlDict `seed`), the root of every random stream (`crate::rng`).
    pub seed: u64,
    /// Index of the step being taken (the time index after the step).
    pub step: u64,
    /// Time at the start of the step, s.
    pub time: f64,
    /// Time step, s.
    pub dt: f64,
}

/// Where and how a phase writes its part of a time directory.
pub struct WriteContext<'a> {
    pub writer: &'a TimeWriter,
    pub options: WriteOptions,
    pub run_time: &'a RunTime,
}
