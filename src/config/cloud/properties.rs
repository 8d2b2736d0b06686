//! `constantProperties { rho0; T0; Cp0; }`: the grains' material.

use super::FILE;
use crate::config::{Key, Section};
use crate::foam::{Dict, Result};

pub const RHO0: Key = Key::positive("rho0", "kg/m3", "the grain density rho0");

pub const T0: Key = Key::positive("T0", "K", "the initial temperature T0")
    .optional("required when the temperature is evolved (heat transfer or stochastic collisions)");

pub const CP0: Key = Key::positive("Cp0", "J/(kg K)", "the specific heat Cp0")
    .optional("required when the temperature is evolved (heat transfer or stochastic collisions)");

pub const SECTIONS: &[Section] = &[Section {
    file: FILE,
    path: "constantProperties",
    doc: "The grains' material.",
    keys: &[RHO0, T0, CP0],
}];

/// The grains' material: density (kg/m3), initial temperature (K) and specific heat (J/(kg K)),
/// the last two when given.
#[derive(Clone, Copy, Debug)]
pub(super) struct Properties {
    pub rho0: f64,
    pub t0: Option<f64>,
    pub cp0: Option<f64>,
}

/// `constantProperties`.
pub(super) fn read_properties(cp: &Dict) -> Result<Properties> {
    Ok(Properties {
        rho0: RHO0.number(cp)?,
        t0: T0.opt_number(cp)?,
        cp0: CP0.opt_number(cp)?,
    })
}
