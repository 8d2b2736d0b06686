//! `constant/kinematicCloudProperties` (the solid cloud, MPPICFoam's schema extended for a DSMC
//! carrier gas) and `constant/g`, read into a [`CloudConfig`].
//!
//! The layout is OpenFOAM v1912's (see the MPPICFoam tutorials): `solution { active; coupled;
//! transient; cellValueSourceCorrection; interpolationSchemes; averagingMethod;
//! integrationSchemes; sourceTerms }`, `constantProperties { rho0; T0; Cp0 }` and `subModels {
//! particleForces; injectionModels; dispersionModel; patchInteractionModel; heatTransferModel;
//! surfaceFilmModel; stochasticCollisionModel; packingModel; dampingModel; isotropyModel ... }`.
//! The MPPIC entries are read by [`mppic`]. One file per keyword group.
//!
//! rarefoam's gas is DSMC, not a continuum: the models of OpenFOAM that need a continuum carrier
//! gas (drag correlations in Reynolds number, lift, pressure gradient, virtual mass, turbulent
//! dispersion, Ranz-Marshall heat transfer, films) are refused with a message that says why and
//! what to use instead (`freeMolecularDrag`, `heatTransferModel freeMolecular`).

pub mod collision;
pub mod coupling;
pub mod distribution;
pub mod forces;
pub mod gravity;
pub mod heat_transfer;
pub mod injection;
pub mod mppic;
pub mod patch_interaction;
pub mod properties;
pub mod refused;
pub mod region;
pub mod solution;

pub use collision::{CollisionModel, StochasticCollisions};
pub use coupling::{CouplingScheme, FreeMolecularDrag, TransitionCorrection};
pub use distribution::SizeDistribution;
pub use gravity::{check_axial_gravity, read_g, read_g_for, Gravity, G_FILE};
pub use heat_transfer::HeatTransfer;
pub use injection::{FillAmount, Injection, InjectionKind};
pub use mppic::MppicConfig;
pub use patch_interaction::{PatchInteraction, WallAction};
pub use region::{read_region, Region};

use crate::config::{Key, Kind, Section};
use crate::foam::error::Loc;
use crate::foam::{Dict, FoamError, Result};
use crate::mesh::track::TrackMesh;
use collision::{check_one_weight, read_collisions};
use heat_transfer::read_heat_transfer;
use patch_interaction::read_walls;
use properties::{read_properties, Properties};
use refused::refuse_continuum_models;
use solution::read_solution;
use std::path::{Path, PathBuf};

pub const FILE: &str = "constant/kinematicCloudProperties";

pub const SOLUTION: Key = Key::of("solution", Kind::Dict, "", "the solution controls");

pub const CONSTANT_PROPERTIES: Key = Key::of(
    "constantProperties",
    Kind::Dict,
    "",
    "the properties of the grains",
);

pub const SUB_MODELS: Key = Key::of("subModels", Kind::Dict, "", "the sub-models");

pub const PARTICLE_FORCES: Key = Key::of(
    "particleForces",
    Kind::Dict,
    "",
    "the forces on the parcels",
)
.optional("no forces");

pub const INJECTION_MODELS: Key = Key::of(
    "injectionModels",
    Kind::Dict,
    "",
    "the injectors, one named dictionary each",
)
.optional("no injectors");

pub const SECTIONS: &[Section] = &[Section {
    file: FILE,
    path: "",
    doc: "The solid cloud (`src/solid/`, docs/solid.md): MPPICFoam's layout; the models that \
              need a continuum carrier gas are refused with the reason.",
    keys: &[SOLUTION, CONSTANT_PROPERTIES, SUB_MODELS],
}];

const SUB_MODELS_SECTIONS: &[Section] = &[Section {
    file: FILE,
    path: "subModels",
    doc: "The cloud's models. The MPPIC models (docs/mppic.md) are on when the cloud names \
              `packingModel`, `dampingModel` or `isotropyModel`, and then all three are required. \
              Refused: any `dispersionModel` or `surfaceFilmModel` but none, `heatTransferModel \
              RanzMarshall` (a continuum Nusselt correlation: use freeMolecular). Stochastic \
              collisions need one parcel weight (every injector the same nParticle) and exclude \
              the MPPIC models unless `regimeSwitch` gives each cell one of them.",
    keys: &[
        PARTICLE_FORCES,
        INJECTION_MODELS,
        refused::DISPERSION_MODEL,
        refused::SURFACE_FILM_MODEL,
        refused::RADIATION,
        heat_transfer::HEAT_TRANSFER_MODEL,
        patch_interaction::PATCH_INTERACTION_MODEL,
        patch_interaction::LOCAL_INTERACTION_COEFFS,
        patch_interaction::STANDARD_WALL_INTERACTION_COEFFS,
        collision::STOCHASTIC_COLLISION_MODEL,
        collision::STOCHASTIC_HARD_SPHERE_COEFFS,
        mppic::packing::PACKING_MODEL,
        mppic::packing::EXPLICIT_COEFFS,
        mppic::packing::IMPLICIT_COEFFS,
        mppic::damping::DAMPING_MODEL,
        mppic::damping::RELAXATION_COEFFS,
        mppic::isotropy::ISOTROPY_MODEL,
        mppic::isotropy::STOCHASTIC_COEFFS,
        mppic::regime::REGIME_SWITCH,
    ],
}];

/// The sections of `constant/kinematicCloudProperties` and `constant/g`, in the reference's order.
pub fn sections() -> Vec<&'static Section> {
    [
        SECTIONS,
        solution::SECTIONS,
        properties::SECTIONS,
        SUB_MODELS_SECTIONS,
        forces::SECTIONS,
        gravity::SECTIONS,
        coupling::SECTIONS,
        injection::SECTIONS,
        distribution::SECTIONS,
        region::SECTIONS,
        patch_interaction::SECTIONS,
        collision::SECTIONS,
    ]
    .iter()
    .flat_map(|s| s.iter())
    .chain(mppic::sections())
    .chain(gravity::G_SECTIONS)
    .collect()
}

/// The whole cloud configuration.
#[derive(Clone, Debug)]
pub struct CloudConfig {
    /// The cloud name (`kinematicCloud` for `kinematicCloudProperties`).
    pub name: String,
    pub path: PathBuf,
    pub active: bool,
    pub coupled: bool,
    pub rho0: f64,
    pub t0: Option<f64>,
    pub cp0: Option<f64>,
    pub gravity: Option<Gravity>,
    pub drag: Option<FreeMolecularDrag>,
    pub heat_transfer: HeatTransfer,
    pub injections: Vec<Injection>,
    /// One action per mesh patch (walls and outflow patches; `None` for the others).
    pub walls: Vec<Option<WallAction>>,
    pub patch_interaction: PatchInteraction,
    pub collisions: Option<StochasticCollisions>,
    /// The MPPIC models, when the cloud names any.
    pub mppic: Option<MppicConfig>,
    /// Settings read but not used by a DSMC gas, for the log.
    pub notes: Vec<String>,
}

/// Where the value of `key` is written in `d`.
fn loc_of(d: &Dict, key: &Key) -> Result<Loc> {
    Ok(d.value(key.name)?.loc.clone())
}

/// What the readers of the cloud's parts need: the constant directory (positions files,
/// constant/g) and the mesh (regions and patches are checked against it).
struct Reader<'a> {
    constant: &'a Path,
    mesh: &'a TrackMesh,
}

impl CloudConfig {
    /// Read `<constant>/<name>Properties`.
    pub fn read(constant: &Path, name: &str, mesh: &TrackMesh) -> Result<CloudConfig> {
        let path = constant.join(format!("{name}Properties"));
        let dict = Dict::read(&path)?;
        Self::from_dict(&dict, &path, constant, name, mesh)
    }

    /// The cloud of the parsed file `dict` (read from `path`); the parts in the order of the
    /// file's layout, so that the first error is the same whatever else is wrong.
    pub fn from_dict(
        dict: &Dict,
        path: &Path,
        constant: &Path,
        name: &str,
        mesh: &TrackMesh,
    ) -> Result<CloudConfig> {
        let r = Reader { constant, mesh };
        let mut notes = Vec::new();
        let (active, coupled) = read_solution(SOLUTION.dict(dict)?, &mut notes)?;
        let cp = CONSTANT_PROPERTIES.dict(dict)?;
        let Properties { rho0, t0, cp0 } = read_properties(cp)?;

        let sm = SUB_MODELS.dict(dict)?;
        let (gravity, drag) = match PARTICLE_FORCES.opt_dict(sm)? {
            Some(pf) => r.read_forces(pf)?,
            None => (None, None),
        };
        refuse_continuum_models(sm)?;
        let heat_transfer = read_heat_transfer(sm, drag.is_some())?;
        let collisions = read_collisions(sm)?;
        let need_thermal = heat_transfer != HeatTransfer::None || collisions.is_some();
        if need_thermal && (t0.is_none() || cp0.is_none()) {
            let missing = if t0.is_none() {
                properties::T0.name
            } else {
                properties::CP0.name
            };
            return Err(FoamError::at_key(
                &cp.loc,
                missing,
                format!(
                    "required keyword '{missing}' is missing from constantProperties: the parcel \
                     temperature is evolved (heat transfer or stochastic collisions are on)"
                ),
            ));
        }
        let injections = match INJECTION_MODELS.opt_dict(sm)? {
            Some(im) => r.read_injections(im)?,
            None => Vec::new(),
        };
        if collisions.is_some() {
            check_one_weight(sm, &injections)?;
        }
        let (patch_interaction, walls) = read_walls(sm, mesh)?;
        let mppic = r.read_mppic(dict, sm, gravity.is_some(), collisions.is_some())?;
        Ok(CloudConfig {
            name: name.to_string(),
            path: path.to_path_buf(),
            active,
            coupled,
            rho0,
            t0,
            cp0,
            gravity,
            drag,
            heat_transfer,
            injections,
            walls,
            patch_interaction,
            collisions,
            mppic,
            notes,
        })
    }
}
