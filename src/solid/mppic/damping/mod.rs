//! Damping models (`dampingModel none | relaxation;`, OpenFOAM `DampingModels`).

pub mod relaxation;

use super::time_scale::TimeScale;
use super::Inputs;
use crate::config::cloud::mppic::DampingCoeffs;
use crate::foam::mesh_io::Vec3;

#[derive(Clone, Debug)]
pub enum Damping {
    Relaxation(relaxation::Relaxation),
}

impl Damping {
    /// The model of the parsed `dampingModel` and its coefficients.
    pub fn new(c: &DampingCoeffs) -> Damping {
        match c {
            DampingCoeffs::Relaxation(r) => {
                Damping::Relaxation(relaxation::Relaxation::new(r.time_scale.clone()))
            }
        }
    }

    pub fn time_scale(&self) -> &TimeScale {
        match self {
            Damping::Relaxation(r) => &r.time_scale,
        }
    }

    pub fn correct(&mut self, x: &Inputs, dt: f64, out: &mut [Vec3]) {
        match self {
            Damping::Relaxation(r) => r.correct(x, dt, out),
        }
    }
}
