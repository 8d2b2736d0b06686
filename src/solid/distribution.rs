//! Parcel size distributions, with OpenFOAM v1912's keywords (`sizeDistribution { type ...;
//! <type>Distribution { ... } }`):
//!
//! * `fixedValue { value d; }`
//! * `normal { expectation; variance; minValue; maxValue; }`: a normal distribution truncated
//!   to [minValue, maxValue]. As in OpenFOAM's `distributionModels::normal`, `variance` is used as
//!   the standard deviation (the name is OpenFOAM's); sampled by inverting the truncated CDF.
//! * `RosinRammler { minValue; maxValue; d; n; }`: OpenFOAM's truncated Rosin-Rammler,
//!   `x = minValue + d (-ln(1 - u K))^(1/n)`, `K = 1 - exp(-((maxValue - minValue)/d)^n)`.

use crate::foam::{Dict, FoamError, Result};
use crate::math::{erf, erf_inv};
use rand::Rng;

#[derive(Clone, Debug, PartialEq)]
pub enum SizeDistribution {
    Fixed(f64),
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

pub const DISTRIBUTIONS: &[&str] = &["fixedValue", "normal", "RosinRammler"];

fn positive(d: &Dict, key: &str, what: &str) -> Result<f64> {
    d.lookup_positive(key, what)
}

impl SizeDistribution {
    pub fn from_dict(d: &Dict) -> Result<SizeDistribution> {
        let kind = d.lookup_choice("type", DISTRIBUTIONS)?;
        let c = d.sub_dict(&format!("{kind}Distribution"))?;
        Ok(match kind {
            "fixedValue" => SizeDistribution::Fixed(positive(c, "value", "the diameter")?),
            "normal" => {
                let mean = positive(c, "expectation", "the mean diameter")?;
                let sd = positive(c, "variance", "the spread (OpenFOAM's 'variance')")?;
                let (min, max) = bounds(c)?;
                SizeDistribution::Normal { mean, sd, min, max }
            }
            _ => {
                let (min, max) = bounds(c)?;
                let d0 = positive(c, "d", "the Rosin-Rammler size d")?;
                let n = positive(c, "n", "the Rosin-Rammler exponent n")?;
                SizeDistribution::RosinRammler { min, max, d: d0, n }
            }
        })
    }

    /// One diameter.
    pub fn sample<R: Rng>(&self, rng: &mut R) -> f64 {
        match *self {
            SizeDistribution::Fixed(d) => d,
            SizeDistribution::Normal { mean, sd, min, max } => {
                let s2 = std::f64::consts::SQRT_2 * sd;
                let a = erf((min - mean) / s2);
                let b = erf((max - mean) / s2);
                let u = a + (b - a) * rng.gen::<f64>();
                (mean + s2 * erf_inv(u)).clamp(min, max)
            }
            SizeDistribution::RosinRammler { min, max, d, n } => {
                let k = 1.0 - (-((max - min) / d).powf(n)).exp();
                let u: f64 = rng.gen();
                (min + d * (-(1.0 - u * k).ln()).powf(1.0 / n)).min(max)
            }
        }
    }

    pub fn describe(&self) -> String {
        match self {
            SizeDistribution::Fixed(d) => format!("fixedValue {d} m"),
            SizeDistribution::Normal { mean, sd, min, max } => {
                format!("normal mean {mean} sd {sd} in [{min}, {max}] m")
            }
            SizeDistribution::RosinRammler { min, max, d, n } => {
                format!("RosinRammler d {d} n {n} in [{min}, {max}] m")
            }
        }
    }
}

fn bounds(c: &Dict) -> Result<(f64, f64)> {
    let min: f64 = c.lookup("minValue")?;
    let max: f64 = c.lookup("maxValue")?;
    if min.is_nan() || min < 0.0 {
        return Err(FoamError::at_key(
            &c.value("minValue")?.loc,
            "minValue",
            format!("a diameter cannot be negative, found {min}"),
        ));
    }
    if max.is_nan() || max <= min {
        return Err(FoamError::at_key(
            &c.value("maxValue")?.loc,
            "maxValue",
            format!("maxValue must exceed minValue ({min}), found {max}"),
        ));
    }
    Ok((min, max))
}
