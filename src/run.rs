//! The time loop of `rarefoam run`, and `rarefoam check`.
//!
//! As OpenFOAM's solvers: open the case, start at `startFrom`, build the scene (mesh and
//! engines) from the start time, then for every step: re-read system/controlDict when
//! `runTimeModifiable` and it changed, step every phase, advance the time (`writeControl`,
//! `stopAt`), and at a write time write every phase and `uniform/time` into one time directory
//! that appears atomically, then purge per `purgeWrite`. SIGINT or SIGTERM finishes the step,
//! writes the current time and ends the run normally (`stopAt writeNow`).
//!
//! The run seed is the optional `seed` keyword of system/controlDict (an integer, default 1):
//! the root of every random stream (`crate::rng`), not a physical parameter; the same case and
//! seed give the same result for any number of threads.

use crate::context::{RunError, RunResult, StepContext, WriteContext};
use crate::foam::case::{write_time_dict, Case, RunTime, StopAt, TimeWriter};
use crate::foam::error::FoamError;
use crate::function_objects::FunctionObjects;
use crate::scene::{GasStart, Scene};
use std::io::Write;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Options of a run.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Threads (None: rayon's default, which honours RAYON_NUM_THREADS).
    pub threads: Option<usize>,
    /// Print no progress lines (tests).
    pub quiet: bool,
}

/// What a run did.
#[derive(Clone, Debug, Default)]
pub struct RunSummary {
    pub steps: u64,
    pub particle_steps: f64,
    pub wall: Duration,
    pub end_time: f64,
    pub written: Vec<String>,
    pub stopped_by_signal: bool,
}

/// A thread pool of `threads` threads (rayon's default size when None).
pub fn pool(threads: Option<usize>) -> RunResult<rayon::ThreadPool> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        if n == 0 {
            return Err(RunError::Other("--threads must be at least 1".into()));
        }
        b = b.num_threads(n);
    }
    b.build()
        .map_err(|e| RunError::Other(format!("cannot start the thread pool: {e}")))
}

fn fmt_duration(s: f64) -> String {
    if !s.is_finite() {
        return "?".into();
    }
    let s = s.max(0.0);
    if s < 60.0 {
        format!("{s:.1}s")
    } else if s < 3600.0 {
        format!("{}m{:02}s", (s / 60.0) as u64, (s % 60.0) as u64)
    } else {
        format!(
            "{}h{:02}m",
            (s / 3600.0) as u64,
            ((s % 3600.0) / 60.0) as u64
        )
    }
}

/// Write the current time of `rt`: every phase, then `uniform/time`, committed at once; then
/// purge per `purgeWrite`.
pub fn write_now(case: &Case, rt: &mut RunTime, scene: &mut Scene) -> RunResult<String> {
    let opts = case.control.write_options();
    let w = TimeWriter::begin(case.root(), rt.name())?;
    scene.write(&WriteContext {
        writer: &w,
        options: opts,
        run_time: rt,
    })?;
    write_time_dict(&w, rt, opts.precision)?;
    w.commit()?;
    let name = rt.name().to_string();
    for old in rt.record_write() {
        if old != name {
            case.remove_time(&old)?;
        }
    }
    Ok(name)
}

/// Run the case at `dir`; progress goes to `log`.
pub fn run_case(
    dir: &Path,
    opts: &RunOptions,
    log: &mut (dyn Write + Send),
) -> RunResult<RunSummary> {
    run_case_with_hook(dir, opts, log, None)
}

/// Called after every step with the scene and the index of the step just taken, before the
/// write check.
pub type StepHook = fn(&mut Scene, u64);

/// [`run_case`] with a hook after every step: fault injection for the watchdog tests
/// (tests/run_watchdog.rs corrupts a particle mid-run and checks that the next step stops the run
/// and leaves the last complete time directory as it was). Not reachable from the command line.
pub fn run_case_with_hook(
    dir: &Path,
    opts: &RunOptions,
    log: &mut (dyn Write + Send),
    hook: Option<StepHook>,
) -> RunResult<RunSummary> {
    let pool = pool(opts.threads)?;
    pool.install(|| run_in_pool(dir, opts, log, hook))
}

fn run_in_pool(
    dir: &Path,
    opts: &RunOptions,
    log: &mut (dyn Write + Send),
    hook: Option<StepHook>,
) -> RunResult<RunSummary> {
    let start_wall = Instant::now();
    let mut case = Case::open(dir)?;
    let mut rt = RunTime::start(&case)?;
    for w in rt.take_warnings() {
        let _ = writeln!(log, "warning: {w}");
    }
    let mut scene = Scene::build(&case, &rt)?;
    if scene.is_empty() {
        return Err(RunError::Foam(FoamError::file(
            case.constant_dir(),
            "no engine is switched on: the case needs constant/dsmcProperties (gas) or \
             constant/kinematicCloudProperties (solid)",
        )));
    }
    let (mut functions, fo_warnings) = FunctionObjects::build(&case, &rt, &scene)?;
    log_start(log, dir, &case, &rt, &scene);
    for l in functions.report() {
        let _ = writeln!(log, "  {l}");
    }
    for w in fo_warnings {
        let _ = writeln!(log, "warning: {w}");
    }
    let stop = Arc::new(AtomicBool::new(false));
    let sig_ids: Vec<_> = [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM]
        .into_iter()
        .filter_map(|s| signal_hook::flag::register(s, stop.clone()).ok())
        .collect();
    let mut summary = RunSummary::default();
    let mut progress = Progress::new(opts.quiet, start_wall);
    let mut run = Run {
        case: &mut case,
        rt: &mut rt,
        scene: &mut scene,
        summary: &mut summary,
        functions: &mut functions,
        log,
    };
    let result = run.time_loop(&stop, hook, &mut progress);
    for id in sig_ids {
        signal_hook::low_level::unregister(id);
    }
    result?;
    summary.wall = start_wall.elapsed();
    summary.end_time = rt.value();
    log_end(
        log,
        &summary,
        progress.loop_start.elapsed().as_secs_f64(),
        &scene,
    );
    Ok(summary)
}

/// The run's first lines: the case, the time control, the geometry, the engines' reports and
/// the stages a step runs.
fn log_start(log: &mut (dyn Write + Send), dir: &Path, case: &Case, rt: &RunTime, scene: &Scene) {
    let _ = writeln!(
        log,
        "rarefoam run: case {}, start time {} (index {}), deltaT {:e}, endTime {:e}, seed {}, \
         {} threads",
        dir.display(),
        rt.name(),
        rt.index(),
        rt.delta_t(),
        rt.end_time(),
        case.control.seed,
        rayon::current_num_threads()
    );
    if let Some(g) = geometry_line(&scene.mesh) {
        let _ = writeln!(log, "  {g}");
    }
    for l in scene.report() {
        let _ = writeln!(log, "  {l}");
    }
    let stages: Vec<&str> = scene.stages().iter().map(|s| s.name()).collect();
    let _ = writeln!(log, "  stages of a step: {}", stages.join(", "));
}

/// The run's last lines: the rate, the time per stage, the coupling's totals.
fn log_end(log: &mut (dyn Write + Send), summary: &RunSummary, loop_wall: f64, scene: &Scene) {
    let rate = summary.particle_steps / loop_wall.max(1e-12);
    let _ = writeln!(
        log,
        "End: {} steps, {:.4e} particle-steps in {:.2} s: {:.3e} particle-steps/s ({:.3e} per \
         thread){}",
        summary.steps,
        summary.particle_steps,
        loop_wall,
        rate,
        rate / rayon::current_num_threads() as f64,
        if summary.stopped_by_signal {
            " (stopped by a signal; the current time was written)"
        } else {
            ""
        }
    );
    let _ = writeln!(log, "  time: {}", scene.timer.line());
    if let Some(m) = scene.cloud.as_ref().and_then(|c| c.mppic.as_ref()) {
        let parts: Vec<String> = m
            .timings()
            .iter()
            .map(|(n, d)| format!("{n} {:.2}s", d.as_secs_f64()))
            .collect();
        let _ = writeln!(log, "  of which mppic: {}", parts.join(", "));
    }
    if let (Some(k), Some(c)) = (&scene.coupling, &scene.cloud) {
        for l in k.report(&c.config.name) {
            let _ = writeln!(log, "  {l}");
        }
    }
}

/// What the time loop works on.
struct Run<'a> {
    case: &'a mut Case,
    rt: &'a mut RunTime,
    scene: &'a mut Scene,
    summary: &'a mut RunSummary,
    functions: &'a mut FunctionObjects,
    log: &'a mut (dyn Write + Send),
}

impl Run<'_> {
    /// Step until the run time says stop: re-read the controlDict when it changed, step the
    /// scene, advance the time, write at write times (and at once after a signal).
    fn time_loop(
        &mut self,
        stop: &AtomicBool,
        hook: Option<StepHook>,
        progress: &mut Progress,
    ) -> RunResult<()> {
        let seed = self.case.control.seed;
        while self.rt.running() {
            self.reread_control();
            let t_step = Instant::now();
            let ctx = StepContext {
                seed,
                step: (self.rt.index() + 1) as u64,
                time: self.rt.value(),
                dt: self.rt.delta_t(),
            };
            let n_before = self.scene.particle_count();
            self.scene.step(&ctx)?;
            if let Some(h) = hook {
                h(self.scene, ctx.step);
            }
            self.summary.particle_steps += n_before as f64;
            self.summary.steps += 1;
            if stop.load(Ordering::Relaxed) {
                self.summary.stopped_by_signal = true;
                self.rt.set_stop_at(StopAt::WriteNow);
            }
            self.rt.advance();
            for w in self.rt.take_warnings() {
                let _ = writeln!(self.log, "warning: {w}");
            }
            self.functions.after_step(self.scene, self.rt, ctx.dt)?;
            if self.rt.is_write_time() {
                let name = write_now(self.case, self.rt, self.scene)?;
                self.summary.written.push(name);
            }
            progress.after_step(t_step.elapsed(), self.rt, self.scene, self.log);
        }
        Ok(())
    }

    /// `runTimeModifiable`: the new controlDict's time control when it changed and reads; the
    /// old one, with a warning, when it does not read.
    fn reread_control(&mut self) {
        match self.case.reread_control_if_modified() {
            Ok(true) => {
                self.rt.apply_control(&self.case.control);
                let _ = writeln!(self.log, "re-read system/controlDict");
            }
            Ok(false) => {}
            Err(e) => {
                let _ = writeln!(
                    self.log,
                    "warning: system/controlDict changed but cannot be read; the old settings \
                     stay: {e}"
                );
            }
        }
    }
}

/// The progress report: every 2 s of wall time, at write times and at the end. It is framed by
/// OpenFOAM's two lines, `Time = <t>` and `ExecutionTime = <cpu> s  ClockTime = <wall> s`, so
/// that PyFoam, foamLog and other readers of OpenFOAM logs follow a run as they follow
/// dsmcFoam's (which prints them every step; we print them with the report only, so that a run
/// of 1e6 steps does not write 3e6 lines).
struct Progress {
    quiet: bool,
    /// Where the run started (OpenFOAM's `ClockTime` counts from the start of the application).
    run_start: Instant,
    loop_start: Instant,
    last_print: Instant,
    recent: Duration,
    recent_steps: u64,
}

impl Progress {
    fn new(quiet: bool, run_start: Instant) -> Progress {
        Progress {
            quiet,
            run_start,
            loop_start: Instant::now(),
            last_print: Instant::now() - Duration::from_secs(10),
            recent: Duration::ZERO,
            recent_steps: 0,
        }
    }

    fn after_step(
        &mut self,
        step_wall: Duration,
        rt: &RunTime,
        scene: &Scene,
        log: &mut (dyn Write + Send),
    ) {
        self.recent += step_wall;
        self.recent_steps += 1;
        let due = self.last_print.elapsed() >= Duration::from_secs(2)
            || !rt.running()
            || rt.is_write_time();
        if self.quiet || !due {
            return;
        }
        let per_step = self.recent.as_secs_f64() / self.recent_steps.max(1) as f64;
        let left_steps = ((rt.end_time() - rt.value()) / rt.delta_t()).max(0.0);
        let counts: Vec<String> = scene
            .counts()
            .iter()
            .map(|(n, c)| format!("{n} {c}"))
            .collect();
        let _ = writeln!(log, "Time = {}", rt.name());
        let _ = writeln!(
            log,
            "  step {}  particles: {}  {:.3e} s/step  {}  left {}{}",
            rt.index(),
            counts.join(", "),
            per_step,
            fmt_duration(self.loop_start.elapsed().as_secs_f64()),
            fmt_duration(per_step * left_steps),
            if rt.is_write_time() {
                "  (written)"
            } else {
                ""
            }
        );
        // OpenFOAM's form: CPU seconds of the process with two decimals, wall seconds whole.
        let _ = writeln!(
            log,
            "ExecutionTime = {:.2} s  ClockTime = {} s",
            crate::scene::timer::process_cpu_time().as_secs_f64(),
            self.run_start.elapsed().as_secs_f64().round() as u64
        );
        self.last_print = Instant::now();
        self.recent = Duration::ZERO;
        self.recent_steps = 0;
    }
}

/// `rarefoam check`: the engines the case switches on and each one's report (the gas as
/// dsmcInitialise would make it when the start time is not filled yet).
pub fn check_case(dir: &Path) -> RunResult<String> {
    let case = Case::open(dir)?;
    let rt = RunTime::start(&case)?;
    let scene = Scene::build_with(&case, &rt, GasStart::PreviewIfUninitialised)?;
    let mut s = format!(
        "case {}: start time {}, deltaT {:e}, endTime {:e}, mesh {} cells\n",
        dir.display(),
        rt.name(),
        rt.delta_t(),
        rt.end_time(),
        scene.mesh.n_cells()
    );
    if let Some(g) = geometry_line(&scene.mesh) {
        s.push_str(&g);
        s.push('\n');
    }
    if scene.is_empty() {
        s.push_str(
            "engines: none (no constant/dsmcProperties, no constant/kinematicCloudProperties)\n",
        );
    } else {
        s.push_str(&format!("engines: {}\n", scene.engine_names().join(", ")));
    }
    for l in scene.report() {
        s.push_str(&format!("  {l}\n"));
    }
    Ok(s)
}

/// The mesh's axisymmetric mode for `check` and the log: `None` for a plain 3-D mesh.
pub fn geometry_line(mesh: &crate::mesh::track::TrackMesh) -> Option<String> {
    if let Some(axi) = &mesh.axi {
        let vol: f64 = axi.cell_volumes.iter().sum();
        let mut line = format!(
            "geometry: 2-D axisymmetric (x axis, y radius; constant/axisymmetricProperties), \
             volume of revolution {vol:.6e} m^3"
        );
        if let Some(rw) = &mesh.radial {
            let (lo, hi) = mesh
                .cell_weights
                .iter()
                .fold((f64::INFINITY, 0.0f64), |(a, b), &w| (a.min(w), b.max(w)));
            line.push_str(&format!(
                "; radial weighting 1 + {} r / {} m: cell weights {lo:.4} to {hi:.4}",
                rw.max_factor, rw.r_max
            ));
        }
        return Some(line);
    }
    mesh.wedge_angle.map(|a| {
        format!(
            "geometry: wedge mesh of {:.4} degrees (axisymmetric, tracked in 3-D)",
            a.to_degrees()
        )
    })
}
