//! Axisymmetric geometry: the 2-D (x, r) mesh mode, wedge meshes, volumes of revolution and radial
//! weighting.
//!
//! **2-D axisymmetric mode** ([`super::track::TrackMesh::set_axisymmetric`]): the mesh lies in the
//! x (axis) - y (radius, y >= 0) plane, one cell thick in z with `empty` front and back (the paper's
//! and dsmcFoam+'s convention). A particle at (x, r) with velocity (v_x, v_y, v_z) (v_y radial, v_z
//! azimuthal) moves on the straight 3-D line from (x, r, 0); its meridional position is
//! `x(t) = x + v_x t`, `r(t) = sqrt((r + v_y t)^2 + (v_z t)^2)`. At the end of the move (and at
//! every face crossing) it is rotated back to the meridional plane and its velocity rotated with
//! it (SPARTA's `axi_remap`): with `y1 = r + v_y t`, `z1 = v_z t`, `r1 = sqrt(y1^2 + z1^2)`,
//! `c = y1/r1`, `s = z1/r1`: `v_y' = c v_y + s v_z`, `v_z' = -s v_y + c v_z`.
//!
//! The cells' side faces are straight edges in (x, r): planes `n_x x + n_y r = w`. The path crosses
//! one where `n_x x(t) + n_y r(t) = w`; with `a = w - n_x x`, `b = n_x v_x` that is
//! `n_y r(t) = a - b t`, squared a quadratic in t, `A t^2 + B t + C = 0` with
//! `A = n_y^2 (v_y^2 + v_z^2) - b^2`, `B = 2 (n_y^2 r v_y + a b)`, `C = n_y^2 r^2 - a^2`; a root is a
//! crossing when `a - b t` has the sign of `n_y` (the squaring's spurious roots fail it) and it is
//! an exit when the path goes outwards there (`n_x v_x + n_y r'(t) > 0`). The exit from a convex
//! cell is the first exit over its faces: exact for the hyperbolic path, so particles do not leak
//! across radial faces (a straight-line test would cut the corner of the curve). The same face can
//! be crossed twice (in at one time, out at a later one) and this handles it.
//!
//! Cell volumes of revolution: `2 pi r_c A` (Pappus; `A` the cell's area in (x, r), `r_c` its
//! centroid radius), exact for straight edges. Requirements (errors name the point, cell or
//! patch): points at y >= 0, one empty direction along z and one cell thick in z, convex cells with planar faces (so that
//! the exit test above is exact), no wedge patches.
//!
//! **Why non-convex cells are refused.** The test above asks when the path leaves each face's
//! half-plane `n_x x + n_y r <= w`; the first such time over the faces is the exit only when the
//! cell is the intersection of those half-planes, i.e. convex. In a non-convex cell the path can
//! leave the half-plane of a reflex-corner face while still inside the cell (that time is too
//! early), and it can cross the line of a face outside the face's segment. The correct test for a
//! non-convex polygon is the first outward crossing of any edge *segment* (the crossing point
//! between the edge's end points), but closed segment tests leave gaps at shared vertices under
//! round-off (a path through a vertex can miss both edges and leak), which the half-plane test of
//! a convex cell cannot do; doing it robustly needs a vertex rule (a tie-break owning each vertex)
//! that is not implemented. Such meshes should be re-meshed with convex (x, r) cells (a
//! non-convex quadrilateral comes from a block distorted beyond 180 degrees at a corner), or
//! written as a wedge mesh, which is tracked in 3-D through the tet walk for any cell shape.
//!
//! **Wedge meshes** (OpenFOAM `wedge` patches): tracked in 3-D, the wedge patches reflecting
//! specularly (see [`super::boundary`]); [`check_wedges`] refuses a wedge that is not planar or not
//! symmetric about the x-y plane with the axis along x (the dsmcFoam+ convention). Their cell
//! volumes of revolution are the wedge volumes times `2 pi / angle`.
//!
//! **Radial weighting** ([`RadialWeighting`]): cell weight `1 + max_factor r_cell / r_max`
//! (dsmcFoam+'s `maxRadialWeightingFactor`). A particle moving from a cell of weight `w_old` into
//! one of weight `w_new` becomes [`copies`]`(w_old / w_new, u)` particles: for a ratio above one,
//! itself plus `floor(ratio - 1)` clones plus one more with probability `frac(ratio - 1)`; below
//! one, itself with probability `ratio` (deleted otherwise). The expected number of copies is the
//! ratio, so the expected number of real molecules (copies times `w_new`) is `w_old`: mass,
//! momentum and energy are conserved on average (clones are exact copies).

use super::boundary::PatchKind;
use super::geometry::{dot, mag};
use super::track::fast::{CellKind, FastCells, FastPath};
use super::track::TrackError;
use crate::foam::mesh_io::{PolyMesh, Vec3};

/// The 2-D axisymmetric mode's per-cell data.
#[derive(Clone, Debug, Default)]
pub struct Axisymmetric {
    /// Volume of revolution of each cell (`2 pi r_c A`).
    pub cell_volumes: Vec<f64>,
    /// Centroid radius of each cell.
    pub cell_radius: Vec<f64>,
    /// Side faces of cell `c`: `offsets[c]..offsets[c+1]` into `planes` (`n_x, n_y, w`, outward),
    /// `next` (neighbour or [`super::track::fast::NO_CELL`]) and `face`.
    pub offsets: Vec<u32>,
    pub planes: Vec<[f64; 3]>,
    pub next: Vec<u32>,
    pub face: Vec<u32>,
}

impl Axisymmetric {
    /// Build and check the 2-D axisymmetric data (see the module documentation).
    pub fn new(
        mesh: &PolyMesh,
        cells: &super::topology::CellFaces,
        geom: &super::geometry::MeshGeometry,
        kinds: &[PatchKind],
        names: &[String],
        empty_directions: &[Vec3],
    ) -> Result<Axisymmetric, TrackError> {
        check_mode(kinds, names, empty_directions)?;
        check_one_cell_thick(mesh, cells, geom)?;
        check_radii(mesh, cells)?;
        let err = |m: String| Err(TrackError::Axisymmetric(m));
        let planar = FastCells::new(mesh, cells, geom, FastPath::Planar);
        let mut me = Axisymmetric {
            offsets: vec![0],
            ..Default::default()
        };
        for c in 0..cells.len() {
            if planar.kind(c) != CellKind::Planar {
                return err(format!(
                    "cell {c} (centre {} {} {}) is not convex with planar faces: the axisymmetric \
                     tracker needs convex cells (re-mesh it into convex (x, r) cells, or use a \
                     wedge mesh, tracked in 3-D for any cell shape)",
                    geom.cell_centres[c].x, geom.cell_centres[c].y, geom.cell_centres[c].z
                ));
            }
            let slot = planar.slots[c];
            let (mut zlo, mut zhi) = (f64::INFINITY, f64::NEG_INFINITY);
            for i in slot.start as usize..slot.start as usize + slot.n as usize {
                let p = planar.plane(slot, i - slot.start as usize);
                for &l in mesh.faces.get(planar.face[i] as usize) {
                    let z = mesh.points[l as usize].z;
                    zlo = zlo.min(z);
                    zhi = zhi.max(z);
                }
                if p.n[2].abs() > 0.5 {
                    // Front or back (empty) face.
                    continue;
                }
                if p.n[2].abs() > 1e-9 {
                    return err(format!(
                        "face {} of cell {c} is neither normal to z nor parallel to it: the mesh \
                         must be one cell thick in z",
                        planar.face[i]
                    ));
                }
                let m = (p.n[0] * p.n[0] + p.n[1] * p.n[1]).sqrt();
                me.planes.push([p.n[0] / m, p.n[1] / m, p.w / m]);
                me.next.push(planar.next[i]);
                me.face.push(planar.face[i]);
            }
            me.offsets.push(me.planes.len() as u32);
            let thickness = zhi - zlo;
            let area = geom.cell_volumes[c] / thickness;
            let r = geom.cell_centres[c].y.max(0.0);
            me.cell_radius.push(r);
            me.cell_volumes.push(2.0 * std::f64::consts::PI * r * area);
        }
        Ok(me)
    }

    /// The first exit of the meridional path from `cell`, within the time `tau`: (time, index into
    /// `planes`), or `(tau, usize::MAX)` when the path ends inside.
    #[inline]
    pub fn exit(&self, cell: usize, x: &Vec3, u: &Vec3, tau: f64) -> (f64, usize) {
        let (s, e) = (self.offsets[cell] as usize, self.offsets[cell + 1] as usize);
        let mut tmin = tau;
        let mut best = usize::MAX;
        for k in s..e {
            let [nx, ny, w] = self.planes[k];
            if let Some(t) = exit_time(nx, ny, w, x, u, tmin) {
                if t < tmin {
                    tmin = t;
                    best = k;
                }
            }
        }
        (tmin, best)
    }
}

/// The 2-D axisymmetric mode needs no wedge patch and exactly one empty direction, along z.
fn check_mode(
    kinds: &[PatchKind],
    names: &[String],
    empty_directions: &[Vec3],
) -> Result<(), TrackError> {
    let err = |m: String| Err(TrackError::Axisymmetric(m));
    if let Some(p) = kinds.iter().position(|k| *k == PatchKind::Wedge) {
        return err(format!(
            "patch '{}' is a wedge: wedge meshes are axisymmetric by their geometry (tracked \
             in 3-D); the 2-D axisymmetric mode is for meshes one cell thick in z with empty \
             front and back",
            names[p]
        ));
    }
    if empty_directions.len() != 1 || empty_directions[0].z.abs() < 1.0 - 1e-9 {
        return err(format!(
            "the 2-D axisymmetric mode needs a mesh in the x (axis) - y (radius) plane, one \
             cell thick in z with empty front and back patches; the mesh's empty directions \
             are {:?}",
            empty_directions
                .iter()
                .map(|d| [d.x, d.y, d.z])
                .collect::<Vec<_>>()
        ));
    }
    Ok(())
}

/// Every cell spans the mesh's whole z range.
fn check_one_cell_thick(
    mesh: &PolyMesh,
    cells: &super::topology::CellFaces,
    geom: &super::geometry::MeshGeometry,
) -> Result<(), TrackError> {
    let err = |m: String| Err(TrackError::Axisymmetric(m));
    // One cell thick in z: every cell spans the mesh's whole z range (a mesh two cells thick
    // has the same single empty direction but is not the 2-D mode).
    let (mut z_lo, mut z_hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for p in &mesh.points {
        z_lo = z_lo.min(p.z);
        z_hi = z_hi.max(p.z);
    }
    let z_tol = 1e-9 * (z_hi - z_lo).abs().max(f64::MIN_POSITIVE);
    for c in 0..cells.len() {
        let (mut a, mut b) = (f64::INFINITY, f64::NEG_INFINITY);
        for &f in cells.get(c) {
            for &l in mesh.faces.get(f as usize) {
                let z = mesh.points[l as usize].z;
                a = a.min(z);
                b = b.max(z);
            }
        }
        if (a - z_lo).abs() > z_tol || (b - z_hi).abs() > z_tol {
            let cc = geom.cell_centres[c];
            return err(format!(
                "the 2-D axisymmetric mode needs a mesh one cell thick in z (x the axis, y the \
                 radius, empty front and back), but cell {c} (centre {} {} {}) spans z {a} to \
                 {b} of the mesh's {z_lo} to {z_hi}",
                cc.x, cc.y, cc.z
            ));
        }
    }
    Ok(())
}

/// Every point of every cell at y >= 0 (the radius).
fn check_radii(mesh: &PolyMesh, cells: &super::topology::CellFaces) -> Result<(), TrackError> {
    let err = |m: String| Err(TrackError::Axisymmetric(m));
    // Points at y >= 0 (round-off allowed: 1e-12 of the mesh extent).
    let (mut lo, mut hi) = (Vec3::repeat(f64::INFINITY), Vec3::repeat(f64::NEG_INFINITY));
    for p in &mesh.points {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    let tol = 1e-12 * (hi - lo).max();
    for c in 0..cells.len() {
        for &f in cells.get(c) {
            for &l in mesh.faces.get(f as usize) {
                let p = mesh.points[l as usize];
                if p.y < -tol {
                    return err(format!(
                        "point {l} ({} {} {}) of cell {c} has y < 0: in the axisymmetric \
                         mode y is the radius (the axis is y = 0)",
                        p.x, p.y, p.z
                    ));
                }
            }
        }
    }
    Ok(())
}

/// The meridional position and rotated velocity after moving for `t` (SPARTA `axi_remap`).
#[inline]
pub fn remap(x: &mut Vec3, u: &mut Vec3, t: f64) {
    x.x += u.x * t;
    let y1 = x.y + u.y * t;
    let z1 = u.z * t;
    let r = (y1 * y1 + z1 * z1).sqrt();
    x.y = r;
    if r > 0.0 {
        let (c, s) = (y1 / r, z1 / r);
        let (vy, vz) = (u.y, u.z);
        u.y = c * vy + s * vz;
        u.z = -s * vy + c * vz;
    }
}

/// The first time in `[0, tau)` at which the path `x(t) = x + v_x t`, `r(t) = |(r + v_y t, v_z t)|`
/// leaves the half-plane `n_x x + n_y r <= w` (see the module documentation), or `None`.
#[inline]
pub fn exit_time(nx: f64, ny: f64, w: f64, x: &Vec3, u: &Vec3, tau: f64) -> Option<f64> {
    let (x0, r0) = (x.x, x.y);
    let (vx, vy, vz) = (u.x, u.y, u.z);
    let f0 = nx * x0 + ny * r0 - w;
    // r'(0): v_y off the axis, |(v_y, v_z)| on it.
    let rd0 = if r0 > 0.0 {
        vy
    } else {
        (vy * vy + vz * vz).sqrt()
    };
    let fd0 = nx * vx + ny * rd0;
    // On the plane (to round-off) and going out: exit now.
    let eps = 1e-13 * (w.abs() + (nx * x0).abs() + (ny * r0).abs());
    if f0 >= -eps && fd0 > 0.0 {
        return Some(0.0);
    }
    let b = nx * vx;
    if ny.abs() < 1e-14 {
        // A face normal to the axis: straight in time.
        if b > 0.0 {
            let t = -f0 / b;
            if t < tau {
                return Some(t.max(0.0));
            }
        }
        return None;
    }
    let a = w - nx * x0;
    let ny2 = ny * ny;
    let qa = ny2 * (vy * vy + vz * vz) - b * b;
    let qb = 2.0 * (ny2 * r0 * vy + a * b);
    // C = (n_y r)^2 - a^2 = f0 (n_y r + a), without the cancellation.
    let qc = f0 * (ny * r0 + a);
    let mut roots = [f64::NAN; 2];
    if qa == 0.0 {
        if qb != 0.0 {
            roots[0] = -qc / qb;
        }
    } else {
        let disc = qb * qb - 4.0 * qa * qc;
        if disc < 0.0 {
            return None;
        }
        let q = -0.5 * (qb + disc.sqrt().copysign(qb));
        roots[0] = q / qa;
        if q != 0.0 {
            roots[1] = qc / q;
        }
    }
    let mut best: Option<f64> = None;
    for t in roots {
        if !(t > 0.0 && t < tau) {
            continue;
        }
        // A true root (not the squaring's mirror) and going out there.
        let g = a - b * t;
        if g * ny < 0.0 {
            continue;
        }
        let y1 = r0 + vy * t;
        let z1 = vz * t;
        let r = (y1 * y1 + z1 * z1).sqrt();
        if r == 0.0 {
            continue;
        }
        let rd = (y1 * vy + z1 * vz) / r;
        if nx * vx + ny * rd <= 0.0 {
            continue;
        }
        if best.is_none_or(|s| t < s) {
            best = Some(t);
        }
    }
    best
}

/// Check every wedge patch of a mesh: planar, and the pair symmetric about the x-y plane with the
/// axis along x through the origin (normals `(0, a, b)` and `(0, a, -b)`, planes through the x
/// axis). Returns the wedge's full angle (radians), or `None` without wedge patches.
pub fn check_wedges(
    mesh: &PolyMesh,
    geom: &super::geometry::MeshGeometry,
    kinds: &[PatchKind],
) -> Result<Option<f64>, TrackError> {
    let mut normals: Vec<(usize, Vec3)> = Vec::new();
    let (mut lo, mut hi) = (Vec3::repeat(f64::INFINITY), Vec3::repeat(f64::NEG_INFINITY));
    for p in &mesh.points {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    let size = (hi - lo).max().max(1e-300);
    for (pi, k) in kinds.iter().enumerate() {
        if *k != PatchKind::Wedge {
            continue;
        }
        let p = &mesh.patches[pi];
        let err = |m: String| {
            Err(TrackError::Axisymmetric(format!(
                "wedge patch '{}': {m}",
                p.name
            )))
        };
        if p.n_faces == 0 {
            continue;
        }
        let mut sum = Vec3::zeros();
        for f in p.start_face..p.start_face + p.n_faces {
            sum += geom.face_areas[f];
        }
        let n = sum / mag(&sum).max(1e-300);
        for f in p.start_face..p.start_face + p.n_faces {
            let a = geom.face_areas[f];
            let nf = a / mag(&a).max(1e-300);
            let off = dot(&n, &geom.face_centres[f]);
            if dot(&nf, &n) < 1.0 - 1e-6 || off.abs() > 1e-6 * size {
                return err(format!(
                    "face {f} is not on the patch's plane through the x axis (normal ({} {} {}), \
                     patch normal ({} {} {}), distance {off} from the axis): a wedge patch must be \
                     one plane containing the axis",
                    nf.x, nf.y, nf.z, n.x, n.y, n.z
                ));
            }
        }
        if n.x.abs() > 1e-6 {
            return err(format!(
                "its normal ({} {} {}) has an x component: the axis must be the x axis, in the \
                 wedge plane",
                n.x, n.y, n.z
            ));
        }
        normals.push((pi, n));
    }
    if normals.is_empty() {
        return Ok(None);
    }
    let name = |pi: usize| mesh.patches[pi].name.clone();
    if normals.len() != 2 {
        return Err(TrackError::Axisymmetric(format!(
            "{} wedge patches ({}): a wedge mesh has two (front and back)",
            normals.len(),
            normals
                .iter()
                .map(|(p, _)| format!("'{}'", name(*p)))
                .collect::<Vec<_>>()
                .join(", ")
        )));
    }
    let ((p1, n1), (p2, n2)) = (normals[0], normals[1]);
    // Mirror images about the x-y plane: n2 = (n1.x, n1.y, -n1.z).
    if (n2 - Vec3::new(n1.x, n1.y, -n1.z)).norm() > 1e-6 || n1.z.abs() < 1e-9 {
        return Err(TrackError::Axisymmetric(format!(
            "wedge patch '{}' (normal ({} {} {})) is not the mirror image of wedge patch '{}' \
             (normal ({} {} {})) about the x-y plane: the wedge must be symmetric about the \
             meridional plane z = 0 with the axis along x",
            name(p2),
            n2.x,
            n2.y,
            n2.z,
            name(p1),
            n1.x,
            n1.y,
            n1.z
        )));
    }
    // Half-angle: the outward normals are (0, -sin a, +-cos a).
    let half = n1.y.abs().asin();
    Ok(Some(2.0 * half))
}

/// Radial weighting (dsmcFoam+ convention): cell weight `1 + max_factor r_cell / r_max`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RadialWeighting {
    /// `maxRadialWeightingFactor`.
    pub max_factor: f64,
    /// The radius at which the weight is `1 + max_factor` (the domain's largest radius).
    pub r_max: f64,
}

impl RadialWeighting {
    /// The weight at radius `r`.
    #[inline]
    pub fn weight(&self, r: f64) -> f64 {
        1.0 + self.max_factor * r / self.r_max
    }

    /// The weight of every cell from its centroid radius.
    pub fn cell_weights(&self, cell_radius: &[f64]) -> Vec<f64> {
        cell_radius.iter().map(|&r| self.weight(r)).collect()
    }
}

/// How many particles a particle becomes when its weight changes by `ratio = w_old / w_new`, given a
/// uniform random number `u` in [0, 1): `1 + floor(ratio - 1)` plus one with probability
/// `frac(ratio - 1)` for `ratio >= 1`; 1 with probability `ratio` (else 0) below one. The mean is
/// `ratio`.
#[inline]
pub fn copies(ratio: f64, u: f64) -> usize {
    if ratio >= 1.0 {
        let extra = ratio - 1.0;
        let whole = extra.floor();
        1 + whole as usize + usize::from(u < extra - whole)
    } else {
        usize::from(u < ratio)
    }
}

/// The area of revolution of face `f` of a one-cell-thick 2-D axisymmetric mesh: a side face (a
/// rectangle of thickness `t` in z, normal in the x-y plane) sweeps `2 pi r_f |S_f| / t` (Pappus:
/// its length in (x, r) is `|S_f| / t`, its centroid radius `r_f`). `None` for a front or back face
/// (normal along z, or no extent in z): nothing crosses those in the axisymmetric mode. The gas's
/// wall and inflow fluxes and the solid's face sums all use this one definition.
pub fn revolution_area(
    mesh: &PolyMesh,
    geom: &super::geometry::MeshGeometry,
    f: usize,
) -> Option<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &p in mesh.faces.get(f) {
        let z = mesh.points[p as usize].z;
        lo = lo.min(z);
        hi = hi.max(z);
    }
    let t = hi - lo;
    let s = geom.face_areas[f];
    let a = s.norm();
    let nz = s.z / a.max(f64::MIN_POSITIVE);
    (t > 0.0 && nz.abs() < 0.5)
        .then(|| 2.0 * std::f64::consts::PI * geom.face_centres[f].y.max(0.0) * a / t)
}
