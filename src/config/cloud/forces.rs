//! `subModels { particleForces { ... } }`: gravity and the free-molecular gas-parcel exchange; the
//! forces of OpenFOAM that need a continuum carrier gas are refused with the reason.

use super::coupling::{read_drag, FreeMolecularDrag};
use super::gravity::Gravity;
use super::{Reader, FILE};
use crate::config::{Key, Kind, Section};
use crate::foam::{Dict, EntryKind, FoamError, Result};

pub const GRAVITY: Key = Key::of(
    "gravity",
    Kind::Other("`gravity;` (the value of constant/g) or a dictionary { ... }"),
    "",
    "gravity on the parcels",
)
.optional("no gravity (the implicit packing model's applyGravity brings its own)");

pub const FREE_MOLECULAR_DRAG: Key = Key::of(
    "freeMolecularDrag",
    Kind::Dict,
    "",
    "the gas-parcel momentum and heat exchange (Gallis et al. 2001)",
)
.optional("no gas-parcel exchange");

pub const SECTIONS: &[Section] = &[Section {
    file: FILE,
    path: "subModels/particleForces",
    doc: "The forces. Refused, because they need continuum carrier fields and the gas is \
              DSMC: ErgunWenYuDrag, WenYuDrag, PlessisMasliyahDrag, sphereDrag, nonSphereDrag, \
              distortedSphereDrag, SaffmanMeiLiftForce, TomiyamaLift, pressureGradient, \
              virtualMass.",
    keys: &[GRAVITY, FREE_MOLECULAR_DRAG],
}];

/// Particle forces that need a continuum carrier gas, and why.
const CONTINUUM_FORCES: &[(&str, &str)] = &[
    (
        "ErgunWenYuDrag",
        "a drag correlation in the carrier-gas Reynolds number and volume fraction",
    ),
    (
        "WenYuDrag",
        "a drag correlation in the carrier-gas Reynolds number and volume fraction",
    ),
    (
        "PlessisMasliyahDrag",
        "a drag correlation in the carrier-gas Reynolds number and volume fraction",
    ),
    (
        "sphereDrag",
        "a continuum drag correlation in the carrier-gas Reynolds number",
    ),
    (
        "nonSphereDrag",
        "a continuum drag correlation in the carrier-gas Reynolds number",
    ),
    (
        "distortedSphereDrag",
        "a continuum drag correlation in the carrier-gas Reynolds number",
    ),
    (
        "SaffmanMeiLiftForce",
        "the vorticity of a continuum carrier velocity field",
    ),
    (
        "TomiyamaLift",
        "the vorticity of a continuum carrier velocity field",
    ),
    (
        "pressureGradient",
        "the pressure gradient of a continuum carrier gas",
    ),
    ("virtualMass", "the added mass of a continuum carrier gas"),
];

/// The forces the cloud has.
const FORCES: [Key; 2] = [GRAVITY, FREE_MOLECULAR_DRAG];

impl Reader<'_> {
    /// `particleForces`: (gravity, free-molecular drag).
    pub(super) fn read_forces(
        &self,
        pf: &Dict,
    ) -> Result<(Option<Gravity>, Option<FreeMolecularDrag>)> {
        let valid = || FORCES.map(|k| k.name).join(", ");
        let (mut gravity, mut drag) = (None, None);
        for e in &pf.entries {
            if let Some((_, why)) = CONTINUUM_FORCES.iter().find(|(k, _)| *k == e.key) {
                return Err(FoamError::at_key(
                    &e.key_loc,
                    &e.key,
                    format!(
                        "this force needs {why}, and rarefoam's gas is DSMC (rarefied, no \
                         continuum fields): use 'freeMolecularDrag' (Gallis et al. 2001 \
                         momentum and heat from the DSMC simulators); valid forces: {}",
                        valid()
                    ),
                ));
            }
            if e.key == GRAVITY.name {
                gravity = Some(self.read_gravity(&e.kind)?);
            } else if e.key == FREE_MOLECULAR_DRAG.name {
                let EntryKind::Dict(d) = &e.kind else {
                    return Err(FoamError::at_key(
                        &e.key_loc,
                        FREE_MOLECULAR_DRAG.name,
                        "expected a dictionary { specularFraction; thermalAccommodation; \
                         coupling; }",
                    ));
                };
                drag = Some(read_drag(d, &e.key_loc)?);
            } else {
                return Err(FoamError::at_key(
                    &e.key_loc,
                    &e.key,
                    format!("unknown particle force; valid forces: {}", valid()),
                ));
            }
        }
        Ok((gravity, drag))
    }
}
