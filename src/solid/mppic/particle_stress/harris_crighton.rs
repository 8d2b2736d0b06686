//! Harris & Crighton (1994, J. Fluid Mech. 266, 243) particle stress as OpenFOAM writes it
//! (`ParticleStressModels/HarrisCrighton`):
//!
//! `tau = P_s alpha^beta / D`, `D = max(alpha_packed - alpha, max(eps (1 - alpha), SMALL))`,
//! `d tau / d alpha = tau (beta / alpha + 1 / D)` (the derivative of the first branch of D).
//!
//! Keywords: `pSolid` (P_s, Pa), `beta`, `alphaPacked`, `eps`.

use crate::foam::dict::Dict;
use crate::foam::error::Result;
use crate::solid::mppic::averaging::SMALL;

#[derive(Clone, Debug, PartialEq)]
pub struct HarrisCrighton {
    pub p_solid: f64,
    pub beta: f64,
    pub alpha_packed: f64,
    pub eps: f64,
}

impl HarrisCrighton {
    pub fn from_dict(d: &Dict, alpha_packed: f64) -> Result<Self> {
        Ok(HarrisCrighton {
            p_solid: crate::solid::mppic::read_positive(d, "pSolid")?,
            beta: crate::solid::mppic::read_positive(d, "beta")?,
            alpha_packed,
            eps: crate::solid::mppic::read_positive(d, "eps")?,
        })
    }

    #[inline]
    fn denominator(&self, alpha: f64) -> f64 {
        (self.alpha_packed - alpha).max((self.eps * (1.0 - alpha)).max(SMALL))
    }

    #[inline]
    pub fn tau(&self, alpha: f64) -> f64 {
        self.p_solid * alpha.max(0.0).powf(self.beta) / self.denominator(alpha)
    }

    #[inline]
    pub fn dtau_dalpha(&self, alpha: f64) -> f64 {
        let d = self.denominator(alpha);
        let a = alpha.max(SMALL);
        self.p_solid * a.powf(self.beta) / d * (self.beta / a + 1.0 / d)
    }
}
