//! The fast path of axis-aligned box cells ([`super::fast::CellKind::AxisBox`]): the end point
//! against the six bounds; only if it is outside, the exit, one division per axis the path moves
//! towards. Crossings snap the coordinate onto the side.

use super::fast::{BoxCell, CellKind, CellSlot, FastCells};
use super::walk::{Family, MoveArgs, MoveState, ParticleMut, Path, NONE};
use super::{Outcome, TrackError, TrackMesh};
use crate::foam::mesh_io::Vec3;

/// Whether the end point `e` is inside the axis-aligned box `b` (`lo x y z`, `hi x y z`; the
/// sides included), without branches.
#[inline(always)]
pub(super) fn box_inside(b: &[f64; 6], e: &Vec3) -> bool {
    // Scalar compares: an SSE2 compare-and-mask version had fewer instructions but ran 15 %
    // slower on SPARTA's box (CPU time); NaN compares false, so a NaN end point is outside.
    (e.x >= b[0]) & (e.x <= b[3]) & (e.y >= b[1]) & (e.y <= b[4]) & (e.z >= b[2]) & (e.z <= b[5])
}

/// The exit of the path `x + ue t` from the box `b` within `tau` for any velocity (a zero
/// component never gives the exit): the time and the side (`lo x y z`, `hi x y z`), or
/// `(tau, NONE)`. The side of each axis it moves towards is chosen without branches.
#[inline(always)]
pub(super) fn box_exit_any(b: &[f64; 6], x: &Vec3, ue: &Vec3, tau: f64) -> (f64, usize) {
    let mut tmin = tau;
    let mut side = NONE;
    let axis = |v: f64, xk: f64, k: usize, tmin: &mut f64, side: &mut usize| {
        let pos = v > 0.0;
        let s = if pos { k + 3 } else { k };
        let bs = if pos { b[k + 3] } else { b[k] };
        let t = (bs - xk) / v;
        let t = if t > 0.0 { t } else { 0.0 };
        let t = if v != 0.0 { t } else { f64::INFINITY };
        let closer = t < *tmin;
        *tmin = if closer { t } else { *tmin };
        *side = if closer { s } else { *side };
    };
    axis(ue.x, x.x, 0, &mut tmin, &mut side);
    axis(ue.y, x.y, 1, &mut tmin, &mut side);
    axis(ue.z, x.z, 2, &mut tmin, &mut side);
    (tmin, side)
}

/// A box cell as the walk keeps it: its index in [`FastCells::boxes`] and its data.
#[derive(Clone, Copy)]
pub(super) struct BoxRef<'a> {
    pub start: usize,
    pub bc: &'a BoxCell,
}

impl<'a> BoxRef<'a> {
    #[inline(always)]
    pub fn new(fast: &'a FastCells, slot: CellSlot) -> BoxRef<'a> {
        let start = slot.start as usize;
        BoxRef {
            start,
            bc: &fast.boxes[start],
        }
    }

    /// Move `x` along the path by `t` onto `side`, the coordinate set exactly to the side's.
    #[inline(always)]
    pub fn cross(&self, side: usize, x: &mut Vec3, ue: &Vec3, t: f64) {
        *x += ue * t;
        let k = if side >= 3 { side - 3 } else { side };
        x[k] = self.bc.b[side];
    }

    /// The outward unit normal of `side`.
    #[inline(always)]
    pub fn normal(side: usize) -> Vec3 {
        let k = if side >= 3 { side - 3 } else { side };
        let mut n = Vec3::zeros();
        n[k] = if side >= 3 { 1.0 } else { -1.0 };
        n
    }
}

/// The box walk's family: axis-aligned boxes, for a velocity with no zero component (3-D, not
/// axisymmetric, no empty directions): the side each axis moves towards does not change within
/// the move, so it is chosen once.
pub(super) struct Boxes<'a> {
    fast: &'a FastCells,
    sides: [usize; 3],
}

impl<'a> Boxes<'a> {
    #[inline(always)]
    fn new(fast: &'a FastCells, ue: &Vec3) -> Boxes<'a> {
        Boxes {
            fast,
            sides: [
                if ue.x > 0.0 { 3 } else { 0 },
                if ue.y > 0.0 { 4 } else { 1 },
                if ue.z > 0.0 { 5 } else { 2 },
            ],
        }
    }
}

impl<'a> Family for Boxes<'a> {
    type Cell = BoxRef<'a>;
    type Out = ();

    #[inline(always)]
    fn cell(&self, slot: CellSlot) -> Option<BoxRef<'a>> {
        (slot.kind == CellKind::AxisBox).then(|| BoxRef::new(self.fast, slot))
    }

    #[inline(always)]
    fn outside(&self, cell: BoxRef<'a>, e: &Vec3) -> Option<()> {
        (!box_inside(&cell.bc.b, e)).then_some(())
    }

    #[inline(always)]
    fn exit(&self, cell: BoxRef<'a>, _: (), x: &Vec3, ue: &Vec3, tau: f64) -> (f64, usize) {
        let b = &cell.bc.b;
        let mut tmin = tau;
        let mut side = NONE;
        // The general walk's test `v != 0` is not needed: no component of `ue` is zero.
        let mut axis = |v: f64, xk: f64, s: usize| {
            let t = (b[s] - xk) / v;
            let t = if t > 0.0 { t } else { 0.0 };
            let closer = t < tmin;
            tmin = if closer { t } else { tmin };
            side = if closer { s } else { side };
        };
        let [sx, sy, sz] = self.sides;
        axis(ue.x, x.x, sx);
        axis(ue.y, x.y, sy);
        axis(ue.z, x.z, sz);
        (tmin, side)
    }

    #[inline(always)]
    fn cross(&self, cell: BoxRef<'a>, k: usize, x: &mut Vec3, ue: &Vec3, t: f64) {
        cell.cross(k, x, ue, t);
    }

    #[inline(always)]
    fn next(&self, cell: BoxRef<'a>, k: usize) -> u32 {
        cell.bc.next[k]
    }

    #[inline(always)]
    fn face(&self, cell: BoxRef<'a>, k: usize) -> u32 {
        self.fast.box_face[cell.start][k]
    }

    #[inline(always)]
    fn normal(&self, _: BoxRef<'a>, k: usize) -> Vec3 {
        BoxRef::normal(k)
    }
}

impl TrackMesh {
    /// A move from the box cell `p.tet.cell` whose end point is outside it (3-D, not
    /// axisymmetric, no empty directions; `fraction > 0`, `dt fraction > 0`, no zero component of
    /// `u`: checked by [`TrackMesh::track`]): the walk specialised for boxes, in a loop of its own
    /// (no per-cell kind dispatch, a small frame); anything else (a boundary face, a cell of
    /// another kind, a stall) goes on in the general path from where the walk stopped.
    #[inline(never)]
    pub(super) fn walk_boxes(
        &self,
        p: ParticleMut,
        args: MoveArgs,
    ) -> Result<(Outcome, usize), TrackError> {
        let slot = self.fast.slots[p.tet.cell as usize];
        let fam = Boxes::new(&self.fast, p.u);
        let mut st = MoveState::new(args.dt, args.fraction, args.id);
        let mut path = Path {
            ue: *p.u,
            tau: args.dt * args.fraction,
            cell: p.tet.cell as usize,
        };
        let cell = BoxRef::new(&self.fast, slot);
        let walk = self.walk_from(&fam, p.x, &mut path, cell, (), &mut st);
        self.end_walk(p, st, path, walk)
    }
}
