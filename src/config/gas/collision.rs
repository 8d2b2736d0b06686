//! The binary collision model of the gas: `BinaryCollisionModel` and its `<model>Coeffs` in
//! `constant/dsmcProperties` (dsmcFoam v1912's names first, then ours; docs/collisions.md). The
//! models' physics is `src/dsmc/collision/`.

use super::species::{SpeciesTable, ALPHA, DISSOCIATION_TEMPERATURE, MOLECULE_PROPERTIES, ZREF};
use crate::config::{Key, Kind, Section};
use crate::foam::dict::Dict;
use crate::foam::error::{FoamError, Loc, Result};
use crate::keyword_enum;

keyword_enum! {
    /// `BinaryCollisionModel`: the cross-section and scattering of a collision, and whether it
    /// exchanges internal energy (physics.md 6).
    pub enum BinaryCollision {
        /// No collisions (free-molecular flow).
        None = "none",
        /// Elastic variable hard sphere, isotropic scattering (`dsmc/collision/vhs.rs`).
        VariableHardSphere = "VariableHardSphere",
        /// VHS with serial Larsen-Borgnakke exchange of the rotational energy and of the
        /// quantised vibrational modes (`dsmc/collision/larsen_borgnakke.rs`, `vibration.rs`).
        LarsenBorgnakkeVariableHardSphere = "LarsenBorgnakkeVariableHardSphere",
        /// The VHS cross-section with VSS scattering (species `alpha`; `dsmc/collision/vss.rs`).
        VariableSoftSphere = "VariableSoftSphere",
        /// VSS scattering with Larsen-Borgnakke exchange.
        LarsenBorgnakkeVariableSoftSphere = "LarsenBorgnakkeVariableSoftSphere",
    }
}

impl BinaryCollision {
    /// The soft-sphere (VSS) models.
    pub fn soft(self) -> bool {
        matches!(
            self,
            BinaryCollision::VariableSoftSphere
                | BinaryCollision::LarsenBorgnakkeVariableSoftSphere
        )
    }

    /// The models that exchange internal energy.
    pub fn larsen_borgnakke(self) -> bool {
        matches!(
            self,
            BinaryCollision::LarsenBorgnakkeVariableHardSphere
                | BinaryCollision::LarsenBorgnakkeVariableSoftSphere
        )
    }
}

keyword_enum! {
    /// `<model>Coeffs/vibrationalRelaxation`: the vibrational collision number Z_v of the
    /// Larsen-Borgnakke models (physics.md 6.3).
    pub enum VibrationalRelaxation {
        /// One Z_v for every mode (`vibrationalRelaxationCollisionNumber`).
        Constant = "constant",
        /// Bird (2010) Z_v(T_coll) per species and mode (species `dissociationTemperature`,
        /// `Zref`, `TrefZv`).
        Bird2010 = "Bird2010",
    }
}

pub const BINARY_COLLISION_MODEL: Key = Key::choice::<BinaryCollision>(
    "BinaryCollisionModel",
    "the binary collision model; its coefficients are in `<model>Coeffs`",
);

pub const T_REF: Key = Key::positive(
    "Tref",
    "K",
    "the reference temperature of the species' diameters",
);
pub const RELAXATION_COLLISION_NUMBER: Key = Key::of(
    "relaxationCollisionNumber",
    Kind::Other("number >= 1"),
    "1",
    "Z_rot: a molecule relaxes its rotational energy with probability 1/Z_rot per collision",
)
.optional("not read by the VHS and VSS models; required by the Larsen-Borgnakke models");
pub const VIBRATIONAL_RELAXATION: Key = Key::choice::<VibrationalRelaxation>(
    "vibrationalRelaxation",
    "how the vibrational collision number Z_v is found",
)
.optional("required by the Larsen-Borgnakke models when a species has vibrational modes");
pub const VIBRATIONAL_RELAXATION_COLLISION_NUMBER: Key = Key::of(
    "vibrationalRelaxationCollisionNumber",
    Kind::Other("number >= 1"),
    "1",
    "the constant Z_v: a mode relaxes with probability 1/Z_v per collision",
)
.optional("required by `vibrationalRelaxation constant`");

pub const SECTIONS: &[Section] = &[Section {
    file: super::FILE,
    path: "<model>Coeffs",
    doc: "The coefficients of the `BinaryCollisionModel` (`VariableHardSphereCoeffs`, \
          `LarsenBorgnakkeVariableSoftSphereCoeffs`, ...; `dsmc/collision/`): the VHS \
          cross-section's reference temperature and the Larsen-Borgnakke relaxation rates \
          (docs/collisions.md, physics.md 6).",
    keys: &[
        T_REF,
        RELAXATION_COLLISION_NUMBER,
        VIBRATIONAL_RELAXATION,
        VIBRATIONAL_RELAXATION_COLLISION_NUMBER,
    ],
}];

/// How the vibrational collision number is found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum VibrationConfig {
    /// `vibrationalRelaxation constant`: `vibrationalRelaxationCollisionNumber` Z_v >= 1.
    Constant { z: f64 },
    /// `vibrationalRelaxation Bird2010` (every species with modes has the Bird 2010 data).
    Bird2010,
}

/// The `BinaryCollisionModel` and its coefficients.
#[derive(Clone, Debug, PartialEq)]
pub struct CollisionConfig {
    pub model: BinaryCollision,
    /// `Tref`, K (`None` for `none`).
    pub t_ref: Option<f64>,
    /// `relaxationCollisionNumber` Z_rot >= 1 (Larsen-Borgnakke models).
    pub z_rot: Option<f64>,
    /// The vibrational relaxation (Larsen-Borgnakke models, when a species has modes).
    pub vibration: Option<VibrationConfig>,
}

impl CollisionConfig {
    /// Read `BinaryCollisionModel` and its coefficients from `dsmc_properties`, checked against
    /// the species (VSS `alpha`, Bird 2010 data).
    pub fn read(dsmc_properties: &Dict, species: &SpeciesTable) -> Result<CollisionConfig> {
        let model = BINARY_COLLISION_MODEL.choice_of::<BinaryCollision>(dsmc_properties)?;
        let mut me = CollisionConfig {
            model,
            t_ref: None,
            z_rot: None,
            vibration: None,
        };
        if model == BinaryCollision::None {
            return Ok(me);
        }
        let coeffs = dsmc_properties.sub_dict(&format!("{model}Coeffs"))?;
        me.t_ref = Some(T_REF.number(coeffs)?);
        if model.soft() {
            check_alpha(dsmc_properties, species, model)?;
        }
        if model.larsen_borgnakke() {
            me.z_rot = Some(at_least_one(
                coeffs,
                &RELAXATION_COLLISION_NUMBER,
                "at least 1 (a probability 1/Z per collision)",
            )?);
            if species.vib_stride > 0 {
                me.vibration = Some(read_vibration(coeffs, dsmc_properties, species)?);
            }
        }
        Ok(me)
    }
}

/// A collision number `key` of `coeffs`, >= 1 (`rule` completes "must be ...").
fn at_least_one(coeffs: &Dict, key: &Key, rule: &str) -> Result<f64> {
    let z: f64 = key.value(coeffs)?;
    if !(z >= 1.0 && z.is_finite()) {
        return Err(FoamError::at_key(
            &coeffs.value(key.name)?.loc,
            key.name,
            format!("must be {rule}, found {z}"),
        ));
    }
    Ok(z)
}

/// Every species has the VSS scattering exponent of a soft-sphere model.
fn check_alpha(props: &Dict, species: &SpeciesTable, model: BinaryCollision) -> Result<()> {
    for s in &species.species {
        if s.alpha.is_none() {
            return Err(FoamError::at_key(
                &species_loc(props, &s.name),
                ALPHA.name,
                format!(
                    "species '{}' needs the VSS scattering exponent 'alpha' for {model} \
                     (1 = VHS; argon 1.40, N2 1.36: Bird 1994 table A1)",
                    s.name
                ),
            ));
        }
    }
    Ok(())
}

/// `vibrationalRelaxation` and its data.
fn read_vibration(coeffs: &Dict, props: &Dict, species: &SpeciesTable) -> Result<VibrationConfig> {
    match VIBRATIONAL_RELAXATION.choice_of::<VibrationalRelaxation>(coeffs)? {
        VibrationalRelaxation::Constant => Ok(VibrationConfig::Constant {
            z: at_least_one(
                coeffs,
                &VIBRATIONAL_RELAXATION_COLLISION_NUMBER,
                "at least 1",
            )?,
        }),
        VibrationalRelaxation::Bird2010 => {
            check_bird2010(props, species)?;
            Ok(VibrationConfig::Bird2010)
        }
    }
}

/// Every species with vibrational modes carries the Bird 2010 data.
fn check_bird2010(props: &Dict, species: &SpeciesTable) -> Result<()> {
    for s in &species.species {
        if s.vib_modes() == 0 {
            continue;
        }
        let loc = species_loc(props, &s.name);
        if s.theta_d.is_none() {
            return Err(FoamError::at_key(
                &loc,
                DISSOCIATION_TEMPERATURE.name,
                format!(
                    "species '{}' needs 'dissociationTemperature' (K) for vibrationalRelaxation \
                     Bird2010",
                    s.name
                ),
            ));
        }
        if s.zv_bird.is_empty() {
            return Err(FoamError::at_key(
                &loc,
                ZREF.name,
                format!(
                    "species '{}' needs 'Zref' and 'TrefZv' (one per vibrational mode) for \
                     vibrationalRelaxation Bird2010",
                    s.name
                ),
            ));
        }
    }
    Ok(())
}

/// Where a species' properties start (for errors about a missing keyword), else the file.
fn species_loc(props: &Dict, name: &str) -> Loc {
    props
        .get(MOLECULE_PROPERTIES.name)
        .and_then(|e| e.as_dict())
        .and_then(|d| d.get(name))
        .and_then(|e| e.as_dict())
        .map(|d| d.loc.clone())
        .unwrap_or_else(|| props.loc.clone())
}
