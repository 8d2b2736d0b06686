//! The geometry checks: valid directions and wedges, edge alignment, cell closedness, face
//! orthogonality, skewness and pyramids.

use super::coupling::{neighbour_centre, Coupling};
use super::{SMALL, VGREAT};
use crate::foam::mesh_io::{CellFaces, Patch, PolyMesh, Vec3};
use crate::mesh::geometry::{cross, dot, mag, MeshGeometry, ROOTVSMALL, VSMALL};
use rayon::prelude::*;
use std::collections::HashSet;

/// Per-patch data of a wedge patch (`wedgePolyPatch::calcGeometry`).
pub(super) struct Wedge {
    pub(super) n: Vec3,
    pub(super) centre_normal: Vec3,
    pub(super) cos_angle: f64,
    pub(super) axis: Vec3,
}

fn sign(x: f64) -> f64 {
    if x >= 0.0 {
        1.0
    } else {
        -1.0
    }
}

pub(super) fn wedge_geometry(p: &Patch, geo: &MeshGeometry) -> Option<Wedge> {
    if p.n_faces == 0 {
        return None;
    }
    let mut sum = Vec3::zeros();
    for f in p.start_face..p.start_face + p.n_faces {
        let a = &geo.face_areas[f];
        let m = mag(a);
        sum += Vec3::new(a.x / m, a.y / m, a.z / m);
    }
    let k = p.n_faces as f64;
    let n = Vec3::new(sum.x / k, sum.y / k, sum.z / k);
    let cn = Vec3::new(
        sign(n.x) * (n.x.abs().max(0.5) - 0.5),
        sign(n.y) * (n.y.abs().max(0.5) - 0.5),
        sign(n.z) * (n.z.abs().max(0.5) - 0.5),
    );
    let m = mag(&cn);
    if m < VSMALL {
        return None;
    }
    let cn = Vec3::new(cn.x / m, cn.y / m, cn.z / m);
    let cos_angle = dot(&cn, &n);
    let axis = cross(&cn, &n);
    let ma = mag(&axis);
    let axis = if ma > 0.0 {
        Vec3::new(axis.x / ma, axis.y / ma, axis.z / ma)
    } else {
        axis
    };
    Some(Wedge {
        n,
        centre_normal: cn,
        cos_angle,
        axis,
    })
}

/// The first point of a wedge patch farther than `sqrt(SMALL)` from the plane through its first
/// point with the wedge's normal, and that distance (`checkWedges`' planarity test).
pub(super) fn wedge_plane_error(mesh: &PolyMesh, pa: &Patch, w: &Wedge) -> Option<(Vec3, f64)> {
    let p0 = mesh.points[mesh.faces.get(pa.start_face)[0] as usize];
    for f in pa.start_face..pa.start_face + pa.n_faces {
        for &pt in mesh.faces.get(f) {
            let x = mesh.points[pt as usize];
            let d = dot(&(x - p0), &w.n).abs();
            if d > SMALL.sqrt() {
                return Some((x, d));
            }
        }
    }
    None
}

/// `polyMesh::calcDirections`: solution directions (empty patches removed) and geometric
/// directions (wedge directions removed too); `1` valid, `-1` not.
pub(super) fn directions(mesh: &PolyMesh, geo: &MeshGeometry) -> ([i32; 3], [i32; 3]) {
    let mut empty_dir = Vec3::zeros();
    let mut n_empty = 0;
    let mut wedge_dir = Vec3::zeros();
    let mut n_wedge = 0;
    for p in &mesh.patches {
        if p.n_faces == 0 {
            continue;
        }
        if p.patch_type == "empty" {
            n_empty += 1;
            let mut s = Vec3::zeros();
            for f in p.start_face..p.start_face + p.n_faces {
                let a = &geo.face_areas[f];
                s += Vec3::new(a.x.abs(), a.y.abs(), a.z.abs());
            }
            empty_dir += s;
        } else if p.patch_type == "wedge" {
            if let Some(w) = wedge_geometry(p, geo) {
                n_wedge += 1;
                let c = &w.centre_normal;
                wedge_dir += Vec3::new(c.x.abs(), c.y.abs(), c.z.abs());
            }
        }
    }
    let mut sol = [1; 3];
    if n_empty > 0 {
        let m = mag(&empty_dir);
        for (k, s) in sol.iter_mut().enumerate() {
            *s = if empty_dir[k] / m > 1e-6 { -1 } else { 1 };
        }
    }
    let mut geom = sol;
    if n_wedge > 0 {
        let m = mag(&wedge_dir);
        for (k, g) in geom.iter_mut().enumerate() {
            *g = if wedge_dir[k] / m > 1e-6 { -1 } else { 1 };
        }
    }
    (sol, geom)
}

/// Edges not aligned with or perpendicular to the valid directions (`checkEdgeAlignment`,
/// `checkWedges`); `skip` holds edges that are never errors (on wedge patches).
pub(super) fn misaligned_edges(
    mesh: &PolyMesh,
    dirs: [i32; 3],
    skip: &HashSet<(u32, u32)>,
) -> usize {
    let mut errors: HashSet<(u32, u32)> = HashSet::new();
    for f in mesh.faces.iter() {
        let n = f.len();
        for i in 0..n {
            let (p0, p1) = (f[i], f[(i + 1) % n]);
            if p0 >= p1 {
                continue;
            }
            let d = mesh.points[p1 as usize] - mesh.points[p0 as usize];
            let m = mag(&d);
            if m <= ROOTVSMALL {
                continue;
            }
            let d = Vec3::new(d.x / m, d.y / m, d.z / m);
            let (mut n_empty, mut n_non_empty) = (0, 0);
            for k in 0..3 {
                if d[k].abs() > 1e-6 {
                    if dirs[k] == 0 {
                        n_empty += 1;
                    } else {
                        n_non_empty += 1;
                    }
                }
            }
            let bad = (n_empty == 1 && n_non_empty > 0) || n_empty > 1;
            if bad && !skip.contains(&(p0, p1)) {
                errors.insert((p0, p1));
            }
        }
    }
    errors.len()
}

/// `primitiveMeshTools::cellClosedness`: per-cell openness and aspect ratio.
pub(super) fn closedness(
    mesh: &PolyMesh,
    cells: &CellFaces,
    geo: &MeshGeometry,
    geometric_d: [i32; 3],
) -> (Vec<f64>, Vec<f64>) {
    let n_dims = geometric_d.iter().filter(|&&d| d == 1).count();
    (0..cells.len())
        .into_par_iter()
        .map(|c| {
            let mut sum = Vec3::zeros();
            let mut sum_mag = Vec3::zeros();
            for &f in cells.get(c) {
                let a = &geo.face_areas[f as usize];
                if mesh.owner[f as usize] as usize == c {
                    sum += a;
                } else {
                    sum -= a;
                }
                sum_mag += Vec3::new(a.x.abs(), a.y.abs(), a.z.abs());
            }
            let mut openness: f64 = 0.0;
            for k in 0..3 {
                openness = openness.max(sum[k].abs() / (sum_mag[k] + ROOTVSMALL));
            }
            let mut min_c = VGREAT;
            let mut max_c = -VGREAT;
            for k in 0..3 {
                if geometric_d[k] == 1 {
                    min_c = min_c.min(sum_mag[k]);
                    max_c = max_c.max(sum_mag[k]);
                }
            }
            let mut aspect = max_c / (min_c + ROOTVSMALL);
            if n_dims == 3 {
                let v = ROOTVSMALL.max(geo.cell_volumes[c]);
                aspect =
                    aspect.max(1.0 / 6.0 * (sum_mag.x + sum_mag.y + sum_mag.z) / v.powf(2.0 / 3.0));
            }
            (openness, aspect)
        })
        .unzip()
}

/// `polyMeshTools::faceOrthogonality` (1 for uncoupled boundary faces).
pub(super) fn orthogonality(mesh: &PolyMesh, geo: &MeshGeometry, cpl: &Coupling) -> Vec<f64> {
    (0..mesh.n_faces())
        .into_par_iter()
        .map(|f| match neighbour_centre(mesh, geo, cpl, f) {
            Some(nc) => {
                let d = nc - geo.cell_centres[mesh.owner[f] as usize];
                let s = &geo.face_areas[f];
                dot(&d, s) / (mag(&d) * mag(s) + ROOTVSMALL)
            }
            None => 1.0,
        })
        .collect()
}

/// `primitiveMeshTools::faceSkewness` / `boundaryFaceSkewness` for every face.
pub(super) fn skewness(mesh: &PolyMesh, geo: &MeshGeometry, cpl: &Coupling) -> Vec<f64> {
    (0..mesh.n_faces())
        .into_par_iter()
        .map(|f| {
            let own_cc = geo.cell_centres[mesh.owner[f] as usize];
            let fc = geo.face_centres[f];
            let sf = geo.face_areas[f];
            let cpf = fc - own_cc;
            let (d, fd0) = match neighbour_centre(mesh, geo, cpl, f) {
                Some(nc) => {
                    let d = nc - own_cc;
                    (d, 0.2 * mag(&d) + ROOTVSMALL)
                }
                None => {
                    let m = mag(&sf) + ROOTVSMALL;
                    let normal = Vec3::new(sf.x / m, sf.y / m, sf.z / m);
                    let k = dot(&normal, &cpf);
                    let d = Vec3::new(normal.x * k, normal.y * k, normal.z * k);
                    (d, 0.4 * mag(&d) + ROOTVSMALL)
                }
            };
            let r = dot(&sf, &cpf) / (dot(&sf, &d) + ROOTVSMALL);
            let sv = cpf - Vec3::new(r * d.x, r * d.y, r * d.z);
            let msv = mag(&sv) + ROOTVSMALL;
            let sv_hat = Vec3::new(sv.x / msv, sv.y / msv, sv.z / msv);
            let mut fd = fd0;
            for &pt in mesh.faces.get(f) {
                fd = fd.max(dot(&sv_hat, &(mesh.points[pt as usize] - fc)).abs());
            }
            mag(&sv) / fd
        })
        .collect()
}

/// `checkFacePyramids` with `minPyrVol = -SMALL`: pyramids from each face to its owner's (and
/// neighbour's) centre must have positive volume.
pub(super) fn face_pyramid_errors(mesh: &PolyMesh, geo: &MeshGeometry) -> usize {
    let n_int = mesh.n_internal_faces();
    (0..mesh.n_faces())
        .into_par_iter()
        .map(|f| {
            let (fc, a) = face_centre_and_normal_of_face(mesh, f);
            let own = geo.cell_centres[mesh.owner[f] as usize];
            let mut n = 0;
            let own_vol = -(1.0 / 3.0) * dot(&a, &(own - fc));
            if own_vol < -SMALL {
                n += 1;
            }
            if f < n_int {
                let nei = geo.cell_centres[mesh.neighbour[f] as usize];
                let nei_vol = (1.0 / 3.0) * dot(&a, &(nei - fc));
                if nei_vol < -SMALL {
                    n += 1;
                }
            }
            n
        })
        .sum()
}

/// `face::centre` and `face::areaNormal` (the pyramid base used by checkFacePyramids).
fn face_centre_and_normal_of_face(mesh: &PolyMesh, f: usize) -> (Vec3, Vec3) {
    let fv = mesh.faces.get(f);
    let pts = &mesh.points;
    let n = fv.len();
    let p = |i: usize| pts[fv[i] as usize];
    if n == 3 {
        let c = (p(0) + p(1) + p(2)) * (1.0 / 3.0);
        let a = cross(&(p(1) - p(0)), &(p(2) - p(0))) * 0.5;
        return (c, a);
    }
    let mut cp = Vec3::zeros();
    for i in 0..n {
        cp += p(i);
    }
    cp /= n as f64;
    let mut sum_a = 0.0;
    let mut sum_ac = Vec3::zeros();
    let mut sum_n = Vec3::zeros();
    for i in 0..n {
        let next = p((i + 1) % n);
        let ttc = p(i) + next + cp;
        let tn = cross(&(p(i) - cp), &(next - cp));
        let ta = mag(&tn);
        sum_a += ta;
        sum_ac += ttc * ta;
        sum_n += tn;
    }
    let c = if sum_a > VSMALL {
        sum_ac / (3.0 * sum_a)
    } else {
        cp
    };
    (c, sum_n * 0.5)
}
