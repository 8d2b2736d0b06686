//! The verification cases of the solid engine:
//!
//! * stochastic solid collisions in one cell: [`haff`] (Haff cooling), [`elastic_collision_rate`];
//! * parcels in a DSMC gas ([`periodic_box`]): [`free_molecular_sphere`] (force and heat),
//!   [`two_way_balance`] (momentum and energy exchange), [`stiff_drag`].

pub mod elastic_collision_rate;
pub mod free_molecular_sphere;
pub mod haff;
pub mod periodic_box;
pub mod stiff_drag;
pub mod two_way_balance;
