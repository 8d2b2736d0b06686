//! Harris & Crighton (1994, J. Fluid Mech. 266, 243) particle stress as OpenFOAM writes it
//! (`ParticleStressModels/HarrisCrighton`):
//!
//! `tau = P_s alpha^beta / D`, `D = max(alpha_packed - alpha, max(eps (1 - alpha), SMALL))`,
//! `d tau / d alpha = tau (beta / alpha + 1 / D)` (the derivative of the first branch of D).
//!
//! Keywords: `pSolid` (P_s, Pa), `beta`, `alphaPacked`, `eps`.

pub use crate::config::cloud::mppic::HarrisCrighton;
use crate::solid::mppic::averaging::SMALL;

impl HarrisCrighton {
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
