//! The species and collision models the gas engine uses, behind one name.
//!
//! The species table (`typeIdList`, `moleculeProperties`) and the binary collision models belong to
//! `src/dsmc/species.rs` and `src/dsmc/collision/` (the `collide` work). Until they are merged this
//! module holds a stand-in with the same interface: the species table as dsmcFoam reads it, the
//! equipartition sampling of internal energy dsmcFoam uses (`DSMCCloud::equipartitionInternalEnergy`),
//! and only the `none` collision model; any other model name is refused with the list of what is
//! available in this build. The rest of the engine uses only the names re-exported here, so the
//! switch to the real models is this one file.

use crate::foam::dict::Dict;
use crate::foam::error::{FoamError, Result};
use crate::foam::mesh_io::Vec3;
use crate::rng::Rng;
use rand::Rng as _;

/// Boltzmann constant, J/K (CODATA 2018, exact).
pub const KB: f64 = 1.380_649e-23;

/// One molecular species.
#[derive(Clone, Debug)]
pub struct Species {
    pub name: String,
    /// kg
    pub mass: f64,
    /// VHS reference diameter, m.
    pub d_ref: f64,
    /// VHS viscosity index.
    pub omega: f64,
    /// Rotational degrees of freedom (dsmcFoam's `internalDegreesOfFreedom`).
    pub rot_dof: f64,
    /// Characteristic vibrational temperatures of the modes, K.
    pub vib_theta: Vec<f64>,
}

impl Species {
    /// Rotational energy in equilibrium at `t`: Gamma(rot_dof/2, kT), sampled as dsmcFoam does
    /// (exponential for two degrees of freedom, acceptance-rejection otherwise).
    pub fn sample_rotational_energy(&self, t: f64, rng: &mut Rng) -> f64 {
        let idof = self.rot_dof;
        if idof < 1e-15 {
            return 0.0;
        }
        if (idof - 2.0).abs() < 1e-15 {
            return -(1.0 - rng.gen::<f64>()).ln() * KB * t;
        }
        let a = 0.5 * idof - 1.0;
        loop {
            let r = 10.0 * rng.gen::<f64>();
            let p = (r / a).powf(a) * (a - r).exp();
            if p >= rng.gen::<f64>() {
                return r * KB * t;
            }
        }
    }
    /// Vibrational levels in equilibrium at `t` (Boltzmann, harmonic ladder per mode).
    pub fn sample_vibrational_levels(&self, t: f64, rng: &mut Rng, out: &mut [u16]) {
        for (o, th) in out.iter_mut().zip(&self.vib_theta) {
            let u: f64 = 1.0 - rng.gen::<f64>();
            *o = (-u.ln() * t / th).floor().min(u16::MAX as f64) as u16;
        }
    }
    /// Vibrational energy of the given levels, J.
    pub fn vibrational_energy(&self, levels: &[u16]) -> f64 {
        levels
            .iter()
            .zip(&self.vib_theta)
            .map(|(&i, th)| i as f64 * KB * th)
            .sum()
    }
    /// Internal degrees of freedom (rotational; vibration is counted from the level statistics).
    pub fn internal_dof(&self) -> f64 {
        self.rot_dof
    }
}

/// The species of a case: `typeIdList` and `moleculeProperties` of constant/dsmcProperties.
#[derive(Clone, Debug)]
pub struct SpeciesTable {
    pub species: Vec<Species>,
    /// Vibrational levels stored per particle (the largest number of modes of any species).
    pub vib_stride: usize,
}

impl SpeciesTable {
    pub fn from_dict(d: &Dict) -> Result<SpeciesTable> {
        let ids = d.value("typeIdList")?;
        let list = ids.as_list().map_err(|e| e.with_key("typeIdList"))?;
        if list.is_empty() {
            return Err(FoamError::at_key(
                &ids.loc,
                "typeIdList",
                "the list of species is empty",
            ));
        }
        let props = d.sub_dict("moleculeProperties")?;
        let mut species = Vec::new();
        for v in list.iter() {
            let name = v.as_word().map_err(|e| e.with_key("typeIdList"))?;
            let Some(p) = props.get(name) else {
                return Err(FoamError::at_key(
                    &v.loc,
                    "typeIdList",
                    format!(
                        "species '{name}' has no entry in moleculeProperties (found: {})",
                        props.keys().collect::<Vec<_>>().join(", ")
                    ),
                ));
            };
            let p = props.sub_dict(&p.key)?;
            let mass: f64 = p.lookup("mass")?;
            let d_ref: f64 = p.lookup("diameter")?;
            let rot_dof: f64 = p.lookup::<f64>("internalDegreesOfFreedom")?;
            let omega: f64 = p.lookup("omega")?;
            for (k, x, ok) in [
                ("mass", mass, mass > 0.0),
                ("diameter", d_ref, d_ref > 0.0),
                ("internalDegreesOfFreedom", rot_dof, rot_dof >= 0.0),
                ("omega", omega, omega > 0.0),
            ] {
                if !ok || !x.is_finite() {
                    let loc = &p.entry(k)?.key_loc;
                    return Err(FoamError::at_key(
                        loc,
                        k,
                        format!("species '{name}': {k} {x} must be positive"),
                    ));
                }
            }
            species.push(Species {
                name: name.to_string(),
                mass,
                d_ref,
                omega,
                rot_dof,
                vib_theta: Vec::new(),
            });
        }
        let vib_stride = species.iter().map(|s| s.vib_theta.len()).max().unwrap_or(0);
        Ok(SpeciesTable {
            species,
            vib_stride,
        })
    }

    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.species.iter().position(|s| s.name == name)
    }
}

/// The particles of one cell, as the collision models see them.
pub struct CellParticles<'a> {
    pub position: &'a [Vec3],
    pub velocity: &'a mut [Vec3],
    pub erot: &'a mut [f64],
    pub vib: &'a mut [u16],
    pub vib_stride: usize,
    pub species: &'a [u16],
    pub cell_centre: Vec3,
}

/// The per-cell state of NTC collision selection.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CellCollisionState {
    /// Maximum of sigma_T c_r, m^3/s.
    pub sigma_tc_r_max: f64,
    /// Fractional pair count carried to the next step.
    pub remainder: f64,
}

/// The binary collision model (`BinaryCollisionModel`).
#[derive(Clone, Debug)]
pub enum CollisionModel {
    None,
}

/// The collision models of this build.
pub const COLLISION_MODELS: &[&str] = &["none"];

impl CollisionModel {
    pub fn from_dict(d: &Dict, _species: &SpeciesTable) -> Result<CollisionModel> {
        let v = d.value("BinaryCollisionModel")?;
        let w = v
            .as_word()
            .map_err(|e| e.with_key("BinaryCollisionModel"))?;
        match w {
            "none" => Ok(CollisionModel::None),
            "VariableHardSphere" | "LarsenBorgnakkeVariableHardSphere" => Err(FoamError::at_key(
                &v.loc,
                "BinaryCollisionModel",
                format!(
                    "'{w}' is not available in this build (the collision models are not \
                         merged yet); valid choices: {}",
                    COLLISION_MODELS.join(", ")
                ),
            )),
            _ => Err(FoamError::at_key(
                &v.loc,
                "BinaryCollisionModel",
                format!(
                    "unknown choice '{w}'; valid choices: {}",
                    COLLISION_MODELS.join(", ")
                ),
            )),
        }
    }

    pub fn name(&self) -> &'static str {
        "none"
    }

    /// Collide the particles of one cell (NTC); returns the number of collisions.
    pub fn collide_cell(
        &self,
        _species: &SpeciesTable,
        _cell: CellParticles,
        _weight_over_volume: f64,
        _dt: f64,
        _state: &mut CellCollisionState,
        _rng: &mut Rng,
    ) -> u64 {
        0
    }
}
