//! `sizeDistribution { type ...; <type>Distribution { ... } }`: the grain diameters, OpenFOAM
//! v1912's distributions (sampled by `solid/distribution.rs`).

use super::{loc_of, FILE};
use crate::config::{Key, Kind, Rule, Section};
use crate::foam::{Dict, FoamError, Result};
use crate::keyword_enum;

keyword_enum! {
    /// `sizeDistribution { type ...; }`.
    pub enum DistributionType {
        FixedValue = "fixedValue",
        Normal = "normal",
        RosinRammler = "RosinRammler",
    }
}

pub const DISTRIBUTION_TYPE: Key = Key::choice::<DistributionType>("type", "the size distribution");

pub const FIXED_VALUE_DISTRIBUTION: Key = Key::of(
    "fixedValueDistribution",
    Kind::Dict,
    "",
    "the fixed diameter",
)
.optional("required by fixedValue");

pub const NORMAL_DISTRIBUTION: Key = Key::of(
    "normalDistribution",
    Kind::Dict,
    "",
    "the truncated normal distribution",
)
.optional("required by normal");

pub const ROSIN_RAMMLER_DISTRIBUTION: Key = Key::of(
    "RosinRammlerDistribution",
    Kind::Dict,
    "",
    "the truncated Rosin-Rammler distribution",
)
.optional("required by RosinRammler");

pub const DIAMETER: Key = Key::positive("value", "m", "the diameter");

pub const EXPECTATION: Key = Key::positive("expectation", "m", "the mean diameter");

pub const VARIANCE: Key = Key::positive("variance", "m", "the spread (OpenFOAM's 'variance')");

pub const MIN_VALUE: Key = Key::scalar("minValue", Rule::NonNegative, "m", "the smallest diameter");

pub const MAX_VALUE: Key = Key::of(
    "maxValue",
    Kind::Other("number > minValue"),
    "m",
    "the largest diameter",
);

pub const ROSIN_RAMMLER_D: Key = Key::positive("d", "m", "the Rosin-Rammler size d");

pub const ROSIN_RAMMLER_N: Key = Key::positive("n", "1", "the Rosin-Rammler exponent n");

pub const SECTIONS: &[Section] = &[
    Section {
        file: FILE,
        path: "subModels/injectionModels/<injector>/sizeDistribution",
        doc: "The diameters (`solid/distribution.rs`), OpenFOAM v1912's distributions: the \
              parameters are in `<type>Distribution { ... }`.",
        keys: &[
            DISTRIBUTION_TYPE,
            FIXED_VALUE_DISTRIBUTION,
            NORMAL_DISTRIBUTION,
            ROSIN_RAMMLER_DISTRIBUTION,
        ],
    },
    Section {
        file: FILE,
        path: "subModels/injectionModels/<injector>/sizeDistribution/fixedValueDistribution",
        doc: "Every grain the same diameter.",
        keys: &[DIAMETER],
    },
    Section {
        file: FILE,
        path: "subModels/injectionModels/<injector>/sizeDistribution/normalDistribution",
        doc: "A normal distribution truncated to [minValue, maxValue]; as in OpenFOAM, `variance` \
              is the standard deviation.",
        keys: &[EXPECTATION, VARIANCE, MIN_VALUE, MAX_VALUE],
    },
    Section {
        file: FILE,
        path: "subModels/injectionModels/<injector>/sizeDistribution/RosinRammlerDistribution",
        doc: "OpenFOAM's truncated Rosin-Rammler: `x = minValue + d (-ln(1 - u K))^(1/n)`, \
              `K = 1 - exp(-((maxValue - minValue)/d)^n)`.",
        keys: &[MIN_VALUE, MAX_VALUE, ROSIN_RAMMLER_D, ROSIN_RAMMLER_N],
    },
];

/// Parcel size distributions, with OpenFOAM v1912's keywords (`solid/distribution.rs` samples
/// them).
#[derive(Clone, Debug, PartialEq)]
pub enum SizeDistribution {
    Fixed(f64),
    /// A normal distribution truncated to [min, max]; `sd` is OpenFOAM's `variance`, used as the
    /// standard deviation.
    Normal {
        mean: f64,
        sd: f64,
        min: f64,
        max: f64,
    },
    RosinRammler {
        min: f64,
        max: f64,
        d: f64,
        n: f64,
    },
}

impl SizeDistribution {
    /// The largest diameter it gives.
    pub fn max_diameter(&self) -> f64 {
        match *self {
            SizeDistribution::Fixed(d) => d,
            SizeDistribution::Normal { max, .. } => max,
            SizeDistribution::RosinRammler { max, .. } => max,
        }
    }
}

/// `sizeDistribution { type ...; <type>Distribution { ... } }`.
pub fn read_size_distribution(d: &Dict) -> Result<SizeDistribution> {
    Ok(match DISTRIBUTION_TYPE.choice_of::<DistributionType>(d)? {
        DistributionType::FixedValue => {
            SizeDistribution::Fixed(DIAMETER.number(FIXED_VALUE_DISTRIBUTION.dict(d)?)?)
        }
        DistributionType::Normal => {
            let c = NORMAL_DISTRIBUTION.dict(d)?;
            let mean = EXPECTATION.number(c)?;
            let sd = VARIANCE.number(c)?;
            let (min, max) = read_bounds(c)?;
            SizeDistribution::Normal { mean, sd, min, max }
        }
        DistributionType::RosinRammler => {
            let c = ROSIN_RAMMLER_DISTRIBUTION.dict(d)?;
            let (min, max) = read_bounds(c)?;
            let d0 = ROSIN_RAMMLER_D.number(c)?;
            let n = ROSIN_RAMMLER_N.number(c)?;
            SizeDistribution::RosinRammler { min, max, d: d0, n }
        }
    })
}

/// `minValue` and `maxValue` of a distribution.
pub(super) fn read_bounds(c: &Dict) -> Result<(f64, f64)> {
    let min: f64 = MIN_VALUE.value(c)?;
    let max: f64 = MAX_VALUE.value(c)?;
    if min.is_nan() || min < 0.0 {
        return Err(FoamError::at_key(
            &loc_of(c, &MIN_VALUE)?,
            MIN_VALUE.name,
            format!("a diameter cannot be negative, found {min}"),
        ));
    }
    if max.is_nan() || max <= min {
        return Err(FoamError::at_key(
            &loc_of(c, &MAX_VALUE)?,
            MAX_VALUE.name,
            format!("maxValue must exceed minValue ({min}), found {max}"),
        ));
    }
    Ok((min, max))
}
