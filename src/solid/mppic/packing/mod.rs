//! Packing models (`packingModel none | explicit | implicit;`, OpenFOAM `PackingModels`): the
//! correction velocity that keeps the volume fraction below close packing.

pub mod explicit;
pub mod implicit;

use super::averaging::Averaging;
use super::{Averages, ParcelsView};
use crate::foam::dict::Dict;
use crate::foam::error::Result;
use crate::foam::mesh_io::Vec3;
use crate::mesh::track::TrackMesh;

#[derive(Clone, Debug)]
pub enum Packing {
    Explicit(explicit::Explicit),
    Implicit(Box<implicit::Implicit>),
}

impl Packing {
    /// `model` is the (already checked) `packingModel` keyword, `d` its coefficients dictionary.
    pub fn from_dict(model: &str, d: &Dict, mesh: &TrackMesh) -> Result<Packing> {
        Ok(match model {
            "explicit" => Packing::Explicit(explicit::Explicit::from_dict(d)?),
            _ => Packing::Implicit(Box::new(implicit::Implicit::from_dict(d, mesh)?)),
        })
    }

    pub fn describe(&self) -> String {
        match self {
            Packing::Explicit(e) => format!(
                "explicit ({}, correctionLimitingMethod {})",
                e.stress.name(),
                e.limiter.name()
            ),
            Packing::Implicit(i) => format!("implicit ({})", i.stress.name()),
        }
    }

    /// Close packing of the particle stress model.
    pub fn alpha_packed(&self) -> f64 {
        match self {
            Packing::Explicit(e) => e.stress.alpha_packed(),
            Packing::Implicit(i) => i.stress.alpha_packed(),
        }
    }

    pub fn needs_usqr(&self) -> bool {
        match self {
            Packing::Explicit(e) => e.stress.needs_usqr(),
            Packing::Implicit(i) => i.stress.needs_usqr(),
        }
    }

    /// Whether the correction reads the density average (the implicit model always; the
    /// explicit one through the particle stress).
    pub fn needs_rho(&self) -> bool {
        match self {
            Packing::Explicit(e) => e.stress.needs_rho(),
            Packing::Implicit(_) => true,
        }
    }

    #[allow(clippy::too_many_arguments)]
    pub fn correct(
        &mut self,
        method: &Averaging,
        avg: &Averages,
        mesh: &TrackMesh,
        p: &ParcelsView,
        dt: f64,
        gravity: Option<(Vec3, f64)>,
        out: &mut [Vec3],
    ) {
        match self {
            Packing::Explicit(e) => e.correct(method, avg, mesh, p, dt, out),
            Packing::Implicit(i) => i.correct(method, avg, mesh, p, dt, gravity, out),
        }
    }
}
