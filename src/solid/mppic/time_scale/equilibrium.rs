//! `equilibrium` time scale (OpenFOAM `TimeScaleModels/Equilibrium`):
//! `1/tau = (16 / sqrt(3 pi)) ((1 - e^2) / 4) alpha sqrt(uSqr) / max(r, SMALL)
//!          alpha_packed / max(alpha_packed - alpha, SMALL)`.

pub use crate::config::cloud::mppic::Equilibrium;
use crate::config::cloud::mppic::TimeScaleCoeffs;
use crate::solid::mppic::averaging::SMALL;

impl Equilibrium {
    #[inline]
    pub fn one_by_tau(&self, alpha: f64, r: f64, u_sqr: f64) -> f64 {
        let TimeScaleCoeffs { alpha_packed, e } = self.0;
        let a = 16.0 / (3.0 * std::f64::consts::PI).sqrt() * 0.25 * (1.0 - e * e);
        a * alpha * u_sqr.max(0.0).sqrt() / r.max(SMALL) * alpha_packed
            / (alpha_packed - alpha).max(SMALL)
    }
}
