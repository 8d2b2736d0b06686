//! The wall interaction of the gas: `WallInteractionModel` of `constant/dsmcProperties` and
//! `MixedDiffuseSpecularCoeffs`. The interaction itself is the move of `src/dsmc/gas.rs`.

use crate::config::{Key, Kind, Section};
use crate::foam::dict::Dict;
use crate::foam::error::Result;
use crate::keyword_enum;

keyword_enum! {
    /// `WallInteractionModel`: what a molecule that hits a `wall` face does (docs/dsmc.md).
    pub enum WallInteraction {
        /// Diffuse re-emission at the wall temperature and velocity, full accommodation.
        MaxwellianThermal = "MaxwellianThermal",
        /// Specular reflection.
        SpecularReflection = "SpecularReflection",
        /// Diffuse with probability `diffuseFraction`, specular otherwise.
        MixedDiffuseSpecular = "MixedDiffuseSpecular",
    }
}

pub const WALL_INTERACTION_MODEL: Key = Key::choice::<WallInteraction>(
    "WallInteractionModel",
    "what a molecule hitting a wall does (the wall's temperature and velocity: `boundaryT`, \
     `boundaryU`)",
);
pub const MIXED_DIFFUSE_SPECULAR_COEFFS: Key = Key::of(
    "MixedDiffuseSpecularCoeffs",
    Kind::Dict,
    "",
    "the settings of `WallInteractionModel MixedDiffuseSpecular`",
)
.optional("required by `MixedDiffuseSpecular`");
pub const DIFFUSE_FRACTION: Key = Key::fraction(
    "diffuseFraction",
    "the fraction of the hits re-emitted diffusely",
);

pub const SECTIONS: &[Section] = &[Section {
    file: super::FILE,
    path: "MixedDiffuseSpecularCoeffs",
    doc: "`WallInteractionModel MixedDiffuseSpecular` (`dsmc/gas.rs`, the move): a hit is \
              diffuse with probability `diffuseFraction`, specular otherwise.",
    keys: &[DIFFUSE_FRACTION],
}];

/// The wall interaction, with its settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WallModel {
    /// Diffuse re-emission at the wall temperature and velocity, full accommodation.
    MaxwellianThermal,
    /// Specular reflection.
    Specular,
    /// Diffuse with probability `diffuse_fraction`, specular otherwise.
    Mixed { diffuse_fraction: f64 },
}

impl WallModel {
    /// The `WallInteractionModel` keyword.
    pub fn keyword(self) -> WallInteraction {
        match self {
            WallModel::MaxwellianThermal => WallInteraction::MaxwellianThermal,
            WallModel::Specular => WallInteraction::SpecularReflection,
            WallModel::Mixed { .. } => WallInteraction::MixedDiffuseSpecular,
        }
    }

    /// Read `WallInteractionModel` and, for the mixed model, its `diffuseFraction`.
    pub fn read(d: &Dict) -> Result<WallModel> {
        Ok(
            match WALL_INTERACTION_MODEL.choice_of::<WallInteraction>(d)? {
                WallInteraction::MaxwellianThermal => WallModel::MaxwellianThermal,
                WallInteraction::SpecularReflection => WallModel::Specular,
                WallInteraction::MixedDiffuseSpecular => {
                    let c = MIXED_DIFFUSE_SPECULAR_COEFFS.dict(d)?;
                    WallModel::Mixed {
                        diffuse_fraction: DIFFUSE_FRACTION.number(c)?,
                    }
                }
            },
        )
    }
}
