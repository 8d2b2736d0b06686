//! Stochastic solid-solid collisions (physics.md 3.2): no-time-counter pair selection per cell
//! with the parcel weight and a per-cell (sigma c_r)max, and the isotropic-restitution hard-sphere
//! model of Morris et al. 2015 as rarefiedMultiphaseFoam codes it (`stochasticHardSphere`).
//!
//! Per cell with N >= 2 parcels of weight W (grains per parcel):
//!
//! ```text
//! N_cand = floor(N (N-1)/2 * W (sigma c_r)max dt / V + U),   sigma = pi (r_P + r_Q)^2
//! accept a random pair with probability sigma c_r / (sigma c_r)max (raising the max if exceeded)
//! u_cm = (m_P u_P + m_Q u_Q)/(m_P + m_Q);  n isotropic
//! u_P' = u_cm + e (m_Q/M) c_r n,   u_Q' = u_cm - e (m_P/M) c_r n
//! ```
//!
//! so the relative speed is scaled by e and scattered isotropically; a fraction (1 - e^2) of the
//! relative kinetic energy is lost. Unlike rarefiedMultiphaseFoam (which evaluates the "initial"
//! energy after the update, so the heating is zero), the kinetic energy lost, computed from the
//! velocities before and after, goes into the two grains' temperatures in proportion to their
//! masses (the same temperature rise for equal c_p): `dT = dKE / ((m_P + m_Q) c_p)` with per-grain
//! masses, so the kinetic + thermal energy `sum W (m u^2/2 + m c_p T)` is conserved to round-off.
//! Both parcels of a pair have the same weight W (the configuration enforces one weight), so
//! every grain of P meets one grain of Q and the per-grain exchange is the per-parcel one.
#![allow(clippy::needless_range_loop)]

use crate::foam::mesh_io::Vec3;
use crate::rng::{stream, Purpose, Rng};
use rand::Rng as _;
use rayon::prelude::*;

/// Candidate pairs per parcel allowed in one cell and step before the count is taken as
/// exploded (the watchdog, issue 7): the collision probability per parcel and step should be far
/// below one (physics.md 8 #8), so thousands of candidates per parcel mean a (sigma c_r)max or a
/// time step out of all proportion. The gas uses the same idea (`MAX_COLLISIONS_PER_PARTICLE`).
pub const MAX_CANDIDATES_PER_PARCEL: f64 = 1000.0;

/// A cell whose candidate-pair count exploded: no pair was tried.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Exploded {
    /// The cell (`usize::MAX` from [`collide_cell`], filled in by [`collide_all`]).
    pub cell: usize,
    /// Index of the fastest parcel within the cell's parcels.
    pub parcel: usize,
    pub parcels: usize,
    /// Expected candidate pairs of the step.
    pub expected: f64,
    pub sigma_cr_max: f64,
}

/// Whether `expected` candidate pairs among `n` parcels are an exploded count.
pub fn pair_count_exploded(expected: f64, n: usize) -> bool {
    expected.is_nan() || expected > MAX_CANDIDATES_PER_PARCEL * n as f64
}

/// Counts of one collision pass.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CollideCounts {
    pub candidates: u64,
    pub collisions: u64,
    /// The first cell (lowest index) whose pair count exploded, if any.
    pub exploded: Option<Exploded>,
}

impl std::ops::Add for CollideCounts {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        CollideCounts {
            candidates: self.candidates + o.candidates,
            collisions: self.collisions + o.collisions,
            exploded: match (self.exploded, o.exploded) {
                (Some(a), Some(b)) => Some(if b.cell < a.cell { b } else { a }),
                (a, b) => a.or(b),
            },
        }
    }
}

/// A uniformly distributed unit vector.
#[inline]
pub fn isotropic(rng: &mut Rng) -> Vec3 {
    let c = 2.0 * rng.gen::<f64>() - 1.0;
    let s = (1.0 - c * c).max(0.0).sqrt();
    let phi = std::f64::consts::TAU * rng.gen::<f64>();
    Vec3::new(s * phi.cos(), s * phi.sin(), c)
}

/// The parcels of one cell, and the cell's data.
pub struct CellParcels<'a> {
    pub u: &'a mut [Vec3],
    pub temperature: &'a mut [f64],
    pub d: &'a [f64],
    pub rho: &'a [f64],
    pub cp: &'a [f64],
}

/// What a collision pass shares across the cells.
#[derive(Clone, Copy, Debug)]
pub struct Collision {
    /// Grains per parcel (one weight for the whole cloud).
    pub weight: f64,
    /// Time step, s.
    pub dt: f64,
    /// Restitution coefficient of the relative speed.
    pub e: f64,
}

/// NTC collisions in one cell for one step. `volume`: cell volume (times the radial weight in
/// axisymmetric runs); `sigma_cr_max` the cell's (sigma c_r)max, raised when exceeded.
pub fn collide_cell(
    p: CellParcels,
    c: &Collision,
    volume: f64,
    sigma_cr_max: &mut f64,
    rng: &mut Rng,
) -> CollideCounts {
    let Collision { weight, dt, e } = *c;
    let n = p.u.len();
    let mut counts = CollideCounts::default();
    if n < 2 {
        return counts;
    }
    let nf = n as f64;
    let expected = 0.5 * nf * (nf - 1.0) * weight * *sigma_cr_max * dt / volume;
    if pair_count_exploded(expected, n) {
        let parcel = (0..n)
            .max_by(|&a, &b| p.u[a].norm_squared().total_cmp(&p.u[b].norm_squared()))
            .unwrap_or(0);
        counts.exploded = Some(Exploded {
            cell: usize::MAX,
            parcel,
            parcels: n,
            expected,
            sigma_cr_max: *sigma_cr_max,
        });
        return counts;
    }
    let n_cand = (expected + rng.gen::<f64>()).floor() as u64;
    counts.candidates = n_cand;
    let pi = std::f64::consts::PI;
    for _ in 0..n_cand {
        let a = rng.gen_range(0..n);
        let mut b = rng.gen_range(0..n - 1);
        if b >= a {
            b += 1;
        }
        let cr_vec = p.u[a] - p.u[b];
        let cr = cr_vec.norm();
        let rsum = 0.5 * (p.d[a] + p.d[b]);
        let sigma_cr = pi * rsum * rsum * cr;
        if sigma_cr > *sigma_cr_max {
            *sigma_cr_max = sigma_cr;
        }
        if sigma_cr < *sigma_cr_max * rng.gen::<f64>() {
            continue;
        }
        counts.collisions += 1;
        let ma = p.rho[a] * pi * p.d[a].powi(3) / 6.0;
        let mb = p.rho[b] * pi * p.d[b].powi(3) / 6.0;
        let m = ma + mb;
        let (ua, ub) = (p.u[a], p.u[b]);
        let ucm = (ua * ma + ub * mb) / m;
        let nv = isotropic(rng);
        let ua2 = ucm + nv * (e * cr * mb / m);
        let ub2 = ucm - nv * (e * cr * ma / m);
        let ke_before = 0.5 * (ma * ua.norm_squared() + mb * ub.norm_squared());
        let ke_after = 0.5 * (ma * ua2.norm_squared() + mb * ub2.norm_squared());
        let lost = ke_before - ke_after;
        p.u[a] = ua2;
        p.u[b] = ub2;
        // Shares in proportion to mass: m_a cp_a dT_a = lost m_a / m.
        p.temperature[a] += lost / (m * p.cp[a]);
        p.temperature[b] += lost / (m * p.cp[b]);
    }
    counts
}

/// The parcels sorted by cell with the cells' data: what a collision pass over the mesh works on.
pub struct SortedCells<'a> {
    /// Every parcel, sorted by cell.
    pub parcels: CellParcels<'a>,
    /// Cell c holds the parcels `cell_start[c]..cell_start[c + 1]`.
    pub cell_start: &'a [u32],
    /// Per cell: the volume the pair count divides by (see [`collide_cell`]).
    pub volumes: &'a [f64],
    /// Per cell: (sigma c_r)max, m3/s.
    pub sigma_cr_max: &'a mut [f64],
}

impl<'a> SortedCells<'a> {
    /// The cells of two parcels or more for which `keep(cell)`: (cell, its parcels, its (sigma
    /// c_r)max).
    fn split(self, keep: impl Fn(usize) -> bool) -> Vec<(usize, CellParcels<'a>, &'a mut f64)> {
        let SortedCells {
            parcels,
            cell_start,
            sigma_cr_max,
            ..
        } = self;
        let CellParcels {
            u: mut ru,
            temperature: mut rt,
            d,
            rho,
            cp,
        } = parcels;
        let mut rs = sigma_cr_max;
        let mut jobs = Vec::new();
        for c in 0..cell_start.len() - 1 {
            let len = (cell_start[c + 1] - cell_start[c]) as usize;
            let (cu, tu) = std::mem::take(&mut ru).split_at_mut(len);
            let (ct, tt) = std::mem::take(&mut rt).split_at_mut(len);
            let (cs, ts) = std::mem::take(&mut rs).split_at_mut(1);
            ru = tu;
            rt = tt;
            rs = ts;
            if len >= 2 && keep(c) {
                let r = cell_start[c] as usize..cell_start[c + 1] as usize;
                let p = CellParcels {
                    u: cu,
                    temperature: ct,
                    d: &d[r.clone()],
                    rho: &rho[r.clone()],
                    cp: &cp[r],
                };
                jobs.push((c, p, &mut cs[0]));
            }
        }
        jobs
    }

    /// Collisions in the cells for which `keep(cell)`, in parallel over cells; each cell draws
    /// from its own stream (seed, step, SolidCollide, cell), so the result is the same for any
    /// thread count and does not depend on which other cells collide.
    pub fn collide(
        self,
        keep: impl Fn(usize) -> bool,
        c: &Collision,
        seed: u64,
        step: u64,
    ) -> CollideCounts {
        let (volumes, cell_start) = (self.volumes, self.cell_start);
        self.split(keep)
            .into_par_iter()
            .map(|(k, p, smax)| {
                let mut rng = stream(seed, step, Purpose::SolidCollide, k as u64);
                let mut n = collide_cell(p, c, volumes[k], smax, &mut rng);
                if let Some(x) = &mut n.exploded {
                    x.cell = k;
                    x.parcel += cell_start[k] as usize;
                }
                n
            })
            .reduce(CollideCounts::default, |a, b| a + b)
    }
}

/// Collisions in every cell (see [`SortedCells::collide`]).
pub fn collide_all(cells: SortedCells, c: &Collision, seed: u64, step: u64) -> CollideCounts {
    cells.collide(|_| true, c, seed, step)
}

/// Haff's law for this model (physics.md 8 #8): theta(t) = theta0 / (1 + t/tau)^2 with
/// 1/tau = (4/3) sqrt(pi) n d^2 (1 - e^2) sqrt(theta0), theta the per-component velocity
/// variance, n the grain number density. Derivation: hard-sphere collision rate per grain
/// nu = 4 sqrt(pi) n d^2 sqrt(theta) for a Maxwellian, loss per collision (1-e^2) m <c_r^3>/(4 <c_r>)
/// = 2 (1-e^2) m theta, energy per grain (3/2) m theta.
pub fn haff_tau(n: f64, d: f64, e: f64, theta0: f64) -> f64 {
    1.0 / (4.0 / 3.0 * std::f64::consts::PI.sqrt() * n * d * d * (1.0 - e * e) * theta0.sqrt())
}

/// Per-component velocity variance about the mean (mass-weighted with equal masses: plain).
pub fn granular_temperature(u: &[Vec3]) -> f64 {
    let n = u.len() as f64;
    let mean = u.iter().fold(Vec3::zeros(), |a, b| a + b) / n;
    u.iter().map(|v| (v - mean).norm_squared()).sum::<f64>() / (3.0 * n)
}
