//! The gas (DSMC) configuration: `constant/dsmcProperties` in dsmcFoam v1912's schema (the
//! species, the binary collision model, the wall interaction, the inflow), the
//! `system/dsmcInitialiseDict` of dsmcInitialise and the averaging windows of the `fieldAverage`
//! function object. The engine is `src/dsmc/` (docs/dsmc.md, docs/collisions.md).

pub mod averaging;
pub mod boundary;
pub mod collision;
pub mod free_stream;
pub mod initialise;
pub mod nozzle;
pub mod nozzle_profile;
pub mod species;
pub mod wall;

use crate::config::{Key, Section};
use crate::foam::dict::Dict;
use crate::foam::error::Result;
use crate::keyword_enum;
use collision::CollisionConfig;
use free_stream::FreeStream;
use nozzle::NozzleInflow;
use species::SpeciesTable;
use std::path::{Path, PathBuf};
use wall::WallModel;

pub const FILE: &str = "constant/dsmcProperties";

keyword_enum! {
    /// `InflowBoundaryModel`: where molecules enter the domain.
    pub enum InflowBoundary {
        /// Nothing enters.
        None = "none",
        /// dsmcFoam's free stream on the `patch` patches (`FreeStreamCoeffs`).
        FreeStream = "FreeStream",
        /// A per-face profile on one patch (`NozzleInflowCoeffs`).
        NozzleInflow = "NozzleInflow",
    }
}

pub const N_EQUIVALENT_PARTICLES: Key = Key::positive(
    "nEquivalentParticles",
    "1",
    "the real molecules a simulator stands for",
);
pub const INFLOW_BOUNDARY_MODEL: Key = Key::choice::<InflowBoundary>(
    "InflowBoundaryModel",
    "where molecules enter; the model's settings are in `<model>Coeffs`",
);
pub const FREE_STREAM_COEFFS: Key = Key::of(
    "FreeStreamCoeffs",
    crate::config::Kind::Dict,
    "",
    "the settings of `InflowBoundaryModel FreeStream`",
)
.optional("required by `FreeStream`");
pub const NOZZLE_INFLOW_COEFFS: Key = Key::of(
    "NozzleInflowCoeffs",
    crate::config::Kind::Dict,
    "",
    "the settings of `InflowBoundaryModel NozzleInflow`",
)
.optional("required by `NozzleInflow`");
pub const SECTIONS: &[Section] = &[Section {
    file: FILE,
    path: "",
    doc: "The gas phase (DSMC, dsmcFoam v1912's schema; `src/dsmc/`, docs/dsmc.md): the \
              species, the weight of a simulator, the collision, wall and inflow models. A case \
              without this file has no gas.",
    keys: &[
        N_EQUIVALENT_PARTICLES,
        species::TYPE_ID_LIST,
        species::MOLECULE_PROPERTIES,
        collision::BINARY_COLLISION_MODEL,
        wall::WALL_INTERACTION_MODEL,
        wall::MIXED_DIFFUSE_SPECULAR_COEFFS,
        INFLOW_BOUNDARY_MODEL,
        FREE_STREAM_COEFFS,
        NOZZLE_INFLOW_COEFFS,
    ],
}];

/// The inflow, with its settings.
#[derive(Clone, Debug)]
pub enum Inflow {
    /// `InflowBoundaryModel none`.
    None,
    FreeStream(FreeStream),
    /// Boxed: it is much larger than the others.
    Nozzle(Box<NozzleInflow>),
}

/// Everything constant/dsmcProperties says.
#[derive(Clone, Debug)]
pub struct DsmcProperties {
    pub path: PathBuf,
    /// Real molecules per simulator (`nEquivalentParticles`).
    pub n_equivalent: f64,
    pub species: SpeciesTable,
    pub collision: CollisionConfig,
    pub wall: WallModel,
    pub inflow: Inflow,
}

impl DsmcProperties {
    /// Read `constant/dsmcProperties` of a case; `None` when the file does not exist.
    pub fn read_case(root: &Path) -> Result<Option<DsmcProperties>> {
        let path = root.join(FILE);
        if !path.is_file() && !path.with_extension("gz").is_file() {
            return Ok(None);
        }
        let d = Dict::read(&path)?;
        Self::read(&d, &path).map(Some)
    }

    /// Read the parsed file `d` (written at `path`: the case directory is two levels up, for
    /// the nozzle's profile files and time directories).
    pub fn read(d: &Dict, path: &Path) -> Result<DsmcProperties> {
        let n_equivalent = N_EQUIVALENT_PARTICLES.number(d)?;
        let species = SpeciesTable::read(d)?;
        let collision = CollisionConfig::read(d, &species)?;
        let wall = WallModel::read(d)?;
        let root = path
            .parent()
            .and_then(|c| c.parent())
            .unwrap_or_else(|| Path::new("."));
        let inflow = match INFLOW_BOUNDARY_MODEL.choice_of::<InflowBoundary>(d)? {
            InflowBoundary::None => Inflow::None,
            InflowBoundary::FreeStream => {
                Inflow::FreeStream(FreeStream::read(FREE_STREAM_COEFFS.dict(d)?, &species)?)
            }
            InflowBoundary::NozzleInflow => Inflow::Nozzle(Box::new(NozzleInflow::read(
                NOZZLE_INFLOW_COEFFS.dict(d)?,
                &species,
                root,
            )?)),
        };
        Ok(DsmcProperties {
            path: path.to_path_buf(),
            n_equivalent,
            species,
            collision,
            wall,
            inflow,
        })
    }

    /// The free stream, with `InflowBoundaryModel FreeStream`.
    pub fn free_stream(&self) -> Option<&FreeStream> {
        match &self.inflow {
            Inflow::FreeStream(f) => Some(f),
            _ => None,
        }
    }
}
