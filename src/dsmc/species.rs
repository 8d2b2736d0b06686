//! The physics of the gas species (their configuration, `typeIdList` and `moleculeProperties`,
//! is [`crate::config::gas::species`]): equilibrium samplers of the rotational energy and the
//! vibrational levels, and the energies and temperatures of the quantised harmonic modes.
//!
//! `internalDegreesOfFreedom` keeps dsmcFoam's meaning: the classical (fully excited) internal
//! degrees of freedom, which the Larsen-Borgnakke model exchanges as one continuous energy (the
//! rotational energy here, `erot`). Quantised vibrational modes come on top of them and are not
//! counted in it.

pub use crate::config::gas::species::{Species, SpeciesTable, ZvBird};
use crate::rng::Rng;
use rand::Rng as _;
use rand_distr::{Distribution, Gamma};

/// Boltzmann constant, J/K (CODATA 2018 exact value; dsmcFoam v1912 uses 1.38064852e-23).
pub const BOLTZMANN: f64 = 1.380649e-23;

impl Species {
    /// Total collision cross-section of the hard-sphere diameter, pi d_ref^2 (dsmcFoam's `sigmaT`).
    pub fn sigma_t(&self) -> f64 {
        std::f64::consts::PI * self.d_ref * self.d_ref
    }

    /// dsmcFoam's `iDof`: the classical internal degrees of freedom (the quantised vibrational
    /// modes are not counted; their share of the energy is temperature dependent, see
    /// [`Species::vibrational_dof`]).
    pub fn internal_dof(&self) -> f64 {
        self.rot_dof
    }

    /// A rotational energy from the equilibrium distribution at `t`: Gamma(zeta/2, kT), J
    /// (exponential for zeta = 2, zero for zeta = 0).
    pub fn sample_rotational_energy(&self, t: f64, rng: &mut Rng) -> f64 {
        if self.rot_dof <= 0.0 || t <= 0.0 {
            return 0.0;
        }
        let kt = BOLTZMANN * t;
        if self.rot_dof == 2.0 {
            // 1 - U is in (0, 1]: -ln never sees 0.
            return -(1.0 - rng.gen::<f64>()).ln() * kt;
        }
        // Shape and scale are positive and finite here, so `new` cannot fail.
        match Gamma::new(0.5 * self.rot_dof, kt) {
            Ok(g) => g.sample(rng),
            Err(_) => 0.0,
        }
    }

    /// Vibrational levels from the equilibrium (Boltzmann) distribution of each harmonic mode at
    /// `t`: `i = floor(-ln(U) T/theta)`, exactly geometric with ratio exp(-theta/T). `levels` has
    /// at least [`Species::vib_modes`] entries; the others are set to 0.
    pub fn sample_vibrational_levels(&self, t: f64, rng: &mut Rng, levels: &mut [u16]) {
        levels.iter_mut().for_each(|l| *l = 0);
        if t <= 0.0 {
            return;
        }
        for (l, &theta) in levels.iter_mut().zip(&self.vib_theta) {
            let x = -(1.0 - rng.gen::<f64>()).ln() * t / theta;
            *l = x.floor().min(u16::MAX as f64) as u16;
        }
    }

    /// Vibrational energy of the levels (harmonic ladders, zero-point energy excluded), J.
    pub fn vibrational_energy(&self, levels: &[u16]) -> f64 {
        self.vib_theta
            .iter()
            .zip(levels)
            .map(|(&theta, &i)| i as f64 * BOLTZMANN * theta)
            .sum()
    }

    /// The temperature of a harmonic mode whose mean level is `mean_level`:
    /// `T_v = theta / ln(1 + 1/<i>)` (zero for a mean level of zero), K.
    pub fn vibrational_temperature(&self, mode: usize, mean_level: f64) -> f64 {
        let theta = self.vib_theta[mode];
        if mean_level <= 0.0 {
            0.0
        } else {
            theta / (1.0 / mean_level).ln_1p()
        }
    }

    /// Mean vibrational energy of mode `mode` at temperature `t`, J:
    /// `k theta / (exp(theta/T) - 1)`.
    pub fn mean_vibrational_energy(&self, mode: usize, t: f64) -> f64 {
        let theta = self.vib_theta[mode];
        if t <= 0.0 {
            0.0
        } else {
            BOLTZMANN * theta / (theta / t).exp_m1()
        }
    }

    /// Effective degrees of freedom of the vibrational modes at `t`:
    /// `sum 2 (theta/T) / (exp(theta/T) - 1)` (so that E_vib = dof/2 k T).
    pub fn vibrational_dof(&self, t: f64) -> f64 {
        if t <= 0.0 {
            return 0.0;
        }
        self.vib_theta
            .iter()
            .map(|&theta| 2.0 * (theta / t) / (theta / t).exp_m1())
            .sum()
    }
}

/// The equilibrium VHS mean free path (Bird 1994 eq. 4.65): `(T/T_ref)^(omega - 1/2) / (sqrt 2
/// pi d_ref^2 n)` for `t_ratio = T/T_ref`, of a gas of number density `n`, m (the written
/// `meanFreePath`, and the particle Knudsen number of the coupling).
pub fn vhs_mean_free_path(t_ratio: f64, omega: f64, d_ref: f64, n: f64) -> f64 {
    t_ratio.powf(omega - 0.5)
        / (std::f64::consts::SQRT_2 * std::f64::consts::PI * d_ref * d_ref * n)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Equilibrium samplers: mean rotational energy (zeta/2) kT and its variance (zeta/2) (kT)^2
    /// (Gamma), mean level x/(1-x) of a harmonic mode (geometric), all within 4 standard errors of
    /// 2e5 samples; the vibrational temperature of the expected mean level is T.
    #[test]
    fn equilibrium_samplers() {
        let t = 1500.0;
        let kt = BOLTZMANN * t;
        let n = 200_000;
        for zeta in [2.0, 3.0, 1.0] {
            let s = Species {
                name: "M".into(),
                mass: 3e-26,
                d_ref: 4e-10,
                omega: 1.0,
                rot_dof: zeta,
                vib_theta: vec![2294.0, 5262.0],
                alpha: None,
                theta_d: None,
                zv_bird: vec![],
            };
            let mut rng = crate::rng::seeded(4);
            let (mut m1, mut m2) = (0.0, 0.0);
            let mut lv = [0u16; 2];
            let mut levels = [0.0; 2];
            for _ in 0..n {
                let e = s.sample_rotational_energy(t, &mut rng) / kt;
                m1 += e;
                m2 += e * e;
                s.sample_vibrational_levels(t, &mut rng, &mut lv);
                levels[0] += lv[0] as f64;
                levels[1] += lv[1] as f64;
            }
            let nf = n as f64;
            let (mean, var) = (m1 / nf, m2 / nf - (m1 / nf).powi(2));
            let a = zeta / 2.0;
            // sd of the mean sqrt(a/n); sd of the sample variance ~ sqrt((m4 - a^2)/n), m4 of
            // Gamma(a) about its mean = 3a^2 + 6a.
            assert!(
                (mean - a).abs() < 4.0 * (a / nf).sqrt(),
                "zeta {zeta}: mean {mean}"
            );
            assert!(
                (var - a).abs() < 4.0 * ((3.0 * a * a + 6.0 * a - a * a) / nf).sqrt(),
                "zeta {zeta}: var {var}"
            );
            for (m, &th) in s.vib_theta.iter().enumerate() {
                let x = (-th / t).exp();
                let want = x / (1.0 - x);
                let got = levels[m] / nf;
                assert!(
                    (got - want).abs() < 4.0 * x.sqrt() / (1.0 - x) / nf.sqrt(),
                    "mode {m}: {got} vs {want}"
                );
                assert!((s.vibrational_temperature(m, want) - t).abs() < 1e-9 * t);
                assert!(
                    (s.mean_vibrational_energy(m, t) - want * BOLTZMANN * th).abs()
                        < 1e-12 * BOLTZMANN * th
                );
            }
        }
    }
}
