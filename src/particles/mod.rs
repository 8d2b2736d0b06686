//! The particle core shared by the gas (src/dsmc) and the solid (src/solid): what both engines
//! need of a cloud of particles stored column-wise, written once.
//!
//! * [`sync`]: the one parallel disjoint-write helper, with its safety contract.

pub mod sync;
