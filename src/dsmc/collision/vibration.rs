//! Quantised harmonic-oscillator vibration in the serial Larsen-Borgnakke procedure (Bird 2013,
//! "The DSMC method", section 5.4; dsmcFoam+ and SPARTA `vibrate discrete`; physics.md 6.3).
//! dsmcFoam v1912 has no vibration.
//!
//! For each mode (characteristic temperature theta) of a molecule, in order: the collision energy
//! `E_c = E_t + i k theta` (E_t the pair's current translational energy, i the current level),
//! `i_max = floor(E_c / k theta)`; the mode relaxes with probability `1/Z_v`; if it does, a level
//! `i'` is drawn uniformly on `0..=i_max` and accepted with probability
//! `(1 - i' k theta / E_c)^(3/2 - omega_pq)` (the equilibrium distribution of the level given E_c
//! when the collision-weighted E_t ~ Gamma(5/2 - omega)), and `E_t = E_c - i' k theta`.
//!
//! Z_v is a constant (`vibrationalRelaxationCollisionNumber`) or Bird's (2010) temperature
//! dependent form evaluated at the quantised collision temperature
//! `T_coll = i_max theta / (7/2 - omega_pq)` (see [`crate::dsmc::species::ZvBird`]); a Z_v below 1
//! is taken as 1 (probability at most one).

use crate::config::gas::collision::VibrationConfig;
use crate::dsmc::species::{Species, BOLTZMANN};
use crate::rng::Rng;
use rand::Rng as _;

/// How the vibrational collision number is found.
#[derive(Clone, Debug)]
pub enum ZvModel {
    /// One Z_v for every mode: relaxation probability `inv_zv`.
    Constant { inv_zv: f64 },
    /// Bird (2010) per species and mode.
    Bird2010,
}

impl ZvModel {
    /// The model of the configuration.
    pub fn of(config: VibrationConfig) -> ZvModel {
        match config {
            VibrationConfig::Constant { z } => ZvModel::Constant { inv_zv: 1.0 / z },
            VibrationConfig::Bird2010 => ZvModel::Bird2010,
        }
    }
}

/// Per species and mode constants of the Bird 2010 form.
#[derive(Clone, Copy, Debug)]
pub struct Bird2010Mode {
    /// theta_d / theta (so that theta_d / T_coll = ratio (7/2 - omega) / i_max).
    pub thetad_over_theta: f64,
    /// ln(Z_ref) - ... pieces: ln Z_ref, ln(theta_d/T_ref), and (theta_d/T_ref)^(1/3) - 1.
    pub ln_zref: f64,
    pub ln_x_ref: f64,
    pub x_ref_cbrt_m1: f64,
}

impl Bird2010Mode {
    /// Z_v at the collision temperature for `i_max`, pair omega `omega`.
    #[inline]
    pub fn zv(&self, i_max: u32, omega: f64) -> f64 {
        // x = theta_d / T_coll, T_coll = i_max theta / (7/2 - omega)
        self.zv_of_x(self.thetad_over_theta * (3.5 - omega) / i_max as f64, omega)
    }

    /// Z_v for x = theta_d / T.
    #[inline]
    pub fn zv_of_x(&self, x: f64, omega: f64) -> f64 {
        let ln_x = x.ln();
        let ln_b = self.ln_zref - omega * self.ln_x_ref;
        let e = (x.cbrt() - 1.0) / self.x_ref_cbrt_m1;
        (omega * ln_x + ln_b * e).exp()
    }
}

/// Vibrational exchange data of a model.
#[derive(Clone, Debug)]
pub struct Vibration {
    pub model: ZvModel,
    /// k theta per species and mode, J.
    pub k_theta: Vec<Vec<f64>>,
    /// Bird 2010 per species and mode (empty unless `model` is Bird2010).
    pub bird: Vec<Vec<Bird2010Mode>>,
}

impl Vibration {
    /// Build for `species`; for Bird 2010 every species with modes carries
    /// `dissociationTemperature`, `Zref`, `TrefZv` (checked by the configuration).
    pub fn new(model: ZvModel, species: &[Species]) -> Self {
        let k_theta = species
            .iter()
            .map(|s| s.vib_theta.iter().map(|t| BOLTZMANN * t).collect())
            .collect();
        let bird = match model {
            ZvModel::Constant { .. } => Vec::new(),
            ZvModel::Bird2010 => species
                .iter()
                .map(|s| {
                    let td = s.theta_d.unwrap_or(f64::INFINITY);
                    s.vib_theta
                        .iter()
                        .zip(&s.zv_bird)
                        .map(|(&theta, z)| {
                            let x_ref = td / z.t_ref;
                            Bird2010Mode {
                                thetad_over_theta: td / theta,
                                ln_zref: z.z_ref.ln(),
                                ln_x_ref: x_ref.ln(),
                                x_ref_cbrt_m1: x_ref.cbrt() - 1.0,
                            }
                        })
                        .collect()
                })
                .collect(),
        };
        Vibration {
            model,
            k_theta,
            bird,
        }
    }

    /// The serial LB step over every mode of one molecule of species `s`.
    #[inline]
    pub fn relax_molecule(
        &self,
        s: usize,
        omega_pq: f64,
        e_t: &mut f64,
        levels: &mut [u16],
        rng: &mut Rng,
    ) -> bool {
        let mut changed = false;
        let exponent = 1.5 - omega_pq;
        for (m, (&kth, level)) in self.k_theta[s].iter().zip(levels.iter_mut()).enumerate() {
            let e_c = *e_t + *level as f64 * kth;
            // e_c / kth >= 0: truncation is floor.
            let i_max = (e_c / kth).min(u16::MAX as f64) as u32;
            if i_max == 0 {
                // Only the ground level is reachable, and the molecule is in it.
                continue;
            }
            let inv_zv = match &self.model {
                ZvModel::Constant { inv_zv } => *inv_zv,
                ZvModel::Bird2010 => 1.0 / self.bird[s][m].zv(i_max, omega_pq).max(1.0),
            };
            if rng.gen::<f64>() >= inv_zv {
                continue;
            }
            let n_levels = i_max + 1;
            let new_level = loop {
                let i = ((rng.gen::<f64>() * n_levels as f64) as u32).min(i_max);
                let frac = 1.0 - i as f64 * kth / e_c;
                let p = if exponent == 0.5 {
                    frac.max(0.0).sqrt()
                } else {
                    frac.max(0.0).powf(exponent)
                };
                if rng.gen::<f64>() < p {
                    break i;
                }
            };
            *level = new_level as u16;
            *e_t = (e_c - new_level as f64 * kth).max(0.0);
            changed = true;
        }
        changed
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bird2010_zv_is_zref_at_tref() {
        let m = Bird2010Mode {
            thetad_over_theta: 60000.0 / 2294.0,
            ln_zref: 20f64.ln(),
            ln_x_ref: (60000.0f64 / 3000.0).ln(),
            x_ref_cbrt_m1: (60000.0f64 / 3000.0).cbrt() - 1.0,
        };
        for omega in [0.75, 1.0] {
            assert!((m.zv_of_x(60000.0 / 3000.0, omega) - 20.0).abs() < 1e-12);
            // Rising temperature lowers Z_v here (x_ref^omega Z_ref^... form).
            assert!(m.zv_of_x(60000.0 / 6000.0, omega) < 20.0);
        }
    }
}
