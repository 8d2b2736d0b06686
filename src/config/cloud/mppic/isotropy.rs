//! `isotropyModel none | stochastic;` and `stochasticCoeffs` (`solid/mppic/isotropy/`).

use super::time_scale::{read_time_scale, TimeScale, TIME_SCALE_MODEL};
use super::{coeffs, FILE, MPPIC_ON};
use crate::config::{Key, Kind, Section};
use crate::foam::{Dict, Result};
use crate::keyword_enum;

keyword_enum! {
    /// `isotropyModel`.
    pub enum IsotropyModel {
        None = "none",
        /// O'Rourke & Snider (2012), `isotropy/stochastic.rs`.
        Stochastic = "stochastic",
    }
}

pub const ISOTROPY_MODEL: Key =
    Key::choice::<IsotropyModel>("isotropyModel", "the isotropy model").optional(MPPIC_ON);

pub const STOCHASTIC_COEFFS: Key = Key::of(
    "stochasticCoeffs",
    Kind::Dict,
    "",
    "the stochastic isotropy model's coefficients",
)
.optional("required with isotropyModel stochastic");

pub const SECTIONS: &[Section] = &[Section {
    file: FILE,
    path: "subModels/stochasticCoeffs",
    doc: "Stochastic return to isotropy (O'Rourke & Snider 2012, \
              `solid/mppic/isotropy/stochastic.rs`): a parcel is resampled with probability \
              `1 - exp(-dt / tau)`, then the mean and granular energy are restored.",
    keys: &[TIME_SCALE_MODEL],
}];

/// `stochasticCoeffs`.
#[derive(Clone, Debug, PartialEq)]
pub struct StochasticCoeffs {
    pub time_scale: TimeScale,
}

/// An isotropy model with its coefficients.
#[derive(Clone, Debug, PartialEq)]
pub enum IsotropyCoeffs {
    Stochastic(StochasticCoeffs),
}

/// `isotropyModel` and its coefficients; `None` for none.
pub(super) fn read_isotropy(sub: &Dict) -> Result<Option<IsotropyCoeffs>> {
    Ok(match ISOTROPY_MODEL.choice_of::<IsotropyModel>(sub)? {
        IsotropyModel::None => None,
        m @ IsotropyModel::Stochastic => {
            let c = coeffs(sub, &ISOTROPY_MODEL, m, &STOCHASTIC_COEFFS)?;
            Some(IsotropyCoeffs::Stochastic(StochasticCoeffs {
                time_scale: read_time_scale(c)?,
            }))
        }
    })
}
