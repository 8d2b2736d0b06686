//! Stochastic return to isotropy (O'Rourke & Snider 2012, Chem. Eng. Sci. 80, 39; OpenFOAM
//! `IsotropyModels/Stochastic`):
//!
//! 1. slot field `X = exp(-dt / tau)` from the time-scale model;
//! 2. each parcel with `X(x_p) < U` (U uniform on [0, 1)) takes a new velocity
//!    `u_mean + xi sqrt(uSqr / 3)`, xi a standard normal 3-vector;
//! 3. conservation: with the mass-weighted mean u~ and mean-square fluctuation u~Sqr of the new
//!    velocities (averaged like every other field), every parcel gets
//!    `u_mean + (u_p - u~) sqrt(uSqr) / max(sqrt(u~Sqr), SMALL)`: the mean and the granular energy
//!    of before the step are restored (exactly per cell with `basic` averaging).
//!
//! Random numbers: one stream per cell, `rng::stream(seed, step, Purpose::Mppic, cell)`, drawn for
//! the cell's parcels in parcel order: the same result for any number of threads.
//!
//! Keywords: `stochasticCoeffs { timeScaleModel { type ...; alphaPacked ...; e ...; } }`.

use crate::foam::mesh_io::Vec3;
use crate::particles::sort::CellSort;
use crate::particles::sync::DisjointWrites;
use crate::rng::{stream, Purpose};
use crate::solid::mppic::averaging::{reset, SMALL};
use crate::solid::mppic::damping::relaxation::fill_one_by_tau;
use crate::solid::mppic::time_scale::TimeScale;
use crate::solid::mppic::{velocity_average, Inputs, MIN_LEN};
use rand::Rng;
use rand_distr::StandardNormal;
use rayon::prelude::*;

#[derive(Clone, Debug)]
pub struct Stochastic {
    pub time_scale: TimeScale,
    x: Vec<[f64; 1]>,
    /// Parcels sorted by cell (the particle core's counting sort, parcel order within a cell)
    /// and the cell starts.
    cells: CellSort,
    start: Vec<u32>,
    /// Per slot (X, u_x, u_y, u_z, uSqr): one gather per parcel reads all five.
    x_u: Vec<[f64; 5]>,
    /// The mean velocity of the new velocities (0, u~_x, u~_y, u~_z); after the conservation
    /// deposit, component 0 holds u~Sqr (one gather then reads both).
    u_tilde: Vec<[f64; 4]>,
    u_tilde_sqr: Vec<[f64; 1]>,
    sums3: Vec<[f64; 3]>,
    scratch: Vec<f64>,
    /// Per parcel: the mean velocity and the rms fluctuation read at it (u_x, u_y, u_z, rms).
    mean: Vec<[f64; 4]>,
    /// Parcels resampled in the last step.
    pub resampled: usize,
}

impl Stochastic {
    pub fn new(time_scale: TimeScale) -> Stochastic {
        Stochastic {
            time_scale,
            x: Vec::new(),
            x_u: Vec::new(),
            sums3: Vec::new(),
            cells: CellSort::default(),
            start: Vec::new(),
            u_tilde: Vec::new(),
            u_tilde_sqr: Vec::new(),
            scratch: Vec::new(),
            mean: Vec::new(),
            resampled: 0,
        }
    }

    pub fn apply(&mut self, x: &Inputs, out: &mut [Vec3], dt: f64, seed: u64, step: u64) {
        let Inputs {
            method,
            avg: a,
            mesh,
            p,
        } = *x;
        let n = p.len();
        fill_one_by_tau(&self.time_scale, a, &mut self.x);
        for x in self.x.iter_mut() {
            x[0] = (-dt * x[0]).exp();
        }
        // Parcels by cell.
        let nc = mesh.n_cells();
        self.cells.sort(p.tet, nc, &mut self.start);
        // Resample.
        self.x_u.resize(self.x.len(), [0.0; 5]);
        for (((o, x), u), q) in self.x_u.iter_mut().zip(&self.x).zip(&a.au).zip(&a.u_sqr) {
            *o = [x[0], u[1], u[2], u[3], q[0]];
        }
        self.mean.resize(n, [0.0; 4]);
        let ptr = DisjointWrites::new(out);
        let mptr = DisjointWrites::new(&mut self.mean);
        let (order, start, xs) = (self.cells.order(), &self.start, &self.x_u);
        let resampled: usize = (0..nc)
            .into_par_iter()
            .with_min_len(64)
            .map(|c| {
                let (s, e) = (start[c] as usize, start[c + 1] as usize);
                if s == e {
                    return 0;
                }
                let mut rng = stream(seed, step, Purpose::Mppic, c as u64);
                let mut count = 0;
                for &i in &order[s..e] {
                    let i = i as usize;
                    let st = &a.stencil[i];
                    // X, the mean and the rms read once per parcel (one gather: each component is
                    // the same weighted sum as a gather of its own field); the conservation pass
                    // reuses the mean and rms.
                    let g = method.gather(mesh, st, xs);
                    let x = g[0];
                    let u01: f64 = rng.gen();
                    let u_rms = g[4].max(0.0).sqrt();
                    // SAFETY (DisjointWrites' contract): as for `out` below.
                    unsafe { *mptr.get().add(i) = [g[1], g[2], g[3], u_rms] };
                    let v = if x < u01 {
                        count += 1;
                        let xi = Vec3::new(
                            rng.sample(StandardNormal),
                            rng.sample(StandardNormal),
                            rng.sample(StandardNormal),
                        );
                        Vec3::new(g[1], g[2], g[3]) + xi * (u_rms * (1.0f64 / 3.0).sqrt())
                    } else {
                        p.velocity[i]
                    };
                    // SAFETY (DisjointWrites' contract): every parcel index appears once in
                    // `order`, so each element of `out` is written by one task only (each cell
                    // is one task); `out` and `mean` outlive the loop, nothing else borrows
                    // them during it, and no task reads them.
                    unsafe { *ptr.get().add(i) = v };
                }
                count
            })
            .sum();
        self.resampled = resampled;
        // Conservation correction.
        velocity_average(method, mesh, p, a, out, &mut self.sums3, &mut self.u_tilde);
        reset(&mut self.u_tilde_sqr, method.n_slots());
        {
            let ut = &self.u_tilde;
            let outr: &[Vec3] = out;
            let dev = |i: usize| -> f64 {
                let g = method.gather(mesh, &a.stencil[i], ut);
                a.parcel_mass[i] * (outr[i] - Vec3::new(g[1], g[2], g[3])).norm_squared()
            };
            if rayon::current_num_threads() == 1 {
                // One thread: gather and deposit in one pass; the same values in the same order.
                for i in 0..n {
                    let v = dev(i);
                    method.scatter(mesh, &a.stencil[i], [v], &mut self.u_tilde_sqr);
                }
            } else {
                self.scratch.resize(n, 0.0);
                self.scratch
                    .par_iter_mut()
                    .enumerate()
                    .with_min_len(MIN_LEN)
                    .for_each(|(i, s)| *s = dev(i));
                for i in 0..n {
                    method.scatter(
                        mesh,
                        &a.stencil[i],
                        [self.scratch[i]],
                        &mut self.u_tilde_sqr,
                    );
                }
            }
        }
        method.average(&mut self.u_tilde_sqr);
        for ((x, m), t) in self
            .u_tilde_sqr
            .iter_mut()
            .zip(&a.mass)
            .zip(self.u_tilde.iter_mut())
        {
            x[0] /= m.max(SMALL);
            t[0] = x[0];
        }
        let (ut, mean) = (&self.u_tilde, &self.mean);
        out[..n]
            .par_iter_mut()
            .enumerate()
            .with_min_len(MIN_LEN)
            .for_each(|(i, o)| {
                let st = &a.stencil[i];
                let g = mean[i];
                let u_rms = g[3];
                let t = method.gather(mesh, st, ut);
                let t_rms = t[0].max(0.0).sqrt();
                let u_mean = Vec3::new(g[0], g[1], g[2]);
                let u_tilde = Vec3::new(t[1], t[2], t[3]);
                *o = u_mean + (*o - u_tilde) * (u_rms / t_rms.max(SMALL));
            });
    }
}
