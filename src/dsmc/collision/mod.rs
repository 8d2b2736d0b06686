//! Binary collisions of the gas: the `BinaryCollisionModel` of `constant/dsmcProperties` (its
//! configuration is [`crate::config::gas::collision`]).
//!
//! Models (dsmcFoam v1912 names first, then ours; see docs/collisions.md):
//! - `none`: no collisions (free-molecular flow);
//! - `VariableHardSphere` (`VariableHardSphereCoeffs { Tref; }`): elastic VHS, isotropic scattering;
//! - `LarsenBorgnakkeVariableHardSphere` (`..Coeffs { Tref; relaxationCollisionNumber; }`): VHS
//!   with serial Larsen-Borgnakke exchange of the rotational energy, and of the quantised
//!   vibrational modes of species that have `vibrationalTemperatures` (then
//!   `vibrationalRelaxation constant | Bird2010` and, for constant, `vibrationalRelaxationCollisionNumber`);
//! - `VariableSoftSphere`, `LarsenBorgnakkeVariableSoftSphere`: the same with VSS scattering
//!   (species `alpha`).
//!
//! The engine (src/dsmc) calls [`CollisionModel::collide_cell`] once per cell and step with the
//! cell's particles ([`CellParticles`], struct-of-arrays slices), and keeps a
//! [`CellCollisionState`] per cell (dsmcFoam's `sigmaTcRMax` and `collisionSelectionRemainder`).

pub mod larsen_borgnakke;
pub mod ntc;
pub mod vhs;
pub mod vibration;
pub mod vss;

pub use crate::config::gas::collision::BinaryCollision;
use crate::config::gas::collision::{CollisionConfig, VibrationConfig};
use crate::dsmc::species::SpeciesTable;
use crate::rng::Rng;
use larsen_borgnakke::RotSampler;
use vhs::PairConstants;
use vibration::{Vibration, ZvModel};

pub use crate::foam::mesh_io::Vec3;

/// The particles of one cell, as slices of the engine's columns. `vib` holds `vib_stride` levels
/// per particle (particle i's are `vib[i*vib_stride..(i+1)*vib_stride]`); `species` is the typeId.
pub struct CellParticles<'a> {
    pub position: &'a [Vec3],
    pub velocity: &'a mut [Vec3],
    pub erot: &'a mut [f64],
    pub vib: &'a mut [u16],
    pub vib_stride: usize,
    pub species: &'a [u16],
    pub cell_centre: Vec3,
}

/// What a cell keeps between steps (written for a restart): dsmcFoam's `sigmaTcRMax` (m^3/s) and
/// the fractional candidate count carried to the next step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CellCollisionState {
    pub sigma_tc_r_max: f64,
    pub remainder: f64,
}

/// One molecule of a pair, borrowed from the columns.
pub struct Molecule<'a> {
    pub species: usize,
    pub velocity: &'a mut Vec3,
    pub erot: &'a mut f64,
    pub vib: &'a mut [u16],
}

/// Larsen-Borgnakke internal-energy exchange data.
#[derive(Clone, Debug)]
pub struct InternalExchange {
    /// 1 / relaxationCollisionNumber (rotation).
    pub inv_z_rot: f64,
    /// `rot[p * n + q]`: sampler of molecule species p in a pair with species q.
    pub rot: Vec<RotSampler>,
    /// Quantised vibration, when any species has modes.
    pub vib: Option<Vibration>,
}

impl InternalExchange {
    /// The exchange of a Larsen-Borgnakke model: rotational relaxation number `z_rot`, the
    /// rotation samplers of every pair (`pairs[p * n + q]`), and the vibration of `vibration`
    /// when a species has modes.
    fn new(
        z_rot: f64,
        vibration: Option<VibrationConfig>,
        species: &SpeciesTable,
        pairs: &[PairConstants],
    ) -> InternalExchange {
        let n = species.len();
        let mut rot = Vec::with_capacity(n * n);
        for (ip, p) in species.species.iter().enumerate() {
            for iq in 0..n {
                rot.push(RotSampler::new(p, pairs[ip * n + iq].omega));
            }
        }
        let vib = vibration
            .filter(|_| species.vib_stride > 0)
            .map(|v| Vibration::new(ZvModel::of(v), &species.species));
        InternalExchange {
            inv_z_rot: 1.0 / z_rot,
            rot,
            vib,
        }
    }

    /// The serial LB steps of one molecule `m` (rotation sampler `rot_index`) in a pair: its
    /// vibrational modes, then its rotation, each taking from and giving to the pair's
    /// translational energy. Returns whether any energy moved.
    #[inline]
    fn exchange(
        &self,
        table: &SpeciesTable,
        m: &mut Molecule,
        rot_index: usize,
        pair: &mut PairEnergy,
        rng: &mut Rng,
    ) -> bool {
        let mut changed = false;
        if let Some(v) = &self.vib {
            if !table.species[m.species].vib_theta.is_empty() {
                changed |= v.relax_molecule(m.species, pair.omega, &mut pair.e_t, m.vib, rng);
            }
        }
        changed |= larsen_borgnakke::relax_rotation(
            &self.rot[rot_index],
            self.inv_z_rot,
            &mut pair.e_t,
            m.erot,
            rng,
        );
        changed
    }
}

/// The energy a Larsen-Borgnakke collision shares out: the pair's omega and its translational
/// energy left, `m_r c_r^2 / 2`.
struct PairEnergy {
    omega: f64,
    e_t: f64,
}

/// A binary collision model built for a species table.
#[derive(Clone, Debug)]
pub struct CollisionModel {
    pub kind: BinaryCollision,
    /// Reference temperature of the cross-section, K.
    pub t_ref: f64,
    n_species: usize,
    /// `pairs[p * n + q]`.
    pairs: Vec<PairConstants>,
    internal: Option<InternalExchange>,
}

impl CollisionModel {
    /// The model of `config` for the species: the constants of every pair, and the
    /// Larsen-Borgnakke samplers.
    pub fn new(config: &CollisionConfig, species: &SpeciesTable) -> CollisionModel {
        let kind = config.model;
        let n = species.len();
        let Some(t_ref) = config.t_ref.filter(|_| kind != BinaryCollision::None) else {
            return CollisionModel {
                kind,
                t_ref: 0.0,
                n_species: n,
                pairs: Vec::new(),
                internal: None,
            };
        };
        let mut pairs = Vec::with_capacity(n * n);
        for p in &species.species {
            for q in &species.species {
                let alpha = if kind.soft() {
                    0.5 * (p.alpha.unwrap_or(1.0) + q.alpha.unwrap_or(1.0))
                } else {
                    1.0
                };
                pairs.push(PairConstants::new(p, q, t_ref, alpha));
            }
        }
        let internal = config
            .z_rot
            .filter(|_| kind.larsen_borgnakke())
            .map(|z| InternalExchange::new(z, config.vibration, species, &pairs));
        CollisionModel {
            kind,
            t_ref,
            n_species: n,
            pairs,
            internal,
        }
    }

    /// No collisions at all (`BinaryCollisionModel none`).
    pub fn is_none(&self) -> bool {
        self.kind == BinaryCollision::None
    }

    /// The constants of the pair (p, q). Panics for `none` (there are no pairs).
    pub fn pair(&self, p: usize, q: usize) -> &PairConstants {
        &self.pairs[p * self.n_species + q]
    }

    /// `sigma_T c_r` of species p and q at relative speed squared `cr2`, m^3/s.
    #[inline]
    pub fn sigma_tc_r(&self, p: usize, q: usize, cr2: f64) -> f64 {
        if self.is_none() {
            return 0.0;
        }
        self.pair(p, q).sigma_tc_r(cr2)
    }

    /// dsmcFoam's initial `sigmaTcRMax`: `pi d^2` of `species` times its most probable thermal
    /// speed `sqrt(2 k T / m)` (Bird 1994 pp. 222-223; DSMCCloud::initialise uses the most
    /// abundant species), m^3/s. The NTC scheme raises it where a pair exceeds it.
    pub fn initial_sigma_tc_r_max(&self, species: &SpeciesTable, typ: usize, t: f64) -> f64 {
        let s = &species.species[typ];
        s.sigma_t() * (2.0 * crate::dsmc::species::BOLTZMANN * t / s.mass).sqrt()
    }

    /// Collide one pair (the post-collision state replaces the pre-collision one). Energy (with the
    /// internal energies) and momentum are conserved exactly up to rounding.
    #[inline]
    pub fn collide_pair(
        &self,
        table: &SpeciesTable,
        mut p: Molecule,
        mut q: Molecule,
        rng: &mut Rng,
    ) {
        if self.is_none() {
            return;
        }
        let pc = *self.pair(p.species, q.species);
        let up = *p.velocity;
        let uq = *q.velocity;
        let ucm = up * pc.frac_p + uq * pc.frac_q;
        let g = up - uq;
        let g2 = g.norm_squared();
        let mut speed = g2.sqrt();
        if let Some(ie) = &self.internal {
            let mut pair = PairEnergy {
                omega: pc.omega,
                e_t: 0.5 * pc.m_r * g2,
            };
            let n = self.n_species;
            let (sp, sq) = (p.species, q.species);
            let mut changed = ie.exchange(table, &mut p, n * sp + sq, &mut pair, rng);
            changed |= ie.exchange(table, &mut q, n * sq + sp, &mut pair, rng);
            if changed {
                speed = (2.0 * pair.e_t / pc.m_r).sqrt();
            }
        }
        let dir = if pc.alpha_inv == 1.0 || g2 < 1e-300 {
            vhs::isotropic(rng)
        } else {
            vss::scatter(g / g2.sqrt(), pc.alpha_inv, rng)
        };
        let g_new = dir * speed;
        *p.velocity = ucm + g_new * pc.frac_q;
        *q.velocity = ucm - g_new * pc.frac_p;
    }

    /// The internal-energy exchange data (Larsen-Borgnakke models only).
    pub fn internal(&self) -> Option<&InternalExchange> {
        self.internal.as_ref()
    }

    /// Lines for `rarefoam check` and the log.
    pub fn describe(&self, species: &SpeciesTable) -> Vec<String> {
        let mut out = vec![format!("binary collisions: {}", self.kind)];
        if self.is_none() {
            return out;
        }
        out.push(format!("  Tref {} K", self.t_ref));
        if let Some(ie) = &self.internal {
            out.push(format!(
                "  rotational relaxation: Z_rot = {}",
                1.0 / ie.inv_z_rot
            ));
            if let Some(v) = &ie.vib {
                match v.model {
                    ZvModel::Constant { inv_zv } => out.push(format!(
                        "  quantised vibration: constant Z_v = {}",
                        1.0 / inv_zv
                    )),
                    ZvModel::Bird2010 => {
                        out.push("  quantised vibration: Bird (2010) Z_v(T_coll)".to_string())
                    }
                }
            }
        }
        for s in &species.species {
            out.push(format!(
                "  {}: m {:e} kg, d_ref {:e} m, omega {}, zeta_rot {}, vibrational modes {:?}{}",
                s.name,
                s.mass,
                s.d_ref,
                s.omega,
                s.rot_dof,
                s.vib_theta,
                if self.kind.soft() {
                    format!(", alpha {}", s.alpha.unwrap_or(1.0))
                } else {
                    String::new()
                }
            ));
        }
        out
    }
}
