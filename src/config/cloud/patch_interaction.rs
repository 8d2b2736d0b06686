//! `subModels { patchInteractionModel ...; }`: what walls and outflow patches do to a parcel
//! (rebound, stick, escape), per patch or for every wall.

use super::FILE;
use crate::config::{Key, Kind, Section};
use crate::foam::dict::regex_match;
use crate::foam::{Dict, FoamError, Result};
use crate::keyword_enum;
use crate::mesh::boundary::PatchKind;
use crate::mesh::track::TrackMesh;

keyword_enum! {
    /// `patchInteractionModel`: what walls and outflow patches do to a parcel.
    pub enum PatchInteraction {
        /// One action per patch (`localInteractionCoeffs { patches ( ... ); }`).
        LocalInteraction = "localInteraction",
        /// One action for every wall (`standardWallInteractionCoeffs`); outflow patches let
        /// parcels escape.
        StandardWallInteraction = "standardWallInteraction",
    }
}

keyword_enum! {
    /// A patch interaction's `type`.
    pub enum WallType {
        Rebound = "rebound",
        Stick = "stick",
        Escape = "escape",
    }
}

pub const PATCH_INTERACTION_MODEL: Key = Key::choice::<PatchInteraction>(
    "patchInteractionModel",
    "what walls and outflow patches do to a parcel",
);

pub const LOCAL_INTERACTION_COEFFS: Key = Key::of(
    "localInteractionCoeffs",
    Kind::Dict,
    "",
    "the interaction of each patch",
)
.optional("required with localInteraction");

pub const STANDARD_WALL_INTERACTION_COEFFS: Key = Key::of(
    "standardWallInteractionCoeffs",
    Kind::Dict,
    "",
    "the interaction of every wall",
)
.optional("required with standardWallInteraction");

pub const PATCHES: Key = Key::of(
    "patches",
    Kind::Other("a list of patch-name { type ...; ... } (quoted names are regular expressions)"),
    "",
    "the interaction of each wall and outflow patch",
);

pub const WALL_TYPE: Key = Key::choice::<WallType>("type", "what the patch does to a parcel");

pub const WALL_E: Key =
    Key::fraction("e", "the restitution coefficient").optional("required by rebound");

pub const WALL_MU: Key =
    Key::fraction("mu", "the tangential friction coefficient").optional("required by rebound");

pub const SECTIONS: &[Section] = &[
    Section {
        file: FILE,
        path: "subModels/localInteractionCoeffs",
        doc: "One interaction per patch; every wall and outflow patch needs one.",
        keys: &[PATCHES],
    },
    Section {
        file: FILE,
        path: "subModels/standardWallInteractionCoeffs, \
               subModels/localInteractionCoeffs/patches/<patch>",
        doc: "What a patch does to a parcel: rebound (`U -= (1 + e) Un n` when moving into the \
              wall, then `U -= mu Ut`), stick (the parcel stops for good) or escape (it leaves \
              the cloud). With standardWallInteraction every wall does this and outflow patches \
              let parcels escape.",
        keys: &[WALL_TYPE, WALL_E, WALL_MU],
    },
];

/// What a boundary patch does to a parcel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WallAction {
    /// Normal restitution e and tangential friction mu (OpenFOAM's localInteraction rebound:
    /// `U -= (1 + e) Un n` when moving into the wall, then `U -= mu Ut`).
    Rebound {
        e: f64,
        mu: f64,
    },
    Stick,
    Escape,
}

/// A patch's interaction (`type rebound | stick | escape`).
pub(super) fn read_wall_action(d: &Dict) -> Result<WallAction> {
    Ok(match WALL_TYPE.choice_of::<WallType>(d)? {
        WallType::Rebound => WallAction::Rebound {
            e: WALL_E.number(d)?,
            mu: WALL_MU.number(d)?,
        },
        WallType::Stick => WallAction::Stick,
        WallType::Escape => WallAction::Escape,
    })
}

/// `patchInteractionModel` and one action per mesh patch.
pub(super) fn read_walls(
    sm: &Dict,
    mesh: &TrackMesh,
) -> Result<(PatchInteraction, Vec<Option<WallAction>>)> {
    let model = PATCH_INTERACTION_MODEL.choice_of::<PatchInteraction>(sm)?;
    let b = &mesh.boundary;
    if model == PatchInteraction::StandardWallInteraction {
        let a = read_wall_action(STANDARD_WALL_INTERACTION_COEFFS.dict(sm)?)?;
        let walls = b
            .kinds
            .iter()
            .map(|k| match k {
                PatchKind::Wall => Some(a),
                PatchKind::Outflow => Some(WallAction::Escape),
                _ => None,
            })
            .collect();
        return Ok((model, walls));
    }
    let mut walls: Vec<Option<WallAction>> = vec![None; b.kinds.len()];
    let c = LOCAL_INTERACTION_COEFFS.dict(sm)?;
    let list = c.value(PATCHES.name)?;
    for (name, d) in list.as_named_dicts()? {
        let a = read_wall_action(d)?;
        let mut hit = false;
        for (i, pn) in b.names.iter().enumerate() {
            if pn == name || (name.contains(['.', '*', '(', '|']) && regex_match(name, pn)) {
                walls[i] = Some(a);
                hit = true;
            }
        }
        if !hit {
            return Err(FoamError::at_key(
                &d.loc,
                PATCHES.name,
                format!(
                    "no mesh patch is named '{name}'; patches: {}",
                    b.names.join(", ")
                ),
            ));
        }
    }
    let needs = |k: &PatchKind| matches!(k, PatchKind::Wall | PatchKind::Outflow);
    let missing: Vec<&str> = b
        .kinds
        .iter()
        .enumerate()
        .filter(|(i, k)| needs(k) && walls[*i].is_none())
        .map(|(i, _)| b.names[i].as_str())
        .collect();
    if !missing.is_empty() {
        return Err(FoamError::at_key(
            &list.loc,
            PATCHES.name,
            format!(
                "no interaction given for the wall/outflow patches {}: add an entry \
                 (type rebound, stick or escape) for each",
                missing.join(", ")
            ),
        ));
    }
    Ok((model, walls))
}
