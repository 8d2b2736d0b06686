//! Particle tracking: a [`TrackMesh`] moves particles along straight lines through its cells.
//!
//! **The general walk** (`tet.rs`) tracks any cell, through its tet decomposition: every cell is
//! split into tets (cell centre, face centre, and one edge of the face), the decomposition of
//! [`super::locate`] and of OpenFOAM's barycentric tracking. Every tet face is a plane, so the
//! crossing of a straight displacement with it is exact up to round-off, whether the mesh faces are
//! planar or warped. A particle's tracking state is its [`Tet`] (cell, face, edge index), stored
//! column-wise in [`Particles`]. A move:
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
//! **Fast paths**, beside it, for the cells whose geometry allows a shortcut (each cell's kind is
//! chosen once, when the mesh is built: [`fast`]):
//!
//! * `boxes.rs`: axis-aligned boxes, by their six bounds;
//! * `planar.rs`: convex cells with planar faces, by their face planes (hexahedra two planes at a
//!   time, SSE2);
//! * [`lattice`]: a mesh that is one structured lattice of boxes: the end cell of a short move from
//!   the end point's lattice indices, no walk;
//! * `axi.rs`: the 2-D axisymmetric mode's meridional path through convex cells (its data:
//!   [`super::axisym`]).
//!
//! `walk.rs` holds what the walks share: the one walk through fast cells, generic over the cell
//! family (boxes, planar hexahedra, or cells of any fast kind) and specialised by it at compile
//! time; the boundary faces (one handler for every walk); crossing counts and stall relocation;
//! and the legs of a move that goes from one kind of cell to another. [`TrackMesh::track`] does the
//! commonest move (one that stays in its fast cell) inline and hands the rest to these.
//!
//! Nothing is allocated per move. `move_all` runs in parallel over particles with rayon; each move
//! depends only on the particle's own state, so the results are identical for any thread count.

mod axi;
mod boxes;
pub mod fast;
pub mod lattice;
mod planar;
mod tet;
mod walk;

use super::axisym::{check_wedges, Axisymmetric, RadialWeighting};
use super::boundary::{Boundary, BoundaryError};
use super::geometry::{dot, MeshGeometry};
use super::locate::{point_in_cell, Locator, Tet};
use super::topology::CellFaces;
use crate::foam::mesh_io::{PolyMesh, Vec3};
use boxes::box_inside;
use fast::{CellKind, FastCells, FastPath};
use planar::hex_outside;
use rayon::prelude::*;
use walk::{MoveArgs, MoveState, ParticleMut};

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

    /// Move one particle by `u dt` times `fraction` (1 for a whole step). `id` names the particle in
    /// errors. On return `x`, `u` (reflected by symmetry/wedge/empty faces) and `tet` are updated;
    /// the second value is the number of crossings (tet faces in tet-tracked cells, cell faces in
    /// fast cells, reflections included).
    ///
    /// Each cell is tracked by its kind ([`fast`]): axis-aligned boxes by their bounds, convex
    /// planar cells by their face planes, the others through their tets; a move goes from one kind
    /// to another at the faces. `tet` may be a resolved tet or a cell-only state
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

    /// [`TrackMesh::track`], inlined into [`TrackMesh::move_all`]'s loop: the commonest move, one
    /// that ends in the fast cell it starts in (no crossing), by the first end-point test of the
    /// walk of that cell's family (the same arithmetic, so the result is the one the walk would
    /// give); every other move goes on in the walk from there.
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
        // The particle and the move's arguments become structs only where a walk takes over:
        // built before the tests, they cost every move about ten instructions (callgrind).
        let c = tet.cell as usize;
        if self.axi.is_none() && self.boundary.empty_directions.is_empty() {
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
                                if let Some((next, crossings)) = l.end(c, &e) {
                                    *x = e;
                                    *tet = Tet::in_cell(next);
                                    return Ok((Outcome::Done, crossings));
                                }
                            } else if box_inside(&self.fast.boxes[slot.start as usize].b, &e) {
                                *x = e;
                                *tet = Tet::in_cell(c as u32);
                                return Ok((Outcome::Done, 0));
                            }
                            let args = MoveArgs { dt, fraction, id };
                            return self.walk_boxes(ParticleMut { x, u, tet }, args);
                        }
                        CellKind::Planar => {
                            if let Some(planes) = self.fast.hex_planes(slot) {
                                let outside = hex_outside(planes, &e);
                                if outside == 0 {
                                    *x = e;
                                    *tet = Tet::in_cell(c as u32);
                                    return Ok((Outcome::Done, 0));
                                }
                                let args = MoveArgs { dt, fraction, id };
                                let p = ParticleMut { x, u, tet };
                                return self.walk_hexes(p, args, (slot.start, planes), outside);
                            }
                        }
                        CellKind::Tet => {}
                    }
                }
            }
        } else if self.axi.is_none() {
            // 2-D (empty directions): the same first test on the constrained displacement, as
            // the first cell of the general fast walk makes it; every other move goes the general
            // way.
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
        self.track_full(ParticleMut { x, u, tet }, MoveState::new(dt, fraction, id))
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
