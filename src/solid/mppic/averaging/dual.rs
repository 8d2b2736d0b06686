//! `averagingMethod dual` (OpenFOAM `AveragingMethods/Dual`): a field has one value per cell and one
//! per mesh point; a parcel's deposit and the value read back at it are linear in its tet.
//!
//! OpenFOAM decomposes a cell into tets (cell centre, three mesh points of a face triangle); our
//! tracker's tets are (cell centre, face centre, two points of a face edge) (`mesh::track`). The
//! face centre is not a mesh point, so its weight is shared equally among the face's points (the
//! face-centre value is the mean of the point values, exact for a linear field on a parallelogram
//! face). A parcel with barycentric coordinates (b_c, b_f, b_a, b_b) adds `b_c v` to its cell,
//! `b_f v / n` to each of the `n` points of the face, and `b_a v`, `b_b v` to the edge's points; the
//! value read back is the same weighted sum of the slot values (interpolation is the transpose of
//! the deposit), and the gradient is the constant gradient of that linear field in the tet.
//!
//! Slot measures: a cell's is a quarter of its volume; a point's is a quarter of the sum over tets
//! touching it of the tet volume times the point's share of the tet (1 for an edge point, 1/n via
//! the face centre). For any tet the shares are 1/4 each on average over the tet (a uniform
//! distribution of parcels gives a uniform field), and the measures sum to the mesh volume: the
//! integral of a deposited field equals the sum of the deposits exactly.
//!
//! The 2-D axisymmetric mode takes the weights in the meridional plane through the cell centres
//! and measures them per volume of revolution ([`Dual::meridional_measures`]).

use super::Stencil;
use crate::foam::mesh_io::Vec3;
use crate::mesh::locate::Tet;
use crate::mesh::track::TrackMesh;
use nalgebra::Matrix3;

/// The smallest barycentric weight a point must have in a hinted tet for the hint to be taken
/// ([`Dual::stencil_hint`]): far above round-off, so that the search would find the same tet.
pub const HINT_MARGIN: f64 = 1e-6;

/// See `Dual::tet_info`.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(32))]
struct TetInfo {
    pts: [u32; 4],
    face_edge_npt: [u32; 4],
}

#[derive(Clone, Debug)]
pub struct Dual {
    pub n_cells: usize,
    pub measure: Vec<f64>,
    pub inv_measure: Vec<f64>,
    /// Per cell-face slot `j` (the index into `mesh.cells.faces`): the first of its tets (one per
    /// face edge) in `inv` and `degenerate`.
    tet_base: Vec<u32>,
    /// Per cell-face slot: `S / (S.(fc - cc))` and `S.(fc - cc)` (the ray test of
    /// [`resolve_tet`]).
    ray: Vec<[f64; 4]>,
    /// Per tet: the inverse of its edge matrix (face centre, a, b minus the cell centre); zero
    /// and `degenerate` for a tet without volume. Computed once: a parcel's weights are then a
    /// matrix-vector product (the tet search and the weights were 35 % of a step before).
    inv: Vec<Matrix3<f64>>,
    degenerate: Vec<bool>,
    /// Per tet, 32 bytes (one cache line): its face's points when it has at most 4 (a triangle
    /// padded with its first point), its face, its edge points a and b, and `n | pt << 16` (n
    /// the face's number of points, pt the place of a in the face, b the next): one line gives
    /// what a stencil needs.
    tet_info: Vec<TetInfo>,
    /// The 2-D axisymmetric mode: weights and gradients are those of the meridional plane
    /// through the cell centres (see [`Dual::meridional_measures`]).
    axi: bool,
}

/// Edge points of tet `t`.
#[inline]
fn edge(mesh: &TrackMesh, t: &Tet) -> (u32, u32) {
    let f = mesh.mesh.faces.get(t.face as usize);
    let i = t.pt as usize;
    let j = if i + 1 == f.len() { 0 } else { i + 1 };
    (f[i], f[j])
}

impl Dual {
    pub fn new(mesh: &TrackMesh) -> Dual {
        let n_cells = mesh.n_cells();
        let n_points = mesh.mesh.points.len();
        let g = &mesh.geom;
        let axi = mesh.axi.is_some();
        let measure = if axi {
            Self::meridional_measures(mesh)
        } else {
            let mut measure = vec![0.0; n_cells + n_points];
            for c in 0..n_cells {
                measure[c] = 0.25 * g.cell_volumes[c];
                let cc = g.cell_centres[c];
                for &f in mesh.cells.get(c) {
                    let pts = mesh.mesh.faces.get(f as usize);
                    let n = pts.len();
                    let fc = g.face_centres[f as usize];
                    for i in 0..n {
                        let a = pts[i] as usize;
                        let b = pts[(i + 1) % n] as usize;
                        let pa = mesh.mesh.points[a];
                        let pb = mesh.mesh.points[b];
                        let v = Matrix3::from_columns(&[fc - cc, pa - cc, pb - cc])
                            .determinant()
                            .abs()
                            / 6.0;
                        measure[n_cells + a] += 0.25 * v;
                        measure[n_cells + b] += 0.25 * v;
                        let share = 0.25 * v / n as f64;
                        for &p in pts {
                            measure[n_cells + p as usize] += share;
                        }
                    }
                }
            }
            measure
        };
        let inv_measure = measure
            .iter()
            .map(|m| if *m > 0.0 { 1.0 / m } else { 0.0 })
            .collect();
        let n_slots = mesh.cells.faces.len();
        let mut tet_base = Vec::with_capacity(n_slots);
        let mut ray = Vec::with_capacity(n_slots);
        let mut inv = Vec::new();
        let mut degenerate = Vec::new();
        let mut tet_info = Vec::new();
        let face_pts: Vec<[u32; 4]> = (0..mesh.mesh.faces.len())
            .map(|f| {
                let fp = mesh.mesh.faces.get(f);
                let mut p = [0u32; 4];
                if fp.len() <= 4 {
                    for j in 0..4 {
                        p[j] = fp[if j < fp.len() { j } else { 0 }];
                    }
                }
                p
            })
            .collect();
        for c in 0..n_cells {
            let cc = g.cell_centres[c];
            for &f in mesh.cells.get(c) {
                let s = g.face_areas[f as usize];
                let den = s.dot(&(g.face_centres[f as usize] - cc));
                // S / (S.(fc - cc)): the ray test is then one dot product (no division).
                let k = if den != 0.0 { 1.0 / den } else { 0.0 };
                ray.push([s.x * k, s.y * k, s.z * k, den]);
                tet_base.push(inv.len() as u32);
                let n = mesh.mesh.faces.get(f as usize).len() as u32;
                for pt in 0..n {
                    let t = Tet {
                        cell: c as u32,
                        face: f,
                        pt,
                    };
                    let (_, e, ea, eb) = Self::edges(mesh, &t);
                    // (A face of 2^16 points or more: its stencil uses the face list anyway.)
                    tet_info.push(TetInfo {
                        pts: face_pts[f as usize],
                        face_edge_npt: [f, ea, eb, n.min(0xffff) | pt.min(0xffff) << 16],
                    });
                    match e.try_inverse() {
                        Some(m) => {
                            inv.push(m);
                            degenerate.push(false);
                        }
                        None => {
                            inv.push(Matrix3::zeros());
                            degenerate.push(true);
                        }
                    }
                }
            }
        }
        Dual {
            n_cells,
            measure,
            inv_measure,
            tet_base,
            ray,
            inv,
            degenerate,
            tet_info,
            axi,
        }
    }

    /// Slot measures of the 2-D axisymmetric mode. A parcel's z there is not a position (its
    /// azimuth is folded into the meridional plane by the tracker), so its weights are taken in
    /// the plane z = z_c through its cell's centre (`stencil` projects it there). That plane cuts
    /// each tet (cell centre, side-face centre, edge a-b) whose edge straddles it in the triangle
    /// (cc, fc, m), `m = l_a a + l_b b` the edge's crossing point, and in that triangle the tet's
    /// weights are the triangle's barycentric coordinates (b_c, b_f, b_m) with `b_a = l_a b_m`,
    /// `b_b = l_b b_m` (fc lies in the plane: the side faces of a one-cell-thick mesh are
    /// symmetric about it). Grains uniform per volume of revolution have a density proportional
    /// to r in that plane, so a slot's measure is the integral of its weight times `2 pi r` over
    /// the triangles, exactly `2 pi A (2 r_i + r_j + r_k) / 12` for the vertex i of a triangle
    /// of area A (a linear weight times a linear r). A uniform bed then averages to a uniform
    /// field in every slot, and the measures of a cell's triangles sum to its volume of
    /// revolution (Pappus). The planar 3-D quarter volumes would be wrong here: parcels do not
    /// fill the slab's thickness (tests/mppic_axisym.rs: 37.5 % off).
    fn meridional_measures(mesh: &TrackMesh) -> Vec<f64> {
        let g = &mesh.geom;
        let n_cells = mesh.n_cells();
        let mut measure = vec![0.0; n_cells + mesh.mesh.points.len()];
        let two_pi_12 = 2.0 * std::f64::consts::PI / 12.0;
        for c in 0..n_cells {
            let cc = g.cell_centres[c];
            for &f in mesh.cells.get(c) {
                let s = g.face_areas[f as usize];
                if s.z.abs() >= 0.5 * s.norm() {
                    // A front or back face: its tets meet the plane in the cc-fc line at most.
                    continue;
                }
                let pts = mesh.mesh.faces.get(f as usize);
                let n = pts.len();
                let fc = g.face_centres[f as usize];
                for i in 0..n {
                    let (a, b) = (pts[i] as usize, pts[(i + 1) % n] as usize);
                    let (pa, pb) = (mesh.mesh.points[a], mesh.mesh.points[b]);
                    if (pa.z - cc.z) * (pb.z - cc.z) >= 0.0 {
                        continue;
                    }
                    let la = (pb.z - cc.z) / (pb.z - pa.z);
                    let m = pa * la + pb * (1.0 - la);
                    let area =
                        0.5 * ((fc.x - cc.x) * (m.y - cc.y) - (fc.y - cc.y) * (m.x - cc.x)).abs();
                    let (rc, rf, rm) = (cc.y.max(0.0), fc.y.max(0.0), m.y.max(0.0));
                    let k = two_pi_12 * area;
                    measure[c] += k * (2.0 * rc + rf + rm);
                    let share = k * (rc + 2.0 * rf + rm) / n as f64;
                    for &p in pts {
                        measure[n_cells + p as usize] += share;
                    }
                    let im = k * (rc + rf + 2.0 * rm);
                    measure[n_cells + a] += la * im;
                    measure[n_cells + b] += (1.0 - la) * im;
                }
            }
        }
        measure
    }

    /// The parcel's offset from its cell centre, in the meridional plane through the centre in
    /// the axisymmetric mode (see [`Dual::meridional_measures`]).
    #[inline]
    fn offset(&self, mesh: &TrackMesh, x: &Vec3, cell: u32) -> Vec3 {
        let mut d = x - mesh.geom.cell_centres[cell as usize];
        if self.axi {
            d.z = 0.0;
        }
        d
    }

    /// The index of tet (cell, face, pt) in `inv`, if the face is one of the cell's.
    #[inline]
    fn tet_index(&self, mesh: &TrackMesh, t: &Tet) -> Option<u32> {
        let c = t.cell as usize;
        let o = mesh.cells.offsets[c];
        let k = mesh.cells.get(c).iter().position(|&f| f == t.face)?;
        Some(self.tet_base[o + k] + t.pt)
    }

    /// Barycentric coordinates of `d = x - cc` in tet `id`.
    #[inline]
    fn bary(&self, id: u32, d: &Vec3) -> [f64; 4] {
        if self.degenerate[id as usize] {
            return [1.0, 0.0, 0.0, 0.0];
        }
        let l = self.inv[id as usize] * d;
        [1.0 - l.x - l.y - l.z, l.x, l.y, l.z]
    }

    /// [`resolve_tet`] with the precomputed ray data and inverses (the same tet up to round-off
    /// in the face choice for a point on a cell diagonal, where both tets hold it): the tet and
    /// the weights, or None for the point-in-cell fallback.
    #[inline]
    fn resolve_fast(&self, mesh: &TrackMesh, c: usize, d: &Vec3) -> Option<(Tet, u32, [f64; 4])> {
        let o = mesh.cells.offsets[c];
        let faces = mesh.cells.get(c);
        let mut best_k = usize::MAX;
        let mut best_r = f64::NEG_INFINITY;
        for (k, r) in self.ray[o..o + faces.len()].iter().enumerate() {
            if r[3] != 0.0 {
                let x = r[0] * d.x + r[1] * d.y + r[2] * d.z;
                if x > best_r {
                    best_r = x;
                    best_k = k;
                }
            }
        }
        if best_k == usize::MAX {
            return None;
        }
        let f = faces[best_k];
        let base = self.tet_base[o + best_k];
        let n = mesh.mesh.faces.get(f as usize).len() as u32;
        let mut best = (0u32, f64::NEG_INFINITY, [0.0; 4]);
        for pt in 0..n {
            let b = self.bary(base + pt, d);
            let m = b.iter().copied().fold(f64::INFINITY, f64::min);
            if m > best.1 {
                best = (pt, m, b);
                if m >= 0.0 {
                    // Inside this tet: no other tet of the face holds the point deeper (only a
                    // point on a shared side is in two, with the same weights).
                    break;
                }
            }
        }
        if best.1 > -1e-9 {
            let t = Tet {
                cell: c as u32,
                face: f,
                pt: best.0,
            };
            return Some((t, base + best.0, best.2));
        }
        None
    }

    /// Edge matrix of the tet (columns: face centre, a, b minus the cell centre).
    #[inline]
    fn edges(mesh: &TrackMesh, t: &Tet) -> (Vec3, Matrix3<f64>, u32, u32) {
        let (a, b) = edge(mesh, t);
        let cc = mesh.geom.cell_centres[t.cell as usize];
        let fc = mesh.geom.face_centres[t.face as usize];
        let pa = mesh.mesh.points[a as usize];
        let pb = mesh.mesh.points[b as usize];
        (
            cc,
            Matrix3::from_columns(&[fc - cc, pa - cc, pb - cc]),
            a,
            b,
        )
    }

    #[inline]
    pub fn stencil(&self, mesh: &TrackMesh, x: &Vec3, t: &Tet) -> Stencil {
        let d = self.offset(mesh, x, t.cell);
        // A degenerate tet holds no volume: `bary` gives the deposit to the cell.
        // The axisymmetric mode: the tracker's tet holds the parcel at its own z, not its
        // projection into the meridional plane (a tet of a front or back edge, say): search.
        let found = if t.is_resolved() && !self.axi {
            self.tet_index(mesh, t)
                .map(|id| (*t, id, self.bary(id, &d)))
        } else {
            self.resolve_fast(mesh, t.cell as usize, &d)
        };
        let (t, id, w) = match found {
            Some(r) => r,
            None => {
                let t = resolve_tet(mesh, &(mesh.geom.cell_centres[t.cell as usize] + d), t.cell);
                let id = self
                    .tet_index(mesh, &t)
                    .expect("point_in_cell returns a tet of the cell");
                (t, id, self.bary(id, &d))
            }
        };
        self.build(t.cell, id, w)
    }

    /// [`Dual::stencil`], trying first tet `hint` (the parcel's tet in the previous update,
    /// `Averages::hint`; any value is safe): when the tracker left only the cell, the hint's
    /// tet is one of that cell's and the point is inside it by a margin (every weight above
    /// [`HINT_MARGIN`]), that tet is the one the search finds: the ray test picks its face (the
    /// point is well inside the face's pyramid) and no other tet of the face holds the point.
    /// The weights are then computed as the search computes them (the same numbers). The
    /// packing correction moves a parcel a small fraction of a cell, so the update after it
    /// mostly hits; a miss costs one matrix-vector product.
    #[inline]
    pub fn stencil_hint(&self, mesh: &TrackMesh, x: &Vec3, t: &Tet, hint: u32) -> Stencil {
        let id = hint as usize;
        if !t.is_resolved() && id < self.inv.len() && !self.degenerate[id] {
            let c = t.cell as usize;
            let o = mesh.cells.offsets[c];
            let n = mesh.cells.get(c).len();
            // The cell's tets: from its first face's first tet to the next cell's first.
            let first = self.tet_base[o] as usize;
            let end = if o + n < self.tet_base.len() {
                self.tet_base[o + n] as usize
            } else {
                self.inv.len()
            };
            if id >= first && id < end {
                let d = self.offset(mesh, x, t.cell);
                let w = self.bary(hint, &d);
                if w.iter().all(|&x| x > HINT_MARGIN) {
                    return self.build(t.cell, hint, w);
                }
            }
        }
        self.stencil(mesh, x, t)
    }

    /// The stencil of a parcel with barycentric weights `b` (cell centre, face centre, a, b) in
    /// tet `id` of `cell`. For a face of at most 4 points, point j's weight is the face-centre
    /// share `b[1] / n` plus the edge weight `b[2]` if it is the tet's point a (j = pt), `b[3]` if
    /// it is point b (j = pt + 1 mod n): the sums `share + b[2] + 0` and `share + 0 + b[3]`
    /// (`share + 0 + 0` for the others), in that order, as a point-by-point comparison with a and
    /// b computes them (the same numbers, zeros' signs included), from the tables of
    /// [`Dual::new`] (no face list read).
    #[inline(always)]
    fn build(&self, cell: u32, id: u32, b: [f64; 4]) -> Stencil {
        let info = &self.tet_info[id as usize];
        let [face, ea, eb, npt] = info.face_edge_npt;
        let (n, pt) = (npt & 0xffff, npt >> 16);
        if n <= 4 {
            let share = b[1] / n as f64;
            let base = share + 0.0;
            let mut w = [b[0], 0.0, 0.0, 0.0, 0.0];
            for j in 0..4 {
                if (j as u32) < n {
                    w[1 + j] = base;
                }
            }
            let jb = if pt + 1 == n { 0 } else { pt + 1 };
            w[1 + pt as usize] = (share + b[2]) + 0.0;
            w[1 + jb as usize] = base + b[3];
            Stencil {
                cell,
                tet: id,
                pts: info.pts,
                w,
            }
        } else {
            Stencil {
                cell,
                tet: id,
                pts: [face, ea, eb, Stencil::LONG_FACE],
                w: [b[0], b[1], b[2], b[3], 0.0],
            }
        }
    }

    /// Ask the cache for tet `id`'s inverse and table line (a hint, no effect on the results;
    /// nothing for an id out of range). The passes over the parcels call it a few parcels
    /// ahead: the tets' data (72 + 32 bytes a tet) are read in a random order within each cell
    /// and missed the cache on nearly every parcel (half the time of the stencil pass was the
    /// inverse's load).
    #[inline(always)]
    pub fn prefetch_tet(&self, id: u32) {
        #[cfg(target_arch = "x86_64")]
        if let (Some(m), Some(t)) = (self.inv.get(id as usize), self.tet_info.get(id as usize)) {
            let p = m as *const Matrix3<f64> as *const i8;
            // SAFETY: a prefetch never faults; `p` and `p + 64` are inside `self.inv` or one
            // line past the 72-byte element at most, `t` is an element (a prefetch of any
            // address is allowed).
            unsafe {
                use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
                _mm_prefetch::<_MM_HINT_T0>(p);
                _mm_prefetch::<_MM_HINT_T0>(p.wrapping_add(64));
                _mm_prefetch::<_MM_HINT_T0>(t as *const TetInfo as *const i8);
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = id;
    }

    /// The tet's face and edge points (face, a, b) of a dual stencil.
    #[inline]
    pub fn face_edge(&self, s: &Stencil) -> (u32, u32, u32) {
        let [f, a, b, _] = self.tet_info[s.tet as usize].face_edge_npt;
        (f, a, b)
    }

    #[inline(always)]
    pub fn scatter<const K: usize>(
        &self,
        mesh: &TrackMesh,
        s: &Stencil,
        v: [f64; K],
        data: &mut [[f64; K]],
    ) {
        let nc = self.n_cells;
        let add = |d: &mut [f64; K], w: f64| {
            for k in 0..K {
                d[k] += w * v[k];
            }
        };
        add(&mut data[s.cell as usize], s.w[0]);
        if !s.long_face() {
            for j in 0..4 {
                add(&mut data[nc + s.pts[j] as usize], s.w[1 + j]);
            }
            return;
        }
        let pts = mesh.mesh.faces.get(s.pts[0] as usize);
        let wf = s.w[1] / pts.len() as f64;
        for &p in pts {
            add(&mut data[nc + p as usize], wf);
        }
        add(&mut data[nc + s.pts[1] as usize], s.w[2]);
        add(&mut data[nc + s.pts[2] as usize], s.w[3]);
    }

    /// Mean of the face's point values.
    #[inline]
    fn face_value<const K: usize>(
        &self,
        mesh: &TrackMesh,
        face: u32,
        data: &[[f64; K]],
    ) -> [f64; K] {
        let nc = self.n_cells;
        let pts = mesh.mesh.faces.get(face as usize);
        let mut r = [0.0; K];
        for &p in pts {
            let d = &data[nc + p as usize];
            for k in 0..K {
                r[k] += d[k];
            }
        }
        let inv = 1.0 / pts.len() as f64;
        for x in r.iter_mut() {
            *x *= inv;
        }
        r
    }

    #[inline(always)]
    pub fn gather<const K: usize>(
        &self,
        mesh: &TrackMesh,
        s: &Stencil,
        data: &[[f64; K]],
    ) -> [f64; K] {
        let nc = self.n_cells;
        if !s.long_face() {
            let c = &data[s.cell as usize];
            let mut r = [0.0; K];
            for k in 0..K {
                r[k] = s.w[0] * c[k];
            }
            for j in 0..4 {
                let d = &data[nc + s.pts[j] as usize];
                for k in 0..K {
                    r[k] += s.w[1 + j] * d[k];
                }
            }
            return r;
        }
        let fv = self.face_value(mesh, s.pts[0], data);
        let c = &data[s.cell as usize];
        let pa = &data[nc + s.pts[1] as usize];
        let pb = &data[nc + s.pts[2] as usize];
        let mut r = [0.0; K];
        for k in 0..K {
            r[k] = s.w[0] * c[k] + s.w[1] * fv[k] + s.w[2] * pa[k] + s.w[3] * pb[k];
        }
        r
    }

    /// The value of every component at the parcel and the gradients of components `k0` and `k1`,
    /// reading the slots once: the same numbers as [`Dual::gather`] and two [`Dual::grad`] (each
    /// is computed with the same operations in the same order).
    #[inline(always)]
    pub fn gather_grad2<const K: usize>(
        &self,
        mesh: &TrackMesh,
        s: &Stencil,
        data: &[[f64; K]],
        k0: usize,
        k1: usize,
    ) -> ([f64; K], Vec3, Vec3) {
        let g = self.gather(mesh, s, data);
        if self.degenerate[s.tet as usize] {
            return (g, Vec3::zeros(), Vec3::zeros());
        }
        let nc = self.n_cells;
        let [face, ea, eb, npt] = self.tet_info[s.tet as usize].face_edge_npt;
        // The face value (mean of the face's points): for a face of at most 4 points the stencil
        // holds them in the face's order.
        let (mut f0, mut f1) = (0.0, 0.0);
        let n = if !s.long_face() {
            let n = (npt & 0xffff) as usize;
            for &p in &s.pts[..n] {
                let d = &data[nc + p as usize];
                f0 += d[k0];
                f1 += d[k1];
            }
            n
        } else {
            let pts = mesh.mesh.faces.get(face as usize);
            for &p in pts {
                let d = &data[nc + p as usize];
                f0 += d[k0];
                f1 += d[k1];
            }
            pts.len()
        };
        let inv_n = 1.0 / n as f64;
        let (f0, f1) = (f0 * inv_n, f1 * inv_n);
        let inv = &self.inv[s.tet as usize];
        let c = &data[s.cell as usize];
        let pa = &data[nc + ea as usize];
        let pb = &data[nc + eb as usize];
        let d0 = Vec3::new(f0 - c[k0], pa[k0] - c[k0], pb[k0] - c[k0]);
        let d1 = Vec3::new(f1 - c[k1], pa[k1] - c[k1], pb[k1] - c[k1]);
        let it = inv.transpose();
        (g, self.meridional(it * d0), self.meridional(it * d1))
    }

    /// A gradient in the axisymmetric mode has no azimuthal (z) component: the fields are
    /// axisymmetric. (In the tet it is round-off: the front and back points of an edge hold the
    /// same deposits over the same measures.)
    #[inline]
    fn meridional(&self, mut g: Vec3) -> Vec3 {
        if self.axi {
            g.z = 0.0;
        }
        g
    }

    /// Gradient of component `k` of the linear field in the parcel's tet.
    #[inline]
    pub fn grad<const K: usize>(
        &self,
        mesh: &TrackMesh,
        s: &Stencil,
        data: &[[f64; K]],
        k: usize,
    ) -> Vec3 {
        let nc = self.n_cells;
        if self.degenerate[s.tet as usize] {
            return Vec3::zeros();
        }
        let inv = &self.inv[s.tet as usize];
        let (face, a, b) = self.face_edge(s);
        let phi_c = data[s.cell as usize][k];
        let d = Vec3::new(
            self.face_value(mesh, face, data)[k] - phi_c,
            data[nc + a as usize][k] - phi_c,
            data[nc + b as usize][k] - phi_c,
        );
        // phi(x) = phi_c + d . (E^-1 (x - cc))  =>  grad phi = E^-T d.
        self.meridional(inv.transpose() * d)
    }
}

/// The tet of `cell` that holds `x`, for a tracking state that records the cell only (the
/// tracker's fast paths, [`Tet::UNRESOLVED`]). The face: the one through which the ray from the cell
/// centre to `x` leaves the cell (largest `S.(x - cc) / S.(fc - cc)`, exact for a convex cell with
/// planar faces); the edge: the tet of that face in which `x` is deepest (largest smallest
/// barycentric coordinate). If `x` is still outside that tet by more than round-off (a non-convex
/// cell), the point-in-cell test of `mesh::locate` decides.
pub fn resolve_tet(mesh: &TrackMesh, x: &Vec3, cell: u32) -> Tet {
    let c = cell as usize;
    let cc = mesh.geom.cell_centres[c];
    let d = x - cc;
    let mut best_f = u32::MAX;
    let mut best_r = f64::NEG_INFINITY;
    for &f in mesh.cells.get(c) {
        let s = mesh.geom.face_areas[f as usize];
        let den = s.dot(&(mesh.geom.face_centres[f as usize] - cc));
        if den != 0.0 {
            let r = s.dot(&d) / den;
            if r > best_r {
                best_r = r;
                best_f = f;
            }
        }
    }
    if best_f != u32::MAX {
        let n = mesh.mesh.faces.get(best_f as usize).len();
        let mut best = (0u32, f64::NEG_INFINITY);
        for pt in 0..n as u32 {
            let t = Tet {
                cell,
                face: best_f,
                pt,
            };
            let b = barycentric(mesh, x, &t);
            let m = b.iter().copied().fold(f64::INFINITY, f64::min);
            if m > best.1 {
                best = (pt, m);
            }
        }
        if best.1 > -1e-9 {
            return Tet {
                cell,
                face: best_f,
                pt: best.0,
            };
        }
    }
    crate::mesh::locate::point_in_cell(&mesh.mesh, &mesh.cells, &mesh.geom, c, x)
        .map(|(t, _)| t)
        .unwrap_or(Tet {
            cell,
            face: mesh.cells.get(c)[0],
            pt: 0,
        })
}

/// Barycentric coordinates (cell centre, face centre, a, b) of `x` in tet `t` (resolved).
#[inline]
pub fn barycentric(mesh: &TrackMesh, x: &Vec3, t: &Tet) -> [f64; 4] {
    let (cc, e, _, _) = Dual::edges(mesh, t);
    match e.try_inverse() {
        Some(inv) => {
            let l = inv * (x - cc);
            [1.0 - l.x - l.y - l.z, l.x, l.y, l.z]
        }
        None => [1.0, 0.0, 0.0, 0.0],
    }
}
