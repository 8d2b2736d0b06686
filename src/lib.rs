//! rarefoam: rarefied multiphase flow (DSMC gas, Lagrangian regolith parcels, MPPIC) in OpenFOAM
//! case directories. See `docs/architecture.md`.

pub mod apps;
pub mod config;
pub mod context;
pub mod coupling;
pub mod dsmc;
pub mod foam;
pub mod function_objects;
pub mod math;
pub mod memory;
pub mod mesh;
pub mod particles;
pub mod rng;
pub mod run;
pub mod scene;
pub mod solid;
pub mod verification;
