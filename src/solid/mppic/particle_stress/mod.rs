//! Particle stress models (`particleStressModel { type ...; }`, OpenFOAM `ParticleStressModels`):
//! the isotropic inter-particle stress tau(alpha) (Pa) that the packing models push parcels with,
//! and its derivative d tau / d alpha (used by the implicit model). The models' parameters are
//! `config::cloud::mppic::{ParticleStress, HarrisCrighton, Lun, Exponential}`.

pub mod exponential;
pub mod harris_crighton;
pub mod lun;

pub use crate::config::cloud::mppic::ParticleStress;

impl ParticleStress {
    /// Whether tau depends on the granular fluctuation (then `uSqr` must be averaged).
    pub fn needs_usqr(&self) -> bool {
        matches!(self, ParticleStress::Lun(_))
    }

    /// Whether tau depends on the particle density (then `rho` must be averaged).
    pub fn needs_rho(&self) -> bool {
        matches!(self, ParticleStress::Lun(_))
    }

    /// tau (Pa) for volume fraction `alpha`, particle density `rho` (kg/m3) and mean-square
    /// velocity fluctuation `u_sqr` (m2/s2).
    #[inline]
    pub fn tau(&self, alpha: f64, rho: f64, u_sqr: f64) -> f64 {
        match self {
            ParticleStress::HarrisCrighton(m) => m.tau(alpha),
            ParticleStress::Lun(m) => m.tau(alpha, rho, u_sqr),
            ParticleStress::Exponential(m) => m.tau(alpha),
        }
    }

    /// d tau / d alpha (Pa).
    #[inline]
    pub fn dtau_dalpha(&self, alpha: f64, rho: f64, u_sqr: f64) -> f64 {
        match self {
            ParticleStress::HarrisCrighton(m) => m.dtau_dalpha(alpha),
            ParticleStress::Lun(m) => m.dtau_dalpha(alpha, rho, u_sqr),
            ParticleStress::Exponential(m) => m.dtau_dalpha(alpha),
        }
    }
}
