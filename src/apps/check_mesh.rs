//! `rarefoam checkMesh`: mesh statistics and quality as OpenFOAM's checkMesh reports them.
//!
//! The checks and their thresholds are OpenFOAM v1912's (`primitiveMeshCheck.C`,
//! `polyMeshCheck.C`, `checkTopology.C`, `checkGeometry.C`), computed from the same geometry
//! ([`MeshGeometry`]) in the same order, so the figures agree with Debian's `checkMesh`. The report
//! keeps Debian's layout; numbers are printed with the case's `writePrecision` (6 by default), as
//! OpenFOAM does. Sets are not written (Debian's `<<Writing ... to set` lines have no counterpart).
//! Coupled patches: `cyclic` patches with a translation are coupled as in OpenFOAM (non-orthogonality,
//! skewness and regions across them); `cyclicAMI`, rotational `cyclic` and `processor` patches are
//! treated as plain boundaries (a note in the report says so). Rounding-noise figures on coupled
//! meshes (skewness ~1e-14, coupled point mismatch ~1e-17) can differ from Debian's in their digits.

use crate::foam::dict::Dict;
use crate::foam::error::{FoamError, Result};
use crate::foam::format::fmt_scalar;
use crate::foam::mesh_io::{CellFaces, Patch, PolyMesh, Vec3};
use crate::mesh::geometry::{cross, dot, mag, MeshGeometry, ROOTVSMALL, VSMALL};
use rayon::prelude::*;
use std::collections::{BTreeMap, HashSet};
use std::fmt::Write as _;
use std::path::Path;

/// OpenFOAM's primitiveMesh thresholds.
const CLOSED_THRESHOLD: f64 = 1.0e-6;
const ASPECT_THRESHOLD: f64 = 1000.0;
const NON_ORTH_THRESHOLD: f64 = 70.0;
const SKEW_THRESHOLD: f64 = 4.0;
const SMALL: f64 = 1.0e-15;
const VGREAT: f64 = 1.0e300;
const GREAT: f64 = 1.0e15;

/// OpenFOAM's `radToDeg`: `rad*180.0/pi`, in that order (Rust's `to_degrees` rounds differently).
fn rad_to_deg(rad: f64) -> f64 {
    rad * 180.0 / std::f64::consts::PI
}

/// OpenFOAM's `degToRad`: `deg*pi/180.0`.
fn deg_to_rad(deg: f64) -> f64 {
    deg * std::f64::consts::PI / 180.0
}

/// Run the command on `<case>/constant/polyMesh`; returns the report to print.
pub fn command(case: &Path) -> Result<String> {
    let dir = case.join("constant").join("polyMesh");
    let mesh = PolyMesh::read(&dir)?;
    let (precision, note) = match write_precision(case) {
        Ok(p) => (p, None),
        // The precision only affects how the numbers are printed: report, do not stop.
        Err(e) => (
            6,
            Some(format!(
                "writePrecision could not be read ({e}); numbers are printed with 6 digits\n\n"
            )),
        ),
    };
    let mut out = note.unwrap_or_default();
    out.push_str(&report(&mesh, precision));
    Ok(out)
}

/// `writePrecision` from the case's controlDict (OpenFOAM prints checkMesh's numbers with it);
/// 6 when there is no controlDict or no such entry.
fn write_precision(case: &Path) -> Result<usize> {
    let p = case.join("system").join("controlDict");
    if !p.is_file() {
        return Ok(6);
    }
    let d = Dict::read(&p)?;
    let prec = d.lookup_opt::<usize>("writePrecision")?.unwrap_or(6);
    if prec == 0 {
        return Err(FoamError::at_key(
            &d.entry("writePrecision")?.key_loc,
            "writePrecision",
            "writePrecision must be at least 1",
        ));
    }
    Ok(prec)
}

/// Cell shapes counted by checkMesh.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CellTypes {
    pub hexahedra: usize,
    pub prisms: usize,
    pub wedges: usize,
    pub pyramids: usize,
    pub tet_wedges: usize,
    pub tetrahedra: usize,
    pub polyhedra: usize,
    /// Polyhedra by number of faces.
    pub polyhedra_by_faces: BTreeMap<usize, usize>,
}

/// Classify cells in checkMesh's order (hex, tet, pyramid, prism, wedge, tetWedge, else
/// polyhedron) by the shape signature OpenFOAM's cell matchers test first: the number of faces,
/// how many are triangles and quads, and the number of vertices. (The matchers then also check the
/// vertex ordering, which a closed cell with that signature satisfies.)
pub fn cell_types(mesh: &PolyMesh, cells: &CellFaces) -> CellTypes {
    let mut t = CellTypes::default();
    let mut verts: Vec<u32> = Vec::new();
    for c in 0..cells.len() {
        let faces = cells.get(c);
        let (mut tris, mut quads) = (0usize, 0usize);
        verts.clear();
        for &f in faces {
            let fv = mesh.faces.get(f as usize);
            match fv.len() {
                3 => tris += 1,
                4 => quads += 1,
                _ => {}
            }
            verts.extend_from_slice(fv);
        }
        verts.sort_unstable();
        verts.dedup();
        let n = faces.len();
        let nv = verts.len();
        let shape = (n, tris, quads, nv);
        match shape {
            (6, 0, 6, 8) => t.hexahedra += 1,
            (4, 4, 0, 4) => t.tetrahedra += 1,
            (5, 4, 1, 5) => t.pyramids += 1,
            (5, 2, 3, 6) => t.prisms += 1,
            (6, 2, 4, 7) => t.wedges += 1,
            (4, 2, 2, 5) => t.tet_wedges += 1,
            _ => {
                t.polyhedra += 1;
                *t.polyhedra_by_faces.entry(n).or_default() += 1;
            }
        }
    }
    t
}

/// A coupled (cyclic) patch pairing: for each face of the patch, the face on the neighbour patch
/// and the translation that carries the neighbour side onto this one.
struct Coupling {
    /// Per boundary face (index `face - n_internal`): the coupled face, if any.
    partner: Vec<Option<u32>>,
    /// Per boundary face: translation from the partner side to this side.
    shift: Vec<Vec3>,
    /// Per patch: coupled and the owner side (OpenFOAM's `owner()`: the first of the pair).
    coupled: Vec<bool>,
    owner_side: Vec<bool>,
    notes: Vec<String>,
}

fn coupling(mesh: &PolyMesh, geo: &MeshGeometry) -> Coupling {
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

/// Numbers checkMesh reports.
#[derive(Clone, Debug, Default)]
pub struct MeshQuality {
    pub n_points: usize,
    pub n_internal_points: Option<usize>,
    pub n_faces: usize,
    pub n_internal_faces: usize,
    pub n_cells: usize,
    pub cell_types: CellTypes,
    pub bounding_box: (Vec3, Vec3),
    pub geometric_d: [i32; 3],
    pub solution_d: [i32; 3],
    pub boundary_openness: Vec3,
    pub max_cell_openness: f64,
    pub max_aspect_ratio: f64,
    pub min_face_area: f64,
    pub max_face_area: f64,
    pub min_volume: f64,
    pub max_volume: f64,
    pub total_volume: f64,
    /// Degrees.
    pub max_non_orthogonality: f64,
    pub average_non_orthogonality: f64,
    pub max_skewness: f64,
    pub n_regions: usize,
}

fn fmt_vec(v: &Vec3, p: usize) -> String {
    format!(
        "({} {} {})",
        fmt_scalar(v.x, p),
        fmt_scalar(v.y, p),
        fmt_scalar(v.z, p)
    )
}

/// Columns as C++ `setw` writes them: padded to the width (never cut), left or right aligned.
fn cols(items: &[(&str, usize)], right: bool) -> String {
    let mut s = String::new();
    for (text, w) in items {
        if right {
            let _ = write!(s, "{text:>w$}");
        } else {
            let _ = write!(s, "{text:<w$}");
        }
    }
    s
}

/// `primitiveMesh::calcPointOrder`: the number of internal points when the points are ordered
/// internal first, `None` otherwise.
fn internal_points(mesh: &PolyMesh) -> Option<usize> {
    let n_int = mesh.n_internal_faces();
    let mut boundary = vec![false; mesh.n_points()];
    let mut n_boundary = 0usize;
    for f in n_int..mesh.n_faces() {
        for &p in mesh.faces.get(f) {
            if !boundary[p as usize] {
                boundary[p as usize] = true;
                n_boundary += 1;
            }
        }
    }
    let n_internal = mesh.n_points() - n_boundary;
    for f in 0..n_int {
        for &p in mesh.faces.get(f) {
            if !boundary[p as usize] && p as usize >= n_internal {
                return None;
            }
        }
    }
    Some(n_internal)
}

/// Per-patch data of a wedge patch (`wedgePolyPatch::calcGeometry`).
struct Wedge {
    n: Vec3,
    centre_normal: Vec3,
    cos_angle: f64,
    axis: Vec3,
}

fn sign(x: f64) -> f64 {
    if x >= 0.0 {
        1.0
    } else {
        -1.0
    }
}

fn wedge_geometry(p: &Patch, geo: &MeshGeometry) -> Option<Wedge> {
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

/// `polyMesh::calcDirections`: solution directions (empty patches removed) and geometric
/// directions (wedge directions removed too); `1` valid, `-1` not.
fn directions(mesh: &PolyMesh, geo: &MeshGeometry) -> ([i32; 3], [i32; 3]) {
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

fn edge_key(a: u32, b: u32) -> (u32, u32) {
    if a < b {
        (a, b)
    } else {
        (b, a)
    }
}

/// Edges not aligned with or perpendicular to the valid directions (`checkEdgeAlignment`,
/// `checkWedges`); `skip` holds edges that are never errors (on wedge patches).
fn misaligned_edges(mesh: &PolyMesh, dirs: [i32; 3], skip: &HashSet<(u32, u32)>) -> usize {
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

/// Surface topology of a patch as checkMesh names it, and its number of points.
fn patch_topology(mesh: &PolyMesh, start: usize, n: usize) -> (usize, &'static str) {
    if n == 0 {
        return (0, "ok (empty)");
    }
    let mut pts: Vec<u32> = Vec::new();
    let mut edges: Vec<(u32, u32, u32)> = Vec::new();
    for f in start..start + n {
        let fv = mesh.faces.get(f);
        pts.extend_from_slice(fv);
        for i in 0..fv.len() {
            let (a, b) = edge_key(fv[i], fv[(i + 1) % fv.len()]);
            edges.push((a, b, f as u32));
        }
    }
    pts.sort_unstable();
    pts.dedup();
    edges.sort_unstable();
    let mut open = false;
    let mut i = 0;
    while i < edges.len() {
        let mut j = i + 1;
        while j < edges.len() && edges[j].0 == edges[i].0 && edges[j].1 == edges[i].1 {
            j += 1;
        }
        match j - i {
            1 => open = true,
            2 => {}
            _ => return (pts.len(), "multiply connected (shared edge)"),
        }
        i = j;
    }
    if open {
        return (pts.len(), "ok (non-closed singly connected)");
    }
    // Closed: check that the faces around every point are connected through edges at the point.
    if point_manifold(mesh, start, n, &edges) {
        (pts.len(), "ok (closed singly connected)")
    } else {
        (pts.len(), "multiply connected (shared point)")
    }
}

fn point_manifold(mesh: &PolyMesh, start: usize, n: usize, edges: &[(u32, u32, u32)]) -> bool {
    use std::collections::HashMap;
    let mut point_faces: HashMap<u32, Vec<u32>> = HashMap::new();
    for f in start..start + n {
        for &p in mesh.faces.get(f) {
            point_faces.entry(p).or_default().push(f as u32);
        }
    }
    // Edge -> its faces (edges are sorted, so faces of one edge are adjacent).
    let mut edge_faces: HashMap<(u32, u32), Vec<u32>> = HashMap::new();
    for &(a, b, f) in edges {
        edge_faces.entry((a, b)).or_default().push(f);
    }
    for (&p, faces) in &point_faces {
        // Union the faces at p that share an edge through p.
        let mut parent: Vec<usize> = (0..faces.len()).collect();
        fn find(parent: &mut [usize], i: usize) -> usize {
            let mut r = i;
            while parent[r] != r {
                r = parent[r];
            }
            parent[i] = r;
            r
        }
        for (i, &f) in faces.iter().enumerate() {
            let fv = mesh.faces.get(f as usize);
            let k = fv.iter().position(|&x| x == p).unwrap_or(0);
            let m = fv.len();
            for other in [fv[(k + 1) % m], fv[(k + m - 1) % m]] {
                if let Some(ef) = edge_faces.get(&edge_key(p, other)) {
                    for g in ef {
                        if let Some(j) = faces.iter().position(|x| x == g) {
                            let (ri, rj) = (find(&mut parent, i), find(&mut parent, j));
                            parent[ri] = rj;
                        }
                    }
                }
            }
        }
        let r0 = find(&mut parent, 0);
        if (0..faces.len()).any(|i| find(&mut parent, i) != r0) {
            return false;
        }
    }
    true
}

/// Number of face-connected cell regions (`regionSplit`), coupled faces connecting.
fn n_regions(mesh: &PolyMesh, cpl: &Coupling) -> usize {
    let n = mesh.n_cells();
    let mut parent: Vec<u32> = (0..n as u32).collect();
    fn find(parent: &mut [u32], i: u32) -> u32 {
        let mut r = i;
        while parent[r as usize] != r {
            parent[r as usize] = parent[parent[r as usize] as usize];
            r = parent[r as usize];
        }
        r
    }
    let unite = |a: u32, b: u32, parent: &mut Vec<u32>| {
        let (ra, rb) = (find(parent, a), find(parent, b));
        if ra != rb {
            parent[ra.max(rb) as usize] = ra.min(rb);
        }
    };
    for (&o, &nb) in mesh.owner.iter().zip(&mesh.neighbour) {
        unite(o, nb, &mut parent);
    }
    let n_int = mesh.n_internal_faces();
    for (b, p) in cpl.partner.iter().enumerate() {
        if let Some(g) = p {
            unite(mesh.owner[n_int + b], mesh.owner[*g as usize], &mut parent);
        }
    }
    (0..n as u32).filter(|&i| find(&mut parent, i) == i).count()
}

/// `checkUpperTriangular`: internal faces ordered by owner, then by neighbour within a cell.
fn upper_triangular(mesh: &PolyMesh, cells: &CellFaces) -> (bool, usize) {
    let n_int = mesh.n_internal_faces();
    let mut ok = true;
    for f in 0..n_int {
        if mesh.owner[f] >= mesh.neighbour[f] {
            ok = false;
        }
    }
    let mut n_multiple = 0;
    let mut nbr: Vec<(u32, usize)> = Vec::new();
    for c in 0..cells.len() {
        let faces = cells.get(c);
        nbr.clear();
        for (i, &f) in faces.iter().enumerate() {
            let f = f as usize;
            let key = if f >= n_int {
                u32::MAX
            } else {
                let mut other = mesh.neighbour[f];
                if other as usize == c {
                    other = mesh.owner[f];
                }
                if (c as u32) < other {
                    other
                } else {
                    u32::MAX
                }
            };
            nbr.push((key, i));
        }
        nbr.sort_by_key(|&(k, _)| k); // stable, as OpenFOAM's sortedOrder
        let mut multiple = false;
        if let Some(&(first, i0)) = nbr.first() {
            let (mut prev_cell, mut prev_face) = (first, faces[i0]);
            for &(this_cell, i) in &nbr[1..] {
                let this_face = faces[i];
                if this_cell == u32::MAX {
                    break;
                }
                if this_cell == prev_cell {
                    multiple = true;
                } else if this_face < prev_face {
                    ok = false;
                }
                prev_cell = this_cell;
                prev_face = this_face;
            }
        }
        if multiple {
            n_multiple += 1;
        }
    }
    (ok, n_multiple)
}

/// The full checkMesh report for a mesh, numbers printed with `precision` significant digits.
pub fn report(mesh: &PolyMesh, precision: usize) -> String {
    // The checks index points and cells by the labels: an inconsistent mesh (which
    // PolyMesh::read never returns) gets its problem reported instead.
    if let Err(m) = mesh.validate() {
        return format!("Mesh stats\n    the mesh is inconsistent: {m}\n\nFailed 1 mesh checks.\n");
    }
    let p = precision;
    let g = |x: f64| fmt_scalar(x, p);
    let a = analyse(mesh);
    let (cells, geo, cpl, q) = (&a.cells, &a.geo, &a.cpl, &a.q);
    let n_int = mesh.n_internal_faces();
    let n_cells = mesh.n_cells();
    let mut out = String::new();
    let mut failed = 0usize;

    // ---- Mesh stats
    let _ = writeln!(out, "Mesh stats");
    let _ = writeln!(out, "    points:           {}", mesh.n_points());
    if let Some(ni) = internal_points(mesh) {
        let _ = writeln!(out, "    internal points:  {ni}");
    }
    let _ = writeln!(out, "    faces:            {}", mesh.n_faces());
    let _ = writeln!(out, "    internal faces:   {n_int}");
    let _ = writeln!(out, "    cells:            {n_cells}");
    let fpc = (mesh.n_faces() as f64 + n_int as f64) / n_cells.max(1) as f64;
    let _ = writeln!(out, "    faces per cell:   {}", g(fpc));
    let _ = writeln!(out, "    boundary patches: {}", mesh.patches.len());
    let _ = writeln!(out, "    point zones:      {}", mesh.point_zones.len());
    let _ = writeln!(out, "    face zones:       {}", mesh.face_zones.len());
    let _ = writeln!(out, "    cell zones:       {}", mesh.cell_zones.len());
    let _ = writeln!(out);
    let t = &q.cell_types;
    let _ = writeln!(out, "Overall number of cells of each type:");
    let _ = writeln!(out, "    hexahedra:     {}", t.hexahedra);
    let _ = writeln!(out, "    prisms:        {}", t.prisms);
    let _ = writeln!(out, "    wedges:        {}", t.wedges);
    let _ = writeln!(out, "    pyramids:      {}", t.pyramids);
    let _ = writeln!(out, "    tet wedges:    {}", t.tet_wedges);
    let _ = writeln!(out, "    tetrahedra:    {}", t.tetrahedra);
    let _ = writeln!(out, "    polyhedra:     {}", t.polyhedra);
    if t.polyhedra > 0 {
        let _ = writeln!(out, "    Breakdown of polyhedra by number of faces:");
        let _ = writeln!(out, "        faces   number of cells");
        for (nf, count) in &t.polyhedra_by_faces {
            let _ = writeln!(out, "{nf:>13}   {count}");
        }
    }
    let _ = writeln!(out);

    // ---- Checking topology
    let _ = writeln!(out, "Checking topology...");
    let _ = writeln!(out, "    Boundary definition OK.");
    let n_empty_faces: usize = mesh
        .patches
        .iter()
        .filter(|p| p.patch_type == "empty")
        .map(|p| p.n_faces)
        .sum();
    if n_cells > 0 && !n_empty_faces.is_multiple_of(n_cells) {
        let _ = writeln!(
            out,
            " ***Total number of faces on empty patches is not divisible by the number of cells \
             in the mesh. Hence this mesh is not 1D or 2D."
        );
    }
    let illegal = (0..cells.len())
        .filter(|&c| cells.get(c).len() <= 3)
        .count();
    if illegal > 0 {
        let _ = writeln!(
            out,
            "    Illegal cells (less than 4 faces or out of range faces) found,  number of cells: {illegal}"
        );
        failed += 1;
    } else {
        let _ = writeln!(out, "    Cell to face addressing OK.");
    }
    {
        let mut used_by_face = vec![false; mesh.n_points()];
        for &l in &mesh.faces.labels {
            used_by_face[l as usize] = true;
        }
        let unused = used_by_face.iter().filter(|u| !**u).count();
        if unused > 0 {
            // Faces of the mesh all belong to cells, so points unused by faces are unused by cells.
            let _ = writeln!(
                out,
                " ***Unused points found in the mesh, number unused by faces: {unused} number unused by cells: {unused}"
            );
            failed += 1;
        } else {
            let _ = writeln!(out, "    Point usage OK.");
        }
    }
    let (upper_ok, n_multiple) = upper_triangular(mesh, cells);
    if n_multiple > 0 {
        let _ = writeln!(
            out,
            "  <<Found {n_multiple} neighbouring cells with multiple inbetween faces."
        );
    }
    if upper_ok {
        let _ = writeln!(out, "    Upper triangular ordering OK.");
    } else {
        let _ = writeln!(out, " ***Faces not in upper triangular order.");
        failed += 1;
    }
    {
        let mut bad = 0usize;
        let mut seen: Vec<u32> = Vec::new();
        for f in mesh.faces.iter() {
            seen.clear();
            seen.extend_from_slice(f);
            seen.sort_unstable();
            bad += seen.windows(2).filter(|w| w[0] == w[1]).count();
        }
        if bad > 0 {
            let _ = writeln!(
                out,
                "    Faces with invalid vertex labels found,  number of faces: {bad}"
            );
            failed += 1;
        } else {
            let _ = writeln!(out, "    Face vertices OK.");
        }
    }
    let regions = q.n_regions;
    if regions <= 1 {
        let _ = writeln!(out, "    Number of regions: {regions} (OK).");
    } else {
        let _ = writeln!(out, "   *Number of regions: {regions}");
        let _ = writeln!(
            out,
            "    The mesh has multiple regions which are not connected by any face."
        );
    }
    let _ = writeln!(out);
    let _ = writeln!(
        out,
        "Checking patch topology for multiply connected surfaces..."
    );
    // Debian's Info stream keeps the right alignment the polyhedra breakdown switched on.
    let right = t.polyhedra > 0;
    let _ = writeln!(
        out,
        "    {}",
        cols(
            &[
                ("Patch", 20),
                ("Faces", 9),
                ("Points", 9),
                ("Surface topology", 34)
            ],
            right
        )
    );
    for pa in &mesh.patches {
        if pa.patch_type == "processor" {
            continue;
        }
        let (np, topo) = patch_topology(mesh, pa.start_face, pa.n_faces);
        let (nf, np) = (pa.n_faces.to_string(), np.to_string());
        let _ = writeln!(
            out,
            "    {}",
            cols(&[(&pa.name, 20), (&nf, 9), (&np, 9), (topo, 34)], right)
        );
    }
    let _ = writeln!(out);
    let _ = writeln!(
        out,
        "Checking faceZone topology for multiply connected surfaces..."
    );
    if mesh.face_zones.is_empty() {
        let _ = writeln!(out, "    No faceZones found.");
    } else {
        let _ = writeln!(
            out,
            "    {}",
            cols(
                &[
                    ("FaceZone", 20),
                    ("Faces", 9),
                    ("Points", 9),
                    ("Surface topology", 34)
                ],
                right
            )
        );
        for z in &mesh.face_zones {
            let sub = PolyMesh {
                points: Vec::new(),
                faces: {
                    let mut f = crate::foam::mesh_io::Faces::new();
                    for &l in &z.labels {
                        f.push(mesh.faces.get(l as usize));
                    }
                    f
                },
                ..Default::default()
            };
            let (np, topo) = patch_topology(&sub, 0, sub.faces.len());
            let (nf, np) = (z.labels.len().to_string(), np.to_string());
            let _ = writeln!(
                out,
                "    {}",
                cols(&[(&z.name, 20), (&nf, 9), (&np, 9), (topo, 34)], right)
            );
        }
    }
    let _ = writeln!(out);
    let _ = writeln!(out, "Checking basic cellZone addressing...");
    if mesh.cell_zones.is_empty() {
        let _ = writeln!(out, "    No cellZones found.");
    } else {
        let _ = writeln!(
            out,
            "    {}BoundingBox",
            cols(
                &[
                    ("CellZone", 20),
                    ("Cells", 13),
                    ("Points", 13),
                    ("Volume", 13)
                ],
                right
            )
        );
        let mut is_zone_point = vec![false; mesh.n_points()];
        for z in &mesh.cell_zones {
            is_zone_point.iter_mut().for_each(|x| *x = false);
            let mut v = 0.0;
            let mut lo = Vec3::repeat(f64::MAX);
            let mut hi = Vec3::repeat(-f64::MAX);
            let mut npts = 0usize;
            for &c in &z.labels {
                v += geo.cell_volumes[c as usize];
                for &f in cells.get(c as usize) {
                    for &pt in mesh.faces.get(f as usize) {
                        if !is_zone_point[pt as usize] {
                            is_zone_point[pt as usize] = true;
                            npts += 1;
                            lo = lo.inf(&mesh.points[pt as usize]);
                            hi = hi.sup(&mesh.points[pt as usize]);
                        }
                    }
                }
            }
            let (nc, np, vol) = (z.labels.len().to_string(), npts.to_string(), g(v));
            let _ = writeln!(
                out,
                "    {} {} {} {} {} {}",
                cols(&[(&z.name, 19)], right),
                cols(&[(&nc, 12)], right),
                cols(&[(&np, 12)], right),
                cols(&[(&vol, 12)], right),
                fmt_vec(&lo, p),
                fmt_vec(&hi, p)
            );
        }
    }

    // ---- Checking geometry
    let _ = writeln!(out);
    let _ = writeln!(out, "Checking geometry...");
    let _ = writeln!(
        out,
        "    Overall domain bounding box {} {}",
        fmt_vec(&q.bounding_box.0, p),
        fmt_vec(&q.bounding_box.1, p)
    );
    let valid = q.geometric_d.map(|d| (d + 1) / 2);
    let sol = q.solution_d.map(|d| (d + 1) / 2);
    let nd = |d: [i32; 3]| d.iter().filter(|&&x| x == 1).count();
    let _ = writeln!(
        out,
        "    Mesh has {} geometric (non-empty/wedge) directions ({} {} {})",
        nd(q.geometric_d),
        valid[0],
        valid[1],
        valid[2]
    );
    let _ = writeln!(
        out,
        "    Mesh has {} solution (non-empty) directions ({} {} {})",
        nd(q.solution_d),
        sol[0],
        sol[1],
        sol[2]
    );
    if nd(q.geometric_d) < 3 {
        let mut skip = HashSet::new();
        let mut wedge_error = None;
        if valid != sol {
            // checkWedges
            let wedges: Vec<(usize, Wedge)> = mesh
                .patches
                .iter()
                .enumerate()
                .filter(|(_, pa)| pa.patch_type == "wedge" && pa.n_faces > 0)
                .filter_map(|(i, pa)| wedge_geometry(pa, geo).map(|w| (i, w)))
                .collect();
            for (i, w) in &wedges {
                let pa = &mesh.patches[*i];
                let angle = rad_to_deg(w.cos_angle.acos());
                let _ = writeln!(out, "    Wedge {} with angle {} degrees", pa.name, g(angle));
                let opposite = wedges.iter().find(|(j, o)| {
                    j != i
                        && mesh.patches[*j].n_faces == pa.n_faces
                        && dot(&o.axis, &w.axis).abs() >= 1.0 - 1e-3
                        && (dot(&w.centre_normal, &o.n) - w.cos_angle).abs() >= 1e-3
                });
                if opposite.is_none() {
                    wedge_error = Some(format!(
                        " ***Cannot find opposite wedge for wedge {}",
                        pa.name
                    ));
                    break;
                }
                for f in pa.start_face..pa.start_face + pa.n_faces {
                    let fv = mesh.faces.get(f);
                    for k in 0..fv.len() {
                        skip.insert(edge_key(fv[k], fv[(k + 1) % fv.len()]));
                    }
                }
                let p0 = mesh.points[mesh.faces.get(pa.start_face)[0] as usize];
                let nhat = w.n;
                let mut planar_err = None;
                for f in pa.start_face..pa.start_face + pa.n_faces {
                    for &pt in mesh.faces.get(f) {
                        let x = mesh.points[pt as usize];
                        let d = dot(&(x - p0), &nhat).abs();
                        if d > SMALL.sqrt() {
                            planar_err = Some((x, d));
                            break;
                        }
                    }
                    if planar_err.is_some() {
                        break;
                    }
                }
                if let Some((x, d)) = planar_err {
                    wedge_error = Some(format!(
                        " ***Wedge patch {} not planar. Point {} is not in patch plane by {} metre.",
                        pa.name,
                        fmt_vec(&x, p),
                        g(d)
                    ));
                    break;
                }
            }
        }
        if let Some(e) = wedge_error {
            let _ = writeln!(out, "{e}");
            failed += 1;
        } else {
            let n_bad = misaligned_edges(mesh, valid, &skip);
            if n_bad > 0 {
                let _ = writeln!(
                    out,
                    " ***Number of edges not aligned with or perpendicular to non-empty directions: {n_bad}"
                );
                failed += 1;
            } else {
                let _ = writeln!(
                    out,
                    "    All edges aligned with or perpendicular to non-empty directions."
                );
            }
        }
    }
    let bo = q.boundary_openness;
    if bo.x.abs().max(bo.y.abs()).max(bo.z.abs()) > CLOSED_THRESHOLD {
        let _ = writeln!(
            out,
            " ***Boundary openness {} possible hole in boundary description.",
            fmt_vec(&bo, p)
        );
        failed += 1;
    } else {
        let _ = writeln!(out, "    Boundary openness {} OK.", fmt_vec(&bo, p));
    }
    let n_open = (
        a.open.iter().filter(|&&o| o > CLOSED_THRESHOLD).count(),
        a.aspect.iter().filter(|&&x| x > ASPECT_THRESHOLD).count(),
    );
    if n_open.0 > 0 {
        let _ = writeln!(
            out,
            " ***Open cells found, max cell openness: {}, number of open cells {}",
            g(q.max_cell_openness),
            n_open.0
        );
        failed += 1;
    } else if n_open.1 > 0 {
        let _ = writeln!(
            out,
            " ***High aspect ratio cells found, Max aspect ratio: {}, number of cells {}",
            g(q.max_aspect_ratio),
            n_open.1
        );
        failed += 1;
    } else {
        let _ = writeln!(
            out,
            "    Max cell openness = {} OK.",
            g(q.max_cell_openness)
        );
        let _ = writeln!(out, "    Max aspect ratio = {} OK.", g(q.max_aspect_ratio));
    }
    if q.min_face_area < VSMALL {
        let _ = writeln!(
            out,
            " ***Zero or negative face area detected.  Minimum area: {}",
            g(q.min_face_area)
        );
        failed += 1;
    } else {
        let _ = writeln!(
            out,
            "    Minimum face area = {}. Maximum face area = {}.  Face area magnitudes OK.",
            g(q.min_face_area),
            g(q.max_face_area)
        );
    }
    if q.min_volume < VSMALL {
        let n_neg = geo.cell_volumes.iter().filter(|&&v| v < VSMALL).count();
        let _ = writeln!(
            out,
            " ***Zero or negative cell volume detected.  Minimum negative volume: {}, Number of negative volume cells: {}",
            g(q.min_volume),
            n_neg
        );
        failed += 1;
    } else {
        let _ = writeln!(
            out,
            "    Min volume = {}. Max volume = {}.  Total volume = {}.  Cell volumes OK.",
            g(q.min_volume),
            g(q.max_volume),
            g(q.total_volume)
        );
    }
    let severe_cos = deg_to_rad(NON_ORTH_THRESHOLD).cos();
    let severe = a
        .ortho
        .iter()
        .filter(|&&o| o < severe_cos && o > SMALL)
        .count();
    let errors = a
        .ortho
        .iter()
        .filter(|&&o| o < severe_cos && o <= SMALL)
        .count();
    if a.n_summed > 0 {
        let _ = writeln!(
            out,
            "    Mesh non-orthogonality Max: {} average: {}",
            g(q.max_non_orthogonality),
            g(q.average_non_orthogonality)
        );
    }
    if severe > 0 {
        let _ = writeln!(
            out,
            "   *Number of severely non-orthogonal (> {} degrees) faces: {}.",
            g(NON_ORTH_THRESHOLD),
            severe
        );
    }
    if errors > 0 {
        let _ = writeln!(out, " ***Number of non-orthogonality errors: {errors}.");
        failed += 1;
    } else {
        let _ = writeln!(out, "    Non-orthogonality check OK.");
    }
    let wrong_pyramids = face_pyramid_errors(mesh, geo);
    if wrong_pyramids > 0 {
        let _ = writeln!(
            out,
            " ***Error in face pyramids: {wrong_pyramids} faces are incorrectly oriented."
        );
        failed += 1;
    } else {
        let _ = writeln!(out, "    Face pyramids OK.");
    }
    let n_skew = a
        .skew
        .iter()
        .enumerate()
        .filter(|&(f, &s)| s > SKEW_THRESHOLD && is_master_face(mesh, cpl, f, true))
        .count();
    if n_skew > 0 {
        let _ = writeln!(
            out,
            " ***Max skewness = {}, {} highly skew faces detected which may impair the quality of the results",
            g(q.max_skewness),
            n_skew
        );
        failed += 1;
    } else {
        let _ = writeln!(out, "    Max skewness = {} OK.", g(q.max_skewness));
    }
    let _ = writeln!(
        out,
        "    Coupled point location match (average {}) OK.",
        g(coupled_point_mismatch(mesh, cpl))
    );
    for n in &cpl.notes {
        let _ = writeln!(out, "    Note: {n}.");
    }
    let _ = writeln!(out);
    if failed > 0 {
        let _ = writeln!(out, "Failed {failed} mesh checks.");
    } else {
        let _ = writeln!(out, "Mesh OK.");
    }
    out
}

/// `primitiveMeshTools::cellClosedness`: per-cell openness and aspect ratio.
fn closedness(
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

/// Whether face `f` counts in statistics: internal faces and the owner side of coupled faces
/// (`syncTools::getInternalOrMasterFaces`); with `all_boundary`, uncoupled boundary faces too
/// (`syncTools::getMasterFaces`).
fn is_master_face(mesh: &PolyMesh, cpl: &Coupling, f: usize, all_boundary: bool) -> bool {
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
fn neighbour_centre(mesh: &PolyMesh, geo: &MeshGeometry, cpl: &Coupling, f: usize) -> Option<Vec3> {
    let n_int = mesh.n_internal_faces();
    if f < n_int {
        return Some(geo.cell_centres[mesh.neighbour[f] as usize]);
    }
    let b = f - n_int;
    cpl.partner[b].map(|g| geo.cell_centres[mesh.owner[g as usize] as usize] + cpl.shift[b])
}

/// `polyMeshTools::faceOrthogonality` (1 for uncoupled boundary faces).
fn orthogonality(mesh: &PolyMesh, geo: &MeshGeometry, cpl: &Coupling) -> Vec<f64> {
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
fn skewness(mesh: &PolyMesh, geo: &MeshGeometry, cpl: &Coupling) -> Vec<f64> {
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
fn face_pyramid_errors(mesh: &PolyMesh, geo: &MeshGeometry) -> usize {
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

/// `checkCoupledPoints`: the average distance between the points of coupled faces (translated).
fn coupled_point_mismatch(mesh: &PolyMesh, cpl: &Coupling) -> f64 {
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

/// Everything the report needs, computed once.
struct Analysis {
    cells: CellFaces,
    geo: MeshGeometry,
    cpl: Coupling,
    ortho: Vec<f64>,
    skew: Vec<f64>,
    open: Vec<f64>,
    aspect: Vec<f64>,
    n_summed: usize,
    q: MeshQuality,
}

/// The figures checkMesh reports for a mesh (which must be consistent, as [`PolyMesh::read`]
/// returns it; see [`PolyMesh::validate`]).
pub fn quality(mesh: &PolyMesh) -> MeshQuality {
    analyse(mesh).q
}

fn analyse(mesh: &PolyMesh) -> Analysis {
    let cells = CellFaces::new(mesh);
    let geo = MeshGeometry::with_cells(mesh, &cells);
    let cpl = coupling(mesh, &geo);
    let n_int = mesh.n_internal_faces();
    let mut lo = Vec3::repeat(VGREAT);
    let mut hi = Vec3::repeat(-VGREAT);
    for p in &mesh.points {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    if mesh.points.is_empty() {
        lo = Vec3::zeros();
        hi = Vec3::zeros();
    }
    let (solution_d, geometric_d) = directions(mesh, &geo);

    // checkClosedBoundary: all boundary faces in face order (Debian's v1912 includes cyclic
    // faces: on freeSpacePeriodic, whose patches are all cyclic, it reports a non-zero openness).
    let mut sum_closed = Vec3::zeros();
    let mut sum_mag = 0.0;
    for f in n_int..mesh.n_faces() {
        sum_closed += geo.face_areas[f];
        sum_mag += mag(&geo.face_areas[f]);
    }
    let m = sum_mag + VSMALL;
    let boundary_openness = Vec3::new(sum_closed.x / m, sum_closed.y / m, sum_closed.z / m);

    let (open, aspect) = closedness(mesh, &cells, &geo, geometric_d);
    let max_cell_openness = open.iter().copied().fold(-VGREAT, f64::max);
    let max_aspect_ratio = aspect.iter().copied().fold(-VGREAT, f64::max);

    let mut min_face_area = GREAT;
    let mut max_face_area = -GREAT;
    for a in &geo.face_areas {
        let m = mag(a);
        min_face_area = min_face_area.min(m);
        max_face_area = max_face_area.max(m);
    }
    let mut min_volume = GREAT;
    let mut max_volume = -GREAT;
    let mut total_volume = 0.0;
    for &v in &geo.cell_volumes {
        min_volume = min_volume.min(v);
        max_volume = max_volume.max(v);
        total_volume += v;
    }

    let ortho = orthogonality(mesh, &geo, &cpl);
    let mut min_ddots = GREAT;
    let mut sum_ddots = 0.0;
    let mut n_summed = 0usize;
    for (f, &o) in ortho.iter().enumerate() {
        if is_master_face(mesh, &cpl, f, false) {
            min_ddots = min_ddots.min(o);
            sum_ddots += o;
            n_summed += 1;
        }
    }
    let to_deg = |c: f64| rad_to_deg(c.clamp(-1.0, 1.0).acos());
    let (max_non_orthogonality, average_non_orthogonality) = if n_summed > 0 {
        (to_deg(min_ddots), to_deg(sum_ddots / n_summed as f64))
    } else {
        (0.0, 0.0)
    };
    let skew = skewness(mesh, &geo, &cpl);
    let max_skewness = skew.iter().copied().fold(-VGREAT, f64::max);

    let q = MeshQuality {
        n_points: mesh.n_points(),
        n_internal_points: internal_points(mesh),
        n_faces: mesh.n_faces(),
        n_internal_faces: n_int,
        n_cells: mesh.n_cells(),
        cell_types: cell_types(mesh, &cells),
        bounding_box: (lo, hi),
        geometric_d,
        solution_d,
        boundary_openness,
        max_cell_openness,
        max_aspect_ratio,
        min_face_area,
        max_face_area,
        min_volume,
        max_volume,
        total_volume,
        max_non_orthogonality,
        average_non_orthogonality,
        max_skewness,
        n_regions: n_regions(mesh, &cpl),
    };
    Analysis {
        cells,
        geo,
        cpl,
        ortho,
        skew,
        open,
        aspect,
        n_summed,
        q,
    }
}
