//! Packing models (`packingModel none | explicit | implicit;`, OpenFOAM `PackingModels`): the
//! correction velocity that keeps the volume fraction below close packing.

pub mod explicit;
pub mod implicit;

use super::Inputs;
use crate::config::cloud::mppic::PackingCoeffs;
use crate::foam::mesh_io::Vec3;
use crate::mesh::track::TrackMesh;

#[derive(Clone, Debug)]
pub enum Packing {
    Explicit(explicit::Explicit),
    Implicit(Box<implicit::Implicit>),
}

impl Packing {
    /// The model's working state on the mesh.
    pub fn new(c: &PackingCoeffs, mesh: &TrackMesh) -> Packing {
        match c {
            PackingCoeffs::Explicit(c) => Packing::Explicit(explicit::Explicit::new(c)),
            PackingCoeffs::Implicit(c) => {
                Packing::Implicit(Box::new(implicit::Implicit::new(c, mesh)))
            }
        }
    }

    pub fn describe(&self) -> String {
        match self {
            Packing::Explicit(e) => format!(
                "explicit ({}, correctionLimitingMethod {})",
                e.coeffs.stress.name(),
                e.coeffs.limiter.name()
            ),
            Packing::Implicit(i) => format!("implicit ({})", i.coeffs.stress.name()),
        }
    }

    /// Close packing of the particle stress model.
    pub fn alpha_packed(&self) -> f64 {
        match self {
            Packing::Explicit(e) => e.coeffs.stress.alpha_packed(),
            Packing::Implicit(i) => i.coeffs.stress.alpha_packed(),
        }
    }

    pub fn needs_usqr(&self) -> bool {
        match self {
            Packing::Explicit(e) => e.coeffs.stress.needs_usqr(),
            Packing::Implicit(i) => i.coeffs.stress.needs_usqr(),
        }
    }

    /// Whether the correction reads the density average (the implicit model always; the
    /// explicit one through the particle stress).
    pub fn needs_rho(&self) -> bool {
        match self {
            Packing::Explicit(e) => e.coeffs.stress.needs_rho(),
            Packing::Implicit(_) => true,
        }
    }

    /// The correction velocities into `out`; `gravity` (m/s2, carrier density kg/m3) for the
    /// implicit model's `applyGravity`.
    pub fn correct(&mut self, x: &Inputs, dt: f64, gravity: Option<(Vec3, f64)>, out: &mut [Vec3]) {
        match self {
            Packing::Explicit(e) => e.correct(x, dt, out),
            Packing::Implicit(i) => i.correct(x, dt, gravity, out),
        }
    }
}
