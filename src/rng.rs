//! Random-number streams keyed by (seed, step, purpose, index).
//!
//! Every random draw in a run comes from a stream named by the run's seed, the time-step index, the
//! purpose (a [`Purpose`]: gas collisions, wall re-emission, inflow ...) and an index within it (a
//! cell, a patch face, a particle). A stream is a fresh PCG generator (`rand_pcg::Pcg64Mcg`) seeded by
//! hashing the four keys, so:
//! - a run gives the same result for any number of threads (work split over cells or particles never
//!   changes which numbers a cell or particle draws);
//! - a restart continues the same sequence with nothing to save: the step index is in the time
//!   directory, and the stream of step `n` does not depend on what steps before it drew.
//!
//! Creating a stream costs a few multiplications; create one per cell or per chunk of particles, not
//! per draw.

use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

/// The generator of every stream.
pub type Rng = Pcg64Mcg;

/// What a stream is for: keeps the draws of different phases of a step independent.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u32)]
pub enum Purpose {
    /// Initial state (dsmcInitialise, parcel injection at start).
    Initialise = 1,
    /// Gas inflow (free stream, nozzle).
    GasInflow = 2,
    /// Gas wall interactions during the move (index: particle chunk).
    GasWall = 3,
    /// Gas binary collisions (index: cell).
    GasCollide = 4,
    /// Radial weighting clone/delete (index: particle chunk).
    RadialWeighting = 5,
    /// Gas-parcel coupling (index: cell).
    Coupling = 6,
    /// Parcel injection.
    SolidInject = 7,
    /// Parcel walls during the move.
    SolidWall = 8,
    /// Solid-solid stochastic collisions (index: cell).
    SolidCollide = 9,
    /// MPPIC isotropy and other stochastic MPPIC parts (index: cell or parcel chunk).
    Mppic = 10,
    /// Tests and tools.
    Other = 11,
}

/// SplitMix64 finaliser (Steele, Lea & Flood 2014): a bijective 64-bit mixer.
#[inline]
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The stream for (seed, step, purpose, index).
pub fn stream(seed: u64, step: u64, purpose: Purpose, index: u64) -> Rng {
    let a = mix(seed ^ 0x9e37_79b9_7f4a_7c15);
    let b = mix(a ^ step.wrapping_mul(0xd6e8_feb8_6659_fd93));
    let c = mix(b ^ (purpose as u64).wrapping_mul(0xa076_1d64_78bd_642f));
    let d = mix(c ^ index.wrapping_mul(0xe703_7ed1_a0b4_28db));
    let hi = mix(d ^ 0x8ebc_6af0_9c88_c6e3);
    Pcg64Mcg::new(((hi as u128) << 64 | d as u128) | 1)
}

/// Seed the generator directly (tests that need a single sequence).
pub fn seeded(seed: u64) -> Rng {
    Pcg64Mcg::seed_from_u64(seed)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng as _;

    #[test]
    fn streams_are_reproducible_and_distinct() {
        let mut a = stream(1, 2, Purpose::GasCollide, 3);
        let mut b = stream(1, 2, Purpose::GasCollide, 3);
        let x: Vec<u64> = (0..8).map(|_| a.gen()).collect();
        let y: Vec<u64> = (0..8).map(|_| b.gen()).collect();
        assert_eq!(x, y);
        let mut seen = std::collections::HashSet::new();
        for seed in 0..4 {
            for step in 0..4 {
                for idx in 0..64 {
                    let mut r = stream(seed, step, Purpose::GasWall, idx);
                    assert!(seen.insert(r.gen::<u64>()), "stream collision");
                }
            }
        }
    }

    #[test]
    fn neighbouring_streams_are_uncorrelated() {
        // Correlation of the first uniforms of streams idx and idx+1 over many idx: |r| ~ 1/sqrt(n).
        let n = 20000u64;
        let u: Vec<f64> = (0..=n)
            .map(|i| stream(7, 0, Purpose::GasCollide, i).gen::<f64>() - 0.5)
            .collect();
        let r: f64 =
            u.windows(2).map(|w| w[0] * w[1]).sum::<f64>() / u.iter().map(|x| x * x).sum::<f64>();
        assert!(r.abs() < 5.0 / (n as f64).sqrt(), "lag-1 correlation {r}");
        let mean = u.iter().sum::<f64>() / u.len() as f64;
        assert!(mean.abs() < 5.0 * (1.0 / 12.0f64).sqrt() / (n as f64).sqrt());
    }
}
