//! The gas species: `typeIdList` and `moleculeProperties` of `constant/dsmcProperties`.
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
//! counted in it. The species' physics (equilibrium samplers, vibrational energies) is
//! `src/dsmc/species.rs`.

use crate::config::{Key, Kind, Rule, Section};
use crate::foam::dict::{Dict, EntryKind, Value};
use crate::foam::error::{FoamError, Loc, Result};

pub const TYPE_ID_LIST: Key = Key::of(
    "typeIdList",
    Kind::Other("list of species names"),
    "",
    "the species, in typeId order (a particle's typeId indexes this list)",
);
pub const MOLECULE_PROPERTIES: Key = Key::of(
    "moleculeProperties",
    Kind::Dict,
    "",
    "one sub-dictionary per species of typeIdList",
);

pub const MASS: Key = Key::positive("mass", "kg", "mass");
pub const DIAMETER: Key = Key::positive("diameter", "m", "diameter");
pub const OMEGA: Key = Key::scalar(
    "omega",
    Rule::Closed(0.5, 1.5),
    "1",
    "the viscosity-temperature exponent (0.5: hard sphere, 1: Maxwell molecule)",
);
pub const INTERNAL_DOF: Key = Key::scalar(
    "internalDegreesOfFreedom",
    Rule::NonNegative,
    "1",
    "the classical internal (rotational) degrees of freedom zeta, exchanged continuously by the \
     Larsen-Borgnakke models (3 for water; the quantised vibrational modes are not counted)",
);
pub const VIBRATIONAL_TEMPERATURES: Key = Key::of(
    "vibrationalTemperatures",
    Kind::Other("list of numbers > 0"),
    "K",
    "the characteristic temperatures of the quantised harmonic vibrational modes, one per mode",
)
.optional("no vibrational modes");
pub const ALPHA: Key = Key::positive("alpha", "1", "alpha")
    .optional("isotropic scattering; required by the soft-sphere models (VSS exponent)");
pub const DISSOCIATION_TEMPERATURE: Key =
    Key::positive("dissociationTemperature", "K", "dissociationTemperature")
        .optional("required by `vibrationalRelaxation Bird2010` for a species with modes");
pub const ZREF: Key = Key::of(
    "Zref",
    Kind::Other("list of numbers > 0, one per vibrational mode"),
    "1",
    "Bird (2010) vibrational collision number of each mode at TrefZv",
)
.optional("required (with TrefZv) by `vibrationalRelaxation Bird2010` for a species with modes");
pub const TREF_ZV: Key = Key::of(
    "TrefZv",
    Kind::Other("list of numbers > 0, one per vibrational mode"),
    "K",
    "the reference temperature of each mode's Zref (below dissociationTemperature)",
)
.optional("required (with Zref) by `vibrationalRelaxation Bird2010` for a species with modes");

pub const SECTIONS: &[Section] = &[Section {
    file: super::FILE,
    path: "moleculeProperties/<species>",
    doc: "One gas species (dsmcFoam's keywords, then ours): its mass, its VHS/VSS reference \
          diameter at the collision model's `Tref`, its internal degrees of freedom and \
          quantised vibrational modes (`dsmc/species.rs`, `dsmc/collision/`; docs/collisions.md, \
          physics.md 6).",
    keys: &[
        MASS,
        DIAMETER,
        INTERNAL_DOF,
        OMEGA,
        VIBRATIONAL_TEMPERATURES,
        ALPHA,
        DISSOCIATION_TEMPERATURE,
        ZREF,
        TREF_ZV,
    ],
}];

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
    /// Number of quantised vibrational modes.
    pub fn vib_modes(&self) -> usize {
        self.vib_theta.len()
    }
}

/// The species of a case, in `typeIdList` order (a particle's `typeId` indexes `species`).
#[derive(Clone, Debug)]
pub struct SpeciesTable {
    pub species: Vec<Species>,
    /// Vibrational levels stored per particle: the largest number of modes over the species.
    pub vib_stride: usize,
}

/// A list of numbers, if given, with its value (for the location of errors).
fn scalar_list(d: &Dict, key: &Key) -> Result<Option<(Vec<f64>, Value)>> {
    if !key.is_in(d) {
        return Ok(None);
    }
    let v = d.value(key.name)?;
    let l = v.as_scalar_list().map_err(|e| e.with_key(key.name))?;
    Ok(Some((l, v.clone())))
}

impl SpeciesTable {
    /// Read `typeIdList` and `moleculeProperties` from `dsmc_properties` (the parsed
    /// `constant/dsmcProperties`).
    pub fn read(dsmc_properties: &Dict) -> Result<SpeciesTable> {
        let list_v = dsmc_properties.value(TYPE_ID_LIST.name)?;
        let names = Self::read_names(list_v)?;
        let props = MOLECULE_PROPERTIES.dict(dsmc_properties)?;
        let mut species = Vec::with_capacity(names.len());
        for name in &names {
            let d = Self::species_dict(props, name, &list_v.loc)?;
            species.push(read_species(name, d)?);
        }
        let vib_stride = species.iter().map(|s| s.vib_modes()).max().unwrap_or(0);
        Ok(SpeciesTable {
            species,
            vib_stride,
        })
    }

    /// The names of `typeIdList`: at least one, at most 65535, none twice.
    fn read_names(list_v: &Value) -> Result<Vec<String>> {
        let key = TYPE_ID_LIST.name;
        let names: Vec<String> = list_v
            .as_list()
            .map_err(|e| e.with_key(key))?
            .iter()
            .map(|v| v.as_text().map(str::to_string))
            .collect::<Result<_>>()
            .map_err(|e| e.with_key(key))?;
        if names.is_empty() {
            return Err(FoamError::at_key(
                &list_v.loc,
                key,
                "needs at least one species",
            ));
        }
        if names.len() > u16::MAX as usize {
            return Err(FoamError::at_key(
                &list_v.loc,
                key,
                "more than 65535 species",
            ));
        }
        for (i, n) in names.iter().enumerate() {
            if names[..i].contains(n) {
                return Err(FoamError::at_key(
                    &list_v.loc,
                    key,
                    format!("species '{n}' is listed twice"),
                ));
            }
        }
        Ok(names)
    }

    /// The sub-dictionary of species `name` in `moleculeProperties` (`list_loc`: where
    /// `typeIdList` is written, for a species without one).
    fn species_dict<'a>(props: &'a Dict, name: &str, list_loc: &Loc) -> Result<&'a Dict> {
        match props.get(name).map(|e| &e.kind) {
            Some(EntryKind::Dict(d)) => Ok(d),
            Some(EntryKind::Value(_)) => Err(FoamError::at_key(
                &props
                    .get(name)
                    .map(|e| e.key_loc.clone())
                    .unwrap_or(props.loc.clone()),
                name,
                "expected a sub-dictionary { mass ..; diameter ..; internalDegreesOfFreedom ..; \
                 omega ..; }",
            )),
            None => {
                let have: Vec<&str> = props.keys().collect();
                Err(FoamError::at_key(
                    list_loc,
                    TYPE_ID_LIST.name,
                    format!(
                        "species '{name}' has no entry in moleculeProperties (it has: {})",
                        if have.is_empty() {
                            "nothing".to_string()
                        } else {
                            have.join(", ")
                        }
                    ),
                ))
            }
        }
    }

    /// The index (typeId) of a species by name.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.species.iter().position(|s| s.name == name)
    }

    /// The species' names, for messages (`A, B`).
    pub fn names(&self) -> String {
        self.species
            .iter()
            .map(|s| s.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    }

    pub fn len(&self) -> usize {
        self.species.len()
    }

    pub fn is_empty(&self) -> bool {
        self.species.is_empty()
    }
}

/// One species' dictionary.
fn read_species(name: &str, d: &Dict) -> Result<Species> {
    let mass = MASS.number(d)?;
    let d_ref = DIAMETER.number(d)?;
    let omega = OMEGA.number(d)?;
    let rot_dof = INTERNAL_DOF.number(d)?;
    let vib_theta = read_vibrational_temperatures(d)?;
    let alpha = ALPHA.opt_number(d)?;
    let theta_d = DISSOCIATION_TEMPERATURE.opt_number(d)?;
    let zv_bird = read_zv_bird(d, vib_theta.len(), theta_d)?;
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

/// `vibrationalTemperatures`: positive characteristic temperatures (none when absent).
fn read_vibrational_temperatures(d: &Dict) -> Result<Vec<f64>> {
    let Some((l, v)) = scalar_list(d, &VIBRATIONAL_TEMPERATURES)? else {
        return Ok(Vec::new());
    };
    if let Some(bad) = l.iter().find(|t| !(**t > 0.0 && t.is_finite())) {
        return Err(FoamError::at_key(
            &v.loc,
            VIBRATIONAL_TEMPERATURES.name,
            format!("characteristic temperatures must be positive (K), found {bad}"),
        ));
    }
    Ok(l)
}

/// `Zref` and `TrefZv` (both or neither): one positive value per mode, the reference
/// temperatures below the dissociation temperature.
fn read_zv_bird(d: &Dict, n_modes: usize, theta_d: Option<f64>) -> Result<Vec<ZvBird>> {
    let zref = scalar_list(d, &ZREF)?;
    let trefzv = scalar_list(d, &TREF_ZV)?;
    let ((z, zv), (t, tv)) =
        match (zref, trefzv) {
            (None, None) => return Ok(Vec::new()),
            (Some(z), Some(t)) => (z, t),
            (Some(_), None) => {
                return Err(d.entry(TREF_ZV.name).err().unwrap_or_else(|| {
                    FoamError::at_key(&d.loc, TREF_ZV.name, "required with Zref")
                }))
            }
            (None, Some(_)) => {
                return Err(d.entry(ZREF.name).err().unwrap_or_else(|| {
                    FoamError::at_key(&d.loc, ZREF.name, "required with TrefZv")
                }))
            }
        };
    for (key, l, v) in [(ZREF.name, &z, &zv), (TREF_ZV.name, &t, &tv)] {
        if l.len() != n_modes {
            return Err(FoamError::at_key(
                &v.loc,
                key,
                format!(
                    "needs one value per vibrational mode ({n_modes} in vibrationalTemperatures), \
                     found {}",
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
                TREF_ZV.name,
                format!(
                    "reference temperature {bad} K must be below dissociationTemperature {td} K"
                ),
            ));
        }
    }
    Ok(z.iter()
        .zip(&t)
        .map(|(&z_ref, &t_ref)| ZvBird { z_ref, t_ref })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn table(text: &str) -> Result<SpeciesTable> {
        SpeciesTable::read(&Dict::parse_str(text, Path::new("dsmcProperties"))?)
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
}
