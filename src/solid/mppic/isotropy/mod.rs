//! Isotropy models (`isotropyModel none | stochastic;`, OpenFOAM `IsotropyModels`).

pub mod stochastic;

use super::time_scale::TimeScale;
use super::Inputs;
use crate::config::cloud::mppic::IsotropyCoeffs;
use crate::foam::mesh_io::Vec3;

#[derive(Clone, Debug)]
pub enum Isotropy {
    Stochastic(stochastic::Stochastic),
}

impl Isotropy {
    /// The model of the parsed `isotropyModel` and its coefficients.
    pub fn new(c: &IsotropyCoeffs) -> Isotropy {
        match c {
            IsotropyCoeffs::Stochastic(s) => {
                Isotropy::Stochastic(stochastic::Stochastic::new(s.time_scale.clone()))
            }
        }
    }

    pub fn time_scale(&self) -> &TimeScale {
        match self {
            Isotropy::Stochastic(s) => &s.time_scale,
        }
    }

    /// New velocities into `out`; the random numbers from (seed, step) streams.
    pub fn apply(&mut self, x: &Inputs, out: &mut [Vec3], dt: f64, seed: u64, step: u64) {
        match self {
            Isotropy::Stochastic(s) => s.apply(x, out, dt, seed, step),
        }
    }
}
