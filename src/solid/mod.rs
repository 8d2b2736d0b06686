//! The solid phase: Lagrangian regolith parcels (`docs/solid.md`).
//!
//! * the configuration (`constant/kinematicCloudProperties`) is `crate::config::cloud` and
//!   `crate::config::mppic`;
//! * `parcels`: the parcels, column-wise; `distribution`: sampling the size distributions;
//!   `region`: the volume and sampling of boxes, cylinders and cellZones;
//! * `cloud`: the phase (injection, forces, move with walls, MPPIC, collisions); `io`: output and
//!   restart;
//! * `collide`: stochastic NTC collisions (Morris et al. 2015 hard-sphere model);
//! * `gallis`: free-molecular force and heat (Gallis et al. 2001), Loth et al. 2021 drag, the
//!   stiff integrators;
//! * `mppic`: the MPPIC models.

pub mod cloud;
pub mod collide;
pub mod distribution;
pub mod estimate;
pub mod gallis;
pub mod io;
pub mod mppic;
pub mod parcels;
pub mod region;
pub mod wall_load;

pub use cloud::{build, SolidCloud};
