//! The verification of the MPPIC models: the [`sedimentation`] column through the engine, and
//! the same column stepped in memory ([`column_run`]) for the benchmark and the stability tests.

pub mod column_run;
pub mod sedimentation;
