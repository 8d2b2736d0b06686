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
use rand::Rng;

impl SizeDistribution {
    /// One diameter.
    pub fn sample<R: Rng>(&self, rng: &mut R) -> f64 {
        match *self {
            SizeDistribution::Fixed(d) => d,
            SizeDistribution::Normal { mean, sd, min, max } => {
                let s2 = std::f64::consts::SQRT_2 * sd;
                let a = libm_erf((min - mean) / s2);
                let b = libm_erf((max - mean) / s2);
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

/// The error function to double precision: the Kummer-type series
/// `erf x = 2x/sqrt(pi) e^{-x^2} sum_n (2x^2)^n / (1 3 5 ... (2n+1))` (all terms positive, so
/// no cancellation; about x^2 + 40 terms), and 1 beyond |x| = 6 (erfc 6 = 2e-17).
pub fn libm_erf(x: f64) -> f64 {
    let z = x.abs();
    if z >= 6.0 {
        return x.signum();
    }
    let z2 = z * z;
    let mut term = 1.0;
    let mut sum = 1.0;
    let mut k = 0.0;
    loop {
        k += 1.0;
        term *= 2.0 * z2 / (2.0 * k + 1.0);
        sum += term;
        if term < 1e-17 * sum {
            break;
        }
    }
    let r = 2.0 * z / std::f64::consts::PI.sqrt() * (-z2).exp() * sum;
    if x < 0.0 {
        -r
    } else {
        r
    }
}

/// Inverse of [`libm_erf`] on (-1, 1): Giles' (2010) single-precision approximation as a start,
/// then Newton iterations.
pub fn erf_inv(y: f64) -> f64 {
    let y = y.clamp(-1.0 + 1e-15, 1.0 - 1e-15);
    let w = -((1.0 - y) * (1.0 + y)).ln();
    let mut x = if w < 5.0 {
        let w = w - 2.5;
        let mut p = 2.810_226_36e-08;
        p = 3.432_739_39e-07 + p * w;
        p = -3.523_387_7e-06 + p * w;
        p = -4.391_506_54e-06 + p * w;
        p = 0.000_218_580_87 + p * w;
        p = -0.001_253_725_03 + p * w;
        p = -0.004_177_681_64 + p * w;
        p = 0.246_640_727 + p * w;
        p = 1.501_409_41 + p * w;
        p * y
    } else {
        let w = w.sqrt() - 3.0;
        let mut p = -0.000_200_214_257;
        p = 0.000_100_950_558 + p * w;
        p = 0.001_349_343_22 + p * w;
        p = -0.003_673_428_44 + p * w;
        p = 0.005_739_507_73 + p * w;
        p = -0.007_622_461_3 + p * w;
        p = 0.009_438_870_47 + p * w;
        p = 1.001_674_06 + p * w;
        p = 2.832_976_82 + p * w;
        p * y
    };
    for _ in 0..3 {
        let e = libm_erf(x) - y;
        x -= e / (2.0 / std::f64::consts::PI.sqrt() * (-x * x).exp());
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn erf_and_its_inverse() {
        // erf(0.5) = 0.5204998778, erf(1) = 0.8427007929 (tables).
        assert!((libm_erf(0.5) - 0.520_499_877_813_046_5).abs() < 1e-15);
        assert!((libm_erf(1.0) - 0.842_700_792_949_714_9).abs() < 1e-15);
        assert!((libm_erf(3.0) - 0.999_977_909_503_001_4).abs() < 1e-15);
        for &y in &[-0.99, -0.5, 0.0, 0.3, 0.9, 0.999] {
            assert!((libm_erf(erf_inv(y)) - y).abs() < 1e-12);
        }
    }
}
