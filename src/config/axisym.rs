//! `constant/axisymmetricProperties`: the 2-D axisymmetric mode with radial weighting (the
//! dsmcFoam+ keywords). Its presence switches the mode on for every phase (x axis, y radius, one
//! cell thick in z with empty front and back); wedge meshes need no file, they are axisymmetric
//! by their geometry. The mode itself is `mesh::axisym`.

use super::{Key, Section};
use crate::foam::case::Case;
use crate::foam::dict::Dict;
use crate::foam::error::{Loc, Result};
use crate::mesh::axisym::RadialWeighting;

pub const FILE: &str = "constant/axisymmetricProperties";

pub const RADIAL_EXTENT: Key = Key::positive(
    "radialExtent",
    "m",
    "radialExtent (the radius of weight 1 + factor)",
);
pub const MAX_RADIAL_WEIGHTING_FACTOR: Key = Key::scalar(
    "maxRadialWeightingFactor",
    super::Rule::NonNegative,
    "1",
    "maxRadialWeightingFactor",
);

pub const SECTIONS: &[Section] = &[Section {
    file: FILE,
    path: "",
    doc: "The 2-D axisymmetric mode (`mesh/axisym.rs`): a simulator or parcel in a cell at radius \
          r stands for `1 + maxRadialWeightingFactor r / radialExtent` times as many molecules or \
          grains as at the axis (physics.md 7.2).",
    keys: &[RADIAL_EXTENT, MAX_RADIAL_WEIGHTING_FACTOR],
}];

/// The case's axisymmetric settings, and where they are written (for messages); `None` without
/// the file.
pub fn read(case: &Case) -> Result<Option<(RadialWeighting, Loc)>> {
    let path = case.constant_dir().join("axisymmetricProperties");
    if !path.exists() && !path.with_extension("gz").exists() {
        return Ok(None);
    }
    let d = Dict::read(&path)?;
    let r_max = RADIAL_EXTENT.number(&d)?;
    let max_factor = MAX_RADIAL_WEIGHTING_FACTOR.number(&d)?;
    Ok(Some((
        RadialWeighting { max_factor, r_max },
        d.value(RADIAL_EXTENT.name)?.loc.clone(),
    )))
}
