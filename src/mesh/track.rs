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

use super::boundary::{Boundary, BoundaryError, PatchKind};
use super::geometry::{cross, dot, MeshGeometry};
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
    /// Bound on tet crossings in one move.
    pub max_crossings: usize,
}

/// Crossings after which a move that has not advanced is relocated.
const STALL_CROSSINGS: usize = 64;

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
        Ok(TrackMesh {
            mesh,
            cells,
            geom,
            boundary,
            locator,
            max_crossings: 100_000,
        })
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
        point_in_cell(&self.mesh, &self.cells, &self.geom, cell, x).is_some()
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
    /// the second value is the number of tet crossings.
    pub fn track(
        &self,
        x: &mut Vec3,
        u: &mut Vec3,
        tet: &mut Tet,
        dt: f64,
        fraction: f64,
        id: usize,
    ) -> Result<(Outcome, usize), TrackError> {
        let mut f = fraction;
        // Index (0..4) of the tet plane the particle came in through, 4 for none.
        let mut entered = 4usize;
        let mut crossings = 0usize;
        let mut stalled = 0usize;
        let mut relocated = false;
        loop {
            let mut d = *u * (dt * f);
            self.boundary.constrain(&mut d);
            if f <= 0.0 || d == Vec3::zeros() {
                return Ok((Outcome::Done, crossings));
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
                return Ok((Outcome::Done, crossings));
            }
            *x += d * best;
            f *= 1.0 - best;
            crossings += 1;
            if best == 0.0 {
                stalled += 1;
            } else {
                stalled = 0;
            }
            if crossings > self.max_crossings || stalled > STALL_CROSSINGS {
                if !relocated && stalled > STALL_CROSSINGS {
                    // Round-off loop round an edge: relocate from scratch.
                    relocated = true;
                    stalled = 0;
                    if let Some(t) = self.locator.locate(&self.mesh, &self.cells, &self.geom, x) {
                        *tet = t;
                        entered = 4;
                        continue;
                    }
                }
                return Err(TrackError::TooManyCrossings {
                    particle: id,
                    cell,
                    crossings,
                    limit: self.max_crossings,
                    position: *x,
                });
            }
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
                        entered = 0;
                        continue;
                    }
                    let patch = self
                        .boundary
                        .patch_of(face)
                        .ok_or_else(|| TrackError::Mesh(format!("face {face} is in no patch")))?;
                    match &self.boundary.kinds[patch] {
                        PatchKind::Wall => {
                            return Ok((
                                Outcome::Wall {
                                    patch: patch as u32,
                                    face: face as u32,
                                    fraction: f,
                                },
                                crossings,
                            ))
                        }
                        PatchKind::Outflow => {
                            return Ok((
                                Outcome::Left {
                                    patch: patch as u32,
                                    face: face as u32,
                                    fraction: f,
                                },
                                crossings,
                            ))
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
                            *x += translation;
                            tet.cell = self.mesh.owner[g];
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
        particles
            .position
            .par_iter_mut()
            .zip(particles.velocity.par_iter_mut())
            .zip(particles.tet.par_iter_mut())
            .zip(outcome.par_iter_mut())
            .enumerate()
            .with_min_len(4096)
            .map(|(i, (((x, u), t), o))| {
                let (res, c) = self.track(x, u, t, dt, 1.0, i)?;
                *o = res;
                Ok(c as u64)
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
