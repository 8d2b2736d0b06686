//! Implicit packing (OpenFOAM `PackingModels/Implicit`), step by step as OpenFOAM computes it:
//!
//! 1. alpha* = max(theta, alphaMin) per cell (theta the cell volume fraction), rho = max(rhoAverage,
//!    rhoMin), tau' = d tau / d alpha per cell; all with zero-gradient boundaries.
//! 2. With `applyGravity`: the face flux per unit alpha `phi_G = dt (g . S_f) (1 - rho_c/rho)_f`.
//! 3. Solve `(alpha - alpha*)/dt - div((dt tau'/rho)_f grad alpha) + div(phi_G alpha) = 0`
//!    (finite volumes: linear face interpolation, orthogonal Laplacian `|S_f| / |d . n|`, the
//!    convective face value linear, zero-gradient boundaries; BiCGStab with a Jacobi
//!    preconditioner to a relative residual of 1e-10; a step where it fails keeps alpha* and
//!    its correction is the gravity flux only, with a warning).
//! 4. Correction flux `phi_c = (face flux of the solved operator) / alpha_f`.
//! 5. With `applyLimiting`: `phi = (u_mean)_f . S_f` (zero on boundary faces); take phi_G out of
//!    phi_c; per face keep phi_c if `phi phi_c < 0`, else `max(phi_c - phi, 0)` for `phi_c > 0`
//!    and `min(phi_c - phi, 0)` otherwise; put phi_G back.
//! 6. Cell correction velocity `U_c = reconstruct(phi_c)` (`(sum S S/|S|)^-1 sum S phi_c/|S|`).
//! 7. Per parcel on tet face f (unit normal n, area |S|) with cell barycentric coordinate t:
//!    `dU = U_c + (1 - t) n (phi_c,f / |S| - U_c . n)`.
//!
//! As in OpenFOAM, `applyGravity` makes the packing correction carry gravity (`dt g` per step):
//! a case that uses it leaves gravity out of the particle forces (the MPPICFoam `column` tutorial
//! does so). The non-orthogonal correction of `Gauss linear corrected` is not applied: on a
//! non-orthogonal mesh the Laplacian is the orthogonal part only.
//!
//! Keywords: `alphaMin`, `rhoMin`, `applyLimiting`, `applyGravity`, `particleStressModel { ... }`.
//!
//! **2-D axisymmetric mode** (docs/solid.md "Axisymmetric mode"): the equation is integrated over
//! the cells' volumes of revolution, and every face flux (diffusion, gravity, the limiter's
//! `phi`) goes through the face's area of revolution `2 pi r_f L` (`area_factor` times |S_f|;
//! none through the axis and the empty front and back). That is the exact finite-volume form of
//! the scalar equation on the ring cells (a scalar divergence has no hoop term). The face-normal
//! velocity `phi_c / A_f` feeds the reconstruct and step 7 as in 3-D; a parcel whose tet lies on
//! an empty face (or the axis) gets the cell velocity `U_c`. In 3-D every factor is 1 (same bits).

use crate::config::cloud::mppic::ImplicitCoeffs;
use crate::foam::mesh_io::Vec3;
use crate::mesh::geometry::dot;
use crate::mesh::track::TrackMesh;
use crate::solid::mppic::averaging::Averaging;
use crate::solid::mppic::{Inputs, MIN_LEN};
use nalgebra::Matrix3;
use rayon::prelude::*;

/// Per step, from the averages: alpha* per cell, the diffusion coefficient (dt tau' / rho)_f per
/// internal face and the gravity flux per unit alpha per face.
struct Coefficients {
    alpha0: Vec<f64>,
    gamma_f: Vec<f64>,
    phi_g: Vec<f64>,
}

#[derive(Clone, Debug)]
pub struct Implicit {
    pub coeffs: ImplicitCoeffs,
    /// Linear interpolation weight of the owner, |S|/|d.n| per internal face.
    weight: Vec<f64>,
    delta: Vec<f64>,
    /// Inverse of sum_f S S / |S| per cell (for reconstruct).
    recon: Vec<Matrix3<f64>>,
    /// Per face: the area the fluxes go through over |S_f|: 1 in 3-D; in the 2-D axisymmetric
    /// mode `2 pi r_f / thickness` for side faces (the area of revolution `2 pi r_f L`, Pappus)
    /// and 0 for the empty front and back.
    area_factor: Vec<f64>,
    /// Per cell: the volume the equation integrates over (of revolution in the axisymmetric mode).
    volume: Vec<f64>,
    /// Last solution: the solved cell volume fraction, corrected face flux and cell correction
    /// velocity.
    pub alpha: Vec<f64>,
    pub phi_c: Vec<f64>,
    pub u_c: Vec<Vec3>,
    /// Solver iterations of the last solve.
    pub iterations: usize,
    warned_gravity: bool,
    warned_solver: bool,
}

impl Implicit {
    /// The model's tables on the mesh (face weights, reconstruction, areas of revolution).
    pub fn new(coeffs: &ImplicitCoeffs, mesh: &TrackMesh) -> Implicit {
        let g = &mesh.geom;
        let m = &mesh.mesh;
        let nif = m.n_internal_faces();
        let mut weight = Vec::with_capacity(nif);
        let mut delta = Vec::with_capacity(nif);
        for f in 0..nif {
            let s = &g.face_areas[f];
            let o = m.owner[f] as usize;
            let n = m.neighbour[f] as usize;
            let d_own = dot(s, &(g.face_centres[f] - g.cell_centres[o])).abs();
            let d_nei = dot(s, &(g.cell_centres[n] - g.face_centres[f])).abs();
            weight.push(d_nei / (d_own + d_nei).max(1e-300));
            let sm = s.norm();
            let dn = dot(&(g.cell_centres[n] - g.cell_centres[o]), s).abs() / sm.max(1e-300);
            delta.push(sm / dn.max(1e-300));
        }
        let area_factor: Vec<f64> = (0..m.n_faces())
            .map(|f| {
                if mesh.axi.is_none() {
                    return 1.0;
                }
                let s = g.face_areas[f];
                if s.z.abs() > 0.5 * s.norm() {
                    return 0.0;
                }
                let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
                for &q in m.faces.get(f) {
                    lo = lo.min(m.points[q as usize].z);
                    hi = hi.max(m.points[q as usize].z);
                }
                2.0 * std::f64::consts::PI * g.face_centres[f].y.max(0.0) / (hi - lo).max(1e-300)
            })
            .collect();
        for f in 0..nif {
            delta[f] *= area_factor[f];
        }
        let volume = mesh.density_volumes().to_vec();
        let mut sums = vec![Matrix3::<f64>::zeros(); mesh.n_cells()];
        for f in 0..m.n_faces() {
            let s = g.face_areas[f];
            let t = s * s.transpose() / s.norm().max(1e-300);
            sums[m.owner[f] as usize] += t;
            if f < nif {
                sums[m.neighbour[f] as usize] += t;
            }
        }
        let recon = sums
            .into_iter()
            .map(|t| t.try_inverse().unwrap_or_else(Matrix3::zeros))
            .collect();
        Implicit {
            coeffs: coeffs.clone(),
            weight,
            delta,
            recon,
            area_factor,
            volume,
            alpha: Vec::new(),
            phi_c: Vec::new(),
            u_c: Vec::new(),
            iterations: 0,
            warned_gravity: false,
            warned_solver: false,
        }
    }

    /// The correction velocities of the parcels into `out`: the volume-fraction equation solved
    /// (steps 1-3), its flux limited (4-5), the cell velocity reconstructed (6), interpolated to
    /// the parcels (7). `gravity`: (m/s2, carrier density kg/m3) for `applyGravity`.
    pub fn correct(&mut self, x: &Inputs, dt: f64, gravity: Option<(Vec3, f64)>, out: &mut [Vec3]) {
        let f = self.face_coefficients(x, dt, gravity);
        let (alpha, gravity_only) = self.solve(x.mesh, dt, &f);
        self.correction_flux(x, &f, &alpha, gravity_only);
        self.alpha.clear();
        self.alpha.extend_from_slice(&alpha);
        self.reconstruct(x.mesh);
        self.parcel_corrections(x, out);
    }

    /// Step 1-2: alpha* per cell, the diffusion coefficient per internal face and the gravity
    /// flux per face.
    fn face_coefficients(
        &mut self,
        x: &Inputs,
        dt: f64,
        gravity: Option<(Vec3, f64)>,
    ) -> Coefficients {
        let (a, mesh) = (x.avg, x.mesh);
        let m = &mesh.mesh;
        let g = &mesh.geom;
        let nc = mesh.n_cells();
        let nif = m.n_internal_faces();
        let nf = m.n_faces();
        // Cell values: the first n_cells slots are the cell data for both averaging methods.
        let alpha0: Vec<f64> = a
            .cell_alpha
            .iter()
            .map(|x| x.max(self.coeffs.alpha_min))
            .collect();
        let rho: Vec<f64> = (0..nc)
            .map(|c| a.rho[c][0].max(self.coeffs.rho_min))
            .collect();
        let gamma_c: Vec<f64> = (0..nc)
            // dtau/dalpha < 0 only past alpha = 1 (Harris-Crighton's eps (1 - alpha) branch): no
            // negative diffusion.
            .map(|c| {
                (dt * self
                    .coeffs
                    .stress
                    .dtau_dalpha(alpha0[c], rho[c], a.u_sqr[c][0])
                    / rho[c])
                    .max(0.0)
            })
            .collect();
        let (gvec, rho_c) = match (self.coeffs.apply_gravity, gravity) {
            (true, Some(gr)) => gr,
            (true, None) => {
                if !self.warned_gravity {
                    eprintln!(
                        "warning: MPPIC implicit packing: applyGravity is on but the solid phase \
                         gave no gravity; the gravity flux is left out"
                    );
                    self.warned_gravity = true;
                }
                (Vec3::zeros(), 0.0)
            }
            (false, _) => (Vec3::zeros(), 0.0),
        };
        let buoy = |c: usize| 1.0 - rho_c / rho[c];
        let lin = |f: usize, x: &dyn Fn(usize) -> f64| {
            if f < nif {
                let w = self.weight[f];
                w * x(m.owner[f] as usize) + (1.0 - w) * x(m.neighbour[f] as usize)
            } else {
                x(m.owner[f] as usize)
            }
        };
        let phi_g: Vec<f64> = (0..nf)
            .map(|f| dt * dot(&gvec, &g.face_areas[f]) * self.area_factor[f] * lin(f, &buoy))
            .collect();
        let gamma_f: Vec<f64> = (0..nif).map(|f| lin(f, &|c| gamma_c[c])).collect();
        Coefficients {
            alpha0,
            gamma_f,
            phi_g,
        }
    }

    /// Step 3: the volume-fraction equation; (alpha, true) where the solver did not converge
    /// (alpha* kept, the correction the gravity flux only).
    fn solve(&mut self, mesh: &TrackMesh, dt: f64, f: &Coefficients) -> (Vec<f64>, bool) {
        let m = &mesh.mesh;
        let nc = mesh.n_cells();
        let nif = m.n_internal_faces();
        let nf = m.n_faces();
        let (alpha0, gamma_f, phi_g) = (&f.alpha0, &f.gamma_f, &f.phi_g);
        // Matrix A alpha = b, A = diag + off-diagonal by faces (owner row: upper, neighbour row:
        // lower), divided through by the cell volume.
        let mut diag: Vec<f64> = (0..nc).map(|c| self.volume[c] / dt).collect();
        let b: Vec<f64> = (0..nc).map(|c| self.volume[c] / dt * alpha0[c]).collect();
        let mut upper = vec![0.0; nif];
        let mut lower = vec![0.0; nif];
        for f in 0..nif {
            let (o, n) = (m.owner[f] as usize, m.neighbour[f] as usize);
            let dcoef = gamma_f[f] * self.delta[f];
            let w = self.weight[f];
            // Diffusion: -dcoef (alpha_n - alpha_o) in the owner row, -dcoef (alpha_o - alpha_n)
            // in the neighbour row; convection: +phi (w a_o + (1-w) a_n) out of the owner.
            diag[o] += dcoef + phi_g[f] * w;
            upper[f] = -dcoef + phi_g[f] * (1.0 - w);
            diag[n] += dcoef - phi_g[f] * (1.0 - w);
            lower[f] = -dcoef - phi_g[f] * w;
        }
        for f in nif..nf {
            diag[m.owner[f] as usize] += phi_g[f];
        }
        let apply = |x: &[f64], y: &mut [f64]| {
            for c in 0..nc {
                y[c] = diag[c] * x[c];
            }
            for f in 0..nif {
                let (o, n) = (m.owner[f] as usize, m.neighbour[f] as usize);
                y[o] += upper[f] * x[n];
                y[n] += lower[f] * x[o];
            }
        };
        let mut alpha = alpha0.clone();
        self.iterations = bicgstab(&apply, &diag, &b, &mut alpha, 1e-10, 1000);
        let gravity_only = self.iterations >= 1000 || alpha.iter().any(|a| !a.is_finite());
        if gravity_only {
            // Not converged: BiCGStab stalls or diverges when the stress derivative spans many
            // decades (a cell at or past close packing: Harris-Crighton's eps (1 - alpha) branch
            // gives 1e15 Pa with eps 1e-7 beside 1e2 in the loose cells, and the residual cannot
            // reach 1e-10 of |b| in double precision). Keep alpha*, and the correction is the
            // gravity flux only: the stress flux of an unsolved alpha (huge coefficients times
            // unbalanced differences) would throw parcels at any speed.
            if !self.warned_solver {
                eprintln!(
                    "warning: MPPIC implicit packing: the volume-fraction equation did not \
                     converge ({} BiCGStab iterations); such steps keep alpha unchanged and \
                     their correction is the gravity flux only (no packing). The packing stress \
                     derivative is too stiff for the solver: raise eps of the particle stress \
                     model (MPPICFoam's tutorials use 1e-2 with implicit packing), reduce \
                     deltaT, or start below close packing",
                    self.iterations
                );
                self.warned_solver = true;
            }
            alpha.copy_from_slice(alpha0);
        }
        (alpha, gravity_only)
    }

    /// Steps 4-5: the correction flux of the solved operator per face, limited with
    /// `applyLimiting`.
    fn correction_flux(&mut self, x: &Inputs, f: &Coefficients, alpha: &[f64], gravity_only: bool) {
        let (a, mesh) = (x.avg, x.mesh);
        let m = &mesh.mesh;
        let g = &mesh.geom;
        let nif = m.n_internal_faces();
        let nf = m.n_faces();
        let (gamma_f, phi_g) = (&f.gamma_f, &f.phi_g);
        // Face flux of the operator and the correction flux.
        self.phi_c.clear();
        self.phi_c.resize(nf, 0.0);
        if gravity_only {
            self.phi_c.copy_from_slice(phi_g);
        }
        // The flux of the solved operator (none in a gravity-only step).
        for f in (0..nf).filter(|_| !gravity_only) {
            let o = m.owner[f] as usize;
            let (af, flux) = if f < nif {
                let n = m.neighbour[f] as usize;
                let w = self.weight[f];
                let af = w * alpha[o] + (1.0 - w) * alpha[n];
                (
                    af,
                    phi_g[f] * af - gamma_f[f] * self.delta[f] * (alpha[n] - alpha[o]),
                )
            } else {
                (alpha[o], phi_g[f] * alpha[o])
            };
            self.phi_c[f] = flux / af.max(1e-300);
        }
        if self.coeffs.apply_limiting {
            for f in 0..nf {
                let phi = if f < nif {
                    let (o, n) = (m.owner[f] as usize, m.neighbour[f] as usize);
                    let w = self.weight[f];
                    let uo = Vec3::new(a.au[o][1], a.au[o][2], a.au[o][3]);
                    let un = Vec3::new(a.au[n][1], a.au[n][2], a.au[n][3]);
                    dot(&(uo * w + un * (1.0 - w)), &g.face_areas[f]) * self.area_factor[f]
                } else {
                    0.0
                };
                self.phi_c[f] = limit(self.phi_c[f] - phi_g[f], phi) + phi_g[f];
            }
        }
    }

    /// Step 6: the cell correction velocity from the face fluxes.
    fn reconstruct(&mut self, mesh: &TrackMesh) {
        let m = &mesh.mesh;
        let g = &mesh.geom;
        let nc = mesh.n_cells();
        let nif = m.n_internal_faces();
        let nf = m.n_faces();
        // Reconstruct the cell velocity.
        let mut sum = vec![Vec3::zeros(); nc];
        for f in 0..nf {
            let s = g.face_areas[f];
            // The face-normal velocity: the flux over the area it goes through (none through
            // the axis and the empty faces of the axisymmetric mode).
            let a_f = s.norm() * self.area_factor[f];
            let v = if a_f > 0.0 {
                s * (self.phi_c[f] / a_f)
            } else {
                Vec3::zeros()
            };
            sum[m.owner[f] as usize] += v;
            if f < nif {
                sum[m.neighbour[f] as usize] += v;
            }
        }
        self.u_c.clear();
        self.u_c.extend((0..nc).map(|c| self.recon[c] * sum[c]));
    }

    /// Step 7: each parcel's correction from its cell's velocity and its tet face's flux.
    fn parcel_corrections(&self, x: &Inputs, out: &mut [Vec3]) {
        let Inputs {
            method,
            avg: a,
            mesh,
            p,
        } = *x;
        let g = &mesh.geom;
        // Per parcel.
        let (u_c, phi_c, k) = (&self.u_c, &self.phi_c, &self.area_factor);
        out[..p.len()]
            .par_iter_mut()
            .enumerate()
            .with_min_len(MIN_LEN)
            .for_each(|(i, o)| {
                let t = &if p.tet[i].is_resolved() {
                    p.tet[i]
                } else {
                    crate::solid::mppic::averaging::dual::resolve_tet(
                        mesh,
                        &p.position[i],
                        p.tet[i].cell,
                    )
                };
                let uc = u_c[t.cell as usize];
                let s = g.face_areas[t.face as usize];
                let smag = s.norm();
                // Axisymmetric mode: a tet on an empty (front or back) face or on the axis has
                // no flux to interpolate towards: the cell's velocity.
                let smag_flux = smag * k[t.face as usize];
                if smag == 0.0 || smag_flux == 0.0 {
                    *o = uc;
                    return;
                }
                let n = s / smag;
                let b0 = match method {
                    Averaging::Basic(_) => {
                        crate::solid::mppic::averaging::dual::barycentric(mesh, &p.position[i], t)
                            [0]
                    }
                    Averaging::Dual(_) => a.stencil[i].w[0],
                };
                *o = uc + n * ((1.0 - b0) * (phi_c[t.face as usize] / smag_flux - uc.dot(&n)));
            });
    }
}

/// OpenFOAM's limiter of the correction flux `c` (gravity taken out) against the face flux of
/// the mean parcel velocity `phi`: `neg(c phi) c + pos0(c phi) (pos(c) max(c - phi, 0) + neg(c)
/// min(c - phi, 0))`, with OpenFOAM's `pos(0) = neg(0) = 0`: a correction opposing the mean flow is
/// kept, one along it loses the mean flux, and a zero correction stays zero.
fn limit(c: f64, phi: f64) -> f64 {
    if c * phi < 0.0 {
        c
    } else if c > 0.0 {
        (c - phi).max(0.0)
    } else if c < 0.0 {
        (c - phi).min(0.0)
    } else {
        0.0
    }
}

/// BiCGStab (van der Vorst 1992) with a Jacobi preconditioner; returns the iterations used.
fn bicgstab(
    apply: &dyn Fn(&[f64], &mut [f64]),
    diag: &[f64],
    b: &[f64],
    x: &mut [f64],
    rel_tol: f64,
    max_iter: usize,
) -> usize {
    let n = b.len();
    let dotv = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let mut r = vec![0.0; n];
    apply(x, &mut r);
    for i in 0..n {
        r[i] = b[i] - r[i];
    }
    let norm_b = dotv(b, b).sqrt().max(1e-300);
    if dotv(&r, &r).sqrt() <= rel_tol * norm_b {
        return 0;
    }
    let r0 = r.clone();
    let (mut rho, mut alpha, mut omega) = (1.0, 1.0, 1.0);
    let mut v = vec![0.0; n];
    let mut pv = vec![0.0; n];
    let mut y = vec![0.0; n];
    let mut z = vec![0.0; n];
    let mut s = vec![0.0; n];
    let mut t = vec![0.0; n];
    for it in 1..=max_iter {
        let rho1 = dotv(&r0, &r);
        if rho1 == 0.0 {
            return it;
        }
        let beta = (rho1 / rho) * (alpha / omega);
        for i in 0..n {
            pv[i] = r[i] + beta * (pv[i] - omega * v[i]);
            y[i] = pv[i] / diag[i];
        }
        apply(&y, &mut v);
        let r0v = dotv(&r0, &v);
        if r0v == 0.0 || !r0v.is_finite() {
            return it;
        }
        alpha = rho1 / r0v;
        for i in 0..n {
            s[i] = r[i] - alpha * v[i];
        }
        if dotv(&s, &s).sqrt() <= rel_tol * norm_b {
            for i in 0..n {
                x[i] += alpha * y[i];
            }
            return it;
        }
        for i in 0..n {
            z[i] = s[i] / diag[i];
        }
        apply(&z, &mut t);
        let tt = dotv(&t, &t);
        omega = if tt > 0.0 { dotv(&t, &s) / tt } else { 0.0 };
        for i in 0..n {
            x[i] += alpha * y[i] + omega * z[i];
            r[i] = s[i] - omega * t[i];
        }
        rho = rho1;
        if dotv(&r, &r).sqrt() <= rel_tol * norm_b || omega == 0.0 {
            return it;
        }
    }
    max_iter
}

#[cfg(test)]
mod tests {
    use super::limit;

    /// The limiter's cases, OpenFOAM's `pos`/`neg` (both 0 at 0). A zero correction stays zero:
    /// it used to become `min(-phi, 0)`, a flux against a positive mean flow made from nothing
    /// (every face of a gravity-only step, whose correction without gravity is exactly 0).
    #[test]
    fn the_limiter_follows_openfoam() {
        assert_eq!(limit(0.0, 1.0), 0.0);
        assert_eq!(limit(0.0, -1.0), 0.0);
        assert_eq!(limit(2.0, -1.0), 2.0);
        assert_eq!(limit(-2.0, 1.0), -2.0);
        assert_eq!(limit(2.0, 0.5), 1.5);
        assert_eq!(limit(2.0, 3.0), 0.0);
        assert_eq!(limit(-2.0, -0.5), -1.5);
        assert_eq!(limit(-2.0, -3.0), 0.0);
        assert_eq!(limit(2.0, 0.0), 2.0);
        assert_eq!(limit(-2.0, 0.0), -2.0);
    }
}
