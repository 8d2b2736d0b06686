//! The structured-lattice path: on a mesh whose cells are all axis-aligned boxes forming one
//! complete lattice, a short move ends from the end point alone ([`Lattice::end`]).

use super::fast::{BoxCell, NO_CELL};
use crate::foam::mesh_io::Vec3;

/// Bits per lattice index in [`Lattice::ijk`].
const IJK_BITS: u32 = 21;

/// A mesh whose cells are all axis-aligned boxes forming one complete structured lattice (one
/// blockMesh block of hexahedra, SPARTA's Cartesian grid), graded or not: `n[a]` cells along
/// axis `a`, the lattice lines `x_0 < x_1 < ... < x_n` per axis, cell `(i, j, k)` the box
/// `[x_i, x_i+1] x [y_j, y_j+1] x [z_k, z_k+1]`, and every lattice-interior side an internal
/// face to the lattice neighbour (no baffles). A straight path from a point of the lattice box
/// to another stays in the (convex) lattice box, so its end cell follows from the end point's
/// indices alone, and the faces it crosses number `|di| + |dj| + |dk|`: no walk, no division,
/// no neighbour data ([`super::TrackMesh::track`] uses this for moves that end within one cell
/// of the start along each axis and inside the lattice box; the others take the box walk).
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

/// Unpack the indices packed in [`Lattice::ijk`].
#[inline(always)]
fn unpack(p: u64) -> [usize; 3] {
    let m = (1u64 << IJK_BITS) - 1;
    [
        (p & m) as usize,
        ((p >> IJK_BITS) & m) as usize,
        (p >> (2 * IJK_BITS)) as usize,
    ]
}

impl Lattice {
    /// The indices of cell `c`.
    #[inline(always)]
    pub fn indices(&self, c: usize) -> [usize; 3] {
        unpack(self.ijk[c])
    }

    /// The end of a straight move from lattice cell `c` to the end point `e`, when `e` is inside
    /// the lattice box and at most one cell from `c` along each axis: the end cell and the number
    /// of faces crossed (`|di| + |dj| + |dk|`). `None` otherwise (the box walk takes the move;
    /// also for a NaN end point). Branch-free up to the final test.
    #[inline(always)]
    pub fn end(&self, c: usize, e: &Vec3) -> Option<(u32, usize)> {
        let id = self.indices(c);
        let mut ok = true;
        let mut crossings = 0usize;
        let mut to = [0usize; 3];
        for a in 0..3 {
            // Cell i spans lines[i + 1] to lines[i + 2]; the sentinels (-inf, +inf) at both ends
            // keep every index below in range: j is usize::MAX (below the lattice), 0 ..= n.
            let lines = &self.lines[a];
            let (i, ea) = (id[a], e[a]);
            let up = (ea > lines[i + 2]) as usize;
            let down = (ea < lines[i + 1]) as usize;
            let j = (i + up).wrapping_sub(down);
            ok &= (j < self.n[a])
                & (ea >= lines[j.wrapping_add(1)])
                & (ea <= lines[j.wrapping_add(2)]);
            crossings += up + down;
            to[a] = j;
        }
        if !ok {
            return None;
        }
        let li = to[0] + self.n[0] * (to[1] + self.n[1] * to[2]);
        Some((
            if self.cell.is_empty() {
                li as u32
            } else {
                self.cell[li]
            },
            crossings,
        ))
    }

    /// The lattice of the box cells `boxes` (cell `c` is `boxes[c]`), if they form one. The bounds
    /// of the cells on one lattice line may differ by round-off (they are face centres): values
    /// within `1e-9` of the axis's smallest cell width are one line, and the line is the smallest
    /// of them; a particle inside the line bounds is then inside its cell's own bounds to that
    /// round-off, far below the point-in-cell tolerance.
    pub(super) fn detect(boxes: &[BoxCell]) -> Option<Lattice> {
        let n_cells = boxes.len();
        if n_cells == 0 {
            return None;
        }
        let mut n = [0usize; 3];
        let mut tols = [0f64; 3];
        let mut lines: [Vec<f64>; 3] = Default::default();
        for a in 0..3 {
            let (l, tol) = axis_lines(boxes, a)?;
            // The lines x_0 ..= x_n and the two sentinels.
            n[a] = l.len() - 3;
            lines[a] = l;
            tols[a] = tol;
        }
        if n[0].checked_mul(n[1])?.checked_mul(n[2])? != n_cells {
            return None;
        }
        let (ijk, mut cell, affine) = index_cells(boxes, n, &lines, tols)?;
        if !sides_match(boxes, n, &ijk, &cell) {
            return None;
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

/// The lattice lines of axis `a` with their sentinels (`[-inf, x_0, ..., x_n, +inf]`) and the
/// tolerance within which bounds are one line; `None` for degenerate widths or too many cells.
fn axis_lines(boxes: &[BoxCell], a: usize) -> Option<(Vec<f64>, f64)> {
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
    let n = l.len() - 2;
    if n == 0 || n >= 1 << IJK_BITS {
        return None;
    }
    l.push(f64::INFINITY);
    Some((l, tol))
}

/// Each cell's packed indices, the cell of each lattice index, and whether the cells are numbered
/// in lattice order; `None` when a cell does not span exactly one interval per axis or two cells
/// claim one index.
fn index_cells(
    boxes: &[BoxCell],
    n: [usize; 3],
    lines: &[Vec<f64>; 3],
    tols: [f64; 3],
) -> Option<(Vec<u64>, Vec<u32>, bool)> {
    let n_cells = boxes.len();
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
    Some((ijk, cell, affine))
}

/// Whether every lattice-interior side leads to the lattice neighbour and every outer side to the
/// boundary.
fn sides_match(boxes: &[BoxCell], n: [usize; 3], ijk: &[u64], cell: &[u32]) -> bool {
    for (c, b) in boxes.iter().enumerate() {
        let id = unpack(ijk[c]);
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
                    return false;
                }
            }
        }
    }
    true
}
