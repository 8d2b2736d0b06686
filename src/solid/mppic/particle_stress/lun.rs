//! Lun et al. (1984, J. Fluid Mech. 140, 223) kinetic-collisional granular pressure:
//!
//! `tau = rho alpha theta (1 + 2 (1 + e) alpha g0)`, theta = uSqr / 3 the granular temperature
//! (uSqr is the mean-square velocity fluctuation), with the radial distribution function
//! `g0 = 0.6 / max(1 - (alpha / alpha_packed)^(1/3), eps)` (the Ogawa et al. form, scaled by 0.6 as
//! in OpenFOAM's twoPhaseEulerFoam `SinclairJackson` radial model). OpenFOAM's `Lun.C` source is not
//! available here; this is the published pressure, and `dtau/dalpha` its exact derivative at fixed
//! theta.
//!
//! Keywords: `alphaPacked`, `e` (restitution), `eps`.

pub use crate::config::cloud::mppic::Lun;

impl Lun {
    #[inline]
    fn g0(&self, alpha: f64) -> (f64, f64) {
        let r = (alpha.max(0.0) / self.alpha_packed).cbrt();
        let den = 1.0 - r;
        if den > self.eps {
            let g = 0.6 / den;
            // d g0 / d alpha = 0.6 / den^2 * (1/3) r / alpha
            let dg = if alpha > 0.0 {
                0.6 / (den * den) * r / (3.0 * alpha)
            } else {
                0.0
            };
            (g, dg)
        } else {
            (0.6 / self.eps, 0.0)
        }
    }

    #[inline]
    pub fn tau(&self, alpha: f64, rho: f64, u_sqr: f64) -> f64 {
        let theta = u_sqr.max(0.0) / 3.0;
        let (g0, _) = self.g0(alpha);
        rho * alpha * theta * (1.0 + 2.0 * (1.0 + self.e) * alpha * g0)
    }

    #[inline]
    pub fn dtau_dalpha(&self, alpha: f64, rho: f64, u_sqr: f64) -> f64 {
        let theta = u_sqr.max(0.0) / 3.0;
        let (g0, dg0) = self.g0(alpha);
        let c = 2.0 * (1.0 + self.e);
        rho * theta * (1.0 + 2.0 * c * alpha * g0 + c * alpha * alpha * dg0)
    }
}
