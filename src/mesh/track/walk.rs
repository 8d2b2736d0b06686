//! What the walks share: the one walk through fast cells ([`TrackMesh::walk_from`], generic over
//! the cell [`Family`]), the boundary faces ([`TrackMesh::boundary_hit`]), crossing counts and
//! stall relocation, and the legs of a move that goes from one kind of cell to another.
//!
//! A fast walk is time-based: the particle moves along `x + ue t` (`ue` the velocity with the
//! empty components removed) for the time left, `tau = f dt`. In each cell it tests the end point
//! first (inside: done, no division); only when the end point is outside does it look for the side
//! the path leaves through, step into the neighbour and go on. What differs between cell families
//! (how a cell's data is loaded, the end-point test, the exit search, the step onto the side) is
//! the [`Family`]; the loop is written once and compiled once per family, so each specialisation
//! runs without a per-cell dispatch.
//!
//! The families: [`super::boxes::Boxes`] (axis-aligned boxes, the exit sides fixed for the move),
//! [`super::planar::Hexes`] (planar hexahedra, one-plane exits) and [`AnyFast`] (a cell of any fast
//! kind, the general fast walk; every walk that leaves its family goes on in it).

use super::boxes::{box_exit_any, box_inside, BoxRef};
use super::fast::{CellKind, CellSlot, FastCells, NO_CELL};
use super::planar::{hex_crossing, hex_inside, plane_crossing, plane_outside};
use super::{Outcome, TrackError, TrackMesh};
use crate::foam::mesh_io::Vec3;
use crate::mesh::boundary::PatchKind;
use crate::mesh::geometry::dot;
use crate::mesh::locate::Tet;

/// Crossings after which a move that has not advanced is relocated.
pub(super) const STALL_CROSSINGS: usize = 64;

/// The side index of "no exit": the path ends inside the cell.
pub(super) const NONE: usize = usize::MAX;

/// The particle being moved: the caller's position, velocity and tracking state.
pub(super) struct ParticleMut<'p> {
    pub x: &'p mut Vec3,
    pub u: &'p mut Vec3,
    pub tet: &'p mut Tet,
}

/// What a move is given: the time step, the fraction of it to move, the particle's index (for
/// errors).
#[derive(Clone, Copy)]
pub(super) struct MoveArgs {
    pub dt: f64,
    pub fraction: f64,
    pub id: usize,
}

/// The state of one move shared by every walk.
pub(super) struct MoveState {
    /// The time step, and the particle's index for errors.
    pub dt: f64,
    pub id: usize,
    /// Fraction of the step left (kept up to date by the tet walk; the fast walks keep the time
    /// left in [`Path::tau`] and set `f` from it when they hand over).
    pub f: f64,
    pub crossings: usize,
    /// Crossings in a row that did not advance the particle.
    pub stalled: usize,
    pub relocated: bool,
}

impl MoveState {
    #[inline(always)]
    pub fn new(dt: f64, fraction: f64, id: usize) -> MoveState {
        MoveState {
            dt,
            id,
            f: fraction,
            crossings: 0,
            stalled: 0,
            relocated: false,
        }
    }
}

/// Where a fast walk is: the velocity with the empty components removed, the time left, the cell.
#[derive(Clone, Copy)]
pub(super) struct Path {
    pub ue: Vec3,
    pub tau: f64,
    pub cell: usize,
}

/// How a walk through fast cells stopped.
pub(super) enum Walk {
    Done,
    /// On the boundary face `face` (outward unit normal `n`) of the walk's cell.
    Boundary {
        face: u32,
        n: Vec3,
    },
    /// In a tet-tracked cell, entered through `face`.
    EnterTet {
        face: u32,
    },
    /// In a fast cell outside the walk's family: the general fast walk goes on from there.
    Other,
    /// Crossings without advancing, or too many crossings.
    Stalled,
}

/// How one leg of a move (in cells of one tracking kind) ended.
pub(super) enum Leg {
    End(Outcome),
    /// In a tet-tracked cell, on a resolved tet; `entered` is the tet plane the particle is on
    /// (0: the cell face; 4: none).
    Tet {
        entered: usize,
    },
    /// In a fast cell (`tet.cell`).
    Fast,
}

/// What a boundary face does to a particle that reaches it.
pub(super) enum Hit {
    /// A wall or an outflow: the move ends.
    End(Outcome),
    /// Symmetry, wedge and empty faces: specular reflection (the walk knows the normal).
    Reflect,
    /// A cyclic face: the particle moves by `translation` onto the face `partner`.
    Cyclic { partner: usize, translation: Vec3 },
}

/// Reflect `u` specularly about the plane of unit normal `n`.
#[inline(always)]
pub(super) fn reflect(u: &mut Vec3, n: &Vec3) {
    *u -= n * (2.0 * dot(n, u));
}

/// Whether every component of `v` is zero (nalgebra's `==` goes through iterators).
#[inline(always)]
pub(super) fn is_zero(v: &Vec3) -> bool {
    (v.x == 0.0) & (v.y == 0.0) & (v.z == 0.0)
}

/// A family of fast cells the walk is specialised for. `Cell` is what the walk keeps of the
/// current cell (its data loaded once per cell), `Out` what the end-point test found.
pub(super) trait Family {
    type Cell: Copy;
    type Out: Copy;
    /// The cell with slot `slot` (not a tet cell), if it is of this family.
    fn cell(&self, slot: CellSlot) -> Option<Self::Cell>;
    /// `None` when the end point `e` is inside the cell (or on its sides).
    fn outside(&self, cell: Self::Cell, e: &Vec3) -> Option<Self::Out>;
    /// The time to the side the path `x + ue t` leaves through first within `tau`, and the side;
    /// `(tau, NONE)` when it leaves through none (the end point outside by round-off only).
    fn exit(&self, cell: Self::Cell, out: Self::Out, x: &Vec3, ue: &Vec3, tau: f64)
        -> (f64, usize);
    /// Move `x` along the path by `t`, onto side `k`.
    fn cross(&self, cell: Self::Cell, k: usize, x: &mut Vec3, ue: &Vec3, t: f64);
    /// The neighbour across side `k` ([`NO_CELL`] on the boundary), the mesh face, and the
    /// outward unit normal.
    fn next(&self, cell: Self::Cell, k: usize) -> u32;
    fn face(&self, cell: Self::Cell, k: usize) -> u32;
    fn normal(&self, cell: Self::Cell, k: usize) -> Vec3;
}

/// A cell of any fast kind.
#[derive(Clone, Copy)]
pub(super) enum AnyCell<'a> {
    Box(BoxRef<'a>),
    /// A planar hexahedron: its component-wise planes.
    Hex(CellSlot, &'a [f64; 24]),
    /// Another planar cell: its component-wise planes.
    Planar(CellSlot, &'a [f64]),
}

/// The general fast walk's family: every fast cell, each by its kind (boxes with any velocity,
/// hexahedra and other planar cells by the first plane crossed of all their planes).
pub(super) struct AnyFast<'a> {
    pub fast: &'a FastCells,
}

impl<'a> Family for AnyFast<'a> {
    type Cell = AnyCell<'a>;
    type Out = ();

    #[inline(always)]
    fn cell(&self, slot: CellSlot) -> Option<AnyCell<'a>> {
        let fast = self.fast;
        match slot.kind {
            CellKind::AxisBox => Some(AnyCell::Box(BoxRef::new(fast, slot))),
            // Hexahedra (six faces) get the exit search unrolled and vectorised.
            CellKind::Planar => Some(match fast.hex_planes(slot) {
                Some(p6) => AnyCell::Hex(slot, p6),
                None => {
                    let s = slot.start as usize;
                    AnyCell::Planar(slot, &fast.soa[4 * s..4 * (s + slot.n as usize)])
                }
            }),
            CellKind::Tet => None,
        }
    }

    #[inline(always)]
    fn outside(&self, cell: AnyCell<'a>, e: &Vec3) -> Option<()> {
        let out = match cell {
            AnyCell::Box(b) => !box_inside(&b.bc.b, e),
            AnyCell::Hex(_, p6) => !hex_inside(p6, e),
            AnyCell::Planar(_, p) => plane_outside(p, e),
        };
        out.then_some(())
    }

    #[inline(always)]
    fn exit(&self, cell: AnyCell<'a>, _: (), x: &Vec3, ue: &Vec3, tau: f64) -> (f64, usize) {
        match cell {
            AnyCell::Box(b) => box_exit_any(&b.bc.b, x, ue, tau),
            AnyCell::Hex(_, p6) => hex_crossing(p6, x, ue, tau),
            AnyCell::Planar(_, p) => plane_crossing(p, x, ue, tau),
        }
    }

    #[inline(always)]
    fn cross(&self, cell: AnyCell<'a>, k: usize, x: &mut Vec3, ue: &Vec3, t: f64) {
        match cell {
            AnyCell::Box(b) => b.cross(k, x, ue, t),
            AnyCell::Hex(..) | AnyCell::Planar(..) => *x += ue * t,
        }
    }

    #[inline(always)]
    fn next(&self, cell: AnyCell<'a>, k: usize) -> u32 {
        match cell {
            AnyCell::Box(b) => b.bc.next[k],
            AnyCell::Hex(slot, _) | AnyCell::Planar(slot, _) => {
                self.fast.next[slot.start as usize + k]
            }
        }
    }

    #[inline(always)]
    fn face(&self, cell: AnyCell<'a>, k: usize) -> u32 {
        match cell {
            AnyCell::Box(b) => self.fast.box_face[b.start][k],
            AnyCell::Hex(slot, _) | AnyCell::Planar(slot, _) => {
                self.fast.face[slot.start as usize + k]
            }
        }
    }

    #[inline(always)]
    fn normal(&self, cell: AnyCell<'a>, k: usize) -> Vec3 {
        match cell {
            AnyCell::Box(_) => BoxRef::normal(k),
            AnyCell::Hex(slot, _) | AnyCell::Planar(slot, _) => {
                let n = self.fast.plane_normal(slot, k);
                Vec3::new(n[0], n[1], n[2])
            }
        }
    }
}

impl TrackMesh {
    /// The walk through the cells of family `fam` along `x + ue t` for the time `path.tau` left,
    /// from `cell` (`path.cell`), whose end-point test found the end point outside (`out`):
    /// returns when the move is done, the path reaches a boundary face, a tet-tracked cell or a
    /// fast cell of another family, or it stalls (crossings without advancing, or the crossing
    /// limit). `x`, `path.tau` and `path.cell` follow the walk.
    #[inline(always)]
    pub(super) fn walk_from<F: Family>(
        &self,
        fam: &F,
        x: &mut Vec3,
        path: &mut Path,
        mut cell: F::Cell,
        mut out: F::Out,
        st: &mut MoveState,
    ) -> Walk {
        let ue = path.ue;
        loop {
            // Here the end point is outside `cell` (`out`: how).
            let (t, k) = fam.exit(cell, out, x, &ue, path.tau);
            if k == NONE {
                *x += ue * path.tau;
                return Walk::Done;
            }
            fam.cross(cell, k, x, &ue, t);
            let next = fam.next(cell, k);
            path.tau -= t;
            st.crossings += 1;
            if next == NO_CELL {
                return Walk::Boundary {
                    face: fam.face(cell, k),
                    n: fam.normal(cell, k),
                };
            }
            let nslot = self.fast.slots[next as usize];
            if nslot.kind == CellKind::Tet {
                path.cell = next as usize;
                return Walk::EnterTet {
                    face: fam.face(cell, k),
                };
            }
            if t > 0.0 {
                st.stalled = 0;
            } else {
                st.stalled += 1;
            }
            path.cell = next as usize;
            if st.crossings > self.max_crossings || st.stalled > STALL_CROSSINGS {
                return Walk::Stalled;
            }
            let Some(c) = fam.cell(nslot) else {
                return Walk::Other;
            };
            let e = *x + ue * path.tau;
            match fam.outside(c, &e) {
                None => {
                    *x = e;
                    return Walk::Done;
                }
                Some(o) => {
                    cell = c;
                    out = o;
                }
            }
        }
    }

    /// The general fast walk ([`AnyFast`]) from `path.cell` (a fast cell) on: the end-point test
    /// of the first cell, then [`TrackMesh::walk_from`].
    #[inline(always)]
    pub(super) fn walk_fast(&self, x: &mut Vec3, path: &mut Path, st: &mut MoveState) -> Walk {
        let fam = AnyFast { fast: &self.fast };
        let Some(cell) = fam.cell(self.fast.slots[path.cell]) else {
            // Not reached: a walk stops before a tet cell.
            return Walk::Stalled;
        };
        let e = *x + path.ue * path.tau;
        match fam.outside(cell, &e) {
            None => {
                *x = e;
                Walk::Done
            }
            Some(()) => self.walk_from(&fam, x, path, cell, (), st),
        }
    }

    /// The end of a specialised walk: done, or on in the general fast walk, or in the legs.
    #[inline(always)]
    pub(super) fn end_walk(
        &self,
        p: ParticleMut,
        st: MoveState,
        path: Path,
        walk: Walk,
    ) -> Result<(Outcome, usize), TrackError> {
        match walk {
            Walk::Done => {
                *p.tet = Tet::in_cell(path.cell as u32);
                Ok((Outcome::Done, st.crossings))
            }
            Walk::Other => self.track_general_from(p, st, path),
            _ => self.track_after_walk(p, st, path, walk),
        }
    }

    /// [`TrackMesh::track`] past its inline first test.
    #[inline(never)]
    pub(super) fn track_full(
        &self,
        p: ParticleMut,
        mut st: MoveState,
    ) -> Result<(Outcome, usize), TrackError> {
        if let Some(axi) = &self.axi {
            return self.track_axi(axi, p, st);
        }
        // The common case inline: a move that stays in fast cells and ends inside one.
        if self.fast.kind(p.tet.cell as usize) != CellKind::Tet {
            let Some(mut path) = self.fast_path(&p, &st) else {
                return Ok((Outcome::Done, 0));
            };
            let walk = self.walk_fast(p.x, &mut path, &mut st);
            if let Walk::Done = walk {
                *p.tet = Tet::in_cell(path.cell as u32);
                return Ok((Outcome::Done, st.crossings));
            }
            return self.track_after_walk(p, st, path, walk);
        }
        self.track_mixed(p, st, Leg::Tet { entered: 4 })
    }

    /// The path of a fast leg from the particle's cell: the velocity with the empty components
    /// removed and the time left; `None` when there is nothing to move.
    #[inline(always)]
    fn fast_path(&self, p: &ParticleMut, st: &MoveState) -> Option<Path> {
        let mut ue = *p.u;
        self.boundary.constrain(&mut ue);
        let tau = st.dt * st.f;
        if st.f <= 0.0 || tau.is_nan() || tau <= 0.0 || is_zero(&ue) {
            return None;
        }
        Some(Path {
            ue,
            tau,
            cell: p.tet.cell as usize,
        })
    }

    /// A specialised walk that reached a fast cell of another family: the general fast walk goes
    /// on from `path.cell`.
    #[inline(never)]
    fn track_general_from(
        &self,
        p: ParticleMut,
        mut st: MoveState,
        mut path: Path,
    ) -> Result<(Outcome, usize), TrackError> {
        let walk = self.walk_fast(p.x, &mut path, &mut st);
        if let Walk::Done = walk {
            *p.tet = Tet::in_cell(path.cell as u32);
            return Ok((Outcome::Done, st.crossings));
        }
        self.track_after_walk(p, st, path, walk)
    }

    /// A move whose first fast walk stopped short of the end (boundary, tet cell, stall).
    #[inline(never)]
    fn track_after_walk(
        &self,
        mut p: ParticleMut,
        mut st: MoveState,
        mut path: Path,
        walk: Walk,
    ) -> Result<(Outcome, usize), TrackError> {
        let leg = self.after_walk(&mut p, &mut st, &mut path, walk)?;
        self.track_mixed(p, st, leg)
    }

    /// The rest of a move that is in, or enters, a tet-tracked cell: legs of each kind in turn.
    #[inline(never)]
    fn track_mixed(
        &self,
        mut p: ParticleMut,
        mut st: MoveState,
        mut leg: Leg,
    ) -> Result<(Outcome, usize), TrackError> {
        loop {
            leg = match leg {
                Leg::End(o) => return Ok((o, st.crossings)),
                Leg::Fast => self.track_fast(&mut p, &mut st)?,
                Leg::Tet { entered } => {
                    if !p.tet.is_resolved() {
                        let f = st.f;
                        let mut d = *p.u * (st.dt * f);
                        self.boundary.constrain(&mut d);
                        if f <= 0.0 || is_zero(&d) {
                            return Ok((Outcome::Done, st.crossings));
                        }
                        *p.tet = self.resolve(p.tet.cell as usize, p.x, st.id)?;
                        if self.fast.kind(p.tet.cell as usize) != CellKind::Tet {
                            leg = Leg::Fast;
                            continue;
                        }
                    }
                    self.track_tets(&mut p, &mut st, entered)?
                }
            };
        }
    }

    /// The fast leg from `tet.cell` (a fast cell) on, until the move ends or enters a tet-tracked
    /// cell: the general fast walk; boundary faces and the entry into tet cells are handled by
    /// [`TrackMesh::after_walk`], out of the hot loop.
    fn track_fast(&self, p: &mut ParticleMut, st: &mut MoveState) -> Result<Leg, TrackError> {
        let Some(mut path) = self.fast_path(p, st) else {
            return Ok(Leg::End(Outcome::Done));
        };
        let walk = self.walk_fast(p.x, &mut path, st);
        self.after_walk(p, st, &mut path, walk)
    }

    /// Go on from a fast walk's stop: boundary faces, relocation after a stall, entry into a tet
    /// cell; more walks, until the move ends or enters a tet cell.
    fn after_walk(
        &self,
        p: &mut ParticleMut,
        st: &mut MoveState,
        path: &mut Path,
        mut walk: Walk,
    ) -> Result<Leg, TrackError> {
        loop {
            match walk {
                Walk::Done => {
                    *p.tet = Tet::in_cell(path.cell as u32);
                    return Ok(Leg::End(Outcome::Done));
                }
                Walk::Stalled => {
                    if let Some(r) = self.stalled_or_too_long(st, p.x, path.cell)? {
                        st.f = path.tau / st.dt;
                        *p.tet = r;
                        if self.fast.kind(r.cell as usize) == CellKind::Tet {
                            return Ok(Leg::Tet { entered: 4 });
                        }
                        path.cell = r.cell as usize;
                    }
                }
                Walk::EnterTet { face } => {
                    return Ok(self.enter_tet_cell(p, st, path, face));
                }
                Walk::Boundary { face, n } => {
                    if let Some(leg) = self.fast_boundary(p, st, path, face, &n)? {
                        return Ok(leg);
                    }
                }
                Walk::Other => {}
            }
            walk = self.walk_fast(p.x, path, st);
        }
    }

    /// What the boundary face `face` does to a particle reaching it with `fraction` of the step
    /// left (the one patch dispatch of every walk).
    #[inline]
    pub(super) fn boundary_hit(&self, face: usize, fraction: f64) -> Result<Hit, TrackError> {
        let patch = self
            .boundary
            .patch_of(face)
            .ok_or_else(|| TrackError::Mesh(format!("face {face} is in no patch")))?;
        Ok(match &self.boundary.kinds[patch] {
            PatchKind::Wall => Hit::End(Outcome::Wall {
                patch: patch as u32,
                face: face as u32,
                fraction,
            }),
            PatchKind::Outflow => Hit::End(Outcome::Left {
                patch: patch as u32,
                face: face as u32,
                fraction,
            }),
            PatchKind::Symmetry | PatchKind::Wedge | PatchKind::Empty => Hit::Reflect,
            PatchKind::Cyclic {
                neighbour,
                translation,
            } => Hit::Cyclic {
                partner: self.boundary.starts[*neighbour] + (face - self.boundary.starts[patch]),
                translation: *translation,
            },
        })
    }

    /// A fast walk reached the boundary face `face` (outward unit normal `n`) of `path.cell`:
    /// wall and outflow end the move; symmetry, wedge and empty faces reflect; cyclic faces move
    /// the particle to the partner face. `Some` when the leg ends.
    #[inline(never)]
    fn fast_boundary(
        &self,
        p: &mut ParticleMut,
        st: &mut MoveState,
        path: &mut Path,
        face: u32,
        n: &Vec3,
    ) -> Result<Option<Leg>, TrackError> {
        match self.boundary_hit(face as usize, path.tau / st.dt)? {
            Hit::End(o) => {
                *p.tet = Tet::in_cell(path.cell as u32);
                st.f = path.tau / st.dt;
                Ok(Some(Leg::End(o)))
            }
            Hit::Reflect => {
                reflect(p.u, n);
                path.ue = *p.u;
                self.boundary.constrain(&mut path.ue);
                Ok(None)
            }
            Hit::Cyclic {
                partner,
                translation,
            } => {
                *p.x += translation;
                path.cell = self.mesh.owner[partner] as usize;
                if self.fast.kind(path.cell) == CellKind::Tet {
                    return Ok(Some(self.enter_tet_cell(p, st, path, partner as u32)));
                }
                Ok(None)
            }
        }
    }

    /// Count a crossing (`advanced`: it moved the particle); error or relocate when the move goes
    /// on too long or stalls. Returns a relocated tet, if any.
    #[inline(always)]
    pub(super) fn count_crossing(
        &self,
        st: &mut MoveState,
        advanced: bool,
        x: &Vec3,
        cell: usize,
    ) -> Result<Option<Tet>, TrackError> {
        st.crossings += 1;
        if advanced {
            st.stalled = 0;
        } else {
            st.stalled += 1;
        }
        if st.crossings > self.max_crossings || st.stalled > STALL_CROSSINGS {
            return self.stalled_or_too_long(st, x, cell);
        }
        Ok(None)
    }

    #[cold]
    #[inline(never)]
    fn stalled_or_too_long(
        &self,
        st: &mut MoveState,
        x: &Vec3,
        cell: usize,
    ) -> Result<Option<Tet>, TrackError> {
        if !st.relocated && st.stalled > STALL_CROSSINGS {
            // Round-off loop round an edge: relocate from scratch.
            st.relocated = true;
            st.stalled = 0;
            if let Some(t) = self.locator.locate(&self.mesh, &self.cells, &self.geom, x) {
                return Ok(Some(t));
            }
        }
        Err(TrackError::TooManyCrossings {
            particle: st.id,
            cell,
            crossings: st.crossings,
            limit: self.max_crossings,
            position: *x,
        })
    }
}
