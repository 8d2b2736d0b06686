//! Coupled (translational cyclic) patches as checkMesh couples them: the partner of each face,
//! the translation between the halves, which faces count in statistics, and the coupled point
//! mismatch.

use super::{GREAT, SMALL};
use crate::foam::mesh_io::{Patch, PolyMesh, Vec3};
use crate::mesh::geometry::{dot, mag, MeshGeometry, VSMALL};

/// A coupled (cyclic) patch pairing: for each face of the patch, the face on the neighbour patch
/// and the translation that carries the neighbour side onto this one.
pub(super) struct Coupling {
    /// Per boundary face (index `face - n_internal`): the coupled face, if any.
    pub(super) partner: Vec<Option<u32>>,
    /// Per boundary face: translation from the partner side to this side.
    pub(super) shift: Vec<Vec3>,
    /// Per patch: coupled and the owner side (OpenFOAM's `owner()`: the first of the pair).
    pub(super) coupled: Vec<bool>,
    pub(super) owner_side: Vec<bool>,
    pub(super) notes: Vec<String>,
}

pub(super) fn coupling(mesh: &PolyMesh, geo: &MeshGeometry) -> Coupling {
    let n_int = mesh.n_internal_faces();
    let nb = mesh.n_faces() - n_int;
    let mut c = Coupling {
        partner: vec![None; nb],
        shift: vec![Vec3::zeros(); nb],
        coupled: vec![false; mesh.patches.len()],
        owner_side: vec![false; mesh.patches.len()],
        notes: Vec::new(),
    };
    for (pi, p) in mesh.patches.iter().enumerate() {
        if p.patch_type != "cyclic" {
            if matches!(
                p.patch_type.as_str(),
                "cyclicAMI" | "processor" | "cyclicACMI"
            ) {
                c.notes.push(format!(
                    "patch {} ({}) is treated as a plain boundary patch",
                    p.name, p.patch_type
                ));
            }
            continue;
        }
        let Some(nbr_name) = &p.neighbour_patch else {
            continue;
        };
        let Some(ni) = mesh.patches.iter().position(|q| &q.name == nbr_name) else {
            c.notes.push(format!(
                "cyclic patch {}: neighbourPatch {} does not exist; treated as a plain boundary",
                p.name, nbr_name
            ));
            continue;
        };
        let q = &mesh.patches[ni];
        if q.n_faces != p.n_faces {
            c.notes.push(format!(
                "cyclic patch {} has {} faces but its neighbour {} has {}; treated as plain boundaries",
                p.name, p.n_faces, q.name, q.n_faces
            ));
            continue;
        }
        // A translation: the normals are opposite and the separation is the same for all faces.
        let mut translational = true;
        for i in 0..p.n_faces {
            let (f, g) = (p.start_face + i, q.start_face + i);
            let (af, ag) = (&geo.face_areas[f], &geo.face_areas[g]);
            let (mf, mg) = (mag(af), mag(ag));
            if mf < VSMALL || mg < VSMALL || dot(af, ag) / (mf * mg) > -1.0 + 1.0e-6 {
                translational = false;
                break;
            }
        }
        if !translational {
            c.notes.push(format!(
                "cyclic patch {} is not a pure translation; treated as a plain boundary",
                p.name
            ));
            continue;
        }
        c.coupled[pi] = true;
        c.owner_side[pi] = pi < ni;
        let sep = separation(mesh, geo, p, q);
        for i in 0..p.n_faces {
            let (f, g) = (p.start_face + i, q.start_face + i);
            c.partner[f - n_int] = Some(g as u32);
            // transformPosition on this side subtracts the separation.
            let s = match sep.len() {
                0 => Vec3::zeros(),
                1 => sep[0],
                _ => sep[i],
            };
            c.shift[f - n_int] = -s;
        }
    }
    c
}

/// `coupledPolyPatch::calcFaceTol`: a typical size of each face of a patch.
fn face_tolerances(mesh: &PolyMesh, geo: &MeshGeometry, p: &Patch) -> Vec<f64> {
    (p.start_face..p.start_face + p.n_faces)
        .map(|f| {
            let cc = geo.face_centres[f];
            let mut max_len_sqr = -GREAT;
            let mut max_cmpt = -GREAT;
            for &pt in mesh.faces.get(f) {
                let x = mesh.points[pt as usize];
                let d = x - cc;
                max_len_sqr = max_len_sqr.max(d.x * d.x + d.y * d.y + d.z * d.z);
                max_cmpt = max_cmpt.max(x.x.abs().max(x.y.abs()).max(x.z.abs()));
            }
            SMALL.max((SMALL * max_cmpt).max(max_len_sqr.sqrt()))
        })
        .collect()
}

/// The separation of a translational cyclic patch `p` from its neighbour `q`, as
/// `coupledPolyPatch::calcTransformTensors` computes it: `(n & (Cr - Cf))*n` per face, collapsed
/// to one vector when all agree within the match tolerance, and to none when that one is smaller
/// than the tolerance (collocated halves).
fn separation(mesh: &PolyMesh, geo: &MeshGeometry, p: &Patch, q: &Patch) -> Vec<Vec3> {
    let match_tol = p
        .extra
        .iter()
        .find(|(k, _)| k == "matchTolerance")
        .and_then(|(_, v)| v.parse::<f64>().ok())
        .unwrap_or(1.0e-4);
    let tols: Vec<f64> = face_tolerances(mesh, geo, p)
        .into_iter()
        .map(|t| match_tol * t)
        .collect();
    let mut sep: Vec<Vec3> = (0..p.n_faces)
        .map(|i| {
            let (f, g) = (p.start_face + i, q.start_face + i);
            let a = &geo.face_areas[f];
            let m = mag(a);
            let n = Vec3::new(a.x / m, a.y / m, a.z / m);
            let d = dot(&n, &(geo.face_centres[g] - geo.face_centres[f]));
            Vec3::new(d * n.x, d * n.y, d * n.z)
        })
        .collect();
    if sep.is_empty() {
        return sep;
    }
    let same = sep.iter().zip(&tols).all(|(s, t)| {
        let d = s - sep[0];
        d.x * d.x + d.y * d.y + d.z * d.z <= t * t
    });
    if same {
        sep.truncate(1);
        if mag(&sep[0]) < tols[0] {
            sep.clear();
        }
    }
    sep
}

/// Whether face `f` counts in statistics: internal faces and the owner side of coupled faces
/// (`syncTools::getInternalOrMasterFaces`); with `all_boundary`, uncoupled boundary faces too
/// (`syncTools::getMasterFaces`).
pub(super) fn is_master_face(
    mesh: &PolyMesh,
    cpl: &Coupling,
    f: usize,
    all_boundary: bool,
) -> bool {
    let n_int = mesh.n_internal_faces();
    if f < n_int {
        return true;
    }
    let pi = mesh
        .patches
        .iter()
        .position(|p| f >= p.start_face && f < p.start_face + p.n_faces);
    match pi {
        Some(pi) if cpl.coupled[pi] => cpl.owner_side[pi],
        _ => all_boundary,
    }
}

/// Cell centre across a face: the neighbour cell (internal faces) or the coupled cell carried
/// onto this side.
pub(super) fn neighbour_centre(
    mesh: &PolyMesh,
    geo: &MeshGeometry,
    cpl: &Coupling,
    f: usize,
) -> Option<Vec3> {
    let n_int = mesh.n_internal_faces();
    if f < n_int {
        return Some(geo.cell_centres[mesh.neighbour[f] as usize]);
    }
    let b = f - n_int;
    cpl.partner[b].map(|g| geo.cell_centres[mesh.owner[g as usize] as usize] + cpl.shift[b])
}

/// `checkCoupledPoints`: the average distance between the points of coupled faces (translated).
pub(super) fn coupled_point_mismatch(mesh: &PolyMesh, cpl: &Coupling) -> f64 {
    let n_int = mesh.n_internal_faces();
    let mut sum = 0.0;
    let mut n = 0usize;
    for (pi, pa) in mesh.patches.iter().enumerate() {
        if !cpl.coupled[pi] || !cpl.owner_side[pi] {
            continue;
        }
        for f in pa.start_face..pa.start_face + pa.n_faces {
            let b = f - n_int;
            let Some(g) = cpl.partner[b] else { continue };
            let fv = mesh.faces.get(f);
            let gv = mesh.faces.get(g as usize);
            if fv.len() != gv.len() {
                continue;
            }
            // The partner's points in its order, matched to ours walked backwards from point 0.
            let m = fv.len();
            let mut fp = 0usize;
            for &q in gv {
                let p0 = mesh.points[fv[fp] as usize];
                let pq = mesh.points[q as usize] + cpl.shift[b];
                sum += mag(&(p0 - pq));
                n += 1;
                fp = (fp + m - 1) % m;
            }
        }
    }
    if n > 0 {
        sum / n as f64
    } else {
        0.0
    }
}
