//! `subModels { stochasticCollisionModel ...; }`: stochastic solid-solid collisions (Morris et
//! al. 2015 hard spheres, `solid/collide.rs`).

use super::injection::Injection;
use super::{loc_of, FILE};
use crate::config::{Key, Kind, Section};
use crate::foam::{Dict, FoamError, Result};
use crate::keyword_enum;

keyword_enum! {
    /// `stochasticCollisionModel`.
    pub enum CollisionModel {
        None = "none",
        /// Morris et al. (2015) isotropic-restitution hard spheres, NTC pairs per cell.
        StochasticHardSphere = "stochasticHardSphere",
    }
}

pub const STOCHASTIC_COLLISION_MODEL: Key = Key::choice::<CollisionModel>(
    "stochasticCollisionModel",
    "solid-solid collisions (physics.md 3.2)",
)
.optional("none");

pub const STOCHASTIC_HARD_SPHERE_COEFFS: Key = Key::of(
    "stochasticHardSphereCoeffs",
    Kind::Dict,
    "",
    "the hard-sphere collision coefficients",
)
.optional("required with stochasticHardSphere");

pub const COLLISION_E: Key = Key::fraction("e", "the restitution coefficient");

pub const INITIAL_RELATIVE_SPEED: Key = Key::positive(
    "initialRelativeSpeed",
    "m/s",
    "the initial relative speed for (sigma c_r)max",
);

pub const SECTIONS: &[Section] = &[Section {
    file: FILE,
    path: "subModels/stochasticHardSphereCoeffs",
    doc: "Stochastic solid-solid collisions (`solid/collide.rs`, physics.md 3.2): NTC pairs \
              per cell, the relative speed scaled by e and scattered isotropically, the kinetic \
              energy lost heating the grains.",
    keys: &[COLLISION_E, INITIAL_RELATIVE_SPEED],
}];

/// Stochastic solid-solid collisions (physics.md 3.2).
#[derive(Clone, Copy, Debug)]
pub struct StochasticCollisions {
    /// Restitution coefficient of the relative speed.
    pub e: f64,
    /// Relative speed used to initialise the per-cell (sigma c_r)max, m/s.
    pub initial_relative_speed: f64,
}

/// `stochasticCollisionModel` and its coefficients.
pub(super) fn read_collisions(sm: &Dict) -> Result<Option<StochasticCollisions>> {
    match STOCHASTIC_COLLISION_MODEL.opt_choice_of::<CollisionModel>(sm)? {
        None | Some(CollisionModel::None) => Ok(None),
        Some(CollisionModel::StochasticHardSphere) => {
            let c = STOCHASTIC_HARD_SPHERE_COEFFS.dict(sm)?;
            Ok(Some(StochasticCollisions {
                e: COLLISION_E.number(c)?,
                initial_relative_speed: INITIAL_RELATIVE_SPEED.number(c)?,
            }))
        }
    }
}

/// Stochastic collisions pair parcels of one weight: every injector the same nParticle.
pub(super) fn check_one_weight(sm: &Dict, injections: &[Injection]) -> Result<()> {
    let Some(first) = injections.first() else {
        return Ok(());
    };
    match injections.iter().find(|i| i.n_particle != first.n_particle) {
        Some(other) => Err(FoamError::at_key(
            &loc_of(sm, &STOCHASTIC_COLLISION_MODEL)?,
            STOCHASTIC_COLLISION_MODEL.name,
            format!(
                "stochastic collisions need one parcel weight: injector '{}' has \
                 nParticle {} and '{}' has {}",
                first.name, first.n_particle, other.name, other.n_particle
            ),
        )),
        None => Ok(()),
    }
}
