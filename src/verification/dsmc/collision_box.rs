//! The 0-D collision box of the collision-model verification (physics.md section 8, rows 1-3):
//! [`Box0D`], the species sets it is filled with, and the `constant/dsmcProperties` text that
//! selects a model. The cases `collisionRate`, `rotationalRelaxation` and
//! `vibrationalEquilibrium` and the tests in tests/collision_*.rs run it.
//!
//! The box: `cells` cells of `ppc` molecules each, positions uniform in a unit cube about the cell
//! centre (so the octant sub-cells are exercised), `F_N / V = n / ppc`. Each step collides every
//! cell with the stream `(seed, step, GasCollide, cell)`, exactly as the engine does.

use crate::config::gas::collision::CollisionConfig;
use crate::dsmc::collision::{CellCollisionState, CellParticles, CollisionModel, Vec3};
use crate::dsmc::species::{SpeciesTable, BOLTZMANN};
use crate::foam::dict::Dict;
use crate::rng::{stream, Purpose, Rng};
use crate::scene::RunResult;
use rand::Rng as _;
use rand_distr::{Distribution, StandardNormal};
use std::path::Path;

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
    let table = SpeciesTable::read(&d)?;
    let model = CollisionModel::new(&CollisionConfig::read(&d, &table)?, &table);
    Ok((table, model))
}

/// The molecules of a [`Box0D`].
#[derive(Clone, Copy, Debug)]
pub struct Population<'a> {
    /// `fractions[s]` of each cell's molecules are of species s (rounded; the rest species 0).
    pub fractions: &'a [f64],
    pub cells: usize,
    /// Molecules per cell.
    pub ppc: usize,
    /// Number density, m^-3.
    pub n: f64,
}

/// The temperatures a [`Box0D`] starts at, K.
#[derive(Clone, Copy, Debug)]
pub struct Temperatures {
    /// Translational.
    pub tr: f64,
    /// Rotational.
    pub rot: f64,
    /// Vibrational.
    pub vib: f64,
}

impl Temperatures {
    /// Equilibrium at `t`.
    pub fn equal(t: f64) -> Temperatures {
        Temperatures {
            tr: t,
            rot: t,
            vib: t,
        }
    }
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
    /// A box of `pop`'s molecules, Maxwellian at the translational temperature and with
    /// rotational and vibrational energies sampled at theirs (stream `(seed, 0, Initialise, 0)`).
    pub fn new(
        table: SpeciesTable,
        model: CollisionModel,
        pop: &Population,
        temps: Temperatures,
        seed: u64,
    ) -> Self {
        let Population {
            fractions,
            cells,
            ppc,
            n,
        } = *pop;
        let Temperatures {
            tr: t_tr,
            rot: t_rot,
            vib: t_vib,
        } = temps;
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
