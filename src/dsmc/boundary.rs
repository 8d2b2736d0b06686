//! The boundary data of the gas (`boundaryT`, `boundaryU` of the start time): the temperature
//! and velocity of the wall faces and the inflow/outflow faces (their patch values read by
//! [`crate::config::gas::boundary`]), and the inflow resolved on them.

use super::inflow::InflowFaces;
use crate::config::gas::boundary::patch_values;
use crate::config::gas::DsmcProperties;
use crate::foam::error::{FoamError, Result};
use crate::foam::field_io::VolField;
use crate::foam::mesh_io::Vec3;
use crate::mesh::boundary::PatchKind;
use crate::mesh::track::TrackMesh;
use std::path::Path;

/// Temperature and velocity of every boundary face of `wall` and `patch` patches (indexed by
/// boundary face, `face - nInternalFaces`), from `boundaryT` and `boundaryU`.
#[derive(Clone, Debug)]
pub struct BoundaryData {
    pub t: Vec<f64>,
    pub u: Vec<Vec3>,
    pub field_t: VolField,
    pub field_u: VolField,
    /// The inflow faces and their state ([`BoundaryData::with_inflow`]).
    pub inflow: InflowFaces,
}

impl BoundaryData {
    pub fn read(time_dir: &Path, mesh: &TrackMesh) -> Result<BoundaryData> {
        let pt = time_dir.join("boundaryT");
        let pu = time_dir.join("boundaryU");
        let ft = VolField::read(&pt)?;
        let fu = VolField::read(&pu)?;
        let n_int = mesh.mesh.n_internal_faces();
        let nb = mesh.mesh.n_faces() - n_int;
        let mut t = vec![0.0; nb];
        let mut u = vec![Vec3::zeros(); nb];
        for (pi, p) in mesh.mesh.patches.iter().enumerate() {
            let kind = &mesh.boundary.kinds[pi];
            if !matches!(kind, PatchKind::Wall | PatchKind::Outflow) {
                continue;
            }
            let vt = patch_values(&ft, &pt, &p.name, &p.in_groups, p.n_faces, 1)?;
            let vu = patch_values(&fu, &pu, &p.name, &p.in_groups, p.n_faces, 3)?;
            for i in 0..p.n_faces {
                let b = p.start_face + i - n_int;
                let ti = vt[i];
                if !(ti > 0.0 && ti.is_finite()) {
                    return Err(FoamError::file(
                        &pt,
                        format!(
                            "patch '{}': the boundary temperature must be positive, found {ti} \
                             (face {i})",
                            p.name
                        ),
                    ));
                }
                t[b] = ti;
                u[b] = Vec3::new(vu[3 * i], vu[3 * i + 1], vu[3 * i + 2]);
                // A wall can slide but not move through itself: re-emitted molecules would be
                // pushed back into it (diffuse walls add the wall velocity) and hit it for ever.
                if matches!(kind, PatchKind::Wall) {
                    let a = mesh.geom.face_areas[p.start_face + i];
                    let un = u[b].dot(&a) / a.norm();
                    if un.abs() > 1e-9 * u[b].norm().max(1.0) {
                        return Err(FoamError::file(
                            &pu,
                            format!(
                                "patch '{}' is a wall, but its velocity ({} {} {}) at face {i} \
                                 has a component {un:e} m/s along the face normal: a wall may \
                                 only slide (give it a tangential velocity, noSlip, or make the \
                                 patch a `patch` for inflow/outflow)",
                                p.name, u[b].x, u[b].y, u[b].z
                            ),
                        ));
                    }
                }
            }
        }
        Ok(BoundaryData {
            t,
            u,
            field_t: ft,
            field_u: fu,
            inflow: InflowFaces::default(),
        })
    }

    /// Resolve the inflow of `props` on the mesh (which faces inject, and their number
    /// densities, temperatures and velocities): errors for a patch that does not exist, profile
    /// lengths that do not match the patch, radii outside the table ...
    pub fn with_inflow(mut self, props: &DsmcProperties, mesh: &TrackMesh) -> Result<Self> {
        self.inflow = InflowFaces::new(&props.inflow, props.species.len(), mesh, &self.t, &self.u)?;
        Ok(self)
    }
}
