//! Explicit packing (Snider 2001, J. Comput. Phys. 170, 523; OpenFOAM `PackingModels/Explicit`).
//!
//! The particle stress tau is evaluated slot by slot from the averaged volume fraction (and density
//! and fluctuation for `Lun`) and kept as an averaged field, so its gradient is read at the parcel
//! like any average. For each parcel, with alpha, grad alpha, the mean velocity and grad tau read at
//! it: if it moves towards denser packing, `(u_p - u_mean) . grad alpha > 0`,
//! `dU = -dt grad tau / (rho_p alpha)`, else 0 (rarefiedMultiphaseFoam's SMALL is added to alpha);
//! then the limiter (`correctionLimitingMethod { type ...; e ...; }`):
//! - `noCorrectionLimiting`: dU;
//! - `absolute`: `minMod(dU, -(1 + e)(u_p - u_mean) |u_p| / max(|u_p - u_mean|, SMALL))`;
//! - `relative`: `minMod(dU, -(1 + e)(u_p - u_mean))`;
//!
//! with OpenFOAM's `minMod(a, b)`: component by component, whichever has the smaller magnitude (no
//! sign test).

use crate::config::cloud::mppic::ExplicitCoeffs;
pub use crate::config::cloud::mppic::Limiter;
use crate::foam::mesh_io::Vec3;
use crate::solid::mppic::averaging::{Averaging, SMALL};
use crate::solid::mppic::{Inputs, MIN_LEN, PREFETCH_AHEAD};
use rayon::prelude::*;

impl Limiter {
    /// The limited correction for parcel velocity `u_p`, raw correction `du`, mean `u_mean`.
    #[inline]
    pub fn limit(&self, u_p: Vec3, du: Vec3, u_mean: Vec3) -> Vec3 {
        let u_rel = u_p - u_mean;
        match *self {
            Limiter::None => du,
            Limiter::Absolute { e } => {
                let b = -(1.0 + e) * u_rel * (u_p.norm() / u_rel.norm().max(SMALL));
                min_mod(du, b)
            }
            Limiter::Relative { e } => min_mod(du, -(1.0 + e) * u_rel),
        }
    }
}

/// OpenFOAM's `minMod` of two vectors: componentwise, the argument of smaller magnitude (the second
/// on a tie).
#[inline]
pub fn min_mod(a: Vec3, b: Vec3) -> Vec3 {
    let m = |x: f64, y: f64| if x.abs() < y.abs() { x } else { y };
    Vec3::new(m(a.x, b.x), m(a.y, b.y), m(a.z, b.z))
}

#[derive(Clone, Debug)]
pub struct Explicit {
    pub coeffs: ExplicitCoeffs,
    tau: Vec<[f64; 1]>,
    /// Per slot (alpha, u_x, u_y, u_z, tau): the dual averaging reads the mean, alpha, and both
    /// gradients from the slots of the parcel's tet once.
    au_tau: Vec<[f64; 5]>,
    grad_alpha: Vec<Vec3>,
    grad_tau: Vec<Vec3>,
}

impl Explicit {
    pub fn new(coeffs: &ExplicitCoeffs) -> Explicit {
        Explicit {
            coeffs: coeffs.clone(),
            tau: Vec::new(),
            au_tau: Vec::new(),
            grad_alpha: Vec::new(),
            grad_tau: Vec::new(),
        }
    }

    pub fn correct(&mut self, x: &Inputs, dt: f64, out: &mut [Vec3]) {
        let Inputs {
            method,
            avg: a,
            mesh,
            p,
        } = *x;
        let ns = method.n_slots();
        self.tau.resize(ns, [0.0]);
        let st = &self.coeffs.stress;
        self.tau
            .par_iter_mut()
            .enumerate()
            .with_min_len(MIN_LEN)
            .for_each(|(k, t)| t[0] = st.tau(a.au[k][0], a.rho[k][0], a.u_sqr[k][0]));
        method.cell_gradients(mesh, &a.au, 0, &mut self.grad_alpha);
        method.cell_gradients(mesh, &self.tau, 0, &mut self.grad_tau);
        self.au_tau.resize(ns, [0.0; 5]);
        for ((x, u), t) in self.au_tau.iter_mut().zip(&a.au).zip(&self.tau) {
            *x = [u[0], u[1], u[2], u[3], t[0]];
        }
        let (tau, ga, gt, lim) = (
            &self.tau,
            &self.grad_alpha,
            &self.grad_tau,
            self.coeffs.limiter,
        );
        let au_tau = &self.au_tau;
        out[..p.len()]
            .par_iter_mut()
            .enumerate()
            .with_min_len(MIN_LEN)
            .for_each(|(i, o)| {
                if let Some(s) = a.stencil.get(i + PREFETCH_AHEAD) {
                    method.prefetch_hint(s.tet);
                }
                let s = &a.stencil[i];
                let (g, alpha_grad, tau_grad) = match method {
                    Averaging::Dual(dl) => dl.gather_grad2(mesh, s, au_tau, 0, 4),
                    Averaging::Basic(_) => (
                        method.gather(mesh, s, au_tau),
                        method.grad(mesh, s, &a.au, 0, ga),
                        method.grad(mesh, s, tau, 0, gt),
                    ),
                };
                let alpha = g[0];
                let u_mean = Vec3::new(g[1], g[2], g[3]);
                let u_p = p.velocity[i];
                let du = if (u_p - u_mean).dot(&alpha_grad) > 0.0 {
                    -dt * tau_grad / (p.rho[i] * (alpha + SMALL))
                } else {
                    Vec3::zeros()
                };
                *o = lim.limit(u_p, du, u_mean);
            });
    }
}
