//! Variable hard sphere (VHS) cross-section and isotropic scattering (Bird 1994, eqs. 4.62-4.65 and
//! 4.79 for mixtures; dsmcFoam v1912 `VariableHardSphere`).
//!
//! `sigma_T(c_r) = pi d_pq^2 (2 k T_ref / (m_r c_r^2))^(omega_pq - 1/2) / Gamma(5/2 - omega_pq)`,
//! with `d_pq`, `omega_pq` the arithmetic means of the two species' values (Bird eq. 4.79; dsmcFoam
//! does the same) and `m_r` the pair's reduced mass. So `sigma_T c_r = coeff (c_r^2)^(1 - omega_pq)`.

use super::Vec3;
use crate::dsmc::species::{Species, BOLTZMANN};
use crate::math::ln_gamma;
use crate::rng::Rng;
use rand::Rng as _;

/// Constants of one species pair (p, q), precomputed when the model is built.
#[derive(Clone, Copy, Debug)]
pub struct PairConstants {
    /// Reduced mass m_p m_q / (m_p + m_q), kg.
    pub m_r: f64,
    /// m_p / (m_p + m_q).
    pub frac_p: f64,
    /// m_q / (m_p + m_q).
    pub frac_q: f64,
    /// Pair-mean omega.
    pub omega: f64,
    /// Pair-mean diameter, m.
    pub d: f64,
    /// `sigma_T c_r = coeff (c_r^2)^exponent`.
    pub coeff: f64,
    /// 1 - omega.
    pub exponent: f64,
    /// 1 / alpha_pq of VSS scattering (pair-mean alpha), 1 for VHS.
    pub alpha_inv: f64,
}

impl PairConstants {
    pub fn new(p: &Species, q: &Species, t_ref: f64, alpha: f64) -> Self {
        let m_r = p.mass * q.mass / (p.mass + q.mass);
        let d = 0.5 * (p.d_ref + q.d_ref);
        let omega = 0.5 * (p.omega + q.omega);
        let coeff =
            std::f64::consts::PI * d * d * (2.0 * BOLTZMANN * t_ref / m_r).powf(omega - 0.5)
                / ln_gamma(2.5 - omega).exp();
        PairConstants {
            m_r,
            frac_p: p.mass / (p.mass + q.mass),
            frac_q: q.mass / (p.mass + q.mass),
            omega,
            d,
            coeff,
            exponent: 1.0 - omega,
            alpha_inv: 1.0 / alpha,
        }
    }

    /// `sigma_T c_r` for the squared relative speed `cr2` (m^3/s); 0 for coincident velocities
    /// (as dsmcFoam).
    #[inline]
    pub fn sigma_tc_r(&self, cr2: f64) -> f64 {
        if cr2 < 1e-300 {
            return 0.0;
        }
        // omega = 1 (Maxwell molecules) and 1/2 (hard spheres) are common: no pow.
        if self.exponent == 0.0 {
            self.coeff
        } else if self.exponent == 0.5 {
            self.coeff * cr2.sqrt()
        } else {
            self.coeff * cr2.powf(self.exponent)
        }
    }

    /// Equilibrium `<sigma_T c_r>` at temperature `t` (K) for this pair:
    /// `2 sqrt(pi) d^2 sqrt(2 k T_ref / m_r) (T/T_ref)^(1-omega)` (physics.md 6.1; Bird 1994 eq. 4.78).
    pub fn mean_sigma_tc_r(&self, t: f64, t_ref: f64) -> f64 {
        2.0 * std::f64::consts::PI.sqrt()
            * self.d
            * self.d
            * (2.0 * BOLTZMANN * t_ref / self.m_r).sqrt()
            * (t / t_ref).powf(1.0 - self.omega)
    }
}

/// An isotropic unit vector (dsmcFoam's `cosTheta = 2U - 1`, `phi = 2 pi U`).
#[inline]
pub fn isotropic(rng: &mut Rng) -> Vec3 {
    let cos_t = 2.0 * rng.gen::<f64>() - 1.0;
    let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
    let phi = std::f64::consts::TAU * rng.gen::<f64>();
    let (s, c) = phi.sin_cos();
    Vec3::new(cos_t, sin_t * c, sin_t * s)
}
