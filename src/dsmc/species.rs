//! Gas species: the `typeIdList` and `moleculeProperties` of `constant/dsmcProperties`.
//!
//! dsmcFoam v1912's schema, read unchanged:
//!
//! ```text
//! typeIdList (H2O N2);
//! moleculeProperties
//! {
//!     H2O { mass 29.9e-27; diameter 5.78e-10; internalDegreesOfFreedom 3; omega 1.0; }
//! }
//! ```
//!
//! plus our extension keywords in the same dictionaries (all optional; see docs/collisions.md):
//! `vibrationalTemperatures (2294 5262 5404);` (K, one quantised harmonic mode each),
//! `alpha 1.4;` (VSS scattering exponent, required by the soft-sphere models),
//! `dissociationTemperature 5.9e4;`, `Zref (..);`, `TrefZv (..);` (Bird 2010 vibrational collision
//! number, one entry per vibrational mode, required by `vibrationalRelaxation Bird2010`).
//!
//! `internalDegreesOfFreedom` keeps dsmcFoam's meaning: the classical (fully excited) internal
//! degrees of freedom, which the Larsen-Borgnakke model exchanges as one continuous energy (the
//! rotational energy here, `erot`). Quantised vibrational modes come on top of them and are not
//! counted in it.

use crate::foam::dict::{Dict, EntryKind, Value};
use crate::foam::error::{FoamError, Result};
use crate::rng::Rng;
use rand::Rng as _;
use rand_distr::{Distribution, Gamma};

/// Boltzmann constant, J/K (CODATA 2018 exact value; dsmcFoam v1912 uses 1.38064852e-23).
pub const BOLTZMANN: f64 = 1.380649e-23;

/// Bird (2010) temperature-dependent vibrational collision number of one mode:
/// `Z_v = (θ_d/T)^ω [Z_ref (θ_d/T_ref)^-ω]^(((θ_d/T)^(1/3) - 1)/((θ_d/T_ref)^(1/3) - 1))`
/// (G.A. Bird, "The Q-K model for gas-phase chemical reaction rates", Phys. Fluids 23, 106101, 2011
/// and Bird, "Molecular Gas Dynamics and the DSMC", 2013, eq. 5.53 form; physics.md 6.3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ZvBird {
    /// Z_v at the reference temperature.
    pub z_ref: f64,
    /// Reference temperature of `z_ref`, K.
    pub t_ref: f64,
}

/// One gas species.
#[derive(Clone, Debug)]
pub struct Species {
    pub name: String,
    /// Molecular mass, kg.
    pub mass: f64,
    /// VHS/VSS reference diameter at the model's `Tref`, m.
    pub d_ref: f64,
    /// Viscosity-temperature exponent.
    pub omega: f64,
    /// Classical internal (rotational) degrees of freedom, zeta (dsmcFoam's
    /// `internalDegreesOfFreedom`; any value >= 0, 3 for water).
    pub rot_dof: f64,
    /// Characteristic temperatures of the quantised harmonic vibrational modes, K.
    pub vib_theta: Vec<f64>,
    /// VSS scattering exponent (`alpha`), when given.
    pub alpha: Option<f64>,
    /// Dissociation temperature, K (Bird 2010 Z_v), when given.
    pub theta_d: Option<f64>,
    /// Bird 2010 Z_v reference data, one per vibrational mode (empty when not given).
    pub zv_bird: Vec<ZvBird>,
}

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

    /// Number of quantised vibrational modes.
    pub fn vib_modes(&self) -> usize {
        self.vib_theta.len()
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

/// The species of a case, in `typeIdList` order (a particle's `typeId` indexes `species`).
#[derive(Clone, Debug)]
pub struct SpeciesTable {
    pub species: Vec<Species>,
    /// Vibrational levels stored per particle: the largest number of modes over the species.
    pub vib_stride: usize,
}

fn positive(d: &Dict, key: &str) -> Result<f64> {
    d.lookup_positive(key, key)
}

fn scalar_list(d: &Dict, key: &str) -> Result<Option<(Vec<f64>, Value)>> {
    if !d.contains(key) {
        return Ok(None);
    }
    let v = d.value(key)?;
    let l = v.as_scalar_list().map_err(|e| e.with_key(key))?;
    Ok(Some((l, v.clone())))
}

impl SpeciesTable {
    /// Read `typeIdList` and `moleculeProperties` from `dsmc_properties` (the parsed
    /// `constant/dsmcProperties`).
    pub fn from_dict(dsmc_properties: &Dict) -> Result<SpeciesTable> {
        let list_v = dsmc_properties.value("typeIdList")?;
        let names: Vec<String> = list_v
            .as_list()
            .map_err(|e| e.with_key("typeIdList"))?
            .iter()
            .map(|v| v.as_text().map(str::to_string))
            .collect::<Result<_>>()
            .map_err(|e| e.with_key("typeIdList"))?;
        if names.is_empty() {
            return Err(FoamError::at_key(
                &list_v.loc,
                "typeIdList",
                "needs at least one species",
            ));
        }
        if names.len() > u16::MAX as usize {
            return Err(FoamError::at_key(
                &list_v.loc,
                "typeIdList",
                "more than 65535 species",
            ));
        }
        for (i, n) in names.iter().enumerate() {
            if names[..i].contains(n) {
                return Err(FoamError::at_key(
                    &list_v.loc,
                    "typeIdList",
                    format!("species '{n}' is listed twice"),
                ));
            }
        }
        let props = dsmc_properties.sub_dict("moleculeProperties")?;
        let mut species = Vec::with_capacity(names.len());
        for name in &names {
            let d = match props.get(name).map(|e| &e.kind) {
                Some(EntryKind::Dict(d)) => d,
                Some(EntryKind::Value(_)) => {
                    return Err(FoamError::at_key(
                        &props.get(name).map(|e| e.key_loc.clone()).unwrap_or(props.loc.clone()),
                        name,
                        "expected a sub-dictionary { mass ..; diameter ..; internalDegreesOfFreedom ..; omega ..; }",
                    ))
                }
                None => {
                    let have: Vec<&str> = props.keys().collect();
                    return Err(FoamError::at_key(
                        &list_v.loc,
                        "typeIdList",
                        format!(
                            "species '{name}' has no entry in moleculeProperties (it has: {})",
                            if have.is_empty() {
                                "nothing".to_string()
                            } else {
                                have.join(", ")
                            }
                        ),
                    ));
                }
            };
            species.push(Self::read_species(name, d)?);
        }
        let vib_stride = species.iter().map(|s| s.vib_modes()).max().unwrap_or(0);
        Ok(SpeciesTable {
            species,
            vib_stride,
        })
    }

    fn read_species(name: &str, d: &Dict) -> Result<Species> {
        let mass = positive(d, "mass")?;
        let d_ref = positive(d, "diameter")?;
        let omega: f64 = d.lookup("omega")?;
        if !(0.5..=1.5).contains(&omega) {
            let v = d.value("omega")?;
            return Err(FoamError::at_key(
                &v.loc,
                "omega",
                format!(
                    "must lie in [0.5, 1.5] (0.5: hard sphere, 1: Maxwell molecule), found {omega}"
                ),
            ));
        }
        let rot_dof: f64 = d.lookup("internalDegreesOfFreedom")?;
        if !(rot_dof >= 0.0 && rot_dof.is_finite()) {
            let v = d.value("internalDegreesOfFreedom")?;
            return Err(FoamError::at_key(
                &v.loc,
                "internalDegreesOfFreedom",
                format!("must be zero or positive, found {rot_dof}"),
            ));
        }
        let mut vib_theta = Vec::new();
        if let Some((l, v)) = scalar_list(d, "vibrationalTemperatures")? {
            if let Some(bad) = l.iter().find(|t| !(**t > 0.0 && t.is_finite())) {
                return Err(FoamError::at_key(
                    &v.loc,
                    "vibrationalTemperatures",
                    format!("characteristic temperatures must be positive (K), found {bad}"),
                ));
            }
            vib_theta = l;
        }
        let alpha = if d.contains("alpha") {
            let a = positive(d, "alpha")?;
            Some(a)
        } else {
            None
        };
        let theta_d = if d.contains("dissociationTemperature") {
            Some(positive(d, "dissociationTemperature")?)
        } else {
            None
        };
        let mut zv_bird = Vec::new();
        let zref = scalar_list(d, "Zref")?;
        let trefzv = scalar_list(d, "TrefZv")?;
        match (zref, trefzv) {
            (None, None) => {}
            (Some((z, zv)), Some((t, tv))) => {
                for (key, l, v) in [("Zref", &z, &zv), ("TrefZv", &t, &tv)] {
                    if l.len() != vib_theta.len() {
                        return Err(FoamError::at_key(
                            &v.loc,
                            key,
                            format!(
                                "needs one value per vibrational mode ({} in vibrationalTemperatures), found {}",
                                vib_theta.len(),
                                l.len()
                            ),
                        ));
                    }
                    if let Some(bad) = l.iter().find(|x| !(**x > 0.0 && x.is_finite())) {
                        return Err(FoamError::at_key(
                            &v.loc,
                            key,
                            format!("values must be positive, found {bad}"),
                        ));
                    }
                }
                if let Some(td) = theta_d {
                    if let Some(bad) = t.iter().find(|x| **x >= td) {
                        return Err(FoamError::at_key(
                            &tv.loc,
                            "TrefZv",
                            format!("reference temperature {bad} K must be below dissociationTemperature {td} K"),
                        ));
                    }
                }
                zv_bird = z
                    .iter()
                    .zip(&t)
                    .map(|(&z_ref, &t_ref)| ZvBird { z_ref, t_ref })
                    .collect();
            }
            (Some(_), None) => {
                return Err(d
                    .entry("TrefZv")
                    .err()
                    .unwrap_or_else(|| FoamError::at_key(&d.loc, "TrefZv", "required with Zref")))
            }
            (None, Some(_)) => {
                return Err(d
                    .entry("Zref")
                    .err()
                    .unwrap_or_else(|| FoamError::at_key(&d.loc, "Zref", "required with TrefZv")))
            }
        }
        Ok(Species {
            name: name.to_string(),
            mass,
            d_ref,
            omega,
            rot_dof,
            vib_theta,
            alpha,
            theta_d,
            zv_bird,
        })
    }

    /// The index (typeId) of a species by name.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.species.iter().position(|s| s.name == name)
    }

    pub fn len(&self) -> usize {
        self.species.len()
    }

    pub fn is_empty(&self) -> bool {
        self.species.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn table(text: &str) -> Result<SpeciesTable> {
        SpeciesTable::from_dict(&Dict::parse_str(text, Path::new("dsmcProperties"))?)
    }

    #[test]
    fn reads_dsmcfoam_schema_and_extensions() {
        let t = table(
            "typeIdList (H2O Ar);\nmoleculeProperties {\n H2O { mass 29.9e-27; diameter 5.78e-10; \
             internalDegreesOfFreedom 3; omega 1.0; vibrationalTemperatures (2294 5262 5404); }\n \
             Ar { mass 66.3e-27; diameter 4.17e-10; internalDegreesOfFreedom 0; omega 0.81; alpha 1.4; }\n}\n",
        )
        .unwrap();
        assert_eq!(t.vib_stride, 3);
        assert_eq!(t.species[0].rot_dof, 3.0);
        assert_eq!(t.species[1].alpha, Some(1.4));
        assert_eq!(t.index_of("Ar"), Some(1));
    }

    #[test]
    fn errors_name_the_key() {
        let e = table("typeIdList (H2O N2);\nmoleculeProperties { H2O { mass 1e-26; diameter 4e-10; internalDegreesOfFreedom 3; omega 1; } }\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("N2") && e.contains("typeIdList") && e.contains(":1:"),
            "{e}"
        );
        let e = table("typeIdList (H2O);\nmoleculeProperties {\n H2O { diameter 4e-10; internalDegreesOfFreedom 3; omega 1; } }\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("'mass'") && e.contains(":3:"), "{e}");
        let e = table("typeIdList (H2O);\nmoleculeProperties {\n H2O { mass -1; diameter 4e-10; internalDegreesOfFreedom 3; omega 1; } }\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("positive"), "{e}");
        let e = table("typeIdList (H2O);\nmoleculeProperties {\n H2O { mass 1e-26; diameter 4e-10; internalDegreesOfFreedom 3; omega 1; vibrationalTemperatures (2294 5262); Zref (50); TrefZv (2294 5262); } }\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("Zref") && e.contains("one value per vibrational mode"),
            "{e}"
        );
    }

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
