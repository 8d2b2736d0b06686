//! The MPPIC models of `constant/kinematicCloudProperties` (the sub-models of OpenFOAM's
//! `MPPICCloud`, with MPPICFoam's keywords), read into an [`MppicConfig`]; one file per model family:
//!
//! ```text
//! solution  { averagingMethod basic | dual; }
//! subModels
//! {
//!     packingModel   none | explicit | implicit;    explicitCoeffs { ... }  implicitCoeffs { ... }
//!     dampingModel   none | relaxation;             relaxationCoeffs { timeScaleModel { ... } }
//!     isotropyModel  none | stochastic;             stochasticCoeffs { timeScaleModel { ... } }
//!     regimeSwitch   { alphaMppic A; alphaStochastic B; }
//! }
//! ```
//!
//! Every family is a closed enum; an unknown keyword lists the valid ones; a model selected
//! without its coefficients dictionary is an error at the model keyword naming the missing
//! dictionary. Physical parameters have no defaults. The models' physics is in
//! `src/solid/mppic/` (docs/mppic.md), one file per model, as `impl` blocks of these types.

pub mod averaging;
pub mod damping;
pub mod isotropy;
pub mod packing;
pub mod particle_stress;
pub mod regime;
pub mod time_scale;

pub use averaging::AveragingMethod;
pub use damping::{DampingCoeffs, DampingModel, RelaxationCoeffs};
pub use isotropy::{IsotropyCoeffs, IsotropyModel, StochasticCoeffs};
pub use packing::{
    CorrectionLimiting, ExplicitCoeffs, ImplicitCoeffs, Limiter, PackingCoeffs, PackingModel,
};
pub use particle_stress::{Exponential, HarrisCrighton, Lun, ParticleStress, ParticleStressModel};
pub use regime::RegimeSwitchCoeffs;
pub use time_scale::{
    Equilibrium, Isotropic, NonEquilibrium, TimeScale, TimeScaleCoeffs, TimeScaleModel,
};

use super::collision::STOCHASTIC_COLLISION_MODEL;
use super::gravity::{check_axial_gravity, read_g_for};
use super::{loc_of, SOLUTION, SUB_MODELS};
use crate::config::{Key, Section};
use crate::foam::mesh_io::Vec3;
use crate::foam::{Dict, EntryKind, FoamError, Result};

const FILE: &str = super::FILE;

const MPPIC_ON: &str = "the MPPIC models are off unless the cloud names packingModel, \
                        dampingModel or isotropyModel; then all three are required";

/// The MPPIC sections, in the reference's order.
pub fn sections() -> impl Iterator<Item = &'static Section> {
    [
        packing::SECTIONS,
        particle_stress::SECTIONS,
        damping::SECTIONS,
        isotropy::SECTIONS,
        time_scale::SECTIONS,
        regime::SECTIONS,
    ]
    .into_iter()
    .flat_map(|s| s.iter())
}

/// The MPPIC models of a cloud.
#[derive(Clone, Debug, PartialEq)]
pub struct MppicConfig {
    pub averaging: AveragingMethod,
    pub packing: Option<PackingCoeffs>,
    pub damping: Option<DampingCoeffs>,
    pub isotropy: Option<IsotropyCoeffs>,
    pub regime: Option<RegimeSwitchCoeffs>,
    /// The cloud's gravity (constant/g, m/s2) that the implicit packing model's `applyGravity`
    /// carries; set by the cloud's reader.
    pub gravity: Option<Vec3>,
}

impl MppicConfig {
    /// The averaging method alone (models are added field by field).
    pub fn new(averaging: AveragingMethod) -> MppicConfig {
        MppicConfig {
            averaging,
            packing: None,
            damping: None,
            isotropy: None,
            regime: None,
            gravity: None,
        }
    }

    /// Whether the packing model's correction carries gravity (`implicit` with `applyGravity`).
    pub fn packing_applies_gravity(&self) -> bool {
        matches!(&self.packing, Some(PackingCoeffs::Implicit(c)) if c.apply_gravity)
    }

    /// The MPPIC models of `constant/kinematicCloudProperties` (its root dictionary); `None`
    /// when packing, damping and isotropy are all `none`.
    pub fn read(root: &Dict) -> Result<Option<MppicConfig>> {
        let sub = SUB_MODELS.dict(root)?;
        let packing = packing::read_packing(sub)?;
        let damping = damping::read_damping(sub)?;
        let isotropy = isotropy::read_isotropy(sub)?;
        if packing.is_none() && damping.is_none() && isotropy.is_none() {
            regime::refuse_without_models(sub)?;
            return Ok(None);
        }
        let averaging = averaging::read_averaging(SOLUTION.dict(root)?)?;
        Ok(Some(MppicConfig {
            averaging,
            packing,
            damping,
            isotropy,
            regime: regime::read_regime_switch(sub)?,
            gravity: None,
        }))
    }
}

/// The coefficients dictionary (`coeffs_key`, `<model>Coeffs`) of the model selected by `key` in
/// `sub_models`; an error at the model keyword naming the missing dictionary when it is absent.
pub(super) fn coeffs<'a>(
    sub_models: &'a Dict,
    key: &Key,
    model: impl std::fmt::Display,
    coeffs_key: &Key,
) -> Result<&'a Dict> {
    let name = coeffs_key.name;
    match sub_models.get(name) {
        Some(e) => match &e.kind {
            EntryKind::Dict(d) => Ok(d),
            EntryKind::Value(_) => Err(FoamError::at_key(
                &e.key_loc,
                name,
                format!("expected a sub-dictionary {name} {{ ... }}, found a value"),
            )),
        },
        None => {
            let loc = sub_models.value(key.name)?.loc.clone();
            Err(FoamError::at_key(
                &loc,
                key.name,
                format!(
                    "{} {model} needs its coefficients dictionary '{name} {{ ... }}' in \
                     subModels; it is missing",
                    key.name
                ),
            ))
        }
    }
}

impl super::Reader<'_> {
    /// The MPPIC models (`super::mppic`), when the cloud names any, with the checks that involve
    /// the rest of the cloud: the implicit packing model's `applyGravity` takes the cloud's `g`
    /// (constant/g, as OpenFOAM's `cloud.g()`) whether or not the particle forces list gravity
    /// (MPPICFoam's `column` tutorial leaves it out of them); with both, gravity would act twice:
    /// refused. Stochastic collisions and MPPIC in the same cells are refused (the regime switch
    /// gives each cell one of them).
    pub(in crate::config::cloud) fn read_mppic(
        &self,
        dict: &Dict,
        sm: &Dict,
        has_gravity: bool,
        has_collisions: bool,
    ) -> Result<Option<MppicConfig>> {
        // A kinematic cloud without any MPPIC keyword has no MPPIC models (MPPICFoam's clouds
        // name all three; the MPPIC reader then requires them).
        let names_mppic = [
            packing::PACKING_MODEL,
            damping::DAMPING_MODEL,
            isotropy::ISOTROPY_MODEL,
        ]
        .iter()
        .any(|k| k.is_in(sm));
        if !names_mppic {
            return Ok(None);
        }
        let Some(mut m) = MppicConfig::read(dict)? else {
            return Ok(None);
        };
        if m.packing_applies_gravity() {
            let key = loc_of(packing::IMPLICIT_COEFFS.dict(sm)?, &packing::APPLY_GRAVITY)?;
            if has_gravity {
                return Err(FoamError::at_key(
                    &key,
                    packing::APPLY_GRAVITY.name,
                    "the implicit packing model's correction carries gravity (applyGravity \
                     true) and particleForces has 'gravity' too: gravity would act twice. \
                     Remove 'gravity' from particleForces (as MPPICFoam's column tutorial \
                     does), or set applyGravity false",
                ));
            }
            let g = read_g_for(
                self.constant,
                "the implicit packing model has applyGravity true, which needs the cloud's \
                 gravity from constant/g (value (gx gy gz);), and there is none: write \
                 constant/g or set applyGravity false",
            )?;
            check_axial_gravity(self.mesh, &g, self.constant, None)?;
            m.gravity = Some(g);
        }
        if m.regime.is_none() && has_collisions {
            return Err(FoamError::at_key(
                &loc_of(sm, &STOCHASTIC_COLLISION_MODEL)?,
                STOCHASTIC_COLLISION_MODEL.name,
                "stochastic collisions and the MPPIC models both act on every cell: choose one \
                 (the per-cell regime switch belongs to the MPPIC models)",
            ));
        }
        Ok(Some(m))
    }
}
