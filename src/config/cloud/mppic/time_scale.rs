//! `timeScaleModel { type ...; }`: the relaxation time of the damping and isotropy models
//! (`solid/mppic/time_scale/`).

use super::particle_stress::ALPHA_PACKED;
use super::FILE;
use crate::config::{Key, Keyword, Kind, Section};
use crate::foam::{Dict, Result};
use crate::keyword_enum;

keyword_enum! {
    /// `timeScaleModel { type ...; }`.
    pub enum TimeScaleModel {
        NonEquilibrium = "nonEquilibrium",
        Isotropic = "isotropic",
        Equilibrium = "equilibrium",
    }
}

pub const TIME_SCALE_MODEL: Key = Key::of(
    "timeScaleModel",
    Kind::Dict,
    "",
    "the relaxation time of the model",
);

pub const TIME_SCALE_TYPE: Key = Key::choice::<TimeScaleModel>("type", "the time-scale model");

pub const TIME_SCALE_E: Key =
    Key::fraction("e", "a coefficient of restitution (grain-grain collisions)");

pub const SECTIONS: &[Section] = &[Section {
    file: FILE,
    path: "subModels/<relaxationCoeffs|stochasticCoeffs>/timeScaleModel",
    doc: "The relaxation time tau of the damping and isotropy models \
              (`solid/mppic/time_scale/`) from the averaged volume fraction, radius, fluctuation \
              and collision frequency.",
    keys: &[TIME_SCALE_TYPE, ALPHA_PACKED, TIME_SCALE_E],
}];

/// The inputs every time-scale model reads (alpha_packed and e).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeScaleCoeffs {
    pub alpha_packed: f64,
    pub e: f64,
}

/// `nonEquilibrium` (`solid/mppic/time_scale/non_equilibrium.rs`).
#[derive(Clone, Debug, PartialEq)]
pub struct NonEquilibrium(pub TimeScaleCoeffs);

/// `isotropic` (`solid/mppic/time_scale/isotropic.rs`).
#[derive(Clone, Debug, PartialEq)]
pub struct Isotropic(pub TimeScaleCoeffs);

/// `equilibrium` (`solid/mppic/time_scale/equilibrium.rs`).
#[derive(Clone, Debug, PartialEq)]
pub struct Equilibrium(pub TimeScaleCoeffs);

/// A time-scale model (a closed set).
#[derive(Clone, Debug, PartialEq)]
pub enum TimeScale {
    NonEquilibrium(NonEquilibrium),
    Isotropic(Isotropic),
    Equilibrium(Equilibrium),
}

impl TimeScale {
    pub fn name(&self) -> &'static str {
        match self {
            TimeScale::NonEquilibrium(_) => TimeScaleModel::NonEquilibrium,
            TimeScale::Isotropic(_) => TimeScaleModel::Isotropic,
            TimeScale::Equilibrium(_) => TimeScaleModel::Equilibrium,
        }
        .keyword()
    }
}

/// The `timeScaleModel { type ...; alphaPacked ...; e ...; }` dictionary of a damping or isotropy
/// model's coefficients.
pub(super) fn read_time_scale(coeffs: &Dict) -> Result<TimeScale> {
    let d = TIME_SCALE_MODEL.dict(coeffs)?;
    let c = TimeScaleCoeffs {
        alpha_packed: ALPHA_PACKED.number(d)?,
        e: TIME_SCALE_E.number(d)?,
    };
    Ok(match TIME_SCALE_TYPE.choice_of::<TimeScaleModel>(d)? {
        TimeScaleModel::NonEquilibrium => TimeScale::NonEquilibrium(NonEquilibrium(c)),
        TimeScaleModel::Isotropic => TimeScale::Isotropic(Isotropic(c)),
        TimeScaleModel::Equilibrium => TimeScale::Equilibrium(Equilibrium(c)),
    })
}
