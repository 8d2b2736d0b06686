//! Face order of cyclic patches as `polyTopoChange` leaves it after Debian's blockMesh
//! ("Detected cyclic patches; ordering boundary faces"): the faces of the second patch of each
//! cyclic pair are put in the order of their partners on the first patch, and each face is
//! rotated so that its first point matches the partner's first point (`cyclicPolyPatch::order`).

use super::spec::{face_centre_area, BlockMeshSpec};
use crate::foam::error::{FoamError, Result};
use crate::foam::mesh_io::{Faces, Patch, PolyMesh, Vec3};
use nalgebra::Matrix3;

const SMALL: f64 = 1.0e-15;

fn extra<'a>(p: &'a Patch, key: &str) -> Option<&'a str> {
    p.extra
        .iter()
        .find(|(k, _)| k == key)
        .map(|(_, v)| v.as_str())
}

fn parse_vec(s: &str) -> Option<Vec3> {
    let v: Vec<f64> = s
        .trim_matches(|c| c == '(' || c == ')')
        .split_whitespace()
        .map(|x| x.parse().ok())
        .collect::<Option<Vec<f64>>>()?;
    (v.len() == 3).then(|| Vec3::new(v[0], v[1], v[2]))
}

/// OpenFOAM's `rotationTensor(n1, n2)`: the rotation taking unit vector n1 onto n2.
fn rotation_tensor(n1: &Vec3, n2: &Vec3) -> Matrix3<f64> {
    let s = n1.dot(n2);
    let n3 = n1.cross(n2);
    let m = n3.norm_squared();
    if m > SMALL {
        Matrix3::identity() * s
            + (1.0 - s) * (n3 * n3.transpose()) / m
            + (n2 * n1.transpose() - n1 * n2.transpose())
    } else if s < 0.0 {
        Matrix3::identity() + 2.0 * n1 * n2.transpose()
    } else {
        Matrix3::identity()
    }
}

/// Order the faces of the second patch of every cyclic pair (see the module notes).
pub fn order_cyclic_faces(mesh: &mut PolyMesh, spec: &BlockMeshSpec) -> Result<()> {
    for pi in 0..mesh.patches.len() {
        order_pair(mesh, spec, pi)?;
    }
    Ok(())
}

/// The two halves of a cyclic pair: `s0` the first face of the owner side (`q`), `s1` of the
/// side being ordered (`p`), `n` faces each.
struct Pair {
    s0: usize,
    s1: usize,
    n: usize,
    tol_factor: f64,
}

/// The face centres of both halves, and the first point of each face of the owner side, the
/// owner side's carried onto the other side by the patch transform.
struct Halves {
    half0: Vec<Vec3>,
    half1: Vec<Vec3>,
    anchors0: Vec<Vec3>,
    /// Centre and area vector of each face of each half.
    ca0: Vec<(Vec3, Vec3)>,
    ca1: Vec<(Vec3, Vec3)>,
}

fn face_points(mesh: &PolyMesh, f: usize) -> Vec<Vec3> {
    mesh.faces
        .get(f)
        .iter()
        .map(|&l| mesh.points[l as usize])
        .collect()
}

/// Order patch `pi` if it is the second (neighbour) side of a cyclic pair.
fn order_pair(mesh: &mut PolyMesh, spec: &BlockMeshSpec, pi: usize) -> Result<()> {
    let p = &mesh.patches[pi];
    if p.patch_type != "cyclic" {
        return Ok(());
    }
    let nbr_name = match &p.neighbour_patch {
        Some(n) => n.clone(),
        None => return Ok(()),
    };
    let ni = mesh
        .patches
        .iter()
        .position(|q| q.name == nbr_name)
        .ok_or_else(|| {
            FoamError::at_key(
                &spec.loc,
                "neighbourPatch",
                format!(
                    "cyclic patch '{}': neighbourPatch '{nbr_name}' does not exist",
                    p.name
                ),
            )
        })?;
    if pi < ni {
        return Ok(()); // owner side: unchanged
    }
    let transform = extra(p, "transform").unwrap_or("unknown").to_string();
    if transform == "noOrdering" {
        return Ok(());
    }
    let tol_factor: f64 = extra(p, "matchTolerance")
        .and_then(|s| s.parse().ok())
        .unwrap_or(1e-4);
    let q = &mesh.patches[ni];
    if q.n_faces != p.n_faces {
        return Err(FoamError::at_key(
            &spec.loc,
            "neighbourPatch",
            format!(
                "cyclic patches '{}' ({} faces) and '{}' ({} faces) differ in size",
                q.name, q.n_faces, p.name, p.n_faces
            ),
        ));
    }
    if p.n_faces == 0 {
        return Ok(());
    }
    let pair = Pair {
        s0: q.start_face,
        s1: p.start_face,
        n: p.n_faces,
        tol_factor,
    };
    let mut h = halves(mesh, &pair);
    match transform.as_str() {
        "translational" => {
            let sep = extra(p, "separationVector")
                .and_then(parse_vec)
                .unwrap_or_default();
            for x in h.half0.iter_mut().chain(h.anchors0.iter_mut()) {
                *x -= sep;
            }
        }
        "rotational" => rotate_first_half(p, &mut h),
        _ => align_first_half(mesh, &pair, &mut h),
    }
    let tols = face_tolerances(mesh, &pair, &h.half1);
    // OpenFOAM reports "Cannot match vectors to faces on both sides of patch" and leaves the
    // faces as they are
    let Some(face_map) = match_centres(&h.half0, &h.half1, &tols) else {
        return Ok(());
    };
    let mut seen = vec![false; pair.n];
    for &m in &face_map {
        if seen[m] {
            return Err(FoamError::at_key(
                &spec.loc,
                "boundary",
                format!(
                    "cyclic patches '{}' and '{}': faces do not match one to one",
                    q.name, p.name
                ),
            ));
        }
        seen[m] = true;
    }
    if let Some((new_faces, new_owner)) = rotated_faces(mesh, &pair, &face_map, &h, &tols) {
        replace_faces(mesh, pair.s1, &new_faces, &new_owner);
    }
    Ok(())
}

fn halves(mesh: &PolyMesh, pair: &Pair) -> Halves {
    let Pair { s0, s1, n, .. } = *pair;
    let ca0: Vec<(Vec3, Vec3)> = (0..n)
        .map(|i| face_centre_area(&face_points(mesh, s0 + i)))
        .collect();
    let ca1: Vec<(Vec3, Vec3)> = (0..n)
        .map(|i| face_centre_area(&face_points(mesh, s1 + i)))
        .collect();
    Halves {
        half0: ca0.iter().map(|x| x.0).collect(),
        half1: ca1.iter().map(|x| x.0).collect(),
        anchors0: (0..n)
            .map(|i| mesh.points[mesh.faces.get(s0 + i)[0] as usize])
            .collect(),
        ca0,
        ca1,
    }
}

/// `rotational`: carry the owner side about `rotationAxis` through `rotationCentre` onto the
/// other side, through the faces farthest from the axis.
fn rotate_first_half(p: &Patch, h: &mut Halves) {
    let axis = extra(p, "rotationAxis")
        .and_then(parse_vec)
        .unwrap_or_default();
    let centre = extra(p, "rotationCentre")
        .and_then(parse_vec)
        .unwrap_or_default();
    let far = |c: &[Vec3]| -> Vec3 {
        let mut best = 0;
        let mut bm = -1.0;
        for (i, x) in c.iter().enumerate() {
            let m = (x - centre).cross(&axis).norm_squared();
            if m > bm {
                bm = m;
                best = i;
            }
        }
        c[best]
    };
    let mut n0 = far(&h.half0);
    let mut n1 = -far(&h.half1);
    n0 /= n0.norm() + 1e-300;
    n1 /= n1.norm() + 1e-300;
    let e0 = Matrix3::from_rows(&[
        axis.transpose(),
        n0.cross(&axis).transpose(),
        n0.transpose(),
    ]);
    let e1 = Matrix3::from_rows(&[
        axis.transpose(),
        (-n1).cross(&axis).transpose(),
        (-n1).transpose(),
    ]);
    let rev = e1.transpose() * e0;
    for x in h.half0.iter_mut().chain(h.anchors0.iter_mut()) {
        *x = rev * (*x - centre) + centre;
    }
}

/// No transform given: rotate the owner side by the rotation between the largest faces of the
/// halves when they are not parallel, else translate it by the difference of the halves' mean
/// points.
fn align_first_half(mesh: &PolyMesh, pair: &Pair, h: &mut Halves) {
    let Pair { s0, s1, n, .. } = *pair;
    let max_area = |ca: &[(Vec3, Vec3)]| -> usize {
        let mut best = 0;
        let mut bm = f64::NEG_INFINITY;
        for (i, x) in ca.iter().enumerate() {
            if x.1.norm_squared() > bm {
                bm = x.1.norm_squared();
                best = i;
            }
        }
        best
    };
    let a0 = h.ca0[max_area(&h.ca0)].1;
    let a1 = h.ca1[max_area(&h.ca1)].1;
    let n0 = a0 / (a0.norm() + 1e-300);
    let n1 = -a1 / (a1.norm() + 1e-300);
    if n0.dot(&n1).abs() < 1.0 - pair.tol_factor {
        let t = rotation_tensor(&n0, &(-n1));
        for x in h.half0.iter_mut().chain(h.anchors0.iter_mut()) {
            *x = t * *x;
        }
    } else {
        let mean = |s: usize| -> Vec3 {
            let mut used: Vec<u32> = (0..n)
                .flat_map(|i| mesh.faces.get(s + i).to_vec())
                .collect();
            used.sort_unstable();
            used.dedup();
            let mut c = Vec3::zeros();
            for &l in &used {
                c += mesh.points[l as usize];
            }
            c / used.len() as f64
        };
        let d = mean(s1) - mean(s0);
        for x in h.half0.iter_mut().chain(h.anchors0.iter_mut()) {
            *x += d;
        }
    }
}

/// The matching tolerance of each face of the second half: its typical size.
fn face_tolerances(mesh: &PolyMesh, pair: &Pair, half1: &[Vec3]) -> Vec<f64> {
    (0..pair.n)
        .map(|i| {
            let c = half1[i];
            let mut max_len = f64::NEG_INFINITY;
            let mut max_cmpt = f64::NEG_INFINITY;
            for x in face_points(mesh, pair.s1 + i) {
                max_len = max_len.max((x - c).norm_squared());
                max_cmpt = max_cmpt.max(x.x.abs().max(x.y.abs()).max(x.z.abs()));
            }
            pair.tol_factor * SMALL.max((SMALL * max_cmpt).max(max_len.sqrt()))
        })
        .collect()
}

/// For each face centre of the second half, the nearest centre of the (carried) first half
/// within its tolerance; None when one has none.
fn match_centres(half0: &[Vec3], half1: &[Vec3], tols: &[f64]) -> Option<Vec<usize>> {
    let n = half0.len();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| half0[a].x.total_cmp(&half0[b].x));
    let xs: Vec<f64> = order.iter().map(|&i| half0[i].x).collect();
    let mut face_map = vec![usize::MAX; n];
    for i in 0..n {
        let c = half1[i];
        let t = tols[i];
        let lo = xs.partition_point(|&x| x < c.x - t);
        let mut best = usize::MAX;
        let mut bd = f64::INFINITY;
        for &j in order.iter().skip(lo) {
            if half0[j].x > c.x + t {
                break;
            }
            let d = (half0[j] - c).norm_squared();
            if d <= t * t && d < bd {
                bd = d;
                best = j;
            }
        }
        if best == usize::MAX {
            return None;
        }
        face_map[i] = best;
    }
    Some(face_map)
}

/// The second half's faces in their new order, each rotated so that the point nearest to the
/// partner's anchor goes first, and their owners; None when a face has no point near its anchor.
fn rotated_faces(
    mesh: &PolyMesh,
    pair: &Pair,
    face_map: &[usize],
    h: &Halves,
    tols: &[f64],
) -> Option<(Vec<Vec<u32>>, Vec<u32>)> {
    let (s1, n) = (pair.s1, pair.n);
    let mut new_faces: Vec<Vec<u32>> = vec![Vec::new(); n];
    let mut new_owner = vec![0u32; n];
    for old in 0..n {
        let nw = face_map[old];
        let f = mesh.faces.get(s1 + old);
        let anchor = h.anchors0[nw];
        let mut fp = 0;
        let mut md = f64::INFINITY;
        for (k, &l) in f.iter().enumerate() {
            let d = (mesh.points[l as usize] - anchor).norm_squared();
            if d < md {
                md = d;
                fp = k;
            }
        }
        if md.sqrt() > tols[old] {
            return None;
        }
        let mut g = f.to_vec();
        g.rotate_left(fp);
        new_faces[nw] = g;
        new_owner[nw] = mesh.owner[s1 + old];
    }
    Some((new_faces, new_owner))
}

/// Put `new_faces` (with their owners) in place of the faces from `s1` on.
fn replace_faces(mesh: &mut PolyMesh, s1: usize, new_faces: &[Vec<u32>], new_owner: &[u32]) {
    let n = new_faces.len();
    let mut faces = Faces {
        offsets: Vec::with_capacity(mesh.faces.offsets.len()),
        labels: Vec::with_capacity(mesh.faces.labels.len()),
    };
    faces.offsets.push(0);
    for fi in 0..mesh.faces.len() {
        if fi >= s1 && fi < s1 + n {
            faces.push(&new_faces[fi - s1]);
        } else {
            faces.push(mesh.faces.get(fi));
        }
    }
    mesh.faces = faces;
    mesh.owner[s1..s1 + n].copy_from_slice(new_owner);
}
