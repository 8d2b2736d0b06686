//! Exponential particle stress (OpenFOAM `ParticleStressModels/exponential`):
//!
//! `d tau / d alpha = g0 min(exp(preExp (alpha - alpha_packed)), expMax)`,
//! `tau = (d tau / d alpha) / preExp`.
//!
//! Keywords: `alphaPacked`, `preExp` (1), `expMax` (1), `g0` (Pa).

pub use crate::config::cloud::mppic::Exponential;

impl Exponential {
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
