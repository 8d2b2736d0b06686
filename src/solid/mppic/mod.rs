//! PLACEHOLDER of the solid branch so that it compiles before the mppic helper's MPPIC models
//! are merged: the mppic helper owns this directory and its version replaces this file at merge.
//! It offers exactly the agreed interface; a case that switches an MPPIC model on is refused
//! with an error saying that this build has no MPPIC models (never a silent no-op).

use crate::foam::mesh_io::Vec3;
use crate::foam::{Dict, FoamError, Result};
use crate::mesh::locate::Tet;
use crate::mesh::track::TrackMesh;
use std::time::Duration;

/// The parcels as the MPPIC models see them.
pub struct ParcelsView<'a> {
    pub position: &'a [Vec3],
    pub tet: &'a [Tet],
    pub velocity: &'a [Vec3],
    pub d: &'a [f64],
    pub rho: &'a [f64],
    pub n_particle: &'a [f64],
}

/// The MPPIC models of a cloud. This placeholder cannot be constructed.
pub struct Mppic {
    never: std::convert::Infallible,
}

impl Mppic {
    /// None when packingModel, dampingModel and isotropyModel are all `none` (or absent).
    pub fn from_dict(cloud_properties: &Dict, _mesh: &TrackMesh) -> Result<Option<Mppic>> {
        let sm = cloud_properties.sub_dict("subModels")?;
        for key in ["packingModel", "dampingModel", "isotropyModel"] {
            if sm.contains(key) {
                let v = sm.value(key)?;
                if v.as_text().ok() != Some("none") {
                    return Err(FoamError::at_key(
                        &v.loc,
                        key,
                        "this build of the solid branch does not include the MPPIC models yet \
                         (src/solid/mppic is merged from the mppic branch); valid here: none",
                    ));
                }
            }
        }
        Ok(None)
    }
    pub fn update_averages(&mut self, _mesh: &TrackMesh, _p: &ParcelsView) {
        match self.never {}
    }
    pub fn damping_correction(
        &mut self,
        _mesh: &TrackMesh,
        _p: &ParcelsView,
        _dt: f64,
        _u_corr: &mut [Vec3],
    ) -> bool {
        match self.never {}
    }
    pub fn packing_correction(
        &mut self,
        _mesh: &TrackMesh,
        _p: &ParcelsView,
        _dt: f64,
        _u_corr: &mut [Vec3],
    ) -> bool {
        match self.never {}
    }
    pub fn isotropy(
        &mut self,
        _mesh: &TrackMesh,
        _p: &ParcelsView,
        _velocity_out: &mut [Vec3],
        _dt: f64,
        _seed: u64,
        _step: u64,
    ) -> bool {
        match self.never {}
    }
    pub fn alpha(&self) -> &[f64] {
        match self.never {}
    }
    pub fn timings(&self) -> Vec<(&'static str, Duration)> {
        match self.never {}
    }
}
