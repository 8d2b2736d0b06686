//! The species and collision models the gas engine uses, under one name: the species table
//! (`src/dsmc/species.rs`) and the binary collision models (`src/dsmc/collision/`).

pub use super::collision::{CellCollisionState, CellParticles, CollisionModel};
pub use super::species::{Species, SpeciesTable, BOLTZMANN as KB};
