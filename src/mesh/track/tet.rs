//! The general walk: through the tet decomposition of any cell (see the module documentation of
//! [`super`]). Fraction-based: the particle moves by the displacement `d = u dt f` for the fraction
//! `f` of the step left, tet by tet.

use super::fast::CellKind;
use super::walk::{is_zero, reflect, Hit, Leg, MoveState, ParticleMut, Path};
use super::{Outcome, TrackError, TrackMesh};
use crate::foam::mesh_io::Vec3;
use crate::mesh::geometry::{cross, dot, mag};
use crate::mesh::locate::{point_in_cell, Tet};

/// The plane a displacement leaves its tet through first.
struct TetExit {
    /// The fraction of the displacement to the crossing (infinite for none).
    lambda: f64,
    /// The tet plane (0: the cell face, 1: the other face on the edge, 2: the next edge, 3: the
    /// previous edge; 4: none).
    plane: usize,
    /// Its outward normal (not unit).
    normal: Vec3,
    /// The tet's face edge (point labels) and the number of points of its face.
    a: u32,
    b: u32,
    nf: u32,
}

/// What crossing a tet plane led to.
enum TetStep {
    /// Into another tet (of a tet-tracked cell), on the given plane of it.
    Entered(usize),
    /// The end of the leg.
    Leave(Leg),
}

impl TrackMesh {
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

    /// The tet of `cell` holding `x` (deepest inside), or, should `x` be outside the cell beyond
    /// the tolerance, the tet found by point location.
    pub(super) fn resolve(&self, cell: usize, x: &Vec3, id: usize) -> Result<Tet, TrackError> {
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

    /// A fast leg entering the tet cell `path.cell` through `face` at `x`: the tet on the face
    /// holding `x`, the particle on its plane 0.
    #[cold]
    pub(super) fn enter_tet_cell(
        &self,
        p: &mut ParticleMut,
        st: &mut MoveState,
        path: &Path,
        face: u32,
    ) -> Leg {
        let pt = self.tet_on_face(path.cell, face, p.x);
        *p.tet = Tet {
            cell: path.cell as u32,
            face,
            pt,
        };
        st.f = path.tau / st.dt;
        Leg::Tet { entered: 0 }
    }

    /// The tet walk, from the resolved tet `p.tet` (in a tet-tracked cell) on, until the move ends
    /// or enters a fast cell. `entered` is the tet plane the particle came in through (4: none).
    #[inline(never)]
    pub(super) fn track_tets(
        &self,
        p: &mut ParticleMut,
        st: &mut MoveState,
        entered: usize,
    ) -> Result<Leg, TrackError> {
        let mut entered = entered;
        loop {
            let f = st.f;
            let mut d = *p.u * (st.dt * f);
            self.boundary.constrain(&mut d);
            if f <= 0.0 || is_zero(&d) {
                return Ok(Leg::End(Outcome::Done));
            }
            let cell = p.tet.cell as usize;
            let exit = self.tet_exit(p.tet, p.x, &d, entered);
            if exit.plane == 4 || exit.lambda >= 1.0 {
                *p.x += d;
                return Ok(Leg::End(Outcome::Done));
            }
            *p.x += d * exit.lambda;
            st.f = f * (1.0 - exit.lambda);
            if let Some(t) = self.count_crossing(st, exit.lambda > 0.0, p.x, cell)? {
                *p.tet = t;
                if self.fast.kind(t.cell as usize) != CellKind::Tet {
                    return Ok(Leg::Fast);
                }
                entered = 4;
                continue;
            }
            match self.cross_tet_plane(p, st, &exit)? {
                TetStep::Entered(k) => entered = k,
                TetStep::Leave(leg) => return Ok(leg),
            }
        }
    }

    /// The first plane of tet `tet` the displacement `d` from `x` leaves through, except the plane
    /// `entered` it came in through.
    #[inline(always)]
    fn tet_exit(&self, tet: &Tet, x: &Vec3, d: &Vec3, entered: usize) -> TetExit {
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
            let nd = dot(&n, d);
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
        TetExit {
            lambda: best,
            plane: best_k,
            normal: best_n,
            a: ia,
            b: ib,
            nf,
        }
    }

    /// Step through the tet plane `exit.plane` the particle is on: into the next or previous tet
    /// of the face, the tet of the other face on the edge, the neighbour cell, or the boundary.
    fn cross_tet_plane(
        &self,
        p: &mut ParticleMut,
        st: &mut MoveState,
        exit: &TetExit,
    ) -> Result<TetStep, TrackError> {
        let tet = &mut *p.tet;
        let cell = tet.cell as usize;
        let nf = exit.nf;
        Ok(match exit.plane {
            2 => {
                tet.pt = if tet.pt + 1 == nf { 0 } else { tet.pt + 1 };
                TetStep::Entered(3)
            }
            3 => {
                tet.pt = if tet.pt == 0 { nf - 1 } else { tet.pt - 1 };
                TetStep::Entered(2)
            }
            1 => {
                let (g, j) = self.across_edge(cell, tet.face, exit.a, exit.b).ok_or(
                    TrackError::OpenCell {
                        cell,
                        face: tet.face as usize,
                        a: exit.a,
                        b: exit.b,
                        count: 0,
                    },
                )?;
                tet.face = g;
                tet.pt = j;
                TetStep::Entered(1)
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
                        return Ok(TetStep::Leave(Leg::Fast));
                    }
                    return Ok(TetStep::Entered(0));
                }
                self.tet_boundary(p, st, exit, face)?
            }
        })
    }

    /// The tet walk reached the boundary face `face` (the tet's plane 0): walls and outflows end
    /// the move, symmetry, wedge and empty faces reflect, cyclic faces move the particle onto the
    /// same triangle of the partner face.
    fn tet_boundary(
        &self,
        p: &mut ParticleMut,
        st: &MoveState,
        exit: &TetExit,
        face: usize,
    ) -> Result<TetStep, TrackError> {
        match self.boundary_hit(face, st.f)? {
            Hit::End(o) => Ok(TetStep::Leave(Leg::End(o))),
            Hit::Reflect => {
                let n = exit.normal / dot(&exit.normal, &exit.normal).sqrt();
                reflect(p.u, &n);
                Ok(TetStep::Entered(0))
            }
            Hit::Cyclic {
                partner,
                translation,
            } => {
                *p.x += translation;
                p.tet.cell = self.mesh.owner[partner];
                if self.fast.kind(p.tet.cell as usize) != CellKind::Tet {
                    return Ok(TetStep::Leave(Leg::Fast));
                }
                let ta = self.point(exit.a) + translation;
                let tb = self.point(exit.b) + translation;
                p.tet.face = partner as u32;
                p.tet.pt = self.matching_edge(partner, &ta, &tb);
                Ok(TetStep::Entered(0))
            }
        }
    }

    /// The edge of face `g` closest to the segment (`ta`, `tb`), either way round.
    fn matching_edge(&self, g: usize, ta: &Vec3, tb: &Vec3) -> u32 {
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
        best_j as u32
    }
}
