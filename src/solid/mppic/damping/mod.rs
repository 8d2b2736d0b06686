//! Damping models (`dampingModel none | relaxation;`, OpenFOAM `DampingModels`).

pub mod relaxation;

use super::averaging::Averaging;
use super::time_scale::TimeScale;
use super::{Averages, ParcelsView};
use crate::foam::dict::Dict;
use crate::foam::error::Result;
use crate::foam::mesh_io::Vec3;
use crate::mesh::track::TrackMesh;

#[derive(Clone, Debug)]
pub enum Damping {
    Relaxation(relaxation::Relaxation),
}

impl Damping {
    /// `model` is the checked `dampingModel` keyword, `d` its coefficients dictionary.
    pub fn from_dict(_model: &str, d: &Dict) -> Result<Damping> {
        Ok(Damping::Relaxation(relaxation::Relaxation::from_dict(d)?))
    }

    pub fn time_scale(&self) -> &TimeScale {
        match self {
            Damping::Relaxation(r) => &r.time_scale,
        }
    }

    pub fn correct(
        &mut self,
        method: &Averaging,
        a: &Averages,
        mesh: &TrackMesh,
        p: &ParcelsView,
        dt: f64,
        out: &mut [Vec3],
    ) {
        match self {
            Damping::Relaxation(r) => r.correct(method, a, mesh, p, dt, out),
        }
    }
}
