//! Verification of the collision models in a 0-D box (physics.md section 8, rows 1-3), for
//! `rarefoam verify` (cases `collisionRate`, `rotationalRelaxation`, `vibrationalEquilibrium`) and
//! for the tests in tests/collision_*.rs, which run the same functions with smaller ladders.
//!
//! The box: `cells` cells of `ppc` molecules each, positions uniform in a unit cube about the cell
//! centre (so the octant sub-cells are exercised), `F_N / V = n / ppc`. Each step collides every
//! cell with the stream `(seed, step, GasCollide, cell)`, exactly as the engine does.

use super::{CellCollisionState, CellParticles, CollisionModel, Vec3};
use crate::dsmc::species::{SpeciesTable, BOLTZMANN};
use crate::foam::dict::Dict;
use crate::rng::{stream, Purpose, Rng};
use crate::scene::RunResult;
use crate::verify::{CaseReport, Rung};
use rand::Rng as _;
use rand_distr::{Distribution, StandardNormal};
use std::path::Path;
use std::time::Instant;

/// H2O, Bird 1994 table A1 VHS set (physics.md 6.2), T_ref = 273 K.
pub const H2O_BIRD: &str =
    "H2O { mass 29.9e-27; diameter 5.78e-10; internalDegreesOfFreedom 3; omega 1.0; }";
/// H2O with the three harmonic modes of physics.md 6.2 (2294, 5262, 5404 K).
pub const H2O_BIRD_VIB: &str =
    "H2O { mass 29.9e-27; diameter 5.78e-10; internalDegreesOfFreedom 3; omega 1.0; \
     vibrationalTemperatures (2294 5262 5404); }";
/// Argon, SPARTA's `bench/in.collide` VSS set (d = 4.11e-10 m, omega 0.81, alpha 1.4, T_ref 273.15 K).
pub const AR_SPARTA: &str =
    "Ar { mass 66.3e-27; diameter 4.11e-10; internalDegreesOfFreedom 0; omega 0.81; alpha 1.4; }";
/// Helium, Bird 1994 table A1 (VHS d = 2.33e-10 m, omega 0.66, alpha 1.26).
pub const HE_BIRD: &str =
    "He { mass 6.65e-27; diameter 2.33e-10; internalDegreesOfFreedom 0; omega 0.66; alpha 1.26; }";

/// A `constant/dsmcProperties` text with the given species entries and model.
pub fn properties_text(species: &[&str], model: &str, coeffs: &str) -> String {
    let names: Vec<&str> = species
        .iter()
        .map(|s| s.split_whitespace().next().unwrap_or(""))
        .collect();
    format!(
        "typeIdList ({});\nmoleculeProperties\n{{\n{}\n}}\nBinaryCollisionModel {model};\n{model}Coeffs\n{{\n{coeffs}\n}}\n",
        names.join(" "),
        species.join("\n")
    )
}

/// Parse a properties text into a species table and a model.
pub fn build(text: &str) -> RunResult<(SpeciesTable, CollisionModel)> {
    let d = Dict::parse_str(text, Path::new("<verify dsmcProperties>"))?;
    let table = SpeciesTable::from_dict(&d)?;
    let model = CollisionModel::from_dict(&d, &table)?;
    Ok((table, model))
}

/// A closed, homogeneous box of cells.
pub struct Box0D {
    pub table: SpeciesTable,
    pub model: CollisionModel,
    pub ppc: usize,
    pub cells: usize,
    pub position: Vec<Vec3>,
    pub velocity: Vec<Vec3>,
    pub erot: Vec<f64>,
    pub vib: Vec<u16>,
    pub species: Vec<u16>,
    pub state: Vec<CellCollisionState>,
    /// F_N / V_cell, 1/m^3.
    pub weight_over_volume: f64,
    pub seed: u64,
    /// Shuffle the molecules over the cells every step (see [`Box0D::step`]); off keeps each
    /// cell's composition (the collision-rate runs count the pairs of each cell).
    pub shuffle: bool,
}

impl Box0D {
    /// `fractions[s]` of each cell's `ppc` molecules are of species s (rounded; the rest species
    /// 0); translational, rotational and vibrational temperatures `t_tr`, `t_rot`, `t_vib`;
    /// number density `n`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        table: SpeciesTable,
        model: CollisionModel,
        fractions: &[f64],
        cells: usize,
        ppc: usize,
        n: f64,
        t_tr: f64,
        t_rot: f64,
        t_vib: f64,
        seed: u64,
    ) -> Self {
        let total = cells * ppc;
        let stride = table.vib_stride;
        let mut b = Box0D {
            ppc,
            cells,
            position: Vec::with_capacity(total),
            velocity: Vec::with_capacity(total),
            erot: Vec::with_capacity(total),
            vib: vec![0; total * stride],
            species: Vec::with_capacity(total),
            state: Vec::with_capacity(cells),
            weight_over_volume: n / ppc as f64,
            seed,
            shuffle: true,
            table,
            model,
        };
        let mut counts: Vec<usize> = fractions
            .iter()
            .map(|f| (f * ppc as f64).round() as usize)
            .collect();
        let assigned: usize = counts.iter().skip(1).sum();
        counts[0] = ppc.saturating_sub(assigned);
        let mut rng = stream(seed, 0, Purpose::Initialise, 0);
        for _ in 0..cells {
            for (s, &k) in counts.iter().enumerate() {
                for _ in 0..k {
                    let sp = &b.table.species[s];
                    let i = b.velocity.len();
                    b.position.push(Vec3::new(
                        rng.gen::<f64>() - 0.5,
                        rng.gen::<f64>() - 0.5,
                        rng.gen::<f64>() - 0.5,
                    ));
                    let sd = (BOLTZMANN * t_tr / sp.mass).sqrt();
                    let g = |r: &mut Rng| -> f64 { StandardNormal.sample(r) };
                    b.velocity
                        .push(Vec3::new(g(&mut rng), g(&mut rng), g(&mut rng)) * sd);
                    b.erot.push(sp.sample_rotational_energy(t_rot, &mut rng));
                    sp.sample_vibrational_levels(
                        t_vib,
                        &mut rng,
                        &mut b.vib[i * stride..(i + 1) * stride],
                    );
                    b.species.push(s as u16);
                }
            }
            // dsmcFoam's initial sigmaTcRMax (most abundant species) and a random remainder.
            let main = (0..counts.len()).max_by_key(|&s| counts[s]).unwrap_or(0);
            b.state.push(CellCollisionState {
                sigma_tc_r_max: b.model.initial_sigma_tc_r_max(&b.table, main, t_tr),
                remainder: rng.gen(),
            });
        }
        b
    }

    pub fn len(&self) -> usize {
        self.velocity.len()
    }

    pub fn is_empty(&self) -> bool {
        self.velocity.is_empty()
    }

    /// Set each cell's `sigma_T c_r` maximum to `factor` times the largest over all its pairs now
    /// (so that the acceptance test is rarely truncated while the maxima are still being learnt).
    pub fn prime_sigma_max(&mut self, factor: f64) {
        let ppc = self.ppc;
        for c in 0..self.cells {
            let mut m = 0.0f64;
            for i in c * ppc..(c + 1) * ppc {
                for j in i + 1..(c + 1) * ppc {
                    let g2 = (self.velocity[i] - self.velocity[j]).norm_squared();
                    m = m.max(self.model.sigma_tc_r(
                        self.species[i] as usize,
                        self.species[j] as usize,
                        g2,
                    ));
                }
            }
            self.state[c].sigma_tc_r_max = factor * m;
        }
    }

    /// Collide every cell once; returns the accepted collisions. The box has no motion, so two
    /// things stand in for it before the collisions: the molecules are shuffled over the cells
    /// (Fisher-Yates, stream `(seed, step, Other, u64::MAX)`), and each gets a new uniform position
    /// in its cell (stream `(seed, step, Other, cell)`). Without them the box is not a gas: a
    /// cell's centre-of-mass energy (1/N of its translational energy) could never relax, and with
    /// positions frozen the octant sub-cells split each cell into small groups that only collide
    /// among themselves (a 20-molecule cell then holds T_tr 15 % above T_rot for ever).
    pub fn step(&mut self, dt: f64, step: u64) -> u64 {
        let ppc = self.ppc;
        let stride = self.table.vib_stride;
        let mut total = 0;
        if self.shuffle {
            self.shuffle_cells(step);
        }
        for c in 0..self.cells {
            let r = c * ppc..(c + 1) * ppc;
            let mut rng = stream(self.seed, step, Purpose::Other, c as u64);
            for x in &mut self.position[r.clone()] {
                *x = Vec3::new(
                    rng.gen::<f64>() - 0.5,
                    rng.gen::<f64>() - 0.5,
                    rng.gen::<f64>() - 0.5,
                );
            }
            let mut rng = stream(self.seed, step, Purpose::GasCollide, c as u64);
            total += self.model.collide_cell(
                &self.table,
                CellParticles {
                    position: &self.position[r.clone()],
                    velocity: &mut self.velocity[r.clone()],
                    erot: &mut self.erot[r.clone()],
                    vib: &mut self.vib[r.start * stride..r.end * stride],
                    vib_stride: stride,
                    species: &self.species[r],
                    cell_centre: Vec3::zeros(),
                },
                self.weight_over_volume,
                dt,
                &mut self.state[c],
                &mut rng,
            );
        }
        total
    }

    fn shuffle_cells(&mut self, step: u64) {
        let mut rng = stream(self.seed, step, Purpose::Other, u64::MAX);
        let stride = self.table.vib_stride;
        for i in (1..self.len()).rev() {
            let j = rng.gen_range(0..=i);
            if i == j {
                continue;
            }
            self.velocity.swap(i, j);
            self.erot.swap(i, j);
            self.species.swap(i, j);
            for m in 0..stride {
                self.vib.swap(i * stride + m, j * stride + m);
            }
        }
    }

    /// Translational temperature about the mass-weighted mean velocity, K.
    pub fn t_tr(&self) -> f64 {
        let (mut p, mut m) = (Vec3::zeros(), 0.0);
        for (v, &s) in self.velocity.iter().zip(&self.species) {
            let ms = self.table.species[s as usize].mass;
            p += v * ms;
            m += ms;
        }
        let mean = p / m;
        let e: f64 = self
            .velocity
            .iter()
            .zip(&self.species)
            .map(|(v, &s)| self.table.species[s as usize].mass * (v - mean).norm_squared())
            .sum();
        e / (3.0 * BOLTZMANN * self.len() as f64)
    }

    /// Rotational temperature `2 sum E_rot / (k sum zeta)`, K.
    pub fn t_rot(&self) -> f64 {
        let dof: f64 = self
            .species
            .iter()
            .map(|&s| self.table.species[s as usize].rot_dof)
            .sum();
        2.0 * self.erot.iter().sum::<f64>() / (BOLTZMANN * dof)
    }

    /// Mean level of mode `mode` over molecules of species `s`.
    pub fn mean_level(&self, s: usize, mode: usize) -> f64 {
        let stride = self.table.vib_stride;
        let (mut sum, mut k) = (0.0, 0usize);
        for (i, &sp) in self.species.iter().enumerate() {
            if sp as usize == s {
                sum += self.vib[i * stride + mode] as f64;
                k += 1;
            }
        }
        sum / k.max(1) as f64
    }

    /// Total energy (kinetic + rotational + vibrational), J.
    pub fn total_energy(&self) -> f64 {
        let stride = self.table.vib_stride;
        (0..self.len())
            .map(|i| {
                let sp = &self.table.species[self.species[i] as usize];
                0.5 * sp.mass * self.velocity[i].norm_squared()
                    + self.erot[i]
                    + sp.vibrational_energy(&self.vib[i * stride..(i + 1) * stride])
            })
            .sum()
    }

    /// Total momentum, kg m/s.
    pub fn momentum(&self) -> Vec3 {
        self.velocity
            .iter()
            .zip(&self.species)
            .map(|(v, &s)| v * self.table.species[s as usize].mass)
            .sum()
    }

    /// Expected accepted collisions per step from kinetic theory at temperature `t`:
    /// `sum_cells sum_pairs N_pq (F_N/V) <sigma c_r>_pq dt` with `N_pp = N_p (N_p - 1)/2`,
    /// `N_pq = N_p N_q` (the NTC pair count of a cell whose population is fixed).
    pub fn expected_collisions_per_step(&self, t: f64, dt: f64) -> f64 {
        let ns = self.table.len();
        let mut per_cell = vec![0usize; ns];
        for &s in &self.species[..self.ppc] {
            per_cell[s as usize] += 1;
        }
        let mut rate = 0.0;
        for p in 0..ns {
            for q in p..ns {
                let pairs = if p == q {
                    0.5 * per_cell[p] as f64 * (per_cell[p] as f64 - 1.0)
                } else {
                    (per_cell[p] * per_cell[q]) as f64
                };
                rate += pairs * self.model.pair(p, q).mean_sigma_tc_r(t, self.model.t_ref);
            }
        }
        rate * self.weight_over_volume * dt * self.cells as f64
    }
}

/// Result of one collision-rate run.
#[derive(Clone, Copy, Debug)]
pub struct RateRun {
    /// Accepted collisions over the counted steps.
    pub collisions: u64,
    /// Expected (kinetic theory) over the same steps.
    pub expected: f64,
    /// Molecule-steps of work.
    pub work: f64,
    pub wall_s: f64,
}

impl RateRun {
    /// measured / expected.
    pub fn ratio(&self) -> f64 {
        self.collisions as f64 / self.expected
    }
    /// One-sigma relative statistical error: Poisson, 1/sqrt(N) (an upper bound: the acceptance
    /// draws are binomial, whose variance is lower).
    pub fn sigma(&self) -> f64 {
        1.0 / (self.collisions.max(1) as f64).sqrt()
    }
}

/// Equilibrium collision rate at `t` (K) and density `n`. The cell maxima start at 1.5 times the
/// largest `sigma_T c_r` of the cell's pairs; 50 steps (2.5 collisions per molecule) let them
/// settle, then `steps` are counted. (Starting from dsmcFoam's `pi d^2 c_mp` instead, the maxima are
/// exceeded while they are learnt, and the truncated acceptance loses 0.1-0.3 % of the collisions
/// over the first few collisions per molecule.) The time step gives about 2 % collisions per molecule per step.
#[allow(clippy::too_many_arguments)]
pub fn collision_rate_run(
    text: &str,
    fractions: &[f64],
    cells: usize,
    ppc: usize,
    n: f64,
    t: f64,
    steps: u64,
    seed: u64,
) -> RunResult<RateRun> {
    let (table, model) = build(text)?;
    let mut b = Box0D::new(table, model, fractions, cells, ppc, n, t, t, t, seed);
    b.shuffle = false;
    // dt from the single-pair collision frequency of the whole box.
    let per_step_at_unit = b.expected_collisions_per_step(t, 1.0);
    let dt = 0.05 * b.len() as f64 / per_step_at_unit;
    b.prime_sigma_max(1.5);
    let warmup = 50;
    let start = Instant::now();
    for s in 0..warmup {
        b.step(dt, s);
    }
    let mut collisions = 0;
    for s in warmup..warmup + steps {
        collisions += b.step(dt, s);
    }
    Ok(RateRun {
        collisions,
        expected: b.expected_collisions_per_step(t, dt) * steps as f64,
        work: (b.len() as u64 * (steps + warmup)) as f64,
        wall_s: start.elapsed().as_secs_f64(),
    })
}

/// The collision frequency `nu = n <sigma c_r>` of a single gas, s^-1 (physics.md 6.1).
pub fn nu_single(text: &str, n: f64, t: f64) -> RunResult<f64> {
    let (_, model) = build(text)?;
    Ok(n * model.pair(0, 0).mean_sigma_tc_r(t, model.t_ref))
}

/// Monte Carlo `<sigma_T c_r>` over `samples` Maxwellian pairs at `t`, divided by the closed form;
/// returns (ratio, one-sigma of the ratio).
pub fn mc_mean_sigma_cr(
    text: &str,
    p: usize,
    q: usize,
    t: f64,
    samples: usize,
    seed: u64,
) -> RunResult<(f64, f64)> {
    let (table, model) = build(text)?;
    let mut rng = stream(seed, 0, Purpose::Other, 0);
    let sd = |s: usize| (BOLTZMANN * t / table.species[s].mass).sqrt();
    let (sp, sq) = (sd(p), sd(q));
    let (mut s1, mut s2) = (0.0, 0.0);
    for _ in 0..samples {
        let mut g = Vec3::zeros();
        for k in 0..3 {
            let a: f64 = StandardNormal.sample(&mut rng);
            let b: f64 = StandardNormal.sample(&mut rng);
            g[k] = a * sp - b * sq;
        }
        let x = model.sigma_tc_r(p, q, g.norm_squared());
        s1 += x;
        s2 += x * x;
    }
    let nf = samples as f64;
    let mean = s1 / nf;
    let var = (s2 / nf - mean * mean).max(0.0);
    let exact = model.pair(p, q).mean_sigma_tc_r(t, model.t_ref);
    Ok((mean / exact, (var / nf).sqrt() / exact))
}

/// Result of a rotational-relaxation run.
#[derive(Clone, Debug)]
pub struct RelaxRun {
    /// Fitted d ln(T_tr - T_rot) / d n_c.
    pub slope: f64,
    /// (n_c, T_tr, T_rot) per step.
    pub history: Vec<(f64, f64, f64)>,
    pub work: f64,
    pub wall_s: f64,
}

/// The Larsen-Borgnakke relaxation rate `d ln(T_tr - T_rot)/dn_c` for constant Z (physics.md 8
/// row 2) when both molecules relax independently: `-(1 + zeta/3)(5/2 - omega) /
/// ((zeta/2 + 5/2 - omega) Z)`.
pub fn lb_rate_independent(zeta: f64, omega: f64, z: f64) -> f64 {
    let (a, b) = (2.5 - omega, 0.5 * zeta);
    -(1.0 + zeta / 3.0) * a / ((a + b) * z)
}

/// The same rate for the serial procedure of dsmcFoam and Bird's INELRS, where the second molecule
/// of a pair relaxes against the translational energy the first one left (derived in
/// docs/collisions.md; exact for Maxwell molecules, omega = 1, whose collision-weighted mean E_t is
/// (3/2) k T_tr for any velocity distribution): the independent rate times
/// `1 - zeta / (4 (zeta/2 + 5/2 - omega) Z)`.
pub fn lb_rate_serial(zeta: f64, omega: f64, z: f64) -> f64 {
    let (a, b) = (2.5 - omega, 0.5 * zeta);
    lb_rate_independent(zeta, omega, z) * (1.0 - b / (2.0 * (a + b) * z))
}

/// Rotational relaxation of a gas with `zeta`, `omega`, `Z_rot` from T_tr0 = 600 K, T_rot0 = 200 K
/// in `n_molecules` molecules (cells of 20), until the difference has fallen by e^2; fit of
/// ln(T_tr - T_rot) against collisions per molecule by least squares.
pub fn rotational_relaxation_run(
    zeta: f64,
    omega: f64,
    z: f64,
    n_molecules: usize,
    seed: u64,
) -> RunResult<RelaxRun> {
    let sp = format!(
        "M {{ mass 29.9e-27; diameter 5.78e-10; internalDegreesOfFreedom {zeta}; omega {omega}; }}"
    );
    let text = properties_text(
        &[&sp],
        "LarsenBorgnakkeVariableHardSphere",
        &format!("Tref 273; relaxationCollisionNumber {z};"),
    );
    let (table, model) = build(&text)?;
    let ppc = 20;
    let cells = n_molecules.div_ceil(ppc);
    let n = 1e21;
    let (t0, r0) = (600.0, 200.0);
    let mut b = Box0D::new(table, model, &[1.0], cells, ppc, n, t0, r0, 0.0, seed);
    let t_mean = (3.0 * t0 + zeta * r0) / (3.0 + zeta);
    let nu = n * b.model.pair(0, 0).mean_sigma_tc_r(t_mean, b.model.t_ref);
    let dt = 0.05 / nu;
    let start = Instant::now();
    let d0 = b.t_tr() - b.t_rot();
    let mut history = vec![(0.0, b.t_tr(), b.t_rot())];
    let mut coll = 0u64;
    let mut step = 0;
    loop {
        step += 1;
        coll += b.step(dt, step);
        let (tt, tr) = (b.t_tr(), b.t_rot());
        let nc = 2.0 * coll as f64 / b.len() as f64;
        history.push((nc, tt, tr));
        if tt - tr < d0 * (-2.0f64).exp() || step > 100_000 {
            break;
        }
    }
    // Least-squares slope of ln(D) on n_c.
    let pts: Vec<(f64, f64)> = history
        .iter()
        .filter(|h| h.1 > h.2)
        .map(|h| (h.0, (h.1 - h.2).ln()))
        .collect();
    let k = pts.len() as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / k;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / k;
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    Ok(RelaxRun {
        slope: sxy / sxx,
        history,
        work: (b.len() * step as usize) as f64,
        wall_s: start.elapsed().as_secs_f64(),
    })
}

/// Mean and standard error of the mean of replicas.
pub fn mean_sem(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let v = x.iter().map(|a| (a - m) * (a - m)).sum::<f64>() / (n - 1.0).max(1.0);
    (m, (v / n).sqrt())
}

/// The equilibrium temperature of a gas of 3 translational, `zeta` rotational degrees of freedom
/// and harmonic modes `theta` whose energy per molecule is `e_per_k` (J/k = K):
/// `3/2 T + zeta/2 T + sum theta/(exp(theta/T) - 1) = e_per_k` (bisection).
pub fn equilibrium_temperature(zeta: f64, theta: &[f64], e_per_k: f64) -> f64 {
    let f = |t: f64| {
        (1.5 + 0.5 * zeta) * t + theta.iter().map(|&th| th / (th / t).exp_m1()).sum::<f64>()
            - e_per_k
    };
    let (mut lo, mut hi) = (1e-3, e_per_k / (1.5 + 0.5 * zeta) + 1.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Result of the vibrational-equilibrium run.
#[derive(Clone, Debug)]
pub struct EquilibriumRun {
    pub t_eq: f64,
    /// Time averages over the sampling steps.
    pub t_tr: f64,
    pub t_rot: f64,
    /// Mean levels per mode, and the vibrational temperatures they give.
    pub mean_levels: Vec<f64>,
    pub t_vib: Vec<f64>,
    /// Fraction of molecules in levels 0..4 of each mode (time averaged).
    pub populations: Vec<[f64; 5]>,
    /// Independent molecule samples behind the averages (molecules x decorrelated samples).
    pub samples: f64,
    pub energy_drift: f64,
    pub work: f64,
    pub wall_s: f64,
}

/// H2O with three quantised modes from T_tr 3000 K, T_rot = T_vib = 300 K (physics.md 8 row 3):
/// LB with Z_rot = 5 and constant Z_v = 5 (so that the box reaches equilibrium in a few tens of
/// collisions per molecule); 60 collisions per molecule to equilibrate, then sampled once every
/// 5 collisions per molecule over 100 more.
pub fn vibrational_equilibrium_run(n_molecules: usize, seed: u64) -> RunResult<EquilibriumRun> {
    let text = properties_text(
        &[H2O_BIRD_VIB],
        "LarsenBorgnakkeVariableHardSphere",
        "Tref 273; relaxationCollisionNumber 5; vibrationalRelaxation constant; \
         vibrationalRelaxationCollisionNumber 5;",
    );
    let (table, model) = build(&text)?;
    let ppc = 20;
    let cells = n_molecules.div_ceil(ppc);
    let n = 1e21;
    let mut b = Box0D::new(
        table,
        model,
        &[1.0],
        cells,
        ppc,
        n,
        3000.0,
        300.0,
        300.0,
        seed,
    );
    let sp = b.table.species[0].clone();
    let n_mol = b.len() as f64;
    let e0 = b.total_energy();
    // Energy per molecule in the centre-of-mass frame (the box's momentum is not exactly zero).
    let p = b.momentum();
    let m_tot = sp.mass * n_mol;
    let e_cm = e0 - 0.5 * p.norm_squared() / m_tot;
    let t_eq = equilibrium_temperature(sp.rot_dof, &sp.vib_theta, e_cm / n_mol / BOLTZMANN);
    let nu = n * b.model.pair(0, 0).mean_sigma_tc_r(t_eq, b.model.t_ref);
    // A quarter of a collision per molecule per step: the box has no motion, so the step length
    // only sets how often the molecules are shuffled between cells.
    let dt = 0.25 / nu;
    let start = Instant::now();
    let mut coll = 0u64;
    let mut step = 0u64;
    let nc = |c: u64| 2.0 * c as f64 / n_mol;
    while nc(coll) < 60.0 {
        step += 1;
        coll += b.step(dt, step);
    }
    let modes = sp.vib_modes();
    let mut acc_tt = 0.0;
    let mut acc_tr = 0.0;
    let mut acc_lv = vec![0.0; modes];
    let mut acc_pop = vec![[0.0; 5]; modes];
    let mut n_samples = 0;
    let mut next = nc(coll);
    while n_samples < 10 {
        step += 1;
        coll += b.step(dt, step);
        if nc(coll) >= next {
            next += 10.0;
            n_samples += 1;
            acc_tt += b.t_tr();
            acc_tr += b.t_rot();
            let stride = b.table.vib_stride;
            for m in 0..modes {
                acc_lv[m] += b.mean_level(0, m);
                for i in 0..b.len() {
                    let l = b.vib[i * stride + m] as usize;
                    if l < 5 {
                        acc_pop[m][l] += 1.0 / n_mol;
                    }
                }
            }
        }
    }
    let k = n_samples as f64;
    let mean_levels: Vec<f64> = acc_lv.iter().map(|x| x / k).collect();
    let t_vib = (0..modes)
        .map(|m| sp.vibrational_temperature(m, mean_levels[m]))
        .collect();
    Ok(EquilibriumRun {
        t_eq,
        t_tr: acc_tt / k,
        t_rot: acc_tr / k,
        t_vib,
        mean_levels,
        populations: acc_pop
            .iter()
            .map(|p| {
                let mut q = *p;
                q.iter_mut().for_each(|x| *x /= k);
                q
            })
            .collect(),
        samples: n_mol * k,
        energy_drift: (b.total_energy() - e0) / e0,
        work: n_mol * step as f64,
        wall_s: start.elapsed().as_secs_f64(),
    })
}

fn rung(label: String, work: f64, wall: f64, value: f64, error: f64, tol: f64) -> Rung {
    Rung {
        label,
        work,
        run_time_s: wall,
        value,
        error,
        tolerance: tol,
    }
}

/// `rarefoam verify collisionRate`: VHS (H2O Bird set, argon), VSS (argon, SPARTA set) and a
/// He-Ar VSS mixture, each on a ladder of growing molecule numbers. Error: |measured/expected - 1|;
/// tolerance 4 sigma of the Poisson count (plus nothing else: the expected count is exact).
pub fn collision_rate(quick: bool) -> RunResult<Vec<CaseReport>> {
    let ladder: &[usize] = if quick {
        &[200, 800, 3200]
    } else {
        &[500, 2000, 8000, 32000]
    };
    let steps = 50;
    let t = 300.0;
    let n = 1e21;
    let vhs_h2o = properties_text(&[H2O_BIRD], "VariableHardSphere", "Tref 273;");
    let vhs_ar = properties_text(&[AR_SPARTA], "VariableHardSphere", "Tref 273.15;");
    let vss_ar = properties_text(&[AR_SPARTA], "VariableSoftSphere", "Tref 273.15;");
    let vss_mix = properties_text(&[AR_SPARTA, HE_BIRD], "VariableSoftSphere", "Tref 273.15;");
    let cases: [(&str, &str, &String, &[f64]); 4] = [
        (
            "collision-rate-vhs-h2o",
            "VHS H2O (Bird), omega 1",
            &vhs_h2o,
            &[1.0],
        ),
        (
            "collision-rate-vhs",
            "VHS argon, omega 0.81",
            &vhs_ar,
            &[1.0],
        ),
        (
            "collision-rate-vss",
            "VSS argon, omega 0.81, alpha 1.4",
            &vss_ar,
            &[1.0],
        ),
        (
            "collision-rate-mixture",
            "VSS Ar-He 50/50 (pair-mean d, omega; reduced mass)",
            &vss_mix,
            &[0.5, 0.5],
        ),
    ];
    let mut out = Vec::new();
    for (name, what, text, frac) in cases {
        let mut rungs = Vec::new();
        let mut pass = true;
        for (i, &cells) in ladder.iter().enumerate() {
            let r = collision_rate_run(text, frac, cells, 20, n, t, steps, 11 + i as u64)?;
            let err = (r.ratio() - 1.0).abs();
            let tol = 4.0 * r.sigma();
            pass &= err <= tol;
            rungs.push(rung(
                format!("molecules={} steps={}", cells * 20, steps),
                r.work,
                r.wall_s,
                r.ratio(),
                err,
                tol,
            ));
        }
        let mut notes = vec![
            format!("{what}; 300 K, n = 1e21 m^-3, 20 molecules per cell"),
            "value: accepted collisions / kinetic-theory count sum N_pq (F_N/V) <sigma c_r>_pq dt"
                .to_string(),
        ];
        if name == "collision-rate-vhs-h2o" {
            notes.push(format!(
                "nu(300 K) = {:.4e} s^-1 (physics.md 6.2: 8.41e5)",
                nu_single(text, n, t)?
            ));
        }
        out.push(CaseReport {
            case: name.to_string(),
            quantity: "collision count ratio".to_string(),
            expected: 1.0,
            unit: "1".to_string(),
            rungs,
            pass,
            notes,
        });
    }
    Ok(out)
}

/// `rarefoam verify rotationalRelaxation`: zeta = 3, omega = 1, Z_rot = 5; value the fitted
/// d ln(T_tr - T_rot)/dn_c (mean of replicas), expected the serial-LB rate (-0.190), tolerance
/// 4 standard errors of the replica mean.
pub fn rotational_relaxation(quick: bool) -> RunResult<Vec<CaseReport>> {
    let ladder: &[usize] = if quick {
        &[4000, 16000, 64000]
    } else {
        &[4000, 16000, 64000, 256000]
    };
    let replicas = 6;
    let expected = lb_rate_serial(3.0, 1.0, 5.0);
    let mut rungs = Vec::new();
    let mut pass = true;
    for &nm in ladder {
        let mut slopes = Vec::new();
        let (mut work, mut wall) = (0.0, 0.0);
        for r in 0..replicas {
            let run = rotational_relaxation_run(3.0, 1.0, 5.0, nm, 100 + r)?;
            slopes.push(run.slope);
            work += run.work;
            wall += run.wall_s;
        }
        let (m, sem) = mean_sem(&slopes);
        let tol = 4.0 * sem / expected.abs();
        let err = (m / expected - 1.0).abs();
        pass &= err <= tol;
        rungs.push(rung(
            format!("molecules={nm} replicas={replicas}"),
            work,
            wall,
            m,
            err,
            tol,
        ));
    }
    Ok(vec![CaseReport {
        case: "rotational-relaxation".to_string(),
        quantity: "d ln(T_tr - T_rot) / d n_c".to_string(),
        expected,
        unit: "1".to_string(),
        rungs,
        pass,
        notes: vec![
            format!(
                "zeta 3, omega 1, Z_rot 5, from T_tr 600 K, T_rot 200 K; independent-relaxation rate {:.4} (physics.md 8 row 2), serial LB (dsmcFoam, Bird INELRS) {:.4}",
                lb_rate_independent(3.0, 1.0, 5.0),
                expected
            ),
            "error relative to the serial rate; tolerance 4 standard errors of the replica mean".to_string(),
        ],
    }])
}

/// `rarefoam verify vibrationalEquilibrium`: H2O with three quantised modes (physics.md 8 row 3);
/// value T_tr, error |T_tr/T_eq - 1|; the tolerance is 4 sigma of the time average, with sigma of
/// one sample `T_eq sqrt(2/(3N))` (canonical; an upper bound in the closed box) and the 10 samples
/// (10 collisions per molecule apart) taken as independent.
pub fn vibrational_equilibrium(quick: bool) -> RunResult<Vec<CaseReport>> {
    let ladder: &[usize] = if quick {
        &[2000, 8000, 32000]
    } else {
        &[2000, 8000, 32000, 128000]
    };
    let mut rungs = Vec::new();
    let mut pass = true;
    let mut t_eq = 0.0;
    let mut notes = Vec::new();
    for (i, &nm) in ladder.iter().enumerate() {
        let r = vibrational_equilibrium_run(nm, 200 + i as u64)?;
        t_eq = r.t_eq;
        let sigma = (2.0 / (3.0 * r.samples)).sqrt();
        let err = (r.t_tr / r.t_eq - 1.0).abs();
        let tol = 4.0 * sigma;
        pass &= err <= tol;
        notes.push(format!(
            "N={nm}: T_tr {:.1} K, T_rot {:.1} K, mean levels {:?} (expected {:?}), T_vib {:?}",
            r.t_tr,
            r.t_rot,
            r.mean_levels
                .iter()
                .map(|x| (x * 1e4).round() / 1e4)
                .collect::<Vec<_>>(),
            [2294.0f64, 5262.0, 5404.0]
                .iter()
                .map(|th| {
                    let x = (-th / r.t_eq).exp();
                    ((x / (1.0 - x)) * 1e4).round() / 1e4
                })
                .collect::<Vec<_>>(),
            r.t_vib.iter().map(|x| x.round()).collect::<Vec<_>>()
        ));
        rungs.push(rung(
            format!("molecules={nm}"),
            r.work,
            r.wall_s,
            r.t_tr,
            err,
            tol,
        ));
    }
    notes.insert(
        0,
        format!(
            "T_eq = {t_eq:.2} K solved from the box's energy (physics.md 8 row 3 quotes 1395.5 K; the energy balance with theta = 2294, 5262, 5404 K gives 1390.2 K)"
        ),
    );
    Ok(vec![CaseReport {
        case: "vibrational-equilibrium-h2o".to_string(),
        quantity: "T_tr at equilibrium".to_string(),
        expected: t_eq,
        unit: "K".to_string(),
        rungs,
        pass,
        notes,
    }])
}
