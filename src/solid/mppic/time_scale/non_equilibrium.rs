//! `nonEquilibrium` time scale (OpenFOAM `TimeScaleModels/NonEquilibrium`; O'Rourke & Snider 2010,
//! Chem. Eng. Sci. 65, 6014):
//! `1/tau = (8 sqrt2 / (3 pi)) ((1 - e^2) / 4) f alpha_packed / max(alpha_packed - alpha, SMALL)`.

pub use crate::config::cloud::mppic::NonEquilibrium;
use crate::config::cloud::mppic::TimeScaleCoeffs;
use crate::solid::mppic::averaging::SMALL;

impl NonEquilibrium {
    #[inline]
    pub fn one_by_tau(&self, alpha: f64, f: f64) -> f64 {
        let TimeScaleCoeffs { alpha_packed, e } = self.0;
        let a =
            8.0 * std::f64::consts::SQRT_2 / (3.0 * std::f64::consts::PI) * 0.25 * (1.0 - e * e);
        a * f * alpha_packed / (alpha_packed - alpha).max(SMALL)
    }
}
