//! Sampling the parcel size distributions (`config::cloud::SizeDistribution`, OpenFOAM v1912's
//! `sizeDistribution { type ...; <type>Distribution { ... } }`):
//!
//! * `fixedValue { value d; }`
//! * `normal { expectation; variance; minValue; maxValue; }`: a normal distribution truncated
//!   to [minValue, maxValue]. As in OpenFOAM's `distributionModels::normal`, `variance` is used as
//!   the standard deviation (the name is OpenFOAM's); sampled by inverting the truncated CDF.
//! * `RosinRammler { minValue; maxValue; d; n; }`: OpenFOAM's truncated Rosin-Rammler,
//!   `x = minValue + d (-ln(1 - u K))^(1/n)`, `K = 1 - exp(-((maxValue - minValue)/d)^n)`.

use crate::config::cloud::SizeDistribution;
use crate::math::{erf, erf_inv};
use rand::Rng;

impl SizeDistribution {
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
