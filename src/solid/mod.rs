//! The solid (regolith parcel) phase.

pub mod mppic;
