//! Gravity on the parcels: `particleForces { gravity; }` (the value of `constant/g`) or `gravity {
//! value ...; excludeRegion { ... } }`, and `constant/g` itself (also read by the implicit
//! packing model's `applyGravity`). In the 2-D axisymmetric mode only a value along the axis.

use super::forces::GRAVITY;
use super::region::{read_region, Region};
use super::{loc_of, Reader, FILE};
use crate::config::{Key, Kind, Section};
use crate::foam::error::Loc;
use crate::foam::mesh_io::Vec3;
use crate::foam::{Dict, EntryKind, FoamError, Result};
use crate::mesh::track::TrackMesh;
use std::path::Path;

pub const G_FILE: &str = "constant/g";

pub const GRAVITY_VALUE: Key = Key::of(
    "value",
    Kind::Vector,
    "m/s2",
    "the gravitational acceleration",
)
.optional("the value of constant/g");

pub const EXCLUDE_REGION: Key = Key::of(
    "excludeRegion",
    Kind::Dict,
    "",
    "a region where gravity is off (the paper's dust layer)",
)
.optional("gravity everywhere");

pub const G_VALUE: Key = Key::of(
    "value",
    Kind::Vector,
    "m/s2",
    "the gravitational acceleration",
);

pub const SECTIONS: &[Section] = &[Section {
    file: FILE,
    path: "subModels/particleForces/gravity",
    doc: "Gravity as a dictionary. In the 2-D axisymmetric mode only a value along the axis \
              (gx 0 0) is accepted.",
    keys: &[GRAVITY_VALUE, EXCLUDE_REGION],
}];

pub const G_SECTIONS: &[Section] = &[Section {
    file: G_FILE,
    path: "",
    doc: "The cloud's gravity: `particleForces { gravity; }` and the implicit packing model's \
              `applyGravity` read it.",
    keys: &[G_VALUE],
}];

/// Gravity on the parcels, optionally switched off inside a region (the paper's dust layer).
#[derive(Clone, Debug)]
pub struct Gravity {
    pub g: Vec3,
    pub exclude: Option<Region>,
}

/// Read `constant/g` (`value (gx gy gz);`).
pub fn read_g(constant: &Path) -> Result<Vec3> {
    read_g_for(
        constant,
        "particleForces has 'gravity' without a value and there is no constant/g: give 'gravity \
         { value (gx gy gz); }' or write constant/g",
    )
}

/// Read `constant/g`; `missing` is the error when there is none (what needs it and what to do).
pub fn read_g_for(constant: &Path, missing: &str) -> Result<Vec3> {
    let p = constant.join("g");
    if !p.is_file() && !p.with_extension("gz").is_file() {
        return Err(FoamError::file(&p, missing));
    }
    let d = Dict::read(&p)?;
    G_VALUE.vector(&d)
}

/// The 2-D axisymmetric mode (x the axis, y the radius): only a force along the axis is the same
/// on every meridional plane; a y or z component would be a force towards one side of the axis,
/// not axisymmetric (the tracker rotates each parcel back to its own meridional plane, where "y"
/// is the local radius). `d` is the `gravity` dictionary when the value may be written there
/// (else it is constant/g's): the error points at the value.
pub fn check_axial_gravity(
    mesh: &TrackMesh,
    g: &Vec3,
    constant: &Path,
    d: Option<&Dict>,
) -> Result<()> {
    if mesh.axi.is_none() || (g.y == 0.0 && g.z == 0.0) {
        return Ok(());
    }
    Err(FoamError::at_key(
        &g_loc(constant, d)?,
        G_VALUE.name,
        format!(
            "gravity ({} {} {}) has a radial component, but in the 2-D axisymmetric mode \
             (constant/axisymmetricProperties; x the axis, y the radius) only a body force along \
             the axis (x) is axisymmetric: a y or z component would pull every meridional plane \
             towards one side. Give (gx 0 0), or run a 3-D mesh",
            g.x, g.y, g.z
        ),
    ))
}

/// The location of the gravity value: `value` in `constant/g` (or in the `gravity` dictionary).
pub(super) fn g_loc(constant: &Path, d: Option<&Dict>) -> Result<Loc> {
    match d {
        Some(d) if GRAVITY_VALUE.is_in(d) => loc_of(d, &GRAVITY_VALUE),
        _ => loc_of(&Dict::read(&constant.join("g"))?, &G_VALUE),
    }
}

impl Reader<'_> {
    /// `gravity;` (constant/g) or `gravity { value ...; excludeRegion { ... } }`.
    pub(super) fn read_gravity(&self, kind: &EntryKind) -> Result<Gravity> {
        let (g, exclude, d) = match kind {
            EntryKind::Value(v) if v.is_empty() => (read_g(self.constant)?, None, None),
            EntryKind::Value(v) => {
                return Err(FoamError::at_key(
                    &v[0].loc,
                    GRAVITY.name,
                    "write 'gravity;' (value from constant/g) or 'gravity { value (gx gy gz); \
                     excludeRegion { ... } }'",
                ))
            }
            EntryKind::Dict(d) => {
                let g = if GRAVITY_VALUE.is_in(d) {
                    GRAVITY_VALUE.vector(d)?
                } else {
                    read_g(self.constant)?
                };
                let ex = match EXCLUDE_REGION.opt_dict(d)? {
                    Some(r) => Some(read_region(r, self.mesh)?),
                    None => None,
                };
                (g, ex, Some(d))
            }
        };
        check_axial_gravity(self.mesh, &g, self.constant, d)?;
        Ok(Gravity { g, exclude })
    }
}
