//! The scene: the mesh and the engines (phases) a case switches on, built once from the case.
//!
//! A phase is the gas (DSMC, `src/dsmc/`) or the solid cloud (`src/solid/`). Each module offers a
//! `build` function that looks at the case and returns `None` when the case does not use it (no
//! `constant/dsmcProperties`: no gas), so a scene holds only what it needs and the time loop
//! (`src/run.rs`) asks the scene, never flags. Coupling between phases goes through
//! [`Phase::as_any_mut`] (the solid phase finds the gas phase by type).

use crate::foam::case::{RunTime, TimeWriter, WriteOptions};
use crate::foam::error::FoamError;
use crate::mesh::track::TrackMesh;
use std::any::Any;
use std::sync::Arc;
use std::time::Duration;

/// Errors while running: case errors, and numerical failures caught by the watchdog.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Foam(#[from] FoamError),
    #[error("{0}")]
    Track(#[from] crate::mesh::track::TrackError),
    /// The watchdog: a NaN/inf, a particle outside its cell, an exploding pair count...
    #[error(
        "{phase} phase stopped at time {time} (step {step}): {message}\n  likely cause: {cause}\n  \
         the last complete time directory is left untouched"
    )]
    Watchdog {
        phase: &'static str,
        time: f64,
        step: u64,
        message: String,
        cause: String,
    },
    #[error("{0}")]
    Other(String),
}

pub type RunResult<T> = std::result::Result<T, RunError>;

/// What a phase needs to advance one step.
#[derive(Clone, Copy, Debug)]
pub struct StepContext {
    /// Run seed (controlDict or phase dictionary), the root of every random stream (`crate::rng`).
    pub seed: u64,
    /// Index of the step being taken (the time index after the step).
    pub step: u64,
    /// Time at the start of the step, s.
    pub time: f64,
    /// Time step, s.
    pub dt: f64,
}

/// Where and how a phase writes its part of a time directory.
pub struct WriteContext<'a> {
    pub writer: &'a TimeWriter,
    pub options: WriteOptions,
    pub run_time: &'a RunTime,
}

/// One engine of the scene.
pub trait Phase: Send + Any {
    /// "gas", "solid": used in the log and in watchdog messages.
    fn name(&self) -> &'static str;
    /// Particles (gas simulators or parcels) now in the phase.
    fn particle_count(&self) -> usize;
    /// Advance one step. `others` are the other phases of the scene (for coupling).
    fn step(&mut self, ctx: &StepContext, others: &mut [Box<dyn Phase>]) -> RunResult<()>;
    /// Write the phase's fields, clouds and restart state into the time directory being written.
    fn write(&mut self, ctx: &WriteContext) -> RunResult<()>;
    /// Lines for `rarefoam check` and for the start of the log: models switched on, quality
    /// estimates, warnings.
    fn report(&self) -> Vec<String>;
    /// Wall time spent in each named part of the step since the start of the run.
    fn timings(&self) -> Vec<(&'static str, Duration)>;
    fn as_any(&self) -> &dyn Any;
    fn as_any_mut(&mut self) -> &mut dyn Any;
}

/// The mesh and the phases of a case.
pub struct Scene {
    pub mesh: Arc<TrackMesh>,
    pub phases: Vec<Box<dyn Phase>>,
}

/// Read constant/polyMesh of a case and prepare it for tracking; with
/// `constant/axisymmetricProperties` the mesh is switched to the 2-D axisymmetric mode with radial
/// weighting ([`read_axisymmetric`]), shared by every phase.
pub fn read_mesh(case: &crate::foam::case::Case) -> RunResult<TrackMesh> {
    let pm = crate::foam::mesh_io::PolyMesh::read(&case.poly_mesh_dir())?;
    let mut mesh = TrackMesh::new(pm)?;
    if let Some((rw, loc)) = read_axisymmetric(case)? {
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

/// The case's axisymmetric settings, `constant/axisymmetricProperties` (the dsmcFoam+ keywords):
///
/// ```text
/// radialExtent             0.065;  // m: the radius r_max at which the weight is 1 + factor
/// maxRadialWeightingFactor 100;    // cell weight 1 + factor r_cell / radialExtent (0: none)
/// ```
///
/// Its presence switches the 2-D axisymmetric mode on for every phase (x axis, y radius, one cell
/// thick in z with empty front and back). `None` without the file. Wedge meshes need no file:
/// they are axisymmetric by their geometry.
pub fn read_axisymmetric(
    case: &crate::foam::case::Case,
) -> RunResult<
    Option<(
        crate::mesh::axisym::RadialWeighting,
        crate::foam::error::Loc,
    )>,
> {
    let path = case.constant_dir().join("axisymmetricProperties");
    if !path.exists() && !path.with_extension("gz").exists() {
        return Ok(None);
    }
    let d = crate::foam::dict::Dict::read(&path)?;
    let r_max = d.lookup_positive(
        "radialExtent",
        "radialExtent (the radius of weight 1 + factor)",
    )?;
    let max_factor =
        d.lookup_non_negative("maxRadialWeightingFactor", "maxRadialWeightingFactor")?;
    Ok(Some((
        crate::mesh::axisym::RadialWeighting { max_factor, r_max },
        d.value("radialExtent")?.loc.clone(),
    )))
}

/// An engine's constructor: `None` when the case does not use the engine.
pub type PhaseBuilder =
    fn(&crate::foam::case::Case, &Arc<TrackMesh>, &RunTime) -> RunResult<Option<Box<dyn Phase>>>;

/// Every engine, in the order they step: (name for the log, builder).
pub fn engines() -> Vec<(&'static str, PhaseBuilder)> {
    vec![
        ("gas (DSMC)", crate::dsmc::build as PhaseBuilder),
        (
            "solid (Lagrangian parcels)",
            crate::solid::build as PhaseBuilder,
        ),
    ]
}

impl Scene {
    /// Read the mesh and build every engine the case switches on, from the start time of
    /// `run_time`.
    pub fn build(case: &crate::foam::case::Case, run_time: &RunTime) -> RunResult<Scene> {
        let mesh = Arc::new(read_mesh(case)?);
        let mut phases = Vec::new();
        for (_, build) in engines() {
            if let Some(p) = build(case, &mesh, run_time)? {
                phases.push(p);
            }
        }
        Ok(Scene { mesh, phases })
    }

    /// Particles of every phase.
    pub fn particle_count(&self) -> usize {
        self.phases.iter().map(|p| p.particle_count()).sum()
    }

    /// Advance every phase by one step, in order; each sees the others for coupling.
    pub fn step(&mut self, ctx: &StepContext) -> RunResult<()> {
        for i in 0..self.phases.len() {
            let mut p = self.phases.remove(i);
            let r = p.step(ctx, &mut self.phases);
            self.phases.insert(i, p);
            r?;
        }
        Ok(())
    }
}
