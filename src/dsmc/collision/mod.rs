//! Binary collisions of the gas: the `BinaryCollisionModel` of `constant/dsmcProperties`.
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

use crate::dsmc::species::SpeciesTable;
use crate::foam::dict::Dict;
use crate::foam::error::{FoamError, Result};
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

/// The `BinaryCollisionModel` names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModelKind {
    None,
    VariableHardSphere,
    LarsenBorgnakkeVariableHardSphere,
    VariableSoftSphere,
    LarsenBorgnakkeVariableSoftSphere,
}

impl ModelKind {
    pub const NAMES: [&'static str; 5] = [
        "none",
        "VariableHardSphere",
        "LarsenBorgnakkeVariableHardSphere",
        "VariableSoftSphere",
        "LarsenBorgnakkeVariableSoftSphere",
    ];

    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }

    fn from_name(n: &str) -> Option<Self> {
        Some(match n {
            "none" => ModelKind::None,
            "VariableHardSphere" => ModelKind::VariableHardSphere,
            "LarsenBorgnakkeVariableHardSphere" => ModelKind::LarsenBorgnakkeVariableHardSphere,
            "VariableSoftSphere" => ModelKind::VariableSoftSphere,
            "LarsenBorgnakkeVariableSoftSphere" => ModelKind::LarsenBorgnakkeVariableSoftSphere,
            _ => return None,
        })
    }

    fn soft(self) -> bool {
        matches!(
            self,
            ModelKind::VariableSoftSphere | ModelKind::LarsenBorgnakkeVariableSoftSphere
        )
    }

    fn larsen_borgnakke(self) -> bool {
        matches!(
            self,
            ModelKind::LarsenBorgnakkeVariableHardSphere
                | ModelKind::LarsenBorgnakkeVariableSoftSphere
        )
    }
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
    /// The serial LB steps of one molecule (species `m`, rotation sampler `rot_index`): its
    /// vibrational modes, then its rotation. Returns whether any energy moved.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn exchange(
        &self,
        table: &SpeciesTable,
        m: usize,
        rot_index: usize,
        omega_pq: f64,
        e_t: &mut f64,
        erot: &mut f64,
        vib: &mut [u16],
        rng: &mut Rng,
    ) -> bool {
        let mut changed = false;
        if let Some(v) = &self.vib {
            if !table.species[m].vib_theta.is_empty() {
                changed |= v.relax_molecule(m, omega_pq, e_t, vib, rng);
            }
        }
        changed |=
            larsen_borgnakke::relax_rotation(&self.rot[rot_index], self.inv_z_rot, e_t, erot, rng);
        changed
    }
}

/// A binary collision model built for a species table.
#[derive(Clone, Debug)]
pub struct CollisionModel {
    pub kind: ModelKind,
    /// Reference temperature of the cross-section, K.
    pub t_ref: f64,
    n_species: usize,
    /// `pairs[p * n + q]`.
    pairs: Vec<PairConstants>,
    internal: Option<InternalExchange>,
}

impl CollisionModel {
    /// Read `BinaryCollisionModel` and its coefficients from `dsmc_properties`.
    pub fn from_dict(dsmc_properties: &Dict, species: &SpeciesTable) -> Result<CollisionModel> {
        let v = dsmc_properties.value("BinaryCollisionModel")?;
        let name = v
            .as_word()
            .map_err(|e| e.with_key("BinaryCollisionModel"))?;
        let kind = ModelKind::from_name(name).ok_or_else(|| {
            FoamError::at_key(
                &v.loc,
                "BinaryCollisionModel",
                format!(
                    "unknown model '{name}'; valid models: {}",
                    ModelKind::NAMES.join(", ")
                ),
            )
        })?;
        let n = species.len();
        if kind == ModelKind::None {
            return Ok(CollisionModel {
                kind,
                t_ref: 0.0,
                n_species: n,
                pairs: Vec::new(),
                internal: None,
            });
        }
        let coeffs_name = format!("{}Coeffs", kind.name());
        let coeffs = dsmc_properties.sub_dict(&coeffs_name)?;
        let t_ref: f64 = coeffs.lookup("Tref")?;
        if !(t_ref > 0.0 && t_ref.is_finite()) {
            return Err(FoamError::at_key(
                &coeffs.value("Tref")?.loc,
                "Tref",
                format!("must be a positive temperature (K), found {t_ref}"),
            ));
        }
        if kind.soft() {
            for s in &species.species {
                if s.alpha.is_none() {
                    return Err(FoamError::at_key(
                        &species_loc(dsmc_properties, &s.name),
                        "alpha",
                        format!(
                            "species '{}' needs the VSS scattering exponent 'alpha' for {} \
                             (1 = VHS; argon 1.40, N2 1.36: Bird 1994 table A1)",
                            s.name,
                            kind.name()
                        ),
                    ));
                }
            }
        }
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
        let internal = if kind.larsen_borgnakke() {
            let z: f64 = coeffs.lookup("relaxationCollisionNumber")?;
            if !(z >= 1.0 && z.is_finite()) {
                return Err(FoamError::at_key(
                    &coeffs.value("relaxationCollisionNumber")?.loc,
                    "relaxationCollisionNumber",
                    format!("must be at least 1 (a probability 1/Z per collision), found {z}"),
                ));
            }
            let mut rot = Vec::with_capacity(n * n);
            for (ip, p) in species.species.iter().enumerate() {
                for iq in 0..n {
                    rot.push(RotSampler::new(p, pairs[ip * n + iq].omega));
                }
            }
            let vib = if species.vib_stride > 0 {
                Some(Self::read_vibration(coeffs, dsmc_properties, species)?)
            } else {
                None
            };
            Some(InternalExchange {
                inv_z_rot: 1.0 / z,
                rot,
                vib,
            })
        } else {
            None
        };
        Ok(CollisionModel {
            kind,
            t_ref,
            n_species: n,
            pairs,
            internal,
        })
    }

    fn read_vibration(coeffs: &Dict, props: &Dict, species: &SpeciesTable) -> Result<Vibration> {
        let which = coeffs.lookup_choice("vibrationalRelaxation", &["constant", "Bird2010"])?;
        let model = if which == "constant" {
            let z: f64 = coeffs.lookup("vibrationalRelaxationCollisionNumber")?;
            if !(z >= 1.0 && z.is_finite()) {
                return Err(FoamError::at_key(
                    &coeffs.value("vibrationalRelaxationCollisionNumber")?.loc,
                    "vibrationalRelaxationCollisionNumber",
                    format!("must be at least 1, found {z}"),
                ));
            }
            ZvModel::Constant { inv_zv: 1.0 / z }
        } else {
            for s in &species.species {
                if s.vib_modes() == 0 {
                    continue;
                }
                let loc = species_loc(props, &s.name);
                if s.theta_d.is_none() {
                    return Err(FoamError::at_key(
                        &loc,
                        "dissociationTemperature",
                        format!(
                            "species '{}' needs 'dissociationTemperature' (K) for vibrationalRelaxation Bird2010",
                            s.name
                        ),
                    ));
                }
                if s.zv_bird.is_empty() {
                    return Err(FoamError::at_key(
                        &loc,
                        "Zref",
                        format!(
                            "species '{}' needs 'Zref' and 'TrefZv' (one per vibrational mode) for vibrationalRelaxation Bird2010",
                            s.name
                        ),
                    ));
                }
            }
            ZvModel::Bird2010
        };
        Ok(Vibration::new(model, &species.species))
    }

    /// No collisions at all (`BinaryCollisionModel none`).
    pub fn is_none(&self) -> bool {
        self.kind == ModelKind::None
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
    pub fn collide_pair(&self, table: &SpeciesTable, p: Molecule, q: Molecule, rng: &mut Rng) {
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
            let mut e_t = 0.5 * pc.m_r * g2;
            let mut changed = false;
            let n = self.n_species;
            let (sp, sq) = (p.species, q.species);
            changed |= ie.exchange(
                table,
                sp,
                n * sp + sq,
                pc.omega,
                &mut e_t,
                p.erot,
                p.vib,
                rng,
            );
            changed |= ie.exchange(
                table,
                sq,
                n * sq + sp,
                pc.omega,
                &mut e_t,
                q.erot,
                q.vib,
                rng,
            );
            if changed {
                speed = (2.0 * e_t / pc.m_r).sqrt();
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
        let mut out = vec![format!("binary collisions: {}", self.kind.name())];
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

/// Where a species' properties start (for errors about a missing keyword), else the file.
fn species_loc(props: &Dict, name: &str) -> crate::foam::error::Loc {
    props
        .get("moleculeProperties")
        .and_then(|e| e.as_dict())
        .and_then(|d| d.get(name))
        .and_then(|e| e.as_dict())
        .map(|d| d.loc.clone())
        .unwrap_or_else(|| props.loc.clone())
}
