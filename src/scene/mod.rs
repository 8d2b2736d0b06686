//! The scene: the mesh and the engines a case switches on, built once from the case, and the
//! time step that runs them.
//!
//! A scene holds, each optional: the gas (DSMC, `src/dsmc/`), the solid cloud (`src/solid/`) and
//! the gas-parcel coupling (`src/coupling/`, present when the cloud asks for
//! `freeMolecularDrag`). What a case does not use is never built: no `constant/dsmcProperties`,
//! no gas; no `constant/kinematicCloudProperties`, no cloud. One step runs the stages of
//! [`STEP`] in order, each timed by the scene's [`Timer`]:
//!
//! ```text
//! gas:      inflow -> gas move -> sort -> gas collide (+ sample per cell) -> gas sample
//! coupling:                                              exchange (gas <-> parcels)
//! solid:    inject -----------------------------------> | -> solid move -> mppic -> solid collide -> check
//! ```
//!
//! A stage whose engine or model the scene lacks is skipped ([`Scene::runs`]).

pub mod timer;

pub use crate::context::{RunError, RunResult, StepContext, WriteContext};
pub use timer::{Stage, Timer};

use crate::coupling::Coupling;
use crate::dsmc::gas::Gas;
use crate::foam::case::{Case, RunTime};
use crate::foam::error::FoamError;
use crate::mesh::track::TrackMesh;
use crate::solid::io::CouplingCells;
use crate::solid::SolidCloud;
use std::sync::Arc;

/// The stages of one time step, in order.
pub const STEP: [Stage; 11] = [
    Stage::Inflow,
    Stage::GasMove,
    Stage::Sort,
    Stage::GasCollide,
    Stage::GasSample,
    Stage::Inject,
    Stage::Coupling,
    Stage::SolidMove,
    Stage::Mppic,
    Stage::SolidCollide,
    Stage::Check,
];

/// The mesh and the engines of a case.
pub struct Scene {
    pub mesh: Arc<TrackMesh>,
    pub gas: Option<Gas>,
    /// The gas was built as dsmcInitialise would make it (`rarefoam check` before the case is
    /// initialised): not a state to run.
    pub gas_preview: bool,
    pub cloud: Option<SolidCloud>,
    pub coupling: Option<Coupling>,
    pub timer: Timer,
}

/// Read constant/polyMesh of a case and prepare it for tracking; with
/// `constant/axisymmetricProperties` the mesh is switched to the 2-D axisymmetric mode with radial
/// weighting (`crate::config::axisym`), shared by every phase.
pub fn read_mesh(case: &Case) -> RunResult<TrackMesh> {
    let pm = crate::foam::mesh_io::PolyMesh::read(&case.poly_mesh_dir())?;
    let mut mesh = TrackMesh::new(pm)?;
    if let Some((rw, loc)) = crate::config::axisym::read(case)? {
        let at = |e: crate::mesh::track::TrackError| {
            RunError::Foam(FoamError::at(
                &loc,
                format!("constant/axisymmetricProperties switches on the axisymmetric mode: {e}"),
            ))
        };
        mesh.set_axisymmetric().map_err(at)?;
        mesh.set_radial_weighting(rw).map_err(at)?;
    }
    Ok(mesh)
}

/// How the gas of a scene is made.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GasStart {
    /// From the start time directory (restart state, or dsmcInitialise's output).
    StartTime,
    /// As dsmcInitialise would make it, in memory, when the start time has not been filled
    /// yet (`rarefoam check` before `dsmcInitialise`).
    PreviewIfUninitialised,
}

impl Scene {
    /// Read the mesh and build every engine the case switches on, from the start time of
    /// `run_time`.
    pub fn build(case: &Case, run_time: &RunTime) -> RunResult<Scene> {
        Scene::build_with(case, run_time, GasStart::StartTime)
    }

    /// As [`Scene::build`], the gas made as `start` says.
    pub fn build_with(case: &Case, run_time: &RunTime, start: GasStart) -> RunResult<Scene> {
        let mesh = Arc::new(read_mesh(case)?);
        let preview = start == GasStart::PreviewIfUninitialised
            && crate::dsmc::needs_initialise(case, run_time);
        let gas = if preview {
            crate::dsmc::build_preview(case, &mesh, run_time)?
        } else {
            crate::dsmc::build_gas(case, &mesh, run_time)?
        };
        let (cloud, majorants) = match crate::solid::build(case, &mesh, run_time)? {
            Some((c, m)) => (Some(c), m),
            None => (None, None),
        };
        let coupling = match &cloud {
            Some(c) if c.config.active => coupling_for(c, gas.is_some(), majorants)?,
            _ => None,
        };
        Ok(Scene {
            mesh,
            gas,
            gas_preview: preview,
            cloud,
            coupling,
            timer: Timer::default(),
        })
    }

    /// A scene of a cloud alone (tests, benches, verification).
    pub fn with_cloud(cloud: SolidCloud) -> Scene {
        Scene {
            mesh: cloud.mesh.clone(),
            gas: None,
            gas_preview: false,
            cloud: Some(cloud),
            coupling: None,
            timer: Timer::default(),
        }
    }

    /// Whether the scene has any engine.
    pub fn is_empty(&self) -> bool {
        self.gas.is_none() && self.cloud.is_none()
    }

    /// Particles of every phase.
    pub fn particle_count(&self) -> usize {
        self.gas.as_ref().map_or(0, |g| g.len())
            + self.cloud.as_ref().map_or(0, |c| c.particle_count())
    }

    /// (phase name, particles) of each engine, for the progress line.
    pub fn counts(&self) -> Vec<(&'static str, usize)> {
        let mut v = Vec::new();
        if let Some(g) = &self.gas {
            v.push(("gas", g.len()));
        }
        if let Some(c) = &self.cloud {
            v.push(("solid", c.particle_count()));
        }
        v
    }

    /// The active cloud, if any (an inactive cloud, `solution { active false; }`, only writes).
    fn active_cloud(&self) -> Option<&SolidCloud> {
        self.cloud.as_ref().filter(|c| c.config.active)
    }

    /// Whether stage `s` runs in this scene: its engine exists and its model is switched on.
    pub fn runs(&self, s: Stage) -> bool {
        let cloud = self.active_cloud();
        match s {
            Stage::Inflow | Stage::GasMove | Stage::Sort | Stage::GasCollide | Stage::GasSample => {
                self.gas.is_some()
            }
            Stage::Coupling => self.coupling.is_some() && self.gas.is_some() && cloud.is_some(),
            Stage::Inject | Stage::SolidMove | Stage::Check => cloud.is_some(),
            Stage::Mppic => cloud.is_some_and(|c| c.mppic.is_some()),
            Stage::SolidCollide => cloud.is_some_and(|c| c.config.collisions.is_some()),
            Stage::Write => true,
        }
    }

    /// The stages of [`STEP`] this scene runs, for the log.
    pub fn stages(&self) -> Vec<Stage> {
        STEP.into_iter().filter(|s| self.runs(*s)).collect()
    }

    /// Advance every engine by one step: the stages of [`STEP`] that the scene runs, in order.
    pub fn step(&mut self, ctx: &StepContext) -> RunResult<()> {
        for s in STEP {
            if self.runs(s) {
                self.run_stage(s, ctx)?;
            }
        }
        Ok(())
    }

    /// The stages of [`STEP`] before `stop` (a test or a verification case that looks at the
    /// state in the middle of a step); [`Scene::step_from`] runs the rest.
    pub fn step_until(&mut self, stop: Stage, ctx: &StepContext) -> RunResult<()> {
        for s in STEP.into_iter().take_while(|s| *s != stop) {
            if self.runs(s) {
                self.run_stage(s, ctx)?;
            }
        }
        Ok(())
    }

    /// The stages of [`STEP`] from `start` on.
    pub fn step_from(&mut self, start: Stage, ctx: &StepContext) -> RunResult<()> {
        for s in STEP.into_iter().skip_while(|s| *s != start) {
            if self.runs(s) {
                self.run_stage(s, ctx)?;
            }
        }
        Ok(())
    }

    /// Run one stage of the step (timed). A stage whose engine is absent does nothing.
    pub fn run_stage(&mut self, s: Stage, ctx: &StepContext) -> RunResult<()> {
        let Scene {
            gas,
            cloud,
            coupling,
            timer,
            ..
        } = self;
        let gas = gas.as_mut();
        let cloud = cloud.as_mut();
        timer.time(s, || match s {
            Stage::Inflow => gas.map_or(Ok(()), |g| g.inflow(ctx)),
            Stage::GasMove => gas.map_or(Ok(()), |g| g.move_particles(ctx)),
            Stage::Sort => {
                if let Some(g) = gas {
                    g.sort();
                }
                Ok(())
            }
            Stage::GasCollide => gas.map_or(Ok(()), |g| g.collide(ctx)),
            Stage::GasSample => gas.map_or(Ok(()), |g| g.sample(ctx)),
            Stage::Inject => cloud.map_or(Ok(()), |c| c.inject_due(ctx)),
            Stage::Coupling => match (coupling.as_mut(), gas, cloud) {
                (Some(k), Some(g), Some(c)) => k.exchange(g, c, ctx),
                _ => Ok(()),
            },
            Stage::SolidMove => cloud.map_or(Ok(()), |c| c.move_parcels(ctx)),
            Stage::Mppic => cloud.map_or(Ok(()), |c| c.mppic(ctx)),
            Stage::SolidCollide => cloud.map_or(Ok(()), |c| c.collide(ctx)),
            Stage::Check => cloud.map_or(Ok(()), |c| c.watchdog(ctx)),
            Stage::Write => Ok(()),
        })
    }

    /// Write every engine's part of the time directory being written (timed as
    /// [`Stage::Write`]).
    pub fn write(&mut self, ctx: &WriteContext) -> RunResult<()> {
        let Scene {
            gas,
            cloud,
            coupling,
            timer,
            ..
        } = self;
        timer.time(Stage::Write, || {
            if let Some(g) = gas {
                g.write(ctx)?;
            }
            if let Some(c) = cloud {
                let cells =
                    coupling
                        .as_ref()
                        .map_or_else(CouplingCells::default, |k| CouplingCells {
                            kn: &k.kn_cell,
                            gas_sigma_cr_max: &k.gas_sigma_cr_max,
                        });
                c.write(cells, ctx)?;
            }
            Ok(())
        })
    }

    /// The engines' lines for `rarefoam check` and the start of the log.
    pub fn report(&self) -> Vec<String> {
        let mut out = Vec::new();
        if let Some(g) = &self.gas {
            out.extend(g.report(self.gas_preview));
        }
        if let Some(c) = &self.cloud {
            out.extend(c.report());
        }
        out
    }

    /// Names of the engines, for `rarefoam check`.
    pub fn engine_names(&self) -> Vec<&'static str> {
        self.counts().into_iter().map(|(n, _)| n).collect()
    }
}

/// The coupling of an active cloud: `None` without `freeMolecularDrag`; an error when the
/// cloud asks for it and the case has no gas.
fn coupling_for(
    cloud: &SolidCloud,
    has_gas: bool,
    majorants: Option<Vec<f64>>,
) -> RunResult<Option<Coupling>> {
    let Some(mut k) = Coupling::new(&cloud.config) else {
        return Ok(None);
    };
    if !has_gas {
        let loc = cloud.config.drag.as_ref().map(|d| &d.key);
        let message = "freeMolecularDrag needs the DSMC gas phase (constant/dsmcProperties); this \
                       case has none: remove freeMolecularDrag to run the cloud without gas";
        return Err(match loc {
            Some(loc) => FoamError::at_key(loc, "freeMolecularDrag", message),
            None => FoamError::file(&cloud.config.path, message),
        }
        .into());
    }
    if let Some(m) = majorants {
        k.gas_sigma_cr_max = m;
    }
    Ok(Some(k))
}
