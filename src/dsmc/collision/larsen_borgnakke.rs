//! Larsen-Borgnakke exchange of the classical (rotational) internal energy (Borgnakke & Larsen,
//! J. Comput. Phys. 18, 405, 1975; Bird 1994 section 5.3, serial "particle selection" application
//! as Bird's INELRS and dsmcFoam v1912 `LarsenBorgnakkeVariableHardSphere`).
//!
//! A molecule with zeta rotational degrees of freedom relaxes with probability `1/Z_rot`: the
//! collision energy `E_c = E_t + E_rot` (E_t = m_r c_r^2 / 2, as left by what the collision already
//! exchanged) is split as `E_rot' = r E_c`, `E_t' = E_c - E_rot'`, with
//! `r ~ Beta(zeta/2, 5/2 - omega_pq)`: the equilibrium distribution of E_rot / (E_t + E_rot) when
//! E_rot ~ Gamma(zeta/2) and the collision-weighted E_t ~ Gamma(5/2 - omega) (Bird eq. 5.45). For
//! zeta = 2 this is `r = 1 - U^(1/(5/2 - omega))` (inverse CDF, as dsmcFoam). For other zeta
//! dsmcFoam's acceptance-rejection `energyRatio` is exact except in its `ChiB = 1` branch (omega =
//! 3/2), where it uses `(1-r)^(ChiA-1)` instead of `r^(ChiA-1)`; we sample the Beta distribution
//! directly (Cheng 1978, via rand_distr) for every zeta.

use crate::dsmc::species::Species;
use crate::rng::Rng;
use rand::Rng as _;
use rand_distr::{Beta, Distribution};

/// How the post-collision rotational fraction of one molecule species in one pair is drawn.
#[derive(Clone, Copy, Debug)]
pub enum RotSampler {
    /// No rotational degrees of freedom.
    Frozen,
    /// zeta = 2: `r = 1 - U^(1/chi_b)`, `inv_b = 1/(5/2 - omega_pq)`.
    Zeta2 { inv_b: f64 },
    /// Any other zeta: Beta(zeta/2, 5/2 - omega_pq).
    General(Beta<f64>),
}

impl RotSampler {
    pub fn new(s: &Species, omega_pq: f64) -> Self {
        let b = 2.5 - omega_pq;
        if s.rot_dof <= 0.0 {
            RotSampler::Frozen
        } else if s.rot_dof == 2.0 {
            RotSampler::Zeta2 { inv_b: 1.0 / b }
        } else {
            match Beta::new(0.5 * s.rot_dof, b) {
                Ok(beta) => RotSampler::General(beta),
                // omega_pq < 2.5 and zeta > 0 always; keep the molecule frozen if not.
                Err(_) => RotSampler::Frozen,
            }
        }
    }

    /// The fraction of the collision energy that goes into rotation.
    #[inline]
    pub fn fraction(&self, rng: &mut Rng) -> f64 {
        match self {
            RotSampler::Frozen => 0.0,
            RotSampler::Zeta2 { inv_b } => 1.0 - rng.gen::<f64>().powf(*inv_b),
            RotSampler::General(beta) => beta.sample(rng),
        }
    }

    pub fn is_frozen(&self) -> bool {
        matches!(self, RotSampler::Frozen)
    }
}

/// One serial LB step for the rotational energy of one molecule: with probability `inv_z`,
/// `E_c = e_t + erot; erot = r E_c; e_t = E_c - erot`. Returns whether it relaxed.
#[inline]
pub fn relax_rotation(
    sampler: &RotSampler,
    inv_z: f64,
    e_t: &mut f64,
    erot: &mut f64,
    rng: &mut Rng,
) -> bool {
    if sampler.is_frozen() || rng.gen::<f64>() >= inv_z {
        return false;
    }
    let e_c = *e_t + *erot;
    let new_rot = sampler.fraction(rng) * e_c;
    *erot = new_rot;
    *e_t = (e_c - new_rot).max(0.0);
    true
}
