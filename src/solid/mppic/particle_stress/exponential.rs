//! Exponential particle stress (OpenFOAM `ParticleStressModels/exponential`):
//!
//! `d tau / d alpha = g0 min(exp(preExp (alpha - alpha_packed)), expMax)`,
//! `tau = (d tau / d alpha) / preExp`.
//!
//! Keywords: `alphaPacked`, `preExp` (1), `expMax` (1), `g0` (Pa).

use crate::foam::dict::Dict;
use crate::foam::error::Result;

#[derive(Clone, Debug, PartialEq)]
pub struct Exponential {
    pub alpha_packed: f64,
    pub pre_exp: f64,
    pub exp_max: f64,
    pub g0: f64,
}

impl Exponential {
    pub fn from_dict(d: &Dict, alpha_packed: f64) -> Result<Self> {
        Ok(Exponential {
            alpha_packed,
            pre_exp: crate::solid::mppic::read_positive(d, "preExp")?,
            exp_max: crate::solid::mppic::read_positive(d, "expMax")?,
            g0: crate::solid::mppic::read_positive(d, "g0")?,
        })
    }

    #[inline]
    pub fn dtau_dalpha(&self, alpha: f64) -> f64 {
        self.g0
            * (self.pre_exp * (alpha - self.alpha_packed))
                .exp()
                .min(self.exp_max)
    }

    #[inline]
    pub fn tau(&self, alpha: f64) -> f64 {
        self.dtau_dalpha(alpha) / self.pre_exp
    }
}
