//! `solution { averagingMethod ...; }`: how parcel values become mesh fields.

use crate::config::Key;
use crate::foam::{Dict, Result};
use crate::keyword_enum;

keyword_enum! {
    /// `solution { averagingMethod ...; }`: how parcel values become mesh fields.
    pub enum AveragingMethod {
        /// Per cell (`averaging/basic.rs`).
        Basic = "basic",
        /// Per cell and mesh point, linear in the parcel's tet (`averaging/dual.rs`).
        Dual = "dual",
    }
}

pub const AVERAGING_METHOD: Key = Key::choice::<AveragingMethod>(
    "averagingMethod",
    "how parcel values become mesh fields (MPPIC)",
)
.optional("required with an MPPIC model");

/// `averagingMethod` of the cloud's `solution`.
pub(super) fn read_averaging(solution: &Dict) -> Result<AveragingMethod> {
    AVERAGING_METHOD.choice_of::<AveragingMethod>(solution)
}
