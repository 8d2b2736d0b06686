//! The fast path of convex cells with planar faces ([`super::fast::CellKind::Planar`]): the end
//! point against the face planes (`n.x <= w`); only if it is outside, the first plane the path
//! crosses (`(w - n.x)/n.u` over the planes with `n.u > 0`), branch-free. A straight path leaves a
//! convex cell through the face plane it meets first, so the exit is exact up to round-off. The
//! planes are stored component-wise per cell ([`super::fast::FastCells::soa`]); hexahedra are
//! tested two planes at a time (SSE2, the same operations in the same order as the scalar code, so
//! the same results bit for bit).

use super::fast::{CellSlot, FastCells};
use super::walk::{Family, MoveArgs, MoveState, ParticleMut, Path, NONE};
use super::{Outcome, TrackError, TrackMesh};
use crate::foam::mesh_io::Vec3;

/// Whether the end point `e` is outside one of the face planes `p` (component-wise,
/// [`FastCells::soa`]: `n` x components, `n` y, `n` z, `n` offsets): no division, no branch per
/// plane.
#[inline(always)]
pub(super) fn plane_outside(p: &[f64], e: &Vec3) -> bool {
    let n = p.len() / 4;
    let (nx, rest) = p.split_at(n);
    let (ny, rest) = rest.split_at(n);
    let (nz, w) = rest.split_at(n);
    let mut out = false;
    for k in 0..n {
        out |= nx[k] * e.x + ny[k] * e.y + nz[k] * e.z > w[k];
    }
    out
}

/// The exit of the path `x + ue t`, `0 <= t < tau`, from a convex cell with the face planes `p`
/// (see [`plane_outside`]), once the end point is known to be outside: the time and the plane
/// index of the first plane the path crosses, branch-free, or `(tau, NONE)`.
#[inline(always)]
pub(super) fn plane_crossing(p: &[f64], x: &Vec3, ue: &Vec3, tau: f64) -> (f64, usize) {
    let n = p.len() / 4;
    let (nx, rest) = p.split_at(n);
    let (ny, rest) = rest.split_at(n);
    let (nz, w) = rest.split_at(n);
    let mut tmin = tau;
    let mut best = NONE;
    for k in 0..n {
        let nd = nx[k] * ue.x + ny[k] * ue.y + nz[k] * ue.z;
        let gap = w[k] - (nx[k] * x.x + ny[k] * x.y + nz[k] * x.z);
        // Planes it does not move out through get nd = +0: t is +inf or NaN, never below tmin.
        let ndp = if nd > 0.0 { nd } else { 0.0 };
        let t = gap.max(0.0) / ndp;
        let closer = t < tmin;
        tmin = if closer { t } else { tmin };
        best = if closer { k } else { best };
    }
    (tmin, best)
}

/// Whether the end point `e` is inside (on the inner side of, or on, every face plane of) the
/// hexahedron with the component-wise planes `p` (six x, six y, six z, six offsets): the negation
/// of [`plane_outside`] for six planes, vectorised.
#[inline(always)]
pub(super) fn hex_inside(p: &[f64; 24], e: &Vec3) -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::*;
        // SSE2 is part of x86_64: no feature detection. Two planes per register; the same
        // operations in the same order as the scalar test, so the same result bit for bit.
        #[allow(unused_unsafe)]
        unsafe {
            let q = p.as_ptr();
            let ex = _mm_set1_pd(e.x);
            let ey = _mm_set1_pd(e.y);
            let ez = _mm_set1_pd(e.z);
            let mut out = _mm_setzero_pd();
            for j in 0..3 {
                let d = _mm_add_pd(
                    _mm_add_pd(
                        _mm_mul_pd(_mm_loadu_pd(q.add(2 * j)), ex),
                        _mm_mul_pd(_mm_loadu_pd(q.add(6 + 2 * j)), ey),
                    ),
                    _mm_mul_pd(_mm_loadu_pd(q.add(12 + 2 * j)), ez),
                );
                out = _mm_or_pd(out, _mm_cmpgt_pd(d, _mm_loadu_pd(q.add(18 + 2 * j))));
            }
            _mm_movemask_pd(out) == 0
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let mut out = false;
        for k in 0..6 {
            out |= p[k] * e.x + p[6 + k] * e.y + p[12 + k] * e.z > p[18 + k];
        }
        !out
    }
}

/// The planes of the hexahedron with the component-wise planes `p` (see [`hex_inside`]) that the
/// end point `e` is outside of, as a bit mask (bit k: plane k): zero exactly when
/// [`hex_inside`] is true (the same operations, bit for bit).
#[inline(always)]
pub(super) fn hex_outside(p: &[f64; 24], e: &Vec3) -> u32 {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::*;
        #[allow(unused_unsafe)]
        unsafe {
            let q = p.as_ptr();
            let ex = _mm_set1_pd(e.x);
            let ey = _mm_set1_pd(e.y);
            let ez = _mm_set1_pd(e.z);
            let mut mask = 0u32;
            for j in 0..3 {
                let d = _mm_add_pd(
                    _mm_add_pd(
                        _mm_mul_pd(_mm_loadu_pd(q.add(2 * j)), ex),
                        _mm_mul_pd(_mm_loadu_pd(q.add(6 + 2 * j)), ey),
                    ),
                    _mm_mul_pd(_mm_loadu_pd(q.add(12 + 2 * j)), ez),
                );
                let out = _mm_cmpgt_pd(d, _mm_loadu_pd(q.add(18 + 2 * j)));
                mask |= (_mm_movemask_pd(out) as u32) << (2 * j);
            }
            mask
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let mut mask = 0u32;
        for k in 0..6 {
            mask |= ((p[k] * e.x + p[6 + k] * e.y + p[12 + k] * e.z > p[18 + k]) as u32) << k;
        }
        mask
    }
}

/// The crossing of the path `x + ue t` with plane `k` of a hexahedron (component-wise planes
/// `p`), when it is the only plane the end point is outside of: `(t, k)` for `t < tau`, else
/// `(tau, NONE)` (the end point outside by round-off only). The arithmetic of
/// [`hex_crossing`] for that plane, so the same time when both pick it.
#[inline(always)]
pub(super) fn hex_plane_crossing(
    p: &[f64; 24],
    k: usize,
    x: &Vec3,
    ue: &Vec3,
    tau: f64,
) -> (f64, usize) {
    let k = k.min(5);
    let (nx, ny, nz, w) = (p[k], p[6 + k], p[12 + k], p[18 + k]);
    let nd = nx * ue.x + ny * ue.y + nz * ue.z;
    let gap = w - (nx * x.x + ny * x.y + nz * x.z);
    let ndp = if nd > 0.0 { nd } else { 0.0 };
    let t = gap.max(0.0) / ndp;
    if t < tau {
        (t, k)
    } else {
        (tau, NONE)
    }
}

/// [`plane_crossing`] for a hexahedron (six planes), vectorised: the first plane crossed, the
/// same operations in the same order, so the same result bit for bit.
#[inline(always)]
pub(super) fn hex_crossing(p: &[f64; 24], x: &Vec3, ue: &Vec3, tau: f64) -> (f64, usize) {
    let mut t = [0.0f64; 6];
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::*;
        #[allow(unused_unsafe)]
        unsafe {
            let q = p.as_ptr();
            let (ux, uy, uz) = (_mm_set1_pd(ue.x), _mm_set1_pd(ue.y), _mm_set1_pd(ue.z));
            let (xx, xy, xz) = (_mm_set1_pd(x.x), _mm_set1_pd(x.y), _mm_set1_pd(x.z));
            let zero = _mm_setzero_pd();
            for j in 0..3 {
                let nx = _mm_loadu_pd(q.add(2 * j));
                let ny = _mm_loadu_pd(q.add(6 + 2 * j));
                let nz = _mm_loadu_pd(q.add(12 + 2 * j));
                let w = _mm_loadu_pd(q.add(18 + 2 * j));
                let nd = _mm_add_pd(
                    _mm_add_pd(_mm_mul_pd(nx, ux), _mm_mul_pd(ny, uy)),
                    _mm_mul_pd(nz, uz),
                );
                let gap = _mm_sub_pd(
                    w,
                    _mm_add_pd(
                        _mm_add_pd(_mm_mul_pd(nx, xx), _mm_mul_pd(ny, xy)),
                        _mm_mul_pd(nz, xz),
                    ),
                );
                // nd > 0 ? nd : +0 (NaN gives +0); max(gap, 0) with NaN giving 0, as
                // f64::max in `plane_crossing` (maxpd returns the second operand on NaN).
                let ndp = _mm_and_pd(nd, _mm_cmpgt_pd(nd, zero));
                let gp = _mm_max_pd(gap, zero);
                _mm_storeu_pd(t.as_mut_ptr().add(2 * j), _mm_div_pd(gp, ndp));
            }
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    for k in 0..6 {
        let nd = p[k] * ue.x + p[6 + k] * ue.y + p[12 + k] * ue.z;
        let gap = p[18 + k] - (p[k] * x.x + p[6 + k] * x.y + p[12 + k] * x.z);
        let ndp = if nd > 0.0 { nd } else { 0.0 };
        t[k] = gap.max(0.0) / ndp;
    }
    let mut tmin = tau;
    let mut best = NONE;
    for (k, &tk) in t.iter().enumerate() {
        let closer = tk < tmin;
        tmin = if closer { tk } else { tmin };
        best = if closer { k } else { best };
    }
    (tmin, best)
}

/// The walk's family of planar hexahedra, for a velocity with no zero component (the conditions
/// of [`TrackMesh::walk_hexes`]). The path leaves a convex cell through a plane its end point is
/// outside of, so when that is one plane (most crossings) the exit is that plane, one division
/// ([`hex_plane_crossing`]); otherwise the first plane crossed of all six ([`hex_crossing`], as the
/// general fast walk). The two choices differ only where round-off decides (an end point within
/// round-off of a plane, a path within round-off of an edge).
pub(super) struct Hexes<'a> {
    fast: &'a FastCells,
}

impl<'a> Family for Hexes<'a> {
    /// The cell's start in the plane data ([`CellSlot::start`]) and its component-wise planes
    /// (the slot's other fields are known: six faces, planar): two words, which the walk keeps in
    /// registers.
    type Cell = (u32, &'a [f64; 24]);
    /// The planes the end point is outside of, as a bit mask ([`hex_outside`]).
    type Out = u32;

    #[inline(always)]
    fn cell(&self, slot: CellSlot) -> Option<Self::Cell> {
        self.fast.hex_planes(slot).map(|p| (slot.start, p))
    }

    #[inline(always)]
    fn outside(&self, (_, p6): Self::Cell, e: &Vec3) -> Option<u32> {
        let outside = hex_outside(p6, e);
        (outside != 0).then_some(outside)
    }

    #[inline(always)]
    fn exit(
        &self,
        (_, p6): Self::Cell,
        outside: u32,
        x: &Vec3,
        ue: &Vec3,
        tau: f64,
    ) -> (f64, usize) {
        if outside & (outside - 1) == 0 {
            hex_plane_crossing(p6, outside.trailing_zeros() as usize, x, ue, tau)
        } else {
            hex_crossing(p6, x, ue, tau)
        }
    }

    #[inline(always)]
    fn cross(&self, _: Self::Cell, _: usize, x: &mut Vec3, ue: &Vec3, t: f64) {
        *x += ue * t;
    }

    #[inline(always)]
    fn next(&self, (start, _): Self::Cell, k: usize) -> u32 {
        self.fast.next[start as usize + k]
    }

    #[inline(always)]
    fn face(&self, (start, _): Self::Cell, k: usize) -> u32 {
        self.fast.face[start as usize + k]
    }

    #[inline(always)]
    fn normal(&self, (_, p6): Self::Cell, k: usize) -> Vec3 {
        // [`FastCells::plane_normal`] of a six-face cell: the same numbers.
        Vec3::new(p6[k], p6[6 + k], p6[12 + k])
    }
}

impl TrackMesh {
    /// A move from the planar hexahedron `cell` (`p.tet.cell`) whose end point is outside the
    /// planes in the bit mask `outside` (not zero; the conditions of [`TrackMesh::walk_boxes`]):
    /// the walk specialised for hexahedra ([`Hexes`]), in a loop of its own; anything else goes
    /// on in the general path from where the walk stopped.
    #[inline(never)]
    pub(super) fn walk_hexes(
        &self,
        p: ParticleMut,
        args: MoveArgs,
        cell: (u32, &[f64; 24]),
        outside: u32,
    ) -> Result<(Outcome, usize), TrackError> {
        let fam = Hexes { fast: &self.fast };
        let mut st = MoveState::new(args.dt, args.fraction, args.id);
        let mut path = Path {
            ue: *p.u,
            tau: args.dt * args.fraction,
            cell: p.tet.cell as usize,
        };
        let walk = self.walk_from(&fam, p.x, &mut path, cell, outside, &mut st);
        self.end_walk(p, st, path, walk)
    }
}
