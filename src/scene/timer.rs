//! The stages of a time step and the timer the log prints: wall time and the process's CPU time
//! (all threads) per stage, so that the work a thread count adds (CPU at 2 threads against 1)
//! and the parallel efficiency (CPU / wall) can be read stage by stage.

use std::time::{Duration, Instant};

/// One stage of the step (and the writes), in the order [`super::STEP`] runs them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// Gas simulators enter through the inflow faces (FreeStream, NozzleInflow).
    Inflow,
    /// The gas moves: tracking, walls, the axisymmetric remap, radial-weight clone/delete.
    GasMove,
    /// The gas is sorted by cell.
    Sort,
    /// NTC collisions per cell (and, fused with them, the sampling of each cell).
    GasCollide,
    /// The gas sample of the step is added to the averages.
    GasSample,
    /// Parcels of the injectors whose start of injection falls in this step.
    Inject,
    /// Momentum and energy between the gas and the parcels (`src/coupling/`).
    Coupling,
    /// The parcels move: forces, tracking, walls, radial-weight clone/delete.
    SolidMove,
    /// The MPPIC corrections: averages, damping, packing, isotropy.
    Mppic,
    /// Stochastic collisions between parcels.
    SolidCollide,
    /// The watchdog over the parcels at the end of the step.
    Check,
    /// Time directories written.
    Write,
}

impl Stage {
    /// Every stage, in order.
    pub const ALL: [Stage; 12] = [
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
        Stage::Write,
    ];

    /// The stage's name in the log.
    pub fn name(self) -> &'static str {
        match self {
            Stage::Inflow => "inflow",
            Stage::GasMove => "gas move",
            Stage::Sort => "sort",
            Stage::GasCollide => "gas collide",
            Stage::GasSample => "gas sample",
            Stage::Inject => "inject",
            Stage::Coupling => "coupling",
            Stage::SolidMove => "solid move",
            Stage::Mppic => "mppic",
            Stage::SolidCollide => "solid collide",
            Stage::Check => "check",
            Stage::Write => "write",
        }
    }
}

/// CPU time of the process, all threads (`CLOCK_PROCESS_CPUTIME_ID`; zero where unavailable).
pub fn process_cpu_time() -> Duration {
    // SAFETY: clock_gettime only writes the struct it is given.
    let mut t: libc::timespec = unsafe { std::mem::zeroed() };
    if unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut t) } != 0 {
        return Duration::ZERO;
    }
    Duration::new(t.tv_sec as u64, t.tv_nsec as u32)
}

/// Wall and CPU time per stage since the start of the run.
#[derive(Clone, Debug, Default)]
pub struct Timer {
    wall: [Duration; Stage::ALL.len()],
    cpu: [Duration; Stage::ALL.len()],
}

impl Timer {
    /// Run `f` as stage `s`, adding its wall and CPU time.
    pub fn time<T>(&mut self, s: Stage, f: impl FnOnce() -> T) -> T {
        let (w0, c0) = (Instant::now(), process_cpu_time());
        let r = f();
        self.wall[s as usize] += w0.elapsed();
        self.cpu[s as usize] += process_cpu_time().saturating_sub(c0);
        r
    }

    /// Wall time of stage `s`.
    pub fn wall(&self, s: Stage) -> Duration {
        self.wall[s as usize]
    }

    /// CPU time of the process (all threads) in stage `s`.
    pub fn cpu(&self, s: Stage) -> Duration {
        self.cpu[s as usize]
    }

    /// The log's line: every stage that took time, with its share of the total.
    pub fn line(&self) -> String {
        let total: f64 = self.wall.iter().map(|d| d.as_secs_f64()).sum();
        Stage::ALL
            .iter()
            .filter(|s| !self.wall(**s).is_zero())
            .map(|s| {
                let w = self.wall(*s).as_secs_f64();
                format!(
                    "{} {w:.2}s ({:.0}%)",
                    s.name(),
                    100.0 * w / total.max(1e-12)
                )
            })
            .collect::<Vec<_>>()
            .join(", ")
    }
}
