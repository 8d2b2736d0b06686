//! Point location: which cell (and which tet of it) contains a point.
//!
//! A cell is decomposed as OpenFOAM's `CELL_TETS` point-in-cell test does: for every face of the
//! cell and every edge `(p_i, p_{i+1})` of that face, the tet (cell centre, face centre, `p_i`,
//! `p_{i+1}`). A point is inside the cell when it is inside one of its tets. This is the same
//! decomposition the tracker moves through (so "inside the cell the tracker records" and "inside by
//! this test" mean the same thing), but the arithmetic here is independent of the tracker's: it uses
//! determinants of the tet's edge vectors (signed sub-volumes) rather than plane crossings.
//!
//! Tolerance policy: a point is inside a tet when its signed distance to each of the four tet faces
//! (positive inwards) is at least `-tol`, with `tol = LOCATE_TOL * L` and `L` the cell's length scale
//! (the largest extent of its bounding box). With `LOCATE_TOL = 1e-8` this absorbs the round-off of
//! tracking (about 1e-16 of the coordinates) on any mesh whose coordinates are less than ~1e7 cell
//! sizes from the origin, and it is far below any physical length. Among several candidate tets (a
//! point on a shared face) the one the point is deepest inside wins; a zero-volume tet contains
//! nothing.
//!
//! The spatial index is a uniform bin grid over the mesh bounding box with about one bin per cell;
//! each bin lists the cells whose bounding boxes overlap it (compressed rows of `u32`).

use super::geometry::MeshGeometry;
use super::topology::CellFaces;
use crate::foam::mesh_io::{PolyMesh, Vec3};
use nalgebra::Matrix3;
use rayon::prelude::*;

/// Relative tolerance of the point-in-tet test (see the module documentation).
pub const LOCATE_TOL: f64 = 1e-8;

/// A tet of the decomposition: cell, face of the cell, and the index `pt` of the face edge
/// `(f[pt], f[(pt+1) % n])`.
///
/// The tracker's fast paths (cells tracked by their face planes, see [`super::track::fast`]) only keep
/// the cell: they set `face` to [`Tet::UNRESOLVED`] (and `pt` to 0), meaning "somewhere in `cell`";
/// the tet path resolves such a state with the point-in-cell test when the particle next moves in a
/// tet-tracked cell. Both states are valid tracking states for [`super::track::TrackMesh::track`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Tet {
    pub cell: u32,
    pub face: u32,
    pub pt: u32,
}

impl Tet {
    /// `face` of a state that records the cell only.
    pub const UNRESOLVED: u32 = u32::MAX;

    /// A state recording only the cell.
    pub fn in_cell(cell: u32) -> Tet {
        Tet {
            cell,
            face: Tet::UNRESOLVED,
            pt: 0,
        }
    }

    /// Whether the tet within the cell is known.
    pub fn is_resolved(&self) -> bool {
        self.face != Tet::UNRESOLVED
    }
}

/// Signed distances (positive inside) of `x` from the four faces of tet `(a, b, c, d)`, and the
/// smallest one; `None` for a degenerate tet.
fn tet_margin(a: &Vec3, b: &Vec3, c: &Vec3, d: &Vec3, x: &Vec3) -> Option<f64> {
    let vol = Matrix3::from_columns(&[b - a, c - a, d - a]).determinant();
    if vol == 0.0 || !vol.is_finite() {
        return None;
    }
    // Face opposite each vertex, written as (p, q, r) with the opposite vertex o.
    let faces: [(&Vec3, &Vec3, &Vec3); 4] = [(b, c, d), (a, c, d), (a, b, d), (a, b, c)];
    let opposite: [&Vec3; 4] = [a, b, c, d];
    let mut min = f64::INFINITY;
    for k in 0..4 {
        let (p, q, r) = faces[k];
        let e1 = q - p;
        let e2 = r - p;
        let area2 = e1.cross(&e2).norm();
        if area2 == 0.0 {
            return None;
        }
        let vx = Matrix3::from_columns(&[e1, e2, x - p]).determinant();
        let vo = Matrix3::from_columns(&[e1, e2, opposite[k] - p]).determinant();
        // Same sign as the opposite vertex means inside.
        let dist = vx * vo.signum() / area2;
        if dist < min {
            min = dist;
        }
    }
    Some(min)
}

/// The cell's length scale used by the tolerance: the largest extent of its bounding box.
pub fn cell_length(mesh: &PolyMesh, cells: &CellFaces, cell: usize) -> f64 {
    let (lo, hi) = cell_bbox(mesh, cells, cell);
    let e = hi - lo;
    e.x.max(e.y).max(e.z)
}

fn cell_bbox(mesh: &PolyMesh, cells: &CellFaces, cell: usize) -> (Vec3, Vec3) {
    let mut lo = Vec3::repeat(f64::INFINITY);
    let mut hi = Vec3::repeat(f64::NEG_INFINITY);
    for &f in cells.get(cell) {
        for &p in mesh.faces.get(f as usize) {
            let x = &mesh.points[p as usize];
            lo = lo.inf(x);
            hi = hi.sup(x);
        }
    }
    (lo, hi)
}

/// The tet of `cell` that contains `x` (deepest inside), or `None` when `x` is outside the cell by
/// more than the tolerance. Also returns the margin (signed distance inside, may be slightly
/// negative).
pub fn point_in_cell(
    mesh: &PolyMesh,
    cells: &CellFaces,
    geom: &MeshGeometry,
    cell: usize,
    x: &Vec3,
) -> Option<(Tet, f64)> {
    let tol = LOCATE_TOL * cell_length(mesh, cells, cell);
    point_in_cell_tol(mesh, cells, geom, cell, x, tol)
}

/// As [`point_in_cell`] with the absolute tolerance given.
pub fn point_in_cell_tol(
    mesh: &PolyMesh,
    cells: &CellFaces,
    geom: &MeshGeometry,
    cell: usize,
    x: &Vec3,
    tol: f64,
) -> Option<(Tet, f64)> {
    let cc = &geom.cell_centres[cell];
    let mut best: Option<(Tet, f64)> = None;
    for &f in cells.get(cell) {
        let fc = &geom.face_centres[f as usize];
        let pts = mesh.faces.get(f as usize);
        let n = pts.len();
        for i in 0..n {
            let a = &mesh.points[pts[i] as usize];
            let b = &mesh.points[pts[(i + 1) % n] as usize];
            if let Some(m) = tet_margin(cc, fc, a, b, x) {
                if m >= -tol && best.is_none_or(|(_, bm)| m > bm) {
                    best = Some((
                        Tet {
                            cell: cell as u32,
                            face: f,
                            pt: i as u32,
                        },
                        m,
                    ));
                    if m > 0.0 {
                        // Strictly inside a tet: the tets do not overlap on a valid cell.
                        return best;
                    }
                }
            }
        }
    }
    best
}

/// Whether `x` is inside `cell` (within the tolerance).
pub fn is_in_cell(
    mesh: &PolyMesh,
    cells: &CellFaces,
    geom: &MeshGeometry,
    cell: usize,
    x: &Vec3,
) -> bool {
    point_in_cell(mesh, cells, geom, cell, x).is_some()
}

/// Uniform bin grid over the cells' bounding boxes.
#[derive(Clone, Debug)]
pub struct Locator {
    lo: Vec3,
    hi: Vec3,
    inv_h: Vec3,
    dims: [usize; 3],
    bin_offsets: Vec<u32>,
    bin_cells: Vec<u32>,
    cell_lo: Vec<Vec3>,
    cell_hi: Vec<Vec3>,
}

impl Locator {
    pub fn new(mesh: &PolyMesh, cells: &CellFaces) -> Self {
        let n_cells = cells.len();
        let (cell_lo, cell_hi): (Vec<Vec3>, Vec<Vec3>) = (0..n_cells)
            .into_par_iter()
            .map(|c| {
                let (lo, hi) = cell_bbox(mesh, cells, c);
                let pad = (hi - lo).max() * LOCATE_TOL * 2.0;
                (lo - Vec3::repeat(pad), hi + Vec3::repeat(pad))
            })
            .unzip();
        let mut lo = Vec3::repeat(f64::INFINITY);
        let mut hi = Vec3::repeat(f64::NEG_INFINITY);
        for c in 0..n_cells {
            lo = lo.inf(&cell_lo[c]);
            hi = hi.sup(&cell_hi[c]);
        }
        if n_cells == 0 {
            lo = Vec3::zeros();
            hi = Vec3::zeros();
        }
        let ext = hi - lo;
        // About one bin per cell, bins roughly cubic; a flat direction (2-D mesh) gets one bin.
        let max_ext = ext.max().max(1e-300);
        let live: Vec<f64> = (0..3).map(|d| ext[d].max(max_ext * 1e-3)).collect();
        let vol = live[0] * live[1] * live[2];
        let h = (vol / n_cells.max(1) as f64).cbrt();
        let mut dims = [1usize; 3];
        for d in 0..3 {
            dims[d] = ((ext[d] / h).ceil() as usize).clamp(1, 1 << 12);
        }
        let inv_h = Vec3::new(
            dims[0] as f64 / ext[0].max(1e-300),
            dims[1] as f64 / ext[1].max(1e-300),
            dims[2] as f64 / ext[2].max(1e-300),
        );
        let mut me = Locator {
            lo,
            hi,
            inv_h,
            dims,
            bin_offsets: Vec::new(),
            bin_cells: Vec::new(),
            cell_lo,
            cell_hi,
        };
        let n_bins = dims[0] * dims[1] * dims[2];
        let mut counts = vec![0u32; n_bins + 1];
        for c in 0..n_cells {
            let (a, b) = (me.bin_of(&me.cell_lo[c]), me.bin_of(&me.cell_hi[c]));
            for k in a[2]..=b[2] {
                for j in a[1]..=b[1] {
                    for i in a[0]..=b[0] {
                        counts[me.index([i, j, k]) + 1] += 1;
                    }
                }
            }
        }
        for b in 0..n_bins {
            counts[b + 1] += counts[b];
        }
        let mut cursor = counts.clone();
        let mut bin_cells = vec![0u32; counts[n_bins] as usize];
        for c in 0..n_cells {
            let (a, b) = (me.bin_of(&me.cell_lo[c]), me.bin_of(&me.cell_hi[c]));
            for k in a[2]..=b[2] {
                for j in a[1]..=b[1] {
                    for i in a[0]..=b[0] {
                        let bi = me.index([i, j, k]);
                        bin_cells[cursor[bi] as usize] = c as u32;
                        cursor[bi] += 1;
                    }
                }
            }
        }
        me.bin_offsets = counts;
        me.bin_cells = bin_cells;
        me
    }

    #[inline]
    fn bin_of(&self, x: &Vec3) -> [usize; 3] {
        let mut b = [0usize; 3];
        for d in 0..3 {
            let t = ((x[d] - self.lo[d]) * self.inv_h[d]).floor();
            b[d] = if t.is_nan() || t < 0.0 {
                0
            } else {
                (t as usize).min(self.dims[d] - 1)
            };
        }
        b
    }

    #[inline]
    fn index(&self, b: [usize; 3]) -> usize {
        b[0] + self.dims[0] * (b[1] + self.dims[1] * b[2])
    }

    /// The cells whose bounding boxes may contain `x`.
    pub fn candidates(&self, x: &Vec3) -> &[u32] {
        for d in 0..3 {
            if !(x[d] >= self.lo[d] && x[d] <= self.hi[d]) {
                return &[];
            }
        }
        let bi = self.index(self.bin_of(x));
        &self.bin_cells[self.bin_offsets[bi] as usize..self.bin_offsets[bi + 1] as usize]
    }

    /// The tet containing `x` (deepest inside among the candidate cells), or `None` when `x` is
    /// outside the mesh.
    pub fn locate(
        &self,
        mesh: &PolyMesh,
        cells: &CellFaces,
        geom: &MeshGeometry,
        x: &Vec3,
    ) -> Option<Tet> {
        let mut best: Option<(Tet, f64)> = None;
        for &c in self.candidates(x) {
            let (lo, hi) = (&self.cell_lo[c as usize], &self.cell_hi[c as usize]);
            if (0..3).any(|d| x[d] < lo[d] || x[d] > hi[d]) {
                continue;
            }
            // The padded box is the cell's box grown by 2 LOCATE_TOL of its extent on each side.
            let len = (hi - lo).max() / (1.0 + 4.0 * LOCATE_TOL);
            let tol = LOCATE_TOL * len;
            if let Some((t, m)) = point_in_cell_tol(mesh, cells, geom, c as usize, x, tol) {
                if m > 0.0 {
                    return Some(t);
                }
                if best.is_none_or(|(_, bm)| m > bm) {
                    best = Some((t, m));
                }
            }
        }
        best.map(|(t, _)| t)
    }
}
