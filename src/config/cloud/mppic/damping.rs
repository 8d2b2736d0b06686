//! `dampingModel none | relaxation;` and `relaxationCoeffs` (`solid/mppic/damping/`).

use super::time_scale::{read_time_scale, TimeScale, TIME_SCALE_MODEL};
use super::{coeffs, FILE, MPPIC_ON};
use crate::config::{Key, Kind, Section};
use crate::foam::{Dict, Result};
use crate::keyword_enum;

keyword_enum! {
    /// `dampingModel`.
    pub enum DampingModel {
        None = "none",
        /// O'Rourke & Snider (2010), `damping/relaxation.rs`.
        Relaxation = "relaxation",
    }
}

pub const DAMPING_MODEL: Key =
    Key::choice::<DampingModel>("dampingModel", "the damping model").optional(MPPIC_ON);

pub const RELAXATION_COEFFS: Key = Key::of(
    "relaxationCoeffs",
    Kind::Dict,
    "",
    "the relaxation damping model's coefficients",
)
.optional("required with dampingModel relaxation");

pub const SECTIONS: &[Section] = &[Section {
    file: FILE,
    path: "subModels/relaxationCoeffs",
    doc: "Relaxation damping (O'Rourke & Snider 2010, `solid/mppic/damping/relaxation.rs`): \
              `dU = (u_mean - u_p) x / (x + 2)`, x = dt / tau.",
    keys: &[TIME_SCALE_MODEL],
}];

/// `relaxationCoeffs`.
#[derive(Clone, Debug, PartialEq)]
pub struct RelaxationCoeffs {
    pub time_scale: TimeScale,
}

/// A damping model with its coefficients.
#[derive(Clone, Debug, PartialEq)]
pub enum DampingCoeffs {
    Relaxation(RelaxationCoeffs),
}

/// `dampingModel` and its coefficients; `None` for none.
pub(super) fn read_damping(sub: &Dict) -> Result<Option<DampingCoeffs>> {
    Ok(match DAMPING_MODEL.choice_of::<DampingModel>(sub)? {
        DampingModel::None => None,
        m @ DampingModel::Relaxation => {
            let c = coeffs(sub, &DAMPING_MODEL, m, &RELAXATION_COEFFS)?;
            Some(DampingCoeffs::Relaxation(RelaxationCoeffs {
                time_scale: read_time_scale(c)?,
            }))
        }
    })
}
