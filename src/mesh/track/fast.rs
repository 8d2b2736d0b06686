//! The tracking kind of every cell, and the per-cell data of the fast paths: face planes for
//! convex cells with planar faces, bounds for axis-aligned box cells.
//!
//! Built once by [`FastCells::new`] (called from [`super::TrackMesh::new`]). Every cell gets one
//! kind:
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
//!   ([`super`]).
//!
//! Planarity and convexity are decided with the tolerance `PLANE_TOL * L`, `L` the cell's length
//! scale (largest extent of its bounding box): every point of a face lies within it of the face's
//! plane, and every point of the cell lies on the inner side of every face plane within it. With
//! `PLANE_TOL = 1e-10` this admits the round-off of meshes written with 12 or more significant
//! digits (blockMesh's ascii output), and it is two orders below the point-in-cell tolerance
//! ([`crate::mesh::locate::LOCATE_TOL`]), so a particle tracked by the face planes is inside its cell by
//! the independent tet test. A face's plane is computed once per face (unit area vector, and its
//! dot product with the face centre) and negated exactly for the neighbour, so the two cells of a
//! face agree on it bit for bit.

use super::lattice::Lattice;
use crate::foam::mesh_io::{PolyMesh, Vec3};
use crate::mesh::geometry::{dot, mag, MeshGeometry};
use crate::mesh::locate::cell_length;
use crate::mesh::topology::CellFaces;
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

enum Class {
    Tet,
    Planar,
    AxisBox([f64; 6], [u32; 6]),
}

impl FastCells {
    /// Classify every cell (in parallel) and store the data of the fast ones.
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
        let face_planes = face_planes(geom, mesh.n_faces());
        let classes: Vec<Class> = (0..n_cells)
            .into_par_iter()
            .map(|c| classify(mesh, cells, geom, &face_planes, c, mode))
            .collect();
        for (c, class) in classes.into_iter().enumerate() {
            match class {
                Class::Tet => me.counts[0] += 1,
                Class::Planar => me.push_planar(mesh, cells, &face_planes, c),
                Class::AxisBox(b, sides) => me.push_box(mesh, c, b, sides),
            }
        }
        if me.counts[2] == n_cells {
            me.lattice = Lattice::detect(&me.boxes);
        }
        me
    }

    /// Store the planar cell `c`: its face planes (outward), neighbours and faces.
    fn push_planar(
        &mut self,
        mesh: &PolyMesh,
        cells: &CellFaces,
        face_planes: &[Option<Plane>],
        c: usize,
    ) {
        let n_int = mesh.n_internal_faces();
        let fs = cells.get(c);
        self.slots[c] = CellSlot {
            start: self.next.len() as u32,
            n: fs.len() as u16,
            kind: CellKind::Planar,
        };
        let n = fs.len();
        let base = self.soa.len();
        self.soa.resize(base + 4 * n, 0.0);
        for (k, &f) in fs.iter().enumerate() {
            let fi = f as usize;
            let p = face_planes[fi].expect("planar cells have non-degenerate faces");
            let own = mesh.owner[fi] as usize == c;
            let s = if own { 1.0 } else { -1.0 };
            self.soa[base + k] = s * p.n[0];
            self.soa[base + n + k] = s * p.n[1];
            self.soa[base + 2 * n + k] = s * p.n[2];
            self.soa[base + 3 * n + k] = s * p.w;
            self.next.push(if fi < n_int {
                if own {
                    mesh.neighbour[fi]
                } else {
                    mesh.owner[fi]
                }
            } else {
                NO_CELL
            });
            self.face.push(f);
        }
        self.counts[1] += 1;
    }

    /// Store the box cell `c`: bounds `b` and the faces `sides` in the same order.
    fn push_box(&mut self, mesh: &PolyMesh, c: usize, b: [f64; 6], sides: [u32; 6]) {
        let n_int = mesh.n_internal_faces();
        self.slots[c] = CellSlot {
            start: self.boxes.len() as u32,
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
        self.boxes.push(BoxCell { b, next });
        self.box_face.push(sides);
        self.counts[2] += 1;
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

/// Every face's plane (unit area vector, offset from the face centre) as seen from its owner;
/// `None` for a degenerate face. Computed once per face, so that the two cells of a face agree on
/// it bit for bit.
fn face_planes(geom: &MeshGeometry, n_faces: usize) -> Vec<Option<Plane>> {
    (0..n_faces)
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
        .collect()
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
