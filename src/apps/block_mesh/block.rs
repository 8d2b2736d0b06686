//! Points, cells and boundary faces of one block (OpenFOAM's `block::createPoints`,
//! `block::cells`, `block::createBoundary`), in the block's local point numbering.

use super::spec::{BlockSpec, EdgeSpec};
use crate::foam::mesh_io::Vec3;

/// The block edges as (start vertex, end vertex) in the hex, OpenFOAM's order.
const EDGES: [(usize, usize); 12] = [
    (0, 1),
    (3, 2),
    (7, 6),
    (4, 5),
    (0, 3),
    (1, 2),
    (5, 6),
    (4, 7),
    (0, 4),
    (1, 5),
    (2, 6),
    (3, 7),
];

pub struct Block {
    pub ni: usize,
    pub nj: usize,
    pub nk: usize,
    /// Unscaled point coordinates, `point_label(i, j, k)` order.
    pub points: Vec<Vec3>,
}

impl Block {
    pub fn n_points(&self) -> usize {
        (self.ni + 1) * (self.nj + 1) * (self.nk + 1)
    }

    pub fn n_cells(&self) -> usize {
        self.ni * self.nj * self.nk
    }

    #[inline]
    pub fn point_label(&self, i: usize, j: usize, k: usize) -> usize {
        i + j * (self.ni + 1) + k * (self.ni + 1) * (self.nj + 1)
    }

    /// Create the block's points (unscaled).
    pub fn create(spec: &BlockSpec, vertices: &[Vec3], edges: &[EdgeSpec]) -> Block {
        let [ni, nj, nk] = spec.density;
        let mut b = Block {
            ni,
            nj,
            nk,
            points: Vec::new(),
        };
        let bp: Vec<Vec3> = spec.verts.iter().map(|&v| vertices[v]).collect();
        let ed = EdgeDivisions::new(spec, &bp, edges);
        let mut pts = vec![Vec3::zeros(); b.n_points()];
        for k in 0..=nk {
            for j in 0..=nj {
                for i in 0..=ni {
                    let is_vertex =
                        (i == 0 || i == ni) && (j == 0 || j == nj) && (k == 0 || k == nk);
                    if !is_vertex {
                        pts[b.point_label(i, j, k)] = ed.interior_point(&bp, i, j, k);
                    }
                }
            }
        }
        let corners = [
            (0, 0, 0, bp[0]),
            (ni, 0, 0, bp[1]),
            (ni, nj, 0, bp[2]),
            (0, nj, 0, bp[3]),
            (0, 0, nk, bp[4]),
            (ni, 0, nk, bp[5]),
            (ni, nj, nk, bp[6]),
            (0, nj, nk, bp[7]),
        ];
        for (i, j, k, x) in corners {
            let l = b.point_label(i, j, k);
            pts[l] = x;
        }
        b.points = pts;
        b
    }

    /// The 8 local point labels of cell `(i, j, k)`.
    #[inline]
    pub fn cell(&self, i: usize, j: usize, k: usize) -> [usize; 8] {
        [
            self.point_label(i, j, k),
            self.point_label(i + 1, j, k),
            self.point_label(i + 1, j + 1, k),
            self.point_label(i, j + 1, k),
            self.point_label(i, j, k + 1),
            self.point_label(i + 1, j, k + 1),
            self.point_label(i + 1, j + 1, k + 1),
            self.point_label(i, j + 1, k + 1),
        ]
    }

    /// Number of faces on block face `f` (0..6: x-min, x-max, y-min, y-max, z-min, z-max).
    pub fn n_boundary_faces(&self, f: usize) -> usize {
        match f {
            0 | 1 => self.nj * self.nk,
            2 | 3 => self.ni * self.nk,
            _ => self.ni * self.nj,
        }
    }

    /// The faces on block face `f`, in OpenFOAM's order and point order.
    pub fn boundary_faces(&self, f: usize) -> Vec<[usize; 4]> {
        let (ni, nj, nk) = (self.ni, self.nj, self.nk);
        let pl = |i, j, k| self.point_label(i, j, k);
        let mut out = Vec::with_capacity(self.n_boundary_faces(f));
        match f {
            0 => {
                for k in 0..nk {
                    for j in 0..nj {
                        out.push([
                            pl(0, j, k),
                            pl(0, j, k + 1),
                            pl(0, j + 1, k + 1),
                            pl(0, j + 1, k),
                        ]);
                    }
                }
            }
            1 => {
                for k in 0..nk {
                    for j in 0..nj {
                        out.push([
                            pl(ni, j, k),
                            pl(ni, j + 1, k),
                            pl(ni, j + 1, k + 1),
                            pl(ni, j, k + 1),
                        ]);
                    }
                }
            }
            2 => {
                for i in 0..ni {
                    for k in 0..nk {
                        out.push([
                            pl(i, 0, k),
                            pl(i + 1, 0, k),
                            pl(i + 1, 0, k + 1),
                            pl(i, 0, k + 1),
                        ]);
                    }
                }
            }
            3 => {
                for i in 0..ni {
                    for k in 0..nk {
                        out.push([
                            pl(i, nj, k),
                            pl(i, nj, k + 1),
                            pl(i + 1, nj, k + 1),
                            pl(i + 1, nj, k),
                        ]);
                    }
                }
            }
            4 => {
                for i in 0..ni {
                    for j in 0..nj {
                        out.push([
                            pl(i, j, 0),
                            pl(i, j + 1, 0),
                            pl(i + 1, j + 1, 0),
                            pl(i + 1, j, 0),
                        ]);
                    }
                }
            }
            _ => {
                for i in 0..ni {
                    for j in 0..nj {
                        out.push([
                            pl(i, j, nk),
                            pl(i + 1, j, nk),
                            pl(i + 1, j + 1, nk),
                            pl(i, j + 1, nk),
                        ]);
                    }
                }
            }
        }
        out
    }
}

/// The graded divisions of the 12 block edges: the points along each edge (on its curve when
/// one is defined) and their weights (the fractions of the edge).
struct EdgeDivisions {
    p: Vec<Vec<Vec3>>,
    w: Vec<Vec<f64>>,
    n_curved: usize,
}

impl EdgeDivisions {
    /// `bp` are the block's 8 vertices.
    fn new(spec: &BlockSpec, bp: &[Vec3], edges: &[EdgeSpec]) -> EdgeDivisions {
        let mut p: Vec<Vec<Vec3>> = Vec::with_capacity(12);
        let mut w: Vec<Vec<f64>> = Vec::with_capacity(12);
        let mut n_curved = 0;
        for (e, &(s, t)) in EDGES.iter().enumerate() {
            let n_div = spec.density[e / 4];
            let gs = spec.verts[s];
            let ge = spec.verts[t];
            let mut found = false;
            for ce in edges {
                let cmp = ce.compare(gs, ge);
                if cmp > 0 {
                    let d = spec.grading[e].divisions(n_div);
                    p.push(d.iter().map(|&x| ce.curve.position(x)).collect());
                    w.push(d);
                    found = true;
                } else if cmp < 0 {
                    let d = spec.grading[e].inv().divisions(n_div);
                    let pts: Vec<Vec3> = d.iter().map(|&x| ce.curve.position(x)).collect();
                    let pn = pts.len() - 1;
                    p.push((0..=pn).map(|i| pts[pn - i]).collect());
                    w.push((0..=pn).map(|i| 1.0 - d[pn - i]).collect());
                    found = true;
                }
                if found {
                    n_curved += 1;
                    break;
                }
            }
            if !found {
                let d = spec.grading[e].divisions(n_div);
                let (a, c) = (bp[s], bp[t]);
                p.push(d.iter().map(|&x| a + x * (c - a)).collect());
                w.push(d);
            }
        }
        EdgeDivisions { p, w, n_curved }
    }

    /// Point `(i, j, k)` inside the block or on its faces: the transfinite interpolation of the
    /// 12 graded straight edges, corrected by the curved edges' offsets.
    fn interior_point(&self, bp: &[Vec3], i: usize, j: usize, k: usize) -> Vec3 {
        let (p, w) = (&self.p, &self.w);
        let p000 = bp[0];
        let p100 = bp[1];
        let p110 = bp[2];
        let p010 = bp[3];
        let p001 = bp[4];
        let p101 = bp[5];
        let p111 = bp[6];
        let p011 = bp[7];

        let (w0, w1, w2, w3) = (w[0][i], w[1][i], w[2][i], w[3][i]);
        let (w4, w5, w6, w7) = (w[4][j], w[5][j], w[6][j], w[7][j]);
        let (w8, w9, w10, w11) = (w[8][k], w[9][k], w[10][k], w[11][k]);

        let mut wx1 = (1.0 - w0) * (1.0 - w4) * (1.0 - w8) + w0 * (1.0 - w5) * (1.0 - w9);
        let mut wx2 = (1.0 - w1) * w4 * (1.0 - w11) + w1 * w5 * (1.0 - w10);
        let mut wx3 = (1.0 - w2) * w7 * w11 + w2 * w6 * w10;
        let mut wx4 = (1.0 - w3) * (1.0 - w7) * w8 + w3 * (1.0 - w6) * w9;
        let s = wx1 + wx2 + wx3 + wx4;
        wx1 /= s;
        wx2 /= s;
        wx3 /= s;
        wx4 /= s;

        let mut wy1 = (1.0 - w4) * (1.0 - w0) * (1.0 - w8) + w4 * (1.0 - w1) * (1.0 - w11);
        let mut wy2 = (1.0 - w5) * w0 * (1.0 - w9) + w5 * w1 * (1.0 - w10);
        let mut wy3 = (1.0 - w6) * w3 * w9 + w6 * w2 * w10;
        let mut wy4 = (1.0 - w7) * (1.0 - w3) * w8 + w7 * (1.0 - w2) * w11;
        let s = wy1 + wy2 + wy3 + wy4;
        wy1 /= s;
        wy2 /= s;
        wy3 /= s;
        wy4 /= s;

        let mut wz1 = (1.0 - w8) * (1.0 - w0) * (1.0 - w4) + w8 * (1.0 - w3) * (1.0 - w7);
        let mut wz2 = (1.0 - w9) * w0 * (1.0 - w5) + w9 * w3 * (1.0 - w6);
        let mut wz3 = (1.0 - w10) * w1 * w5 + w10 * w2 * w6;
        let mut wz4 = (1.0 - w11) * (1.0 - w1) * w4 + w11 * (1.0 - w2) * w7;
        let s = wz1 + wz2 + wz3 + wz4;
        wz1 /= s;
        wz2 /= s;
        wz3 /= s;
        wz4 /= s;

        let edgex1 = p000 + (p100 - p000) * w0;
        let edgex2 = p010 + (p110 - p010) * w1;
        let edgex3 = p011 + (p111 - p011) * w2;
        let edgex4 = p001 + (p101 - p001) * w3;

        let edgey1 = p000 + (p010 - p000) * w4;
        let edgey2 = p100 + (p110 - p100) * w5;
        let edgey3 = p101 + (p111 - p101) * w6;
        let edgey4 = p001 + (p011 - p001) * w7;

        let edgez1 = p000 + (p001 - p000) * w8;
        let edgez2 = p100 + (p101 - p100) * w9;
        let edgez3 = p110 + (p111 - p110) * w10;
        let edgez4 = p010 + (p011 - p010) * w11;

        let mut x = (wx1 * edgex1
            + wx2 * edgex2
            + wx3 * edgex3
            + wx4 * edgex4
            + wy1 * edgey1
            + wy2 * edgey2
            + wy3 * edgey3
            + wy4 * edgey4
            + wz1 * edgez1
            + wz2 * edgez2
            + wz3 * edgez3
            + wz4 * edgez4)
            / 3.0;

        if self.n_curved > 0 {
            x += wx1 * (p[0][i] - edgex1)
                + wx2 * (p[1][i] - edgex2)
                + wx3 * (p[2][i] - edgex3)
                + wx4 * (p[3][i] - edgex4)
                + wy1 * (p[4][j] - edgey1)
                + wy2 * (p[5][j] - edgey2)
                + wy3 * (p[6][j] - edgey3)
                + wy4 * (p[7][j] - edgey4)
                + wz1 * (p[8][k] - edgez1)
                + wz2 * (p[9][k] - edgez2)
                + wz3 * (p[10][k] - edgez3)
                + wz4 * (p[11][k] - edgez4);
        }
        x
    }
}
