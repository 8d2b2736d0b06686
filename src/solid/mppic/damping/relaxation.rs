//! Relaxation damping (O'Rourke & Snider 2010, Chem. Eng. Sci. 65, 6014; OpenFOAM
//! `DampingModels/Relaxation`): with `x = dt / tau` (the time-scale model's 1/tau averaged slot by
//! slot and read at the parcel), the correction `dU = (u_mean - u_p) x / (x + 2)`.
//!
//! Keywords: `relaxationCoeffs { timeScaleModel { type ...; alphaPacked ...; e ...; } }`.

use crate::foam::mesh_io::Vec3;
use crate::solid::mppic::time_scale::TimeScale;
use crate::solid::mppic::{Averages, Inputs, MIN_LEN};
use rayon::prelude::*;

#[derive(Clone, Debug)]
pub struct Relaxation {
    pub time_scale: TimeScale,
    one_by_tau: Vec<[f64; 1]>,
}

/// The relaxation increment for `x = dt/tau`.
#[inline]
pub fn increment(u_mean: Vec3, u_p: Vec3, x: f64) -> Vec3 {
    (u_mean - u_p) * (x / (x + 2.0))
}

impl Relaxation {
    pub fn new(time_scale: TimeScale) -> Relaxation {
        Relaxation {
            time_scale,
            one_by_tau: Vec::new(),
        }
    }

    pub fn correct(&mut self, x: &Inputs, dt: f64, out: &mut [Vec3]) {
        let Inputs {
            method,
            avg: a,
            mesh,
            p,
        } = *x;
        fill_one_by_tau(&self.time_scale, a, &mut self.one_by_tau);
        let obt = &self.one_by_tau;
        out[..p.len()]
            .par_iter_mut()
            .enumerate()
            .with_min_len(MIN_LEN)
            .for_each(|(i, o)| {
                let s = &a.stencil[i];
                let x = dt * method.gather(mesh, s, obt)[0];
                let g = method.gather(mesh, s, &a.au);
                *o = increment(Vec3::new(g[1], g[2], g[3]), p.velocity[i], x);
            });
    }
}

/// 1/tau slot by slot (OpenFOAM evaluates the time-scale model on the cell and point data alike).
pub fn fill_one_by_tau(ts: &TimeScale, a: &Averages, out: &mut Vec<[f64; 1]>) {
    let ns = a.au.len();
    out.resize(ns, [0.0]);
    let get = |v: &Vec<[f64; 1]>, k: usize| v.get(k).map_or(0.0, |x| x[0]);
    for (k, o) in out.iter_mut().enumerate() {
        o[0] = ts.one_by_tau(
            a.au[k][0],
            get(&a.radius, k),
            get(&a.u_sqr, k),
            get(&a.frequency, k),
        );
    }
}
