//! The verification cases of the DSMC gas engine:
//!
//! * collisions in a 0-D box ([`collision_box`]): [`collision_rate`], [`rotational_relaxation`],
//!   [`vibrational_equilibrium`];
//! * the axisymmetric mode with radial weighting ([`axisym_case`]): [`axisym_collision_rate`],
//!   [`axisym_uniform`];
//! * inflow: [`inflow_flux`] (FreeStream), [`nozzle_inflow`] (NozzleInflow);
//! * diffuse walls in the free-molecular limit: [`free_molecular_plates`] (Couette, Fourier).

pub mod axisym_case;
pub mod axisym_collision_rate;
pub mod axisym_uniform;
pub mod collision_box;
pub mod collision_rate;
pub mod free_molecular_plates;
pub mod inflow_flux;
pub mod nozzle_inflow;
pub mod rotational_relaxation;
pub mod vibrational_equilibrium;
