//! Isotropy models (`isotropyModel none | stochastic;`, OpenFOAM `IsotropyModels`).

pub mod stochastic;

use super::averaging::Averaging;
use super::time_scale::TimeScale;
use super::{Averages, ParcelsView};
use crate::foam::dict::Dict;
use crate::foam::error::Result;
use crate::foam::mesh_io::Vec3;
use crate::mesh::track::TrackMesh;

#[derive(Clone, Debug)]
pub enum Isotropy {
    Stochastic(stochastic::Stochastic),
}

impl Isotropy {
    /// `model` is the checked `isotropyModel` keyword, `d` its coefficients dictionary.
    pub fn from_dict(_model: &str, d: &Dict) -> Result<Isotropy> {
        Ok(Isotropy::Stochastic(stochastic::Stochastic::from_dict(d)?))
    }

    pub fn time_scale(&self) -> &TimeScale {
        match self {
            Isotropy::Stochastic(s) => &s.time_scale,
        }
    }

    #[allow(clippy::too_many_arguments)]
    pub fn apply(
        &mut self,
        method: &Averaging,
        a: &Averages,
        mesh: &TrackMesh,
        p: &ParcelsView,
        out: &mut [Vec3],
        dt: f64,
        seed: u64,
        step: u64,
    ) {
        match self {
            Isotropy::Stochastic(s) => s.apply(method, a, mesh, p, out, dt, seed, step),
        }
    }
}
