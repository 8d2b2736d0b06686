//! Time-scale models (`timeScaleModel { type ...; alphaPacked ...; e ...; }`, OpenFOAM
//! `TimeScaleModels`): the inverse relaxation time 1/tau (1/s) of the damping and isotropy models,
//! from the cell averages: volume fraction alpha, radius r (OpenFOAM's `radiusAverage`), mean-square
//! velocity fluctuation uSqr, collision frequency f (`frequencyAverage`).

pub mod equilibrium;
pub mod isotropic;
pub mod non_equilibrium;

use crate::foam::dict::Dict;
use crate::foam::error::Result;

/// The keywords of `timeScaleModel { type ...; }`.
pub const TYPES: &[&str] = &["nonEquilibrium", "isotropic", "equilibrium"];

#[derive(Clone, Debug, PartialEq)]
pub enum TimeScale {
    NonEquilibrium(non_equilibrium::NonEquilibrium),
    Isotropic(isotropic::Isotropic),
    Equilibrium(equilibrium::Equilibrium),
}

/// The inputs every model reads (alpha_packed and e).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coeffs {
    pub alpha_packed: f64,
    pub e: f64,
}

impl TimeScale {
    pub fn from_dict(d: &Dict) -> Result<TimeScale> {
        let c = Coeffs {
            alpha_packed: super::read_fraction(d, "alphaPacked")?,
            e: super::read_restitution(d, "e")?,
        };
        Ok(match d.lookup_choice("type", TYPES)? {
            "nonEquilibrium" => TimeScale::NonEquilibrium(non_equilibrium::NonEquilibrium(c)),
            "isotropic" => TimeScale::Isotropic(isotropic::Isotropic(c)),
            _ => TimeScale::Equilibrium(equilibrium::Equilibrium(c)),
        })
    }

    pub fn name(&self) -> &'static str {
        match self {
            TimeScale::NonEquilibrium(_) => "nonEquilibrium",
            TimeScale::Isotropic(_) => "isotropic",
            TimeScale::Equilibrium(_) => "equilibrium",
        }
    }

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
