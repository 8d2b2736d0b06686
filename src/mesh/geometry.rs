//! Face and cell geometry as OpenFOAM computes it (triangle and pyramid decomposition).
//!
//! The arithmetic follows OpenFOAM v1912's `primitiveMeshFaceCentresAndAreas` and
//! `primitiveMeshCellCentresAndVols` operation by operation (same decomposition, same order of
//! sums), so the results agree with OpenFOAM's to the last bit on the same mesh. The loops run in
//! parallel over faces and over cells; each result is computed by one thread in a fixed order, so
//! they are identical for any number of threads.

use super::topology::CellFaces;
use crate::foam::mesh_io::{PolyMesh, Vec3};
use rayon::prelude::*;

/// OpenFOAM's `VSMALL` and `ROOTVSMALL` for double precision.
pub const VSMALL: f64 = 1.0e-300;
pub const ROOTVSMALL: f64 = 1.0e-150;

/// Face centres, face area vectors (magnitude = area, direction = normal pointing out of the
/// owner cell), cell centres and cell volumes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshGeometry {
    pub face_centres: Vec<Vec3>,
    pub face_areas: Vec<Vec3>,
    pub cell_centres: Vec<Vec3>,
    pub cell_volumes: Vec<f64>,
}

/// `a & b` in OpenFOAM: `a.x*b.x + a.y*b.y + a.z*b.z`, summed left to right.
#[inline]
pub fn dot(a: &Vec3, b: &Vec3) -> f64 {
    a.x * b.x + a.y * b.y + a.z * b.z
}

/// `a ^ b` in OpenFOAM.
#[inline]
pub fn cross(a: &Vec3, b: &Vec3) -> Vec3 {
    Vec3::new(
        a.y * b.z - a.z * b.y,
        a.z * b.x - a.x * b.z,
        a.x * b.y - a.y * b.x,
    )
}

/// `mag(v)` in OpenFOAM: `sqrt(x*x + y*y + z*z)`.
#[inline]
pub fn mag(v: &Vec3) -> f64 {
    (v.x * v.x + v.y * v.y + v.z * v.z).sqrt()
}

/// Two unit tangents of the plane normal to the unit vector `n`: (`t1`, `n x t1`).
///
/// Here rather than in `math.rs`: it is vector geometry on the mesh's `Vec3`, built from [`cross`],
/// used for wall frames and inflow axes, not a special function of a real variable.
#[inline]
pub fn tangents(n: &Vec3) -> (Vec3, Vec3) {
    let a = if n.x.abs() < 0.6 {
        Vec3::new(1.0, 0.0, 0.0)
    } else if n.y.abs() < 0.6 {
        Vec3::new(0.0, 1.0, 0.0)
    } else {
        Vec3::new(0.0, 0.0, 1.0)
    };
    let t1 = cross(n, &a);
    let t1 = t1 / t1.norm();
    let t2 = cross(n, &t1);
    (t1, t2)
}

#[inline]
fn scale(s: f64, v: &Vec3) -> Vec3 {
    Vec3::new(s * v.x, s * v.y, s * v.z)
}

#[inline]
fn div(v: &Vec3, s: f64) -> Vec3 {
    Vec3::new(v.x / s, v.y / s, v.z / s)
}

/// Centre and area vector of one face (`primitiveMeshFaceCentresAndAreas`).
pub fn face_centre_and_area(points: &[Vec3], f: &[u32]) -> (Vec3, Vec3) {
    let p = |i: usize| &points[f[i] as usize];
    let n = f.len();
    if n == 3 {
        let c = scale(1.0 / 3.0, &(p(0) + p(1) + p(2)));
        let a = scale(0.5, &cross(&(p(1) - p(0)), &(p(2) - p(0))));
        return (c, a);
    }
    let mut f_centre = *p(0);
    for i in 1..n {
        f_centre += p(i);
    }
    f_centre = div(&f_centre, n as f64);

    let mut sum_n = Vec3::zeros();
    let mut sum_a = 0.0;
    let mut sum_ac = Vec3::zeros();
    for i in 0..n {
        let this = p(i);
        let next = p((i + 1) % n);
        let c = this + next + f_centre;
        let nv = cross(&(next - this), &(f_centre - this));
        let a = mag(&nv);
        sum_n += nv;
        sum_a += a;
        sum_ac += scale(a, &c);
    }
    if sum_a < ROOTVSMALL {
        (f_centre, Vec3::zeros())
    } else {
        (div(&scale(1.0 / 3.0, &sum_ac), sum_a), scale(0.5, &sum_n))
    }
}

impl MeshGeometry {
    pub fn new(mesh: &PolyMesh) -> Self {
        let cells = CellFaces::new(mesh);
        Self::with_cells(mesh, &cells)
    }

    /// As [`MeshGeometry::new`] with the cell-to-face addressing already built.
    pub fn with_cells(mesh: &PolyMesh, cells: &CellFaces) -> Self {
        let (face_centres, face_areas): (Vec<Vec3>, Vec<Vec3>) = (0..mesh.n_faces())
            .into_par_iter()
            .map(|i| face_centre_and_area(&mesh.points, mesh.faces.get(i)))
            .unzip();
        let (cell_centres, cell_volumes) =
            cell_centres_and_volumes(mesh, cells, &face_centres, &face_areas);
        MeshGeometry {
            face_centres,
            face_areas,
            cell_centres,
            cell_volumes,
        }
    }
}

/// Cell centres and volumes (`primitiveMeshCellCentresAndVols`): pyramids from each face to the
/// estimated centre (the average of the face centres).
pub fn cell_centres_and_volumes(
    mesh: &PolyMesh,
    cells: &CellFaces,
    face_centres: &[Vec3],
    face_areas: &[Vec3],
) -> (Vec<Vec3>, Vec<f64>) {
    let owner = &mesh.owner;
    (0..cells.len())
        .into_par_iter()
        .map(|c| {
            let faces = cells.get(c);
            // cEst: the sum over owned faces then neighbour faces, in face order (as OpenFOAM's
            // two loops over owner and neighbour add them), divided by the count.
            let mut c_est = Vec3::zeros();
            for &f in faces {
                c_est += face_centres[f as usize];
            }
            let c_est = div(&c_est, faces.len() as f64);
            let mut ctr = Vec3::zeros();
            let mut vol = 0.0;
            for &f in faces {
                let f = f as usize;
                let fc = &face_centres[f];
                let pyr3_vol = if owner[f] as usize == c {
                    dot(&face_areas[f], &(fc - c_est))
                } else {
                    dot(&face_areas[f], &(c_est - fc))
                };
                let pc = scale(3.0 / 4.0, fc) + scale(1.0 / 4.0, &c_est);
                ctr += scale(pyr3_vol, &pc);
                vol += pyr3_vol;
            }
            let ctr = if vol.abs() > VSMALL {
                div(&ctr, vol)
            } else {
                c_est
            };
            (ctr, vol * (1.0 / 3.0))
        })
        .unzip()
}
