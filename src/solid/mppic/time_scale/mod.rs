//! Time-scale models (`timeScaleModel { type ...; alphaPacked ...; e ...; }`, OpenFOAM
//! `TimeScaleModels`): the inverse relaxation time 1/tau (1/s) of the damping and isotropy models,
//! from the cell averages: volume fraction alpha, radius r (OpenFOAM's `radiusAverage`), mean-square
//! velocity fluctuation uSqr, collision frequency f (`frequencyAverage`). The models' parameters
//! are `config::cloud::mppic::{TimeScale, TimeScaleCoeffs}`.

pub mod equilibrium;
pub mod isotropic;
pub mod non_equilibrium;

pub use crate::config::cloud::mppic::{TimeScale, TimeScaleCoeffs};

impl TimeScale {
    /// Whether the model reads the collision frequency (else radius and uSqr).
    pub fn needs_frequency(&self) -> bool {
        !matches!(self, TimeScale::Equilibrium(_))
    }

    /// 1/tau (1/s).
    #[inline]
    pub fn one_by_tau(&self, alpha: f64, r: f64, u_sqr: f64, f: f64) -> f64 {
        match self {
            TimeScale::NonEquilibrium(m) => m.one_by_tau(alpha, f),
            TimeScale::Isotropic(m) => m.one_by_tau(alpha, f),
            TimeScale::Equilibrium(m) => m.one_by_tau(alpha, r, u_sqr),
        }
    }
}
