//! `averagingMethod basic` (OpenFOAM `AveragingMethods/Basic`): a parcel adds its value to its cell;
//! a field is piecewise constant (the cell value); its gradient is the finite-volume Gauss gradient
//! of the cell field with linear face interpolation and zero-gradient boundaries, as `fvc::grad`
//! with `Gauss linear` computes it.

use crate::foam::mesh_io::Vec3;
use crate::mesh::geometry::dot;
use crate::mesh::track::TrackMesh;

#[derive(Clone, Debug)]
pub struct Basic {
    pub measure: Vec<f64>,
    pub inv_measure: Vec<f64>,
    /// Linear interpolation weight of the owner for every internal face (OpenFOAM's
    /// `surfaceInterpolation::weights`: `|S.(C_n - x_f)| / (|S.(x_f - C_o)| + |S.(C_n - x_f)|)`).
    pub face_weight: Vec<f64>,
}

impl Basic {
    pub fn new(mesh: &TrackMesh) -> Basic {
        // Volumes of revolution in the axisymmetric mode (grain counts carry the radial weight).
        let measure = match &mesh.axi {
            Some(a) => a.cell_volumes.clone(),
            None => mesh.geom.cell_volumes.clone(),
        };
        let inv_measure = measure.iter().map(|v| 1.0 / v.max(1e-300)).collect();
        let g = &mesh.geom;
        let face_weight = (0..mesh.mesh.n_internal_faces())
            .map(|f| {
                let s = &g.face_areas[f];
                let o = mesh.mesh.owner[f] as usize;
                let n = mesh.mesh.neighbour[f] as usize;
                let d_own = dot(s, &(g.face_centres[f] - g.cell_centres[o])).abs();
                let d_nei = dot(s, &(g.cell_centres[n] - g.face_centres[f])).abs();
                d_nei / (d_own + d_nei).max(1e-300)
            })
            .collect();
        Basic {
            measure,
            inv_measure,
            face_weight,
        }
    }

    /// Gauss gradient of component `k` of the cell field `data`.
    pub fn gauss_grad<const K: usize>(
        &self,
        mesh: &TrackMesh,
        data: &[[f64; K]],
        k: usize,
        out: &mut Vec<Vec3>,
    ) {
        let n_cells = mesh.n_cells();
        out.clear();
        out.resize(n_cells, Vec3::zeros());
        let m = &mesh.mesh;
        let areas = &mesh.geom.face_areas;
        for f in 0..m.n_internal_faces() {
            let o = m.owner[f] as usize;
            let n = m.neighbour[f] as usize;
            let w = self.face_weight[f];
            let phi = w * data[o][k] + (1.0 - w) * data[n][k];
            out[o] += areas[f] * phi;
            out[n] -= areas[f] * phi;
        }
        for f in m.n_internal_faces()..m.n_faces() {
            let o = m.owner[f] as usize;
            out[o] += areas[f] * data[o][k];
        }
        for (g, im) in out.iter_mut().zip(&self.inv_measure) {
            *g *= *im;
        }
        // [solidaxi] Axisymmetric: the gradient in the meridional plane is the planar Gauss sum
        // over the planar cell volume (the averages are per volume of revolution, the geometry is not).
        if mesh.axi.is_some() {
            out.iter_mut()
                .zip(&self.measure)
                .zip(&mesh.geom.cell_volumes)
                .for_each(|((g, m), v)| *g *= m / v);
        }
    }
}
