//! `system/dsmcInitialiseDict`: the uniform gas that `dsmcInitialise` fills the mesh with
//! (`src/dsmc/init.rs`, `src/apps/dsmc_initialise.rs`).

use super::DsmcProperties;
use crate::config::{Key, Kind, Section};
use crate::foam::case::Case;
use crate::foam::dict::Dict;
use crate::foam::error::{FoamError, Result};
use crate::foam::mesh_io::Vec3;

pub const FILE: &str = "system/dsmcInitialiseDict";

pub const TEMPERATURE: Key = Key::positive(
    "temperature",
    "K",
    "the temperature of the velocities and of the internal energy",
);
pub const VELOCITY: Key = Key::of("velocity", Kind::Vector, "m/s", "the drift velocity");
pub const NUMBER_DENSITIES: Key = Key::of(
    "numberDensities",
    Kind::Dict,
    "m^-3",
    "the number density of each species: `{ <species> n; }`, n >= 0, at least one species",
);

pub const SECTIONS: &[Section] = &[Section {
    file: FILE,
    path: "",
    doc: "The initial gas of `dsmcInitialise` (`dsmc/init.rs`): in every cell, per species, \
          n V / nEquivalentParticles simulators, uniform in the cell, Maxwellian at \
          `temperature` drifting with `velocity`, internal energy in equilibrium (docs/dsmc.md).",
    keys: &[NUMBER_DENSITIES, TEMPERATURE, VELOCITY],
}];

/// `system/dsmcInitialiseDict`.
#[derive(Clone, Debug)]
pub struct InitialiseDict {
    pub temperature: f64,
    pub velocity: Vec3,
    /// (species index, number density m^-3), in the file's order.
    pub densities: Vec<(usize, f64)>,
}

impl InitialiseDict {
    /// Read the case's file; the species are those of `props`.
    pub fn read(case: &Case, props: &DsmcProperties) -> Result<InitialiseDict> {
        let path = case.system_dir().join("dsmcInitialiseDict");
        let d = Dict::read(&path)?;
        let temperature = TEMPERATURE.number(&d)?;
        let velocity = VELOCITY.vector(&d)?;
        let densities = read_densities(NUMBER_DENSITIES.dict(&d)?, props)?;
        Ok(InitialiseDict {
            temperature,
            velocity,
            densities,
        })
    }
}

/// `numberDensities`: species of `typeIdList`, densities >= 0, at least one.
fn read_densities(nd: &Dict, props: &DsmcProperties) -> Result<Vec<(usize, f64)>> {
    let mut densities = Vec::new();
    for e in &nd.entries {
        let Some(s) = props.species.index_of(&e.key) else {
            return Err(FoamError::at_key(
                &e.key_loc,
                &e.key,
                format!(
                    "molecule type '{}' is not in typeIdList of {} ({})",
                    e.key,
                    props.path.display(),
                    props.species.names()
                ),
            ));
        };
        let n: f64 = nd.lookup(&e.key)?;
        if !(n >= 0.0 && n.is_finite()) {
            return Err(FoamError::at_key(
                &e.key_loc,
                &e.key,
                format!("the number density must not be negative, not {n}"),
            ));
        }
        densities.push((s, n));
    }
    if densities.is_empty() {
        return Err(FoamError::at_key(
            &nd.loc,
            NUMBER_DENSITIES.name,
            "no species given",
        ));
    }
    Ok(densities)
}
