//! Particle stress models (`particleStressModel { type ...; }`, OpenFOAM `ParticleStressModels`):
//! the isotropic inter-particle stress tau(alpha) (Pa) that the packing models push parcels with,
//! and its derivative d tau / d alpha (used by the implicit model).

pub mod exponential;
pub mod harris_crighton;
pub mod lun;

use crate::foam::dict::Dict;
use crate::foam::error::Result;

/// The keywords of `particleStressModel { type ...; }`.
pub const TYPES: &[&str] = &["HarrisCrighton", "Lun", "exponential"];

/// A particle stress model (a closed set).
#[derive(Clone, Debug, PartialEq)]
pub enum ParticleStress {
    HarrisCrighton(harris_crighton::HarrisCrighton),
    Lun(lun::Lun),
    Exponential(exponential::Exponential),
}

impl ParticleStress {
    /// From a `particleStressModel { type ...; alphaPacked ...; ... }` dictionary.
    pub fn from_dict(d: &Dict) -> Result<ParticleStress> {
        let alpha_packed = super::read_fraction(d, "alphaPacked")?;
        Ok(match d.lookup_choice("type", TYPES)? {
            "HarrisCrighton" => ParticleStress::HarrisCrighton(
                harris_crighton::HarrisCrighton::from_dict(d, alpha_packed)?,
            ),
            "Lun" => ParticleStress::Lun(lun::Lun::from_dict(d, alpha_packed)?),
            _ => ParticleStress::Exponential(exponential::Exponential::from_dict(d, alpha_packed)?),
        })
    }

    pub fn name(&self) -> &'static str {
        match self {
            ParticleStress::HarrisCrighton(_) => "HarrisCrighton",
            ParticleStress::Lun(_) => "Lun",
            ParticleStress::Exponential(_) => "exponential",
        }
    }

    pub fn alpha_packed(&self) -> f64 {
        match self {
            ParticleStress::HarrisCrighton(m) => m.alpha_packed,
            ParticleStress::Lun(m) => m.alpha_packed,
            ParticleStress::Exponential(m) => m.alpha_packed,
        }
    }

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
