//! Fast tracking data: per-cell face planes for convex cells with planar faces, and per-cell
//! bounds for axis-aligned box cells.
//!
//! Built once by [`FastCells::new`] (called from [`super::track::TrackMesh::new`]). Every cell gets
//! one kind:
//!
//! * [`CellKind::AxisBox`]: six planar faces, each normal to a coordinate axis, one per side (the
//!   cells of an axis-aligned blockMesh block, of SPARTA-style Cartesian boxes). Stored as the six
//!   bounds (`lo x y z`, `hi x y z`) and the six neighbours in the same order; the crossing of a
//!   straight path with a side is one subtraction and one multiplication by the reciprocal
//!   velocity component.
//! * [`CellKind::Planar`]: a convex cell whose faces are planar. Stored as the outward unit normal
//!   and offset of each face (`n . x = w` on the face) and the neighbour across it. A straight path
//!   leaves a convex cell through the face plane it meets first, so the exit is the smallest
//!   `(w - n.x) / n.u` over the faces it moves outwards through (`n.u > 0`), exact up to round-off.
//! * [`CellKind::Tet`]: everything else (warped faces, non-convex cells, degenerate faces, two faces
//!   on one plane, as a split face or a polyhedron's boundary face cut in pieces, where the plane
//!   test cannot tell which face the path crosses): tracked through the tet decomposition
//!   ([`super::track`]).
//!
//! Planarity and convexity are decided with the tolerance `PLANE_TOL * L`, `L` the cell's length
//! scale (largest extent of its bounding box): every point of a face lies within it of the face's
//! plane, and every point of the cell lies on the inner side of every face plane within it. With
//! `PLANE_TOL = 1e-10` this admits the round-off of meshes written with 12 or more significant
//! digits (blockMesh's ascii output), and it is two orders below the point-in-cell tolerance
//! ([`super::locate::LOCATE_TOL`]), so a particle tracked by the face planes is inside its cell by
//! the independent tet test. A face's plane is computed once per face (unit area vector, and its
//! dot product with the face centre) and negated exactly for the neighbour, so the two cells of a
//! face agree on it bit for bit.

use super::geometry::{dot, mag, MeshGeometry};
use super::locate::cell_length;
use super::topology::CellFaces;
use crate::foam::mesh_io::{PolyMesh, Vec3};
use rayon::prelude::*;

/// Relative tolerance for planar faces and convex cells (see the module documentation).
pub const PLANE_TOL: f64 = 1e-10;

/// Neighbour label of a face on the boundary.
pub const NO_CELL: u32 = u32::MAX;

/// How a cell is tracked.
#[repr(u8)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum CellKind {
    #[default]
    Tet = 0,
    Planar = 1,
    AxisBox = 2,
}

/// Which fast paths [`FastCells::new`] may choose.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FastPath {
    /// Tet decomposition everywhere (the reference).
    Off,
    /// Face planes for convex planar cells, tets elsewhere.
    Planar,
    /// Axis-aligned boxes, then face planes, then tets (the default).
    #[default]
    Auto,
}

/// Where a cell's data is: `start` indexes `next`/`face` (Planar, `n` entries; the planes are
/// `soa[4 start .. 4 (start + n)]`, see [`FastCells::soa`]) or `boxes`/`box_face` (AxisBox).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[repr(C)]
pub struct CellSlot {
    pub start: u32,
    pub n: u16,
    pub kind: CellKind,
}

/// A face plane seen from one cell: outward unit normal `n`, offset `w` (`n . x = w` on the face).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(32))]
pub struct Plane {
    pub n: [f64; 3],
    pub w: f64,
}

/// An axis-aligned box cell: bounds (`lo x y z`, `hi x y z`) and the neighbour across each side,
/// in the same order ([`NO_CELL`] on the boundary).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub struct BoxCell {
    pub b: [f64; 6],
    pub next: [u32; 6],
}

/// The fast tracking data of a mesh.
#[derive(Clone, Debug, Default)]
pub struct FastCells {
    pub mode: FastPath,
    pub slots: Vec<CellSlot>,
    /// The face planes of the planar cells, component-wise per cell (so that the tests against
    /// all faces of a cell vectorise): a cell with `n` faces at `start` has its outward unit
    /// normals' x components at `soa[4 start ..][..n]`, then the `n` y components, the `n` z
    /// components and the `n` offsets `w` (`n . x = w` on the face).
    pub soa: Vec<f64>,
    pub next: Vec<u32>,
    pub face: Vec<u32>,
    pub boxes: Vec<BoxCell>,
    pub box_face: Vec<[u32; 6]>,
    /// Cells of each kind (Tet, Planar, AxisBox).
    pub counts: [usize; 3],
    /// Set when every cell is an axis-aligned box and together they form one structured lattice
    /// (see [`Lattice`]).
    pub lattice: Option<Lattice>,
}

/// Bits per lattice index in [`Lattice::ijk`].
const IJK_BITS: u32 = 21;

/// A mesh whose cells are all axis-aligned boxes forming one complete structured lattice (one
/// blockMesh block of hexahedra, SPARTA's Cartesian grid), graded or not: `n[a]` cells along
/// axis `a`, the lattice lines `x_0 < x_1 < ... < x_n` per axis, cell `(i, j, k)` the box
/// `[x_i, x_i+1] x [y_j, y_j+1] x [z_k, z_k+1]`, and every lattice-interior side an internal
/// face to the lattice neighbour (no baffles). A straight path from a point of the lattice box
/// to another stays in the (convex) lattice box, so its end cell follows from the end point's
/// indices alone, and the faces it crosses number `|di| + |dj| + |dk|`: no walk, no division,
/// no neighbour data ([`super::track::TrackMesh::track`] uses this for moves that end within
/// one cell of the start along each axis and inside the lattice box; the others take the box
/// walk).
#[derive(Clone, Debug, Default)]
pub struct Lattice {
    /// Cells per axis.
    pub n: [usize; 3],
    /// Per axis, the lattice lines with a sentinel at each end: `[-inf, x_0, ..., x_n, +inf]`,
    /// so that cell `i`'s bounds are `lines[a][i + 1]` and `lines[a][i + 2]`.
    pub lines: [Vec<f64>; 3],
    /// Per cell, its indices packed `i | j << 21 | k << 42`.
    pub ijk: Vec<u64>,
    /// Per lattice index `i + n0 (j + n1 k)`, the cell (empty when the cells are numbered that
    /// way, as blockMesh numbers one block: then the cell is the index).
    pub cell: Vec<u32>,
}

impl Lattice {
    /// The indices of cell `c`.
    #[inline(always)]
    pub fn indices(&self, c: usize) -> [usize; 3] {
        let p = self.ijk[c];
        let m = (1u64 << IJK_BITS) - 1;
        [
            (p & m) as usize,
            ((p >> IJK_BITS) & m) as usize,
            (p >> (2 * IJK_BITS)) as usize,
        ]
    }

    /// The lattice of the box cells `boxes` (cell `c` is `boxes[c]`), if they form one. The bounds
    /// of the cells on one lattice line may differ by round-off (they are face centres): values
    /// within `1e-9` of the axis's smallest cell width are one line, and the line is the smallest
    /// of them; a particle inside the line bounds is then inside its cell's own bounds to that
    /// round-off, far below the point-in-cell tolerance.
    fn detect(boxes: &[BoxCell]) -> Option<Lattice> {
        let n_cells = boxes.len();
        if n_cells == 0 {
            return None;
        }
        let mut n = [0usize; 3];
        let mut tols = [0f64; 3];
        let mut lines: [Vec<f64>; 3] = Default::default();
        for a in 0..3 {
            let min_w = boxes
                .iter()
                .map(|b| b.b[a + 3] - b.b[a])
                .fold(f64::INFINITY, f64::min);
            if !(min_w.is_finite() && min_w > 0.0) {
                return None;
            }
            let tol = 1e-9 * min_w;
            let mut v: Vec<f64> = boxes.iter().flat_map(|b| [b.b[a], b.b[a + 3]]).collect();
            v.sort_unstable_by(f64::total_cmp);
            let mut l = vec![f64::NEG_INFINITY];
            for &x in &v {
                if l.len() == 1 || x - l[l.len() - 1] > tol {
                    l.push(x);
                }
            }
            n[a] = l.len() - 2;
            if n[a] == 0 || n[a] >= 1 << IJK_BITS {
                return None;
            }
            l.push(f64::INFINITY);
            lines[a] = l;
            tols[a] = tol;
        }
        if n[0].checked_mul(n[1])?.checked_mul(n[2])? != n_cells {
            return None;
        }
        // The line within the tolerance of `x` (1 ..= n + 1 in `l`, which has the sentinels).
        let line = |x: f64, l: &[f64], tol: f64| -> Option<usize> {
            let q = l.partition_point(|&y| y <= x + tol).checked_sub(1)?;
            (q >= 1 && q < l.len() - 1 && (x - l[q]).abs() <= tol).then_some(q)
        };
        let mut ijk = vec![0u64; n_cells];
        let mut cell = vec![NO_CELL; n_cells];
        let mut affine = true;
        for (c, b) in boxes.iter().enumerate() {
            let mut id = [0usize; 3];
            for a in 0..3 {
                // Cell i spans lines i + 1 and i + 2 of `lines[a]`.
                let lo = line(b.b[a], &lines[a], tols[a])?;
                let hi = line(b.b[a + 3], &lines[a], tols[a])?;
                if hi != lo + 1 {
                    return None;
                }
                id[a] = lo - 1;
            }
            let li = id[0] + n[0] * (id[1] + n[1] * id[2]);
            if cell[li] != NO_CELL {
                return None;
            }
            cell[li] = c as u32;
            affine &= li == c;
            ijk[c] = id[0] as u64 | (id[1] as u64) << IJK_BITS | (id[2] as u64) << (2 * IJK_BITS);
        }
        // Every lattice-interior side leads to the lattice neighbour, every outer side to the
        // boundary.
        for (c, b) in boxes.iter().enumerate() {
            let p = ijk[c];
            let m = (1u64 << IJK_BITS) - 1;
            let id = [
                (p & m) as usize,
                ((p >> IJK_BITS) & m) as usize,
                (p >> (2 * IJK_BITS)) as usize,
            ];
            for a in 0..3 {
                for (side, d) in [(a, -1isize), (a + 3, 1)] {
                    let mut nb = id;
                    let j = id[a] as isize + d;
                    let expect = if j < 0 || j >= n[a] as isize {
                        NO_CELL
                    } else {
                        nb[a] = j as usize;
                        cell[nb[0] + n[0] * (nb[1] + n[1] * nb[2])]
                    };
                    if b.next[side] != expect {
                        return None;
                    }
                }
            }
        }
        if affine {
            cell = Vec::new();
        }
        Some(Lattice {
            n,
            lines,
            ijk,
            cell,
        })
    }
}

enum Class {
    Tet,
    Planar,
    AxisBox([f64; 6], [u32; 6]),
}

impl FastCells {
    pub fn new(mesh: &PolyMesh, cells: &CellFaces, geom: &MeshGeometry, mode: FastPath) -> Self {
        let n_cells = cells.len();
        let mut me = FastCells {
            mode,
            slots: vec![CellSlot::default(); n_cells],
            ..Default::default()
        };
        // Labels must leave room for NO_CELL.
        if mode == FastPath::Off
            || n_cells >= NO_CELL as usize
            || mesh.n_faces() >= NO_CELL as usize
        {
            me.counts[0] = n_cells;
            return me;
        }
        let face_planes: Vec<Option<Plane>> = (0..mesh.n_faces())
            .into_par_iter()
            .map(|f| {
                let a = geom.face_areas[f];
                let m = mag(&a);
                if !(m.is_finite() && m > 0.0) {
                    return None;
                }
                let n = a / m;
                Some(Plane {
                    n: [n.x, n.y, n.z],
                    w: dot(&n, &geom.face_centres[f]),
                })
            })
            .collect();
        let classes: Vec<Class> = (0..n_cells)
            .into_par_iter()
            .map(|c| classify(mesh, cells, geom, &face_planes, c, mode))
            .collect();
        let n_int = mesh.n_internal_faces();
        for (c, class) in classes.into_iter().enumerate() {
            match class {
                Class::Tet => me.counts[0] += 1,
                Class::Planar => {
                    let fs = cells.get(c);
                    me.slots[c] = CellSlot {
                        start: me.next.len() as u32,
                        n: fs.len() as u16,
                        kind: CellKind::Planar,
                    };
                    let n = fs.len();
                    let base = me.soa.len();
                    me.soa.resize(base + 4 * n, 0.0);
                    for (k, &f) in fs.iter().enumerate() {
                        let fi = f as usize;
                        let p = face_planes[fi].expect("planar cells have non-degenerate faces");
                        let own = mesh.owner[fi] as usize == c;
                        let s = if own { 1.0 } else { -1.0 };
                        me.soa[base + k] = s * p.n[0];
                        me.soa[base + n + k] = s * p.n[1];
                        me.soa[base + 2 * n + k] = s * p.n[2];
                        me.soa[base + 3 * n + k] = s * p.w;
                        me.next.push(if fi < n_int {
                            if own {
                                mesh.neighbour[fi]
                            } else {
                                mesh.owner[fi]
                            }
                        } else {
                            NO_CELL
                        });
                        me.face.push(f);
                    }
                    me.counts[1] += 1;
                }
                Class::AxisBox(b, sides) => {
                    me.slots[c] = CellSlot {
                        start: me.boxes.len() as u32,
                        n: 6,
                        kind: CellKind::AxisBox,
                    };
                    let mut next = [NO_CELL; 6];
                    for (k, &f) in sides.iter().enumerate() {
                        let fi = f as usize;
                        if fi < n_int {
                            next[k] = if mesh.owner[fi] as usize == c {
                                mesh.neighbour[fi]
                            } else {
                                mesh.owner[fi]
                            };
                        }
                    }
                    me.boxes.push(BoxCell { b, next });
                    me.box_face.push(sides);
                    me.counts[2] += 1;
                }
            }
        }
        if me.counts[2] == n_cells {
            me.lattice = Lattice::detect(&me.boxes);
        }
        me
    }

    /// The outward unit normal of face `k` of the planar cell with slot `slot`.
    #[inline]
    pub fn plane_normal(&self, slot: CellSlot, k: usize) -> [f64; 3] {
        self.plane(slot, k).n
    }

    /// The plane of face `k` (in the cell's face order) of the planar cell with slot `slot`.
    #[inline]
    pub fn plane(&self, slot: CellSlot, k: usize) -> Plane {
        let n = slot.n as usize;
        let p = &self.soa[4 * slot.start as usize..][..4 * n];
        Plane {
            n: [p[k], p[n + k], p[2 * n + k]],
            w: p[3 * n + k],
        }
    }

    /// The component-wise planes of a planar hexahedron (six faces), `None` for other cells.
    #[inline(always)]
    pub fn hex_planes(&self, slot: CellSlot) -> Option<&[f64; 24]> {
        if slot.n != 6 || slot.kind != CellKind::Planar {
            return None;
        }
        let s = 4 * slot.start as usize;
        self.soa.get(s..s + 24).and_then(|p| p.try_into().ok())
    }

    /// The kind of cell `c`.
    #[inline]
    pub fn kind(&self, c: usize) -> CellKind {
        self.slots[c].kind
    }
}

fn classify(
    mesh: &PolyMesh,
    cells: &CellFaces,
    geom: &MeshGeometry,
    face_planes: &[Option<Plane>],
    c: usize,
    mode: FastPath,
) -> Class {
    let fs = cells.get(c);
    if fs.len() < 4 || fs.len() > u16::MAX as usize {
        return Class::Tet;
    }
    let len = cell_length(mesh, cells, c);
    if !(len.is_finite() && len > 0.0) {
        return Class::Tet;
    }
    let tol = PLANE_TOL * len;
    let pt = |l: u32| &mesh.points[l as usize];
    let signed = |f: u32| -> Option<(Vec3, f64)> {
        let p = face_planes[f as usize]?;
        let s = if mesh.owner[f as usize] as usize == c {
            1.0
        } else {
            -1.0
        };
        Some((Vec3::new(s * p.n[0], s * p.n[1], s * p.n[2]), s * p.w))
    };
    for &f in fs {
        let Some((n, w)) = signed(f) else {
            return Class::Tet;
        };
        // Planar face.
        for &l in mesh.faces.get(f as usize) {
            if (dot(&n, pt(l)) - w).abs() > tol {
                return Class::Tet;
            }
        }
        // Convex cell: every point of the cell on the inner side of this face's plane.
        for &g in fs {
            for &l in mesh.faces.get(g as usize) {
                if dot(&n, pt(l)) - w > tol {
                    return Class::Tet;
                }
            }
        }
        // The cell centre strictly inside.
        if dot(&n, &geom.cell_centres[c]) - w > -tol {
            return Class::Tet;
        }
    }
    // Two faces on one plane (a split face, a polyhedron's boundary face cut in pieces): the plane
    // test cannot tell which of them the path crosses, so the tet walk takes the cell.
    for (i, &f) in fs.iter().enumerate() {
        let (n, w) = signed(f).expect("checked above");
        for &g in &fs[i + 1..] {
            let (m, v) = signed(g).expect("checked above");
            if dot(&n, &m) > 1.0 - 1e-9 && (w - v).abs() <= tol {
                return Class::Tet;
            }
        }
    }
    if mode == FastPath::Auto && fs.len() == 6 {
        let mut b = [0.0f64; 6];
        let mut sides = [NO_CELL; 6];
        let mut is_box = true;
        for &f in fs {
            let (n, _) = signed(f).expect("checked above");
            let Some(k) = (0..3).find(|&k| n[k].abs() > 1.0 - 1e-12) else {
                is_box = false;
                break;
            };
            let side = if n[k] > 0.0 { k + 3 } else { k };
            if sides[side] != NO_CELL {
                is_box = false;
                break;
            }
            let v = geom.face_centres[f as usize][k];
            if mesh
                .faces
                .get(f as usize)
                .iter()
                .any(|&l| (pt(l)[k] - v).abs() > tol)
            {
                is_box = false;
                break;
            }
            sides[side] = f;
            b[side] = v;
        }
        if is_box && (0..3).all(|k| b[k] < b[k + 3]) {
            return Class::AxisBox(b, sides);
        }
    }
    Class::Planar
}
