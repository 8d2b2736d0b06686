//! `InflowBoundaryModel FreeStream` (`FreeStreamCoeffs` of `constant/dsmcProperties`):
//! dsmcFoam's free stream, number densities by species on every `patch`-type patch, or on those
//! of the optional `patches (a b ..)` list (the other `patch` patches are then outflow only).
//! The inflow itself is `src/dsmc/inflow.rs`.

use super::species::SpeciesTable;
use crate::config::{Key, Kind, Section};
use crate::foam::dict::Dict;
use crate::foam::error::{FoamError, Loc, Result};

pub const NUMBER_DENSITIES: Key = Key::of(
    "numberDensities",
    Kind::Dict,
    "m^-3",
    "the number density of each entering species: `{ <species> n; }`, n > 0",
);
pub const PATCHES: Key = Key::of(
    "patches",
    Kind::Other("list of patch names"),
    "",
    "the inflow patches (of type `patch`); the other `patch` patches are outflow only",
)
.optional("every `patch` patch is an inflow (dsmcFoam)");

pub const SECTIONS: &[Section] = &[Section {
    file: super::FILE,
    path: "FreeStreamCoeffs",
    doc: "`InflowBoundaryModel FreeStream` (`dsmc/inflow.rs`): molecules enter through the inflow \
          faces with the number flux of a Maxwellian at the face's `boundaryT`, drifting with its \
          `boundaryU` (Bird 1994 eqs 4.22 and 12.5; docs/dsmc.md, \"Inflow boundaries\").",
    keys: &[NUMBER_DENSITIES, PATCHES],
}];

/// `InflowBoundaryModel FreeStream`.
#[derive(Clone, Debug)]
pub struct FreeStream {
    /// (species index, number density m^-3), in the file's order.
    pub densities: Vec<(usize, f64)>,
    /// `FreeStreamCoeffs/patches`: the inflow patches (name, where written); `None`: all.
    pub patches: Option<Vec<(String, Loc)>>,
}

impl FreeStream {
    /// Read `FreeStreamCoeffs` (`c`).
    pub fn read(c: &Dict, species: &SpeciesTable) -> Result<FreeStream> {
        let densities = read_densities(NUMBER_DENSITIES.dict(c)?, species)?;
        let patches = read_patches(c)?;
        Ok(FreeStream { densities, patches })
    }
}

/// `numberDensities`: species of `typeIdList`, positive densities, at least one.
fn read_densities(nd: &Dict, species: &SpeciesTable) -> Result<Vec<(usize, f64)>> {
    let mut densities = Vec::new();
    for e in &nd.entries {
        let Some(i) = species.index_of(&e.key) else {
            return Err(FoamError::at_key(
                &e.key_loc,
                &e.key,
                format!(
                    "species '{}' of FreeStreamCoeffs/numberDensities is not in typeIdList ({})",
                    e.key,
                    species.names()
                ),
            ));
        };
        let n: f64 = nd.lookup(&e.key)?;
        if !(n > 0.0 && n.is_finite()) {
            return Err(FoamError::at_key(
                &e.key_loc,
                &e.key,
                format!(
                    "the inflow number density of '{}' must be positive, not {n}",
                    e.key
                ),
            ));
        }
        densities.push((i, n));
    }
    if densities.is_empty() {
        return Err(FoamError::at_key(
            &nd.loc,
            NUMBER_DENSITIES.name,
            "FreeStream needs the number density of at least one species",
        ));
    }
    Ok(densities)
}

/// `patches`, if given: a non-empty list of names.
fn read_patches(c: &Dict) -> Result<Option<Vec<(String, Loc)>>> {
    if !PATCHES.is_in(c) {
        return Ok(None);
    }
    let key = PATCHES.name;
    let v = c.value(key)?;
    let mut list = Vec::new();
    for e in v.as_list().map_err(|e| e.with_key(key))?.iter() {
        let w = e.as_word().map_err(|x| x.with_key(key))?;
        list.push((w.to_string(), e.loc.clone()));
    }
    if list.is_empty() {
        return Err(FoamError::at_key(
            &v.loc,
            key,
            "an empty list: name the inflow patches, or leave `patches` out for every `patch` \
             patch (dsmcFoam), or use `InflowBoundaryModel none`",
        ));
    }
    Ok(Some(list))
}
