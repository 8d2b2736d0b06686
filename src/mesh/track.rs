//! Particle tracking through the tet decomposition of the cells.
//!
//! Every cell is split into tets (cell centre, face centre, and one edge of the face), the
//! decomposition of [`super::locate`] and of OpenFOAM's barycentric tracking. Every tet face is a
//! plane, so the crossing of a straight displacement with it is exact up to round-off, whether the
//! mesh faces are planar or warped. A particle's tracking state is its [`Tet`] (cell, face, edge
//! index), stored column-wise in [`Particles`]. A move:
//!
//! 1. takes the displacement `u dt` times the fraction of the step left, with the components along
//!    the empty directions removed (2-D meshes);
//! 2. for the current tet, computes for each of its four planes (outward normal `n`) the fraction
//!    `lambda = max(0, n.(p - x)) / n.d` at which the displacement leaves through it, for the planes
//!    it moves outwards through (`n.d > 0`), except the plane it just entered through;
//! 3. if the smallest `lambda` is at least one, the particle ends inside the tet; otherwise it moves
//!    to the crossing and steps into the neighbouring tet: the next or previous edge of the same
//!    face, the other face of the cell sharing the edge, or, through the cell face, the same
//!    triangle seen from the neighbour cell (or the boundary: [`super::boundary`]).
//!
//! Clamping `lambda` at zero makes a particle that starts on a face, edge or vertex (or a hair
//! outside through round-off) cross at once instead of getting stuck; a displacement along a plane
//! (`n.d = 0`) never crosses it; zero displacement returns at once. The number of crossings in one
//! move is bounded ([`TrackMesh::max_crossings`]); if a particle goes round a ring of tets without
//! advancing (round-off at an edge), it is relocated once with the point-location index, and if it
//! still does not advance the move fails with an error naming the particle and the cell.
//!
//! Nothing is allocated per move. `move_all` runs in parallel over particles with rayon; each move
//! depends only on the particle's own state, so the results are identical for any thread count.

use super::axisym::{check_wedges, remap, Axisymmetric, RadialWeighting};
use super::boundary::{Boundary, BoundaryError, PatchKind};
use super::fast::{CellKind, FastCells, FastPath, Lattice, NO_CELL};
use super::geometry::{cross, dot, mag, MeshGeometry};
use super::locate::{point_in_cell, Locator, Tet};
use super::topology::CellFaces;
use crate::foam::mesh_io::{PolyMesh, Vec3};
use rayon::prelude::*;

/// Tracking errors: bad meshes, particles that cannot be placed or moved.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TrackError {
    #[error("mesh: {0}")]
    Mesh(String),
    #[error(transparent)]
    Boundary(#[from] BoundaryError),
    #[error("axisymmetric mesh: {0}")]
    Axisymmetric(String),
    #[error(
        "cell {cell}: the edge ({a} {b}) of face {face} is shared by {count} other faces of the \
         cell, not exactly one: the cell is not closed (inconsistent faces)"
    )]
    OpenCell {
        cell: usize,
        face: usize,
        a: u32,
        b: u32,
        count: usize,
    },
    #[error("point ({} {} {}) is outside the mesh{}", .point.x, .point.y, .point.z,
        .particle.map_or(String::new(), |p| format!(" (particle {p})")))]
    Outside {
        point: Vec3,
        particle: Option<usize>,
    },
    #[error(
        "particle {particle} in cell {cell}: {crossings} tet crossings in one move without \
         finishing it (limit {limit}); position ({} {} {})", .position.x, .position.y, .position.z
    )]
    TooManyCrossings {
        particle: usize,
        cell: usize,
        crossings: usize,
        limit: usize,
        position: Vec3,
    },
}

/// How a move ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Outcome {
    /// The whole displacement was tracked.
    Done,
    /// Stopped on a wall face: the wall model sets the velocity and calls `track` again with
    /// `fraction` (the fraction of the step left).
    Wall {
        patch: u32,
        face: u32,
        fraction: f64,
    },
    /// Left the domain through an outflow (`patch`) face: remove the particle.
    Left {
        patch: u32,
        face: u32,
        fraction: f64,
    },
}

/// Particles, column-wise: position, velocity and the tracking state (tet).
#[derive(Clone, Debug, Default)]
pub struct Particles {
    pub position: Vec<Vec3>,
    pub velocity: Vec<Vec3>,
    pub tet: Vec<Tet>,
}

impl Particles {
    pub fn len(&self) -> usize {
        self.position.len()
    }
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }
    /// Remove particle `i` (swap with the last).
    pub fn swap_remove(&mut self, i: usize) {
        self.position.swap_remove(i);
        self.velocity.swap_remove(i);
        self.tet.swap_remove(i);
    }
}

/// A mesh ready for tracking: addressing, geometry, boundary semantics and the location index.
#[derive(Clone, Debug)]
pub struct TrackMesh {
    pub mesh: PolyMesh,
    pub cells: CellFaces,
    pub geom: MeshGeometry,
    pub boundary: Boundary,
    pub locator: Locator,
    /// Per-cell data of the fast paths (face planes, box bounds) and each cell's tracking kind.
    pub fast: FastCells,
    /// The 2-D axisymmetric mode ([`TrackMesh::set_axisymmetric`]), if set.
    pub axi: Option<Axisymmetric>,
    /// The full angle (radians) of a wedge mesh (checked symmetric about the x-y plane), if any.
    pub wedge_angle: Option<f64>,
    /// Radial weighting of the 2-D axisymmetric mode ([`TrackMesh::set_radial_weighting`]), if set.
    pub radial: Option<RadialWeighting>,
    /// Per-cell radial weight (empty without radial weighting; see [`TrackMesh::radial_weight`]).
    pub cell_weights: Vec<f64>,
    /// Bound on crossings in one move.
    pub max_crossings: usize,
}

/// Crossings after which a move that has not advanced is relocated.
const STALL_CROSSINGS: usize = 64;

/// The state of one move shared by the tet walk and the fast paths.
struct MoveState {
    /// Fraction of the step left.
    f: f64,
    crossings: usize,
    /// Crossings in a row that did not advance the particle.
    stalled: usize,
    relocated: bool,
}

/// How a walk through fast cells stopped.
enum Walk {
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
    /// Crossings without advancing, or too many crossings.
    Stalled,
}

/// How one leg of a move (in cells of one tracking kind) ended.
enum Leg {
    End(Outcome),
    /// In a tet-tracked cell, on a resolved tet; `entered` is the tet plane the particle is on
    /// (0: the cell face; 4: none).
    Tet {
        entered: usize,
    },
    /// In a fast cell (`tet.cell`).
    Fast,
}

impl TrackMesh {
    /// Build the tracking mesh; checks that the mesh files agree, that every cell is closed (each
    /// edge of each face shared with exactly one other face of the cell), and the patch types.
    pub fn new(mesh: PolyMesh) -> Result<Self, TrackError> {
        mesh.validate().map_err(TrackError::Mesh)?;
        let n_faces = mesh.n_faces();
        let covered: usize = mesh.patches.iter().map(|p| p.n_faces).sum();
        if mesh.n_internal_faces() + covered != n_faces {
            return Err(TrackError::Mesh(format!(
                "{} internal faces and {} patch faces but {} faces: every boundary face must be \
                 in a patch",
                mesh.n_internal_faces(),
                covered,
                n_faces
            )));
        }
        let cells = CellFaces::new(&mesh);
        check_closed(&mesh, &cells)?;
        let geom = MeshGeometry::with_cells(&mesh, &cells);
        let boundary = Boundary::new(&mesh, &geom)?;
        let locator = Locator::new(&mesh, &cells);
        let wedge_angle = check_wedges(&mesh, &geom, &boundary.kinds)?;
        let fast = FastCells::new(&mesh, &cells, &geom, FastPath::Auto);
        Ok(TrackMesh {
            mesh,
            cells,
            geom,
            boundary,
            locator,
            fast,
            axi: None,
            wedge_angle,
            radial: None,
            cell_weights: Vec::new(),
            max_crossings: 100_000,
        })
    }

    /// Switch to the 2-D axisymmetric mode (x axis, y radius; see [`super::axisym`]): particles
    /// move in 3-D and are rotated back to the meridional plane. Errors name the point, cell or
    /// patch that does not fit (a point at y < 0, a wedge patch, a mesh not one cell thick in z,
    /// a non-convex cell).
    pub fn set_axisymmetric(&mut self) -> Result<(), TrackError> {
        self.axi = Some(Axisymmetric::new(
            &self.mesh,
            &self.cells,
            &self.geom,
            &self.boundary.kinds,
            &self.boundary.names,
            &self.boundary.empty_directions,
        )?);
        Ok(())
    }

    /// Radial weighting for the 2-D axisymmetric mode (call [`TrackMesh::set_axisymmetric`]
    /// first): every cell gets the weight `1 + max_factor r_c / r_max` of its centroid radius. A
    /// particle of either phase in cell `c` stands for `radial_weight(c)` times the phase's base
    /// number of real molecules or grains.
    pub fn set_radial_weighting(&mut self, rw: RadialWeighting) -> Result<(), TrackError> {
        let Some(axi) = &self.axi else {
            return Err(TrackError::Axisymmetric(
                "radial weighting needs the 2-D axisymmetric mode".into(),
            ));
        };
        if !(rw.max_factor >= 0.0 && rw.max_factor.is_finite() && rw.r_max > 0.0) {
            return Err(TrackError::Axisymmetric(format!(
                "radial weighting needs maxRadialWeightingFactor >= 0 and a radial extent > 0; \
                 found {} and {}",
                rw.max_factor, rw.r_max
            )));
        }
        self.cell_weights = rw.cell_weights(&axi.cell_radius);
        self.radial = Some(rw);
        Ok(())
    }

    /// The radial weight of cell `c` (1 without radial weighting).
    #[inline]
    pub fn radial_weight(&self, c: usize) -> f64 {
        if self.cell_weights.is_empty() {
            1.0
        } else {
            self.cell_weights[c]
        }
    }

    /// The volumes of revolution of the cells (full 2 pi): `2 pi r A` in the 2-D axisymmetric
    /// mode, the wedge volume times `2 pi / angle` on a wedge mesh; `None` otherwise.
    pub fn revolution_volumes(&self) -> Option<Vec<f64>> {
        if let Some(a) = &self.axi {
            return Some(a.cell_volumes.clone());
        }
        let angle = self.wedge_angle?;
        let k = 2.0 * std::f64::consts::PI / angle;
        Some(self.geom.cell_volumes.iter().map(|v| v * k).collect())
    }

    /// The volume each cell's densities divide by: the volume of revolution (`2 pi r_c A`) in the
    /// 2-D axisymmetric mode, the cell volume otherwise (a wedge mesh's densities are per unit
    /// wedge volume).
    pub fn density_volumes(&self) -> &[f64] {
        match &self.axi {
            Some(a) => &a.cell_volumes,
            None => &self.geom.cell_volumes,
        }
    }

    /// The distance of each cell centre from the axis (the x axis) in the 2-D axisymmetric mode
    /// and on wedge meshes; `None` otherwise.
    pub fn cell_radii(&self) -> Option<Vec<f64>> {
        if let Some(a) = &self.axi {
            return Some(a.cell_radius.clone());
        }
        self.wedge_angle?;
        Some(
            self.geom
                .cell_centres
                .iter()
                .map(|c| (c.y * c.y + c.z * c.z).sqrt())
                .collect(),
        )
    }

    /// Choose the fast paths (the default is [`FastPath::Auto`]; [`FastPath::Off`] tracks every
    /// cell through its tets, the reference the fast paths are tested against). Particles keep
    /// valid states across the change: a cell-only state is resolved when needed.
    pub fn set_fast_path(&mut self, mode: FastPath) {
        if self.fast.mode != mode {
            self.fast = FastCells::new(&self.mesh, &self.cells, &self.geom, mode);
        }
    }

    pub fn n_cells(&self) -> usize {
        self.cells.len()
    }

    /// The tet containing `x`, or an error naming the point.
    pub fn locate(&self, x: &Vec3) -> Result<Tet, TrackError> {
        self.locator
            .locate(&self.mesh, &self.cells, &self.geom, x)
            .ok_or(TrackError::Outside {
                point: *x,
                particle: None,
            })
    }

    /// Whether `x` is inside `cell` by the independent point-in-cell test of `locate.rs`.
    pub fn is_in_cell(&self, cell: usize, x: &Vec3) -> bool {
        // Quick accept for a convex cell with planar faces (a property of its geometry, checked
        // once: `fast::CellKind`): strictly inside every face plane (face centre and area vector
        // of the geometry, outward for this cell) means inside. Points on or near a face, and
        // every other cell, take the tet test.
        if self.fast.kind(cell) != CellKind::Tet {
            let inside = self.cells.get(cell).iter().all(|&f| {
                let f = f as usize;
                let s = self.geom.face_areas[f];
                let side = dot(&s, &(x - self.geom.face_centres[f]));
                if self.mesh.owner[f] as usize == cell {
                    side < 0.0
                } else {
                    side > 0.0
                }
            });
            if inside {
                return true;
            }
        }
        point_in_cell(&self.mesh, &self.cells, &self.geom, cell, x).is_some()
    }

    /// The watchdog's check (at every write): the first particle that does not lie in the cell
    /// it records, by the independent point-in-cell test of [`super::locate`], not the
    /// tracker's own arithmetic. One parallel pass; the same answer for any thread count.
    pub fn first_outside(&self, position: &[Vec3], tet: &[Tet]) -> Option<usize> {
        position
            .par_iter()
            .zip(tet.par_iter())
            .position_first(|(x, t)| !self.is_in_cell(t.cell as usize, x))
    }

    /// Add particles at the given positions (located with the index).
    pub fn place(
        &self,
        particles: &mut Particles,
        positions: &[Vec3],
        velocities: &[Vec3],
    ) -> Result<(), TrackError> {
        let tets: Vec<Result<Tet, TrackError>> = positions
            .par_iter()
            .enumerate()
            .map(|(i, x)| {
                self.locate(x).map_err(|_| TrackError::Outside {
                    point: *x,
                    particle: Some(particles.len() + i),
                })
            })
            .collect();
        for ((x, u), t) in positions.iter().zip(velocities).zip(tets) {
            let t = t?;
            particles.position.push(*x);
            particles.velocity.push(*u);
            particles.tet.push(t);
        }
        Ok(())
    }

    #[inline]
    fn point(&self, label: u32) -> &Vec3 {
        &self.mesh.points[label as usize]
    }

    /// The edge `(a, b)` of tet `t` as point labels, and the number of points of its face.
    #[inline]
    fn edge(&self, t: &Tet) -> (u32, u32, u32) {
        let f = self.mesh.faces.get(t.face as usize);
        let n = f.len();
        let i = t.pt as usize;
        let j = if i + 1 == n { 0 } else { i + 1 };
        (f[i], f[j], n as u32)
    }

    /// The other face of `cell` holding the edge `(a, b)`, and the edge index in it.
    fn across_edge(&self, cell: usize, face: u32, a: u32, b: u32) -> Option<(u32, u32)> {
        for &g in self.cells.get(cell) {
            if g == face {
                continue;
            }
            let pts = self.mesh.faces.get(g as usize);
            let n = pts.len();
            for j in 0..n {
                let (p, q) = (pts[j], pts[(j + 1) % n]);
                if (p == a && q == b) || (p == b && q == a) {
                    return Some((g, j as u32));
                }
            }
        }
        None
    }

    /// Move one particle by `u dt` times `fraction` (1 for a whole step). `id` names the particle in
    /// errors. On return `x`, `u` (reflected by symmetry/wedge/empty faces) and `tet` are updated;
    /// the second value is the number of crossings (tet faces in tet-tracked cells, cell faces in
    /// fast cells, reflections included).
    ///
    /// Each cell is tracked by its kind ([`super::fast`]): axis-aligned boxes by their bounds,
    /// convex planar cells by their face planes, the others through their tets; a move goes from
    /// one kind to another at the faces. `tet` may be a resolved tet or a cell-only state
    /// ([`Tet::UNRESOLVED`]); on return it is cell-only when the move ended in a fast cell.
    #[inline]
    pub fn track(
        &self,
        x: &mut Vec3,
        u: &mut Vec3,
        tet: &mut Tet,
        dt: f64,
        fraction: f64,
        id: usize,
    ) -> Result<(Outcome, usize), TrackError> {
        self.track_inline(x, u, tet, dt, fraction, id)
    }

    /// [`TrackMesh::track`], inlined into [`TrackMesh::move_all`]'s loop.
    #[inline(always)]
    fn track_inline(
        &self,
        x: &mut Vec3,
        u: &mut Vec3,
        tet: &mut Tet,
        dt: f64,
        fraction: f64,
        id: usize,
    ) -> Result<(Outcome, usize), TrackError> {
        // The commonest move, inline: one that ends in the fast cell it starts in (no crossing).
        // The same arithmetic as the first cell of `walk_fast`, so the result is the one the full
        // path would give.
        if self.axi.is_none() && self.boundary.empty_directions.is_empty() {
            let c = tet.cell as usize;
            if let Some(&slot) = self.fast.slots.get(c) {
                let tau = dt * fraction;
                // A velocity component exactly zero (rare in 3-D) takes the general path, so the
                // walks below need no test for it.
                if fraction > 0.0 && tau > 0.0 && (u.x != 0.0) & (u.y != 0.0) & (u.z != 0.0) {
                    let e = *x + *u * tau;
                    match slot.kind {
                        CellKind::AxisBox => {
                            if let Some(l) = &self.fast.lattice {
                                // One structured lattice: the end cell from the end point's
                                // indices when it is at most one cell away along each axis.
                                if let Some((next, crossings)) = lattice_end(l, c, &e) {
                                    *x = e;
                                    *tet = Tet::in_cell(next);
                                    return Ok((Outcome::Done, crossings));
                                }
                            } else if box_inside(&self.fast.boxes[slot.start as usize].b, &e) {
                                *x = e;
                                *tet = Tet::in_cell(c as u32);
                                return Ok((Outcome::Done, 0));
                            }
                            return self.track_boxes(x, u, tet, dt, fraction, c, e, id);
                        }
                        CellKind::Planar => {
                            if let Some(p) = self.fast.hex_planes(slot) {
                                let outside = hex_outside(p, &e);
                                if outside == 0 {
                                    *x = e;
                                    *tet = Tet::in_cell(c as u32);
                                    return Ok((Outcome::Done, 0));
                                }
                                return self.track_hexes(x, u, tet, dt, fraction, c, outside, id);
                            }
                        }
                        CellKind::Tet => {}
                    }
                }
            }
        } else if self.axi.is_none() {
            // 2-D (empty directions): the same first test on the constrained displacement, as
            // the first cell of `walk_fast` makes it; every other move goes the general way.
            let c = tet.cell as usize;
            if let Some(&slot) = self.fast.slots.get(c) {
                let tau = dt * fraction;
                if fraction > 0.0 && tau > 0.0 {
                    let mut ue = *u;
                    self.boundary.constrain(&mut ue);
                    let e = *x + ue * tau;
                    let inside = match slot.kind {
                        CellKind::AxisBox => {
                            box_inside(&self.fast.boxes[slot.start as usize].b, &e)
                        }
                        CellKind::Planar => self
                            .fast
                            .hex_planes(slot)
                            .is_some_and(|p| hex_outside(p, &e) == 0),
                        CellKind::Tet => false,
                    };
                    if inside {
                        *x = e;
                        *tet = Tet::in_cell(c as u32);
                        return Ok((Outcome::Done, 0));
                    }
                }
            }
        }
        self.track_full(x, u, tet, dt, fraction, id)
    }

    /// [`TrackMesh::track`] past its inline first test.
    #[inline(never)]
    fn track_full(
        &self,
        x: &mut Vec3,
        u: &mut Vec3,
        tet: &mut Tet,
        dt: f64,
        fraction: f64,
        id: usize,
    ) -> Result<(Outcome, usize), TrackError> {
        let mut st = MoveState {
            f: fraction,
            crossings: 0,
            stalled: 0,
            relocated: false,
        };
        if let Some(axi) = &self.axi {
            return self.track_axi(axi, x, u, tet, dt, st, id);
        }
        // The common case inline: a move that stays in fast cells and ends inside one.
        if self.fast.kind(tet.cell as usize) != CellKind::Tet {
            let mut ue = *u;
            self.boundary.constrain(&mut ue);
            let mut tau = dt * st.f;
            if st.f <= 0.0 || tau.is_nan() || tau <= 0.0 || is_zero(&ue) {
                return Ok((Outcome::Done, 0));
            }
            let mut cell = tet.cell as usize;
            let walk = self.walk_fast(x, &ue, &mut tau, &mut cell, &mut st);
            if let Walk::Done = walk {
                *tet = Tet::in_cell(cell as u32);
                return Ok((Outcome::Done, st.crossings));
            }
            return self.track_after_walk(x, u, ue, tet, dt, st, cell, tau, walk, id);
        }
        self.track_mixed(x, u, tet, dt, st, Leg::Tet { entered: 4 }, id)
    }

    /// A move from the box cell `c` whose end point `e` is outside it (3-D, not axisymmetric, no
    /// empty directions; `fraction > 0`, `dt fraction > 0`, no zero component of `u`: checked by
    /// [`TrackMesh::track`]): the walk of [`TrackMesh::walk_fast`] through box cells, the same
    /// arithmetic in the same order, in a loop of its own (no per-cell kind dispatch, a small
    /// frame); anything else (a boundary face, a cell of another kind, a stall) goes on in the
    /// general path from where the walk stopped.
    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    fn track_boxes(
        &self,
        x: &mut Vec3,
        u: &mut Vec3,
        tet: &mut Tet,
        dt: f64,
        fraction: f64,
        c0: usize,
        e0: Vec3,
        id: usize,
    ) -> Result<(Outcome, usize), TrackError> {
        let fast = &self.fast;
        let ue = *u;
        let mut tau = dt * fraction;
        let mut c = c0;
        let mut e = e0;
        let mut crossings = 0usize;
        let mut stalled = 0usize;
        // The side each axis moves towards (the exit sides do not change within the move).
        let (sx, sy, sz) = (
            if ue.x > 0.0 { 3 } else { 0 },
            if ue.y > 0.0 { 4 } else { 1 },
            if ue.z > 0.0 { 5 } else { 2 },
        );
        let mut start = fast.slots[c].start as usize;
        let stop = loop {
            // Here the end point `e` is outside box `c` (its data at `start`).
            let bc = &fast.boxes[start];
            let b = &bc.b;
            let mut tmin = tau;
            let mut side = 6usize;
            // `walk_fast`'s test `v != 0` is not needed: no component of `ue` is zero.
            let mut axis = |v: f64, xk: f64, s: usize| {
                let t = (b[s] - xk) / v;
                let t = if t > 0.0 { t } else { 0.0 };
                let closer = t < tmin;
                tmin = if closer { t } else { tmin };
                side = if closer { s } else { side };
            };
            axis(ue.x, x.x, sx);
            axis(ue.y, x.y, sy);
            axis(ue.z, x.z, sz);
            if side == 6 {
                *x = e;
                *tet = Tet::in_cell(c as u32);
                return Ok((Outcome::Done, crossings));
            }
            *x += ue * tmin;
            // On the side exactly.
            let k = if side >= 3 { side - 3 } else { side };
            x[k] = b[side];
            let next = bc.next[side];
            tau -= tmin;
            crossings += 1;
            if next == NO_CELL {
                let mut n = Vec3::zeros();
                n[k] = if side >= 3 { 1.0 } else { -1.0 };
                break Walk::Boundary {
                    face: fast.box_face[start][side],
                    n,
                };
            }
            let nslot = fast.slots[next as usize];
            if nslot.kind == CellKind::Tet {
                c = next as usize;
                break Walk::EnterTet {
                    face: fast.box_face[start][side],
                };
            }
            if tmin > 0.0 {
                stalled = 0;
            } else {
                stalled += 1;
            }
            c = next as usize;
            if crossings > self.max_crossings || stalled > STALL_CROSSINGS {
                break Walk::Stalled;
            }
            if nslot.kind != CellKind::AxisBox {
                // A planar cell: the general walk goes on from here.
                let st = (fraction, crossings, stalled);
                return self.track_general_from(x, u, ue, tet, dt, st, c, tau, id);
            }
            e = *x + ue * tau;
            start = nslot.start as usize;
            if box_inside(&fast.boxes[start].b, &e) {
                *x = e;
                *tet = Tet::in_cell(c as u32);
                return Ok((Outcome::Done, crossings));
            }
        };
        let st = MoveState {
            f: fraction,
            crossings,
            stalled,
            relocated: false,
        };
        self.track_after_walk(x, u, ue, tet, dt, st, c, tau, stop, id)
    }

    /// A move from the planar hexahedron `c` whose end point is outside the planes in the bit
    /// mask `outside` (not zero; the conditions of [`TrackMesh::track_boxes`]): the walk of
    /// [`TrackMesh::walk_fast`] through planar hexahedra, in a loop of its own; anything else
    /// goes on in the general path from where the walk stopped. The path leaves a convex cell
    /// through a plane its end point is outside of, so when that is one plane (most crossings)
    /// the exit is that plane, one division ([`hex_plane_crossing`]); otherwise the first plane
    /// crossed of all six ([`hex_crossing`], as `walk_fast`). The two choices differ only where
    /// round-off decides (an end point within round-off of a plane, a path within round-off of
    /// an edge).
    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    fn track_hexes(
        &self,
        x: &mut Vec3,
        u: &mut Vec3,
        tet: &mut Tet,
        dt: f64,
        fraction: f64,
        c0: usize,
        outside0: u32,
        id: usize,
    ) -> Result<(Outcome, usize), TrackError> {
        let fast = &self.fast;
        let ue = *u;
        let mut tau = dt * fraction;
        let mut c = c0;
        let mut crossings = 0usize;
        let mut stalled = 0usize;
        let mut outside = outside0;
        let mut slot = fast.slots[c];
        let Some(mut p6) = fast.hex_planes(slot) else {
            // Not reached (the caller found a hexahedron): the general path.
            return self.track_full(x, u, tet, dt, fraction, id);
        };
        let stop = loop {
            // Here the end point is outside the planes `outside` of the hexahedron `c` (slot
            // `slot`, planes `p6`): tested for the first cell by `track`, for the others below.
            let (tmin, best) = if outside & (outside - 1) == 0 {
                hex_plane_crossing(p6, outside.trailing_zeros() as usize, x, &ue, tau)
            } else {
                hex_crossing(p6, x, &ue, tau)
            };
            if best == usize::MAX {
                *x += ue * tau;
                *tet = Tet::in_cell(c as u32);
                return Ok((Outcome::Done, crossings));
            }
            *x += ue * tmin;
            let s = slot.start as usize;
            let next = fast.next[s + best];
            tau -= tmin;
            crossings += 1;
            if next == NO_CELL {
                let n = fast.plane_normal(slot, best);
                break Walk::Boundary {
                    face: fast.face[s + best],
                    n: Vec3::new(n[0], n[1], n[2]),
                };
            }
            let nslot = fast.slots[next as usize];
            if nslot.kind == CellKind::Tet {
                c = next as usize;
                break Walk::EnterTet {
                    face: fast.face[s + best],
                };
            }
            if tmin > 0.0 {
                stalled = 0;
            } else {
                stalled += 1;
            }
            c = next as usize;
            if crossings > self.max_crossings || stalled > STALL_CROSSINGS {
                break Walk::Stalled;
            }
            let Some(p) = fast.hex_planes(nslot) else {
                // Not a hexahedron: the general walk goes on from here.
                let st = (fraction, crossings, stalled);
                return self.track_general_from(x, u, ue, tet, dt, st, c, tau, id);
            };
            let e = *x + ue * tau;
            outside = hex_outside(p, &e);
            if outside == 0 {
                *x = e;
                *tet = Tet::in_cell(c as u32);
                return Ok((Outcome::Done, crossings));
            }
            slot = nslot;
            p6 = p;
        };
        let st = MoveState {
            f: fraction,
            crossings,
            stalled,
            relocated: false,
        };
        self.track_after_walk(x, u, ue, tet, dt, st, c, tau, stop, id)
    }

    /// A move in the 2-D axisymmetric mode: the meridional path of the 3-D straight line through
    /// the cells' side faces (see [`super::axisym`]), rotated back to the meridional plane at every
    /// crossing and at the end.
    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    fn track_axi(
        &self,
        axi: &Axisymmetric,
        x: &mut Vec3,
        u: &mut Vec3,
        tet: &mut Tet,
        dt: f64,
        mut st: MoveState,
        id: usize,
    ) -> Result<(Outcome, usize), TrackError> {
        let mut tau = dt * st.f;
        if st.f <= 0.0 || tau.is_nan() || tau <= 0.0 || is_zero(u) {
            return Ok((Outcome::Done, 0));
        }
        let mut cell = tet.cell as usize;
        loop {
            let (t, k) = axi.exit(cell, x, u, tau);
            if k == usize::MAX {
                remap(x, u, tau);
                *tet = Tet::in_cell(cell as u32);
                return Ok((Outcome::Done, st.crossings));
            }
            remap(x, u, t);
            tau -= t;
            if let Some(r) = self.count_crossing(&mut st, t > 0.0, x, cell, id)? {
                cell = r.cell as usize;
                continue;
            }
            let next = axi.next[k];
            if next != NO_CELL {
                cell = next as usize;
                continue;
            }
            let face = axi.face[k];
            let fi = face as usize;
            let patch = self
                .boundary
                .patch_of(fi)
                .ok_or_else(|| TrackError::Mesh(format!("face {fi} is in no patch")))?;
            let fraction = tau / dt;
            match &self.boundary.kinds[patch] {
                PatchKind::Wall => {
                    *tet = Tet::in_cell(cell as u32);
                    let patch = patch as u32;
                    return Ok((
                        Outcome::Wall {
                            patch,
                            face,
                            fraction,
                        },
                        st.crossings,
                    ));
                }
                PatchKind::Outflow => {
                    *tet = Tet::in_cell(cell as u32);
                    let patch = patch as u32;
                    return Ok((
                        Outcome::Left {
                            patch,
                            face,
                            fraction,
                        },
                        st.crossings,
                    ));
                }
                PatchKind::Symmetry | PatchKind::Wedge | PatchKind::Empty => {
                    // The surface of revolution's normal at the meridional point.
                    let [nx, ny, _] = axi.planes[k];
                    let n = Vec3::new(nx, ny, 0.0);
                    *u -= n * (2.0 * dot(&n, u));
                }
                PatchKind::Cyclic {
                    neighbour,
                    translation,
                } => {
                    let g = self.boundary.starts[*neighbour] + (fi - self.boundary.starts[patch]);
                    *x += translation;
                    cell = self.mesh.owner[g] as usize;
                }
            }
        }
    }

    /// A box or hexahedron walk that reached a cell of another kind: the general fast walk goes on
    /// from cell `c` with `tau` left, the move's `(fraction, crossings, stalled)` so far.
    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    fn track_general_from(
        &self,
        x: &mut Vec3,
        u: &mut Vec3,
        ue: Vec3,
        tet: &mut Tet,
        dt: f64,
        (fraction, crossings, stalled): (f64, usize, usize),
        mut c: usize,
        mut tau: f64,
        id: usize,
    ) -> Result<(Outcome, usize), TrackError> {
        let mut st = MoveState {
            f: fraction,
            crossings,
            stalled,
            relocated: false,
        };
        let walk = self.walk_fast(x, &ue, &mut tau, &mut c, &mut st);
        if let Walk::Done = walk {
            *tet = Tet::in_cell(c as u32);
            return Ok((Outcome::Done, st.crossings));
        }
        self.track_after_walk(x, u, ue, tet, dt, st, c, tau, walk, id)
    }

    /// A move whose first fast walk stopped short of the end (boundary, tet cell, stall).
    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    fn track_after_walk(
        &self,
        x: &mut Vec3,
        u: &mut Vec3,
        ue: Vec3,
        tet: &mut Tet,
        dt: f64,
        mut st: MoveState,
        cell: usize,
        tau: f64,
        walk: Walk,
        id: usize,
    ) -> Result<(Outcome, usize), TrackError> {
        let leg = self.after_walk(x, u, ue, tet, dt, &mut st, cell, tau, walk, id)?;
        self.track_mixed(x, u, tet, dt, st, leg, id)
    }

    /// The rest of a move that is in, or enters, a tet-tracked cell: legs of each kind in turn.
    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    fn track_mixed(
        &self,
        x: &mut Vec3,
        u: &mut Vec3,
        tet: &mut Tet,
        dt: f64,
        mut st: MoveState,
        mut leg: Leg,
        id: usize,
    ) -> Result<(Outcome, usize), TrackError> {
        loop {
            leg = match leg {
                Leg::End(o) => return Ok((o, st.crossings)),
                Leg::Fast => self.track_fast(x, u, tet, dt, &mut st, id)?,
                Leg::Tet { entered } => {
                    if !tet.is_resolved() {
                        let f = st.f;
                        let mut d = *u * (dt * f);
                        self.boundary.constrain(&mut d);
                        if f <= 0.0 || is_zero(&d) {
                            return Ok((Outcome::Done, st.crossings));
                        }
                        *tet = self.resolve(tet.cell as usize, x, id)?;
                        if self.fast.kind(tet.cell as usize) != CellKind::Tet {
                            leg = Leg::Fast;
                            continue;
                        }
                    }
                    self.track_tets(x, u, tet, dt, &mut st, entered, id)?
                }
            };
        }
    }

    /// The tet of `cell` holding `x` (deepest inside), or, should `x` be outside the cell beyond
    /// the tolerance, the tet found by point location.
    fn resolve(&self, cell: usize, x: &Vec3, id: usize) -> Result<Tet, TrackError> {
        if let Some((t, _)) = point_in_cell(&self.mesh, &self.cells, &self.geom, cell, x) {
            return Ok(t);
        }
        self.locator
            .locate(&self.mesh, &self.cells, &self.geom, x)
            .ok_or(TrackError::Outside {
                point: *x,
                particle: Some(id),
            })
    }

    /// The edge index of the tet of (`cell`, `face`) holding `x`, a point on the face: the wedge
    /// about the line from the cell centre to the face centre that `x` is deepest inside.
    fn tet_on_face(&self, cell: usize, face: u32, x: &Vec3) -> u32 {
        let cc = &self.geom.cell_centres[cell];
        let fc = &self.geom.face_centres[face as usize];
        let pts = self.mesh.faces.get(face as usize);
        let n = pts.len();
        let axis = fc - cc;
        let side = |p: &Vec3, o: &Vec3| -> f64 {
            // Signed distance of x from the plane (cc, fc, p), positive on the side of o.
            let m = cross(&axis, &(p - cc));
            let mm = mag(&m);
            if mm == 0.0 {
                return f64::NEG_INFINITY;
            }
            let so = dot(&m, &(o - cc));
            dot(&m, &(x - cc)) * so.signum() / mm
        };
        let mut best = f64::NEG_INFINITY;
        let mut best_i = 0u32;
        for i in 0..n {
            let a = self.point(pts[i]);
            let b = self.point(pts[(i + 1) % n]);
            let m = side(b, a).min(side(a, b));
            if m > best {
                best = m;
                best_i = i as u32;
            }
        }
        best_i
    }

    /// Count a crossing (`advanced`: it moved the particle); error or relocate when the move goes
    /// on too long or stalls. Returns a relocated tet, if any.
    #[inline(always)]
    fn count_crossing(
        &self,
        st: &mut MoveState,
        advanced: bool,
        x: &Vec3,
        cell: usize,
        id: usize,
    ) -> Result<Option<Tet>, TrackError> {
        st.crossings += 1;
        if advanced {
            st.stalled = 0;
        } else {
            st.stalled += 1;
        }
        if st.crossings > self.max_crossings || st.stalled > STALL_CROSSINGS {
            return self.stalled_or_too_long(st, x, cell, id);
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
        id: usize,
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
            particle: id,
            cell,
            crossings: st.crossings,
            limit: self.max_crossings,
            position: *x,
        })
    }

    /// The face-plane tracking of fast cells (see [`super::fast`]), from `tet.cell` (a fast cell)
    /// on, until the move ends or enters a tet-tracked cell. Time-based: the particle moves along
    /// `x + ue t` (`ue` the velocity with the empty components removed) for the time left,
    /// `tau = f dt`. The walk through the cells is [`TrackMesh::walk_fast`]; boundary faces and
    /// the entry into tet cells are handled here, out of the hot loop.
    fn track_fast(
        &self,
        x: &mut Vec3,
        u: &mut Vec3,
        tet: &mut Tet,
        dt: f64,
        st: &mut MoveState,
        id: usize,
    ) -> Result<Leg, TrackError> {
        let mut ue = *u;
        self.boundary.constrain(&mut ue);
        let mut tau = dt * st.f;
        if st.f <= 0.0 || tau.is_nan() || tau <= 0.0 || is_zero(&ue) {
            return Ok(Leg::End(Outcome::Done));
        }
        let mut cell = tet.cell as usize;
        let walk = self.walk_fast(x, &ue, &mut tau, &mut cell, st);
        self.after_walk(x, u, ue, tet, dt, st, cell, tau, walk, id)
    }

    /// Go on from a fast walk's stop: boundary faces, relocation after a stall, entry into a tet
    /// cell; more walks, until the move ends or enters a tet cell.
    #[allow(clippy::too_many_arguments)]
    fn after_walk(
        &self,
        x: &mut Vec3,
        u: &mut Vec3,
        mut ue: Vec3,
        tet: &mut Tet,
        dt: f64,
        st: &mut MoveState,
        mut cell: usize,
        mut tau: f64,
        mut walk: Walk,
        id: usize,
    ) -> Result<Leg, TrackError> {
        loop {
            match walk {
                Walk::Done => {
                    *tet = Tet::in_cell(cell as u32);
                    return Ok(Leg::End(Outcome::Done));
                }
                Walk::Stalled => {
                    if let Some(r) = self.stalled_or_too_long(st, x, cell, id)? {
                        st.f = tau / dt;
                        *tet = r;
                        if self.fast.kind(r.cell as usize) == CellKind::Tet {
                            return Ok(Leg::Tet { entered: 4 });
                        }
                        cell = r.cell as usize;
                    }
                }
                Walk::EnterTet { face } => {
                    return Ok(self.enter_tet_cell(cell, face, x, tet, st, tau, dt));
                }
                Walk::Boundary { face, n } => {
                    if let Some(leg) =
                        self.fast_boundary(x, u, &mut ue, tet, &mut cell, face, &n, st, tau, dt)?
                    {
                        return Ok(leg);
                    }
                }
            }
            walk = self.walk_fast(x, &ue, &mut tau, &mut cell, st);
        }
    }

    /// Walk through fast cells along `x + ue t` for the time `tau` left, from `cell`: returns when
    /// the move is done, the path reaches a boundary face or a tet-tracked cell, or it stalls
    /// (crossings without advancing, or the crossing limit). `x`, `tau` and `cell` follow the walk.
    #[inline(always)]
    fn walk_fast(
        &self,
        x: &mut Vec3,
        ue: &Vec3,
        tau: &mut f64,
        cell: &mut usize,
        st: &mut MoveState,
    ) -> Walk {
        let fast = &self.fast;
        let mut c = *cell;
        loop {
            let slot = fast.slots[c];
            let (t, next) = match slot.kind {
                CellKind::AxisBox => {
                    let bc = &fast.boxes[slot.start as usize];
                    let b = &bc.b;
                    // The end point first: inside the box (most moves), done without a division;
                    // the six tests combined without branching.
                    let e = *x + *ue * *tau;
                    let mut tmin = *tau;
                    let mut side = 6usize;
                    if !box_inside(b, &e) {
                        // The side of each axis it moves towards, without branches: a zero
                        // velocity component never gives the exit.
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
                    }
                    if side == 6 {
                        *x = e;
                        *cell = c;
                        return Walk::Done;
                    }
                    *x += ue * tmin;
                    // On the side exactly.
                    let k = if side >= 3 { side - 3 } else { side };
                    x[k] = b[side];
                    let next = bc.next[side];
                    if next == NO_CELL {
                        *tau -= tmin;
                        *cell = c;
                        st.crossings += 1;
                        let mut n = Vec3::zeros();
                        n[k] = if side >= 3 { 1.0 } else { -1.0 };
                        return Walk::Boundary {
                            face: fast.box_face[slot.start as usize][side],
                            n,
                        };
                    }
                    if fast.slots[next as usize].kind == CellKind::Tet {
                        *tau -= tmin;
                        *cell = next as usize;
                        st.crossings += 1;
                        return Walk::EnterTet {
                            face: fast.box_face[slot.start as usize][side],
                        };
                    }
                    (tmin, next)
                }
                CellKind::Planar => {
                    let s = slot.start as usize;
                    // Hexahedra (six faces) get the exit search unrolled and vectorised.
                    let (tmin, best) = match fast.hex_planes(slot) {
                        Some(p6) => hex_exit(p6, x, ue, *tau),
                        None => {
                            plane_exit(&fast.soa[4 * s..4 * (s + slot.n as usize)], x, ue, *tau)
                        }
                    };
                    if best == usize::MAX {
                        *x += ue * *tau;
                        *cell = c;
                        return Walk::Done;
                    }
                    *x += ue * tmin;
                    let next = fast.next[s + best];
                    if next == NO_CELL {
                        *tau -= tmin;
                        *cell = c;
                        st.crossings += 1;
                        let n = fast.plane_normal(slot, best);
                        return Walk::Boundary {
                            face: fast.face[s + best],
                            n: Vec3::new(n[0], n[1], n[2]),
                        };
                    }
                    if fast.slots[next as usize].kind == CellKind::Tet {
                        *tau -= tmin;
                        *cell = next as usize;
                        st.crossings += 1;
                        return Walk::EnterTet {
                            face: fast.face[s + best],
                        };
                    }
                    (tmin, next)
                }
                CellKind::Tet => {
                    // Not reached: a walk stops before a tet cell.
                    *cell = c;
                    return Walk::Stalled;
                }
            };
            *tau -= t;
            st.crossings += 1;
            if t > 0.0 {
                st.stalled = 0;
            } else {
                st.stalled += 1;
            }
            c = next as usize;
            if st.crossings > self.max_crossings || st.stalled > STALL_CROSSINGS {
                *cell = c;
                return Walk::Stalled;
            }
        }
    }

    /// A fast walk reached the boundary face `face` (outward unit normal `n`) of `cell`: wall and
    /// outflow end the move; symmetry, wedge and empty faces reflect; cyclic faces move the
    /// particle to the partner face. `Some` when the leg ends.
    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    fn fast_boundary(
        &self,
        x: &mut Vec3,
        u: &mut Vec3,
        ue: &mut Vec3,
        tet: &mut Tet,
        cell: &mut usize,
        face: u32,
        n: &Vec3,
        st: &mut MoveState,
        tau: f64,
        dt: f64,
    ) -> Result<Option<Leg>, TrackError> {
        let fi = face as usize;
        let patch = self
            .boundary
            .patch_of(fi)
            .ok_or_else(|| TrackError::Mesh(format!("face {fi} is in no patch")))?;
        match &self.boundary.kinds[patch] {
            PatchKind::Wall => {
                *tet = Tet::in_cell(*cell as u32);
                st.f = tau / dt;
                Ok(Some(Leg::End(Outcome::Wall {
                    patch: patch as u32,
                    face,
                    fraction: st.f,
                })))
            }
            PatchKind::Outflow => {
                *tet = Tet::in_cell(*cell as u32);
                st.f = tau / dt;
                Ok(Some(Leg::End(Outcome::Left {
                    patch: patch as u32,
                    face,
                    fraction: st.f,
                })))
            }
            PatchKind::Symmetry | PatchKind::Wedge | PatchKind::Empty => {
                *u -= n * (2.0 * dot(n, u));
                *ue = *u;
                self.boundary.constrain(ue);
                Ok(None)
            }
            PatchKind::Cyclic {
                neighbour,
                translation,
            } => {
                let g = self.boundary.starts[*neighbour] + (fi - self.boundary.starts[patch]);
                *x += translation;
                *cell = self.mesh.owner[g] as usize;
                if self.fast.kind(*cell) == CellKind::Tet {
                    return Ok(Some(
                        self.enter_tet_cell(*cell, g as u32, x, tet, st, tau, dt),
                    ));
                }
                Ok(None)
            }
        }
    }

    /// A fast leg entering the tet cell `cell` through `face` at `x`: the tet on the face holding
    /// `x`, the particle on its plane 0.
    #[cold]
    #[allow(clippy::too_many_arguments)]
    fn enter_tet_cell(
        &self,
        cell: usize,
        face: u32,
        x: &Vec3,
        tet: &mut Tet,
        st: &mut MoveState,
        tau: f64,
        dt: f64,
    ) -> Leg {
        let pt = self.tet_on_face(cell, face, x);
        *tet = Tet {
            cell: cell as u32,
            face,
            pt,
        };
        st.f = tau / dt;
        Leg::Tet { entered: 0 }
    }

    /// The tet walk, from the resolved tet `tet` (in a tet-tracked cell) on, until the move ends
    /// or enters a fast cell.
    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    fn track_tets(
        &self,
        x: &mut Vec3,
        u: &mut Vec3,
        tet: &mut Tet,
        dt: f64,
        st: &mut MoveState,
        entered: usize,
        id: usize,
    ) -> Result<Leg, TrackError> {
        // Index (0..4) of the tet plane the particle came in through, 4 for none.
        let mut entered = entered;
        loop {
            let f = st.f;
            let mut d = *u * (dt * f);
            self.boundary.constrain(&mut d);
            if f <= 0.0 || is_zero(&d) {
                return Ok(Leg::End(Outcome::Done));
            }
            let cell = tet.cell as usize;
            let (ia, ib, nf) = self.edge(tet);
            let cc = &self.geom.cell_centres[cell];
            let fc = &self.geom.face_centres[tet.face as usize];
            let a = self.point(ia);
            let b = self.point(ib);
            // Planes: 0 (fc,a,b) opposite cc: the cell face; 1 (cc,a,b) opposite fc: the other face
            // on the edge; 2 (cc,fc,b) opposite a: next edge; 3 (cc,fc,a) opposite b: previous edge.
            // With the tet's orientation s = sign(det[fc-cc, a-cc, b-cc]) (that determinant
            // equals ((a-fc)x(b-fc)).(fc-cc)), the outward normals are s (q-p)x(r-p) for planes
            // 0 and 2 and -s (q-p)x(r-p) for planes 1 and 3 (vertex order as listed).
            let c0 = cross(&(a - fc), &(b - fc));
            let s = if dot(&c0, &(fc - cc)) < 0.0 {
                -1.0
            } else {
                1.0
            };
            let planes: [(&Vec3, &Vec3, &Vec3, f64); 4] = [
                (fc, a, b, s),
                (cc, a, b, -s),
                (cc, fc, b, s),
                (cc, fc, a, -s),
            ];
            let mut best = f64::INFINITY;
            let mut best_k = 4usize;
            let mut best_n = Vec3::zeros();
            for (k, &(p, q, r, sk)) in planes.iter().enumerate() {
                if k == entered {
                    continue;
                }
                let n = if k == 0 {
                    c0 * sk
                } else {
                    cross(&(q - p), &(r - p)) * sk
                };
                let nd = dot(&n, &d);
                if nd <= 0.0 {
                    continue;
                }
                let lam = dot(&n, &(p - *x)).max(0.0) / nd;
                if lam < best {
                    best = lam;
                    best_k = k;
                    best_n = n;
                }
            }
            if best_k == 4 || best >= 1.0 {
                *x += d;
                return Ok(Leg::End(Outcome::Done));
            }
            *x += d * best;
            st.f = f * (1.0 - best);
            if let Some(t) = self.count_crossing(st, best > 0.0, x, cell, id)? {
                *tet = t;
                if self.fast.kind(t.cell as usize) != CellKind::Tet {
                    return Ok(Leg::Fast);
                }
                entered = 4;
                continue;
            }
            let f = st.f;
            match best_k {
                2 => {
                    tet.pt = if tet.pt + 1 == nf { 0 } else { tet.pt + 1 };
                    entered = 3;
                }
                3 => {
                    tet.pt = if tet.pt == 0 { nf - 1 } else { tet.pt - 1 };
                    entered = 2;
                }
                1 => {
                    let (g, j) =
                        self.across_edge(cell, tet.face, ia, ib)
                            .ok_or(TrackError::OpenCell {
                                cell,
                                face: tet.face as usize,
                                a: ia,
                                b: ib,
                                count: 0,
                            })?;
                    tet.face = g;
                    tet.pt = j;
                    entered = 1;
                }
                _ => {
                    let face = tet.face as usize;
                    if face < self.mesh.n_internal_faces() {
                        let own = self.mesh.owner[face];
                        tet.cell = if own == tet.cell {
                            self.mesh.neighbour[face]
                        } else {
                            own
                        };
                        if self.fast.kind(tet.cell as usize) != CellKind::Tet {
                            return Ok(Leg::Fast);
                        }
                        entered = 0;
                        continue;
                    }
                    let patch = self
                        .boundary
                        .patch_of(face)
                        .ok_or_else(|| TrackError::Mesh(format!("face {face} is in no patch")))?;
                    match &self.boundary.kinds[patch] {
                        PatchKind::Wall => {
                            return Ok(Leg::End(Outcome::Wall {
                                patch: patch as u32,
                                face: face as u32,
                                fraction: f,
                            }))
                        }
                        PatchKind::Outflow => {
                            return Ok(Leg::End(Outcome::Left {
                                patch: patch as u32,
                                face: face as u32,
                                fraction: f,
                            }))
                        }
                        PatchKind::Symmetry | PatchKind::Wedge | PatchKind::Empty => {
                            let n = best_n / dot(&best_n, &best_n).sqrt();
                            *u -= n * (2.0 * dot(&n, u));
                            entered = 0;
                        }
                        PatchKind::Cyclic {
                            neighbour,
                            translation,
                        } => {
                            let i = face - self.boundary.starts[patch];
                            let g = self.boundary.starts[*neighbour] + i;
                            *x += translation;
                            tet.cell = self.mesh.owner[g];
                            if self.fast.kind(tet.cell as usize) != CellKind::Tet {
                                return Ok(Leg::Fast);
                            }
                            let ta = a + translation;
                            let tb = b + translation;
                            let pts = self.mesh.faces.get(g);
                            let n = pts.len();
                            let mut best_j = 0usize;
                            let mut best_e = f64::INFINITY;
                            for j in 0..n {
                                let p = self.point(pts[j]);
                                let q = self.point(pts[(j + 1) % n]);
                                let e = ((p - ta).norm_squared() + (q - tb).norm_squared())
                                    .min((p - tb).norm_squared() + (q - ta).norm_squared());
                                if e < best_e {
                                    best_e = e;
                                    best_j = j;
                                }
                            }
                            tet.face = g as u32;
                            tet.pt = best_j as u32;
                            entered = 0;
                        }
                    }
                }
            }
        }
    }

    /// Move every particle by `velocity * dt` (one whole step), in parallel. `outcome[i]` receives
    /// how particle `i` ended (walls and outflows are left to the caller). Returns the total number
    /// of tet crossings.
    pub fn move_all(
        &self,
        particles: &mut Particles,
        dt: f64,
        outcome: &mut [Outcome],
    ) -> Result<u64, TrackError> {
        let n = particles.len();
        assert_eq!(outcome.len(), n, "outcome must have one entry per particle");
        // Chunks of particles per task: the per-particle work is a few tens of nanoseconds, so a
        // plain loop inside a chunk keeps rayon's per-item cost out of it.
        const CHUNK: usize = 2048;
        particles
            .position
            .par_chunks_mut(CHUNK)
            .zip(particles.velocity.par_chunks_mut(CHUNK))
            .zip(particles.tet.par_chunks_mut(CHUNK))
            .zip(outcome.par_chunks_mut(CHUNK))
            .enumerate()
            .map(|(ci, (((xs, us), ts), os))| {
                let n = xs.len();
                let (us, ts, os) = (&mut us[..n], &mut ts[..n], &mut os[..n]);
                let mut c = 0u64;
                for j in 0..n {
                    let (res, cr) =
                        self.track(&mut xs[j], &mut us[j], &mut ts[j], dt, 1.0, ci * CHUNK + j)?;
                    os[j] = res;
                    c += cr as u64;
                }
                Ok(c)
            })
            .try_reduce(|| 0, |a, b| Ok(a + b))
    }
}

/// Every edge of every face of a cell must be shared with exactly one other face of the cell.
fn check_closed(mesh: &PolyMesh, cells: &CellFaces) -> Result<(), TrackError> {
    (0..cells.len()).into_par_iter().try_for_each(|c| {
        let fs = cells.get(c);
        for &f in fs {
            let pts = mesh.faces.get(f as usize);
            let n = pts.len();
            for i in 0..n {
                let (a, b) = (pts[i], pts[(i + 1) % n]);
                let mut count = 0;
                for &g in fs {
                    if g == f {
                        continue;
                    }
                    let q = mesh.faces.get(g as usize);
                    let m = q.len();
                    for j in 0..m {
                        let (p, r) = (q[j], q[(j + 1) % m]);
                        if (p == a && r == b) || (p == b && r == a) {
                            count += 1;
                        }
                    }
                }
                if count != 1 {
                    return Err(TrackError::OpenCell {
                        cell: c,
                        face: f as usize,
                        a,
                        b,
                        count,
                    });
                }
            }
        }
        Ok(())
    })
}

/// The exit of the path `x + ue t`, `0 <= t < tau`, from a convex cell with the face planes `p`
/// (component-wise, [`FastCells::soa`]: `n` x components, `n` y, `n` z, `n` offsets): the time and
/// the plane index, or `(tau, usize::MAX)` when the path ends inside. First pass: is the end point
/// outside a face plane (no division, no branch per plane)? Only then the second pass: the first
/// plane the path crosses, branch-free.
#[inline(always)]
fn plane_exit(p: &[f64], x: &Vec3, ue: &Vec3, tau: f64) -> (f64, usize) {
    let n = p.len() / 4;
    let (nx, rest) = p.split_at(n);
    let (ny, rest) = rest.split_at(n);
    let (nz, w) = rest.split_at(n);
    let e = x + ue * tau;
    let mut out = false;
    for k in 0..n {
        out |= nx[k] * e.x + ny[k] * e.y + nz[k] * e.z > w[k];
    }
    let mut tmin = tau;
    let mut best = usize::MAX;
    if out {
        for k in 0..n {
            let nd = nx[k] * ue.x + ny[k] * ue.y + nz[k] * ue.z;
            let gap = w[k] - (nx[k] * x.x + ny[k] * x.y + nz[k] * x.z);
            // Planes it does not move out through get nd = +0: t is +inf or NaN, never below
            // tmin.
            let ndp = if nd > 0.0 { nd } else { 0.0 };
            let t = gap.max(0.0) / ndp;
            let closer = t < tmin;
            tmin = if closer { t } else { tmin };
            best = if closer { k } else { best };
        }
    }
    (tmin, best)
}

/// The end of a straight move from lattice cell `c` to the end point `e` (see [`Lattice`]), when
/// `e` is inside the lattice box and at most one cell from `c` along each axis: the end cell and
/// the number of faces crossed (`|di| + |dj| + |dk|`). `None` otherwise (the box walk takes the
/// move; also for a NaN end point). Branch-free up to the final test.
#[inline(always)]
fn lattice_end(l: &Lattice, c: usize, e: &Vec3) -> Option<(u32, usize)> {
    let id = l.indices(c);
    let mut ok = true;
    let mut crossings = 0usize;
    let mut to = [0usize; 3];
    for a in 0..3 {
        // Cell i spans lines[i + 1] to lines[i + 2]; the sentinels (-inf, +inf) at both ends keep
        // every index below in range: j is usize::MAX (below the lattice), 0 ..= n.
        let lines = &l.lines[a];
        let (i, ea) = (id[a], e[a]);
        let up = (ea > lines[i + 2]) as usize;
        let down = (ea < lines[i + 1]) as usize;
        let j = (i + up).wrapping_sub(down);
        ok &= (j < l.n[a]) & (ea >= lines[j.wrapping_add(1)]) & (ea <= lines[j.wrapping_add(2)]);
        crossings += up + down;
        to[a] = j;
    }
    if !ok {
        return None;
    }
    let li = to[0] + l.n[0] * (to[1] + l.n[1] * to[2]);
    Some((
        if l.cell.is_empty() {
            li as u32
        } else {
            l.cell[li]
        },
        crossings,
    ))
}

/// Whether the end point `e` is inside the axis-aligned box `b` (`lo x y z`, `hi x y z`; the
/// sides included), without branches.
#[inline(always)]
fn box_inside(b: &[f64; 6], e: &Vec3) -> bool {
    // Scalar compares: an SSE2 compare-and-mask version had fewer instructions but ran 15 %
    // slower on SPARTA's box (CPU time, session 3); NaN compares false, so a NaN end point is
    // outside.
    (e.x >= b[0]) & (e.x <= b[3]) & (e.y >= b[1]) & (e.y <= b[4]) & (e.z >= b[2]) & (e.z <= b[5])
}

/// Whether the end point `e` is inside (on the inner side of, or on, every face plane of) the
/// hexahedron with the component-wise planes `p` (six x, six y, six z, six offsets): the first
/// pass of [`plane_exit`], vectorised.
#[inline(always)]
fn hex_inside(p: &[f64; 24], e: &Vec3) -> bool {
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
fn hex_outside(p: &[f64; 24], e: &Vec3) -> u32 {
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
/// `(tau, usize::MAX)` (the end point outside by round-off only). The arithmetic of
/// [`hex_crossing`] for that plane, so the same time when both pick it.
#[inline(always)]
fn hex_plane_crossing(p: &[f64; 24], k: usize, x: &Vec3, ue: &Vec3, tau: f64) -> (f64, usize) {
    let k = k.min(5);
    let (nx, ny, nz, w) = (p[k], p[6 + k], p[12 + k], p[18 + k]);
    let nd = nx * ue.x + ny * ue.y + nz * ue.z;
    let gap = w - (nx * x.x + ny * x.y + nz * x.z);
    let ndp = if nd > 0.0 { nd } else { 0.0 };
    let t = gap.max(0.0) / ndp;
    if t < tau {
        (t, k)
    } else {
        (tau, usize::MAX)
    }
}

/// [`plane_exit`] for a hexahedron (six planes), vectorised: the same operations in the same
/// order, so the same result bit for bit.
#[inline(always)]
fn hex_exit(p: &[f64; 24], x: &Vec3, ue: &Vec3, tau: f64) -> (f64, usize) {
    let e = x + ue * tau;
    if hex_inside(p, &e) {
        return (tau, usize::MAX);
    }
    hex_crossing(p, x, ue, tau)
}

/// The second pass of [`hex_exit`] (the end point is outside): the first plane crossed.
#[inline(always)]
fn hex_crossing(p: &[f64; 24], x: &Vec3, ue: &Vec3, tau: f64) -> (f64, usize) {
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
                // f64::max in `plane_exit` (maxpd returns the second operand on NaN).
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
    let mut best = usize::MAX;
    for (k, &tk) in t.iter().enumerate() {
        let closer = tk < tmin;
        tmin = if closer { tk } else { tmin };
        best = if closer { k } else { best };
    }
    (tmin, best)
}

/// Whether every component of `v` is zero (nalgebra's `==` goes through iterators).
#[inline(always)]
fn is_zero(v: &Vec3) -> bool {
    (v.x == 0.0) & (v.y == 0.0) & (v.z == 0.0)
}
