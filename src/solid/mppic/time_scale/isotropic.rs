//! `isotropic` time scale (OpenFOAM `TimeScaleModels/Isotropic`; O'Rourke & Snider 2012, Chem. Eng.
//! Sci. 80, 39):
//! `1/tau = (8 sqrt2 / (5 pi)) ((3 - e)(1 + e) / 4) f alpha_packed / max(alpha_packed - alpha, SMALL)`.
//! Finite for e = 1: elastic collisions still make the fluctuations isotropic.

pub use crate::config::cloud::mppic::Isotropic;
use crate::config::cloud::mppic::TimeScaleCoeffs;
use crate::solid::mppic::averaging::SMALL;

impl Isotropic {
    #[inline]
    pub fn one_by_tau(&self, alpha: f64, f: f64) -> f64 {
        let TimeScaleCoeffs { alpha_packed, e } = self.0;
        let a = 8.0 * std::f64::consts::SQRT_2 / (5.0 * std::f64::consts::PI)
            * 0.25
            * (3.0 - e)
            * (1.0 + e);
        a * f * alpha_packed / (alpha_packed - alpha).max(SMALL)
    }
}
