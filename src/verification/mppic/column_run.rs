//! The sedimentation column of [`super::sedimentation`] stepped in memory by the MPPIC harness
//! of `solid::mppic::column` (no case directory, no writes): for the benchmark
//! (`cargo bench --bench mppic`) and the stability tests (tests/mppic_stability.rs).

use super::sedimentation::{cloud_dict, column_alpha0, column_box, column_parcels};
use super::sedimentation::{Recorder, ALPHA_CP, H};
use super::sedimentation::{SedimentationRun, D, DT, G, NZ, N_PARTICLE, RHO, TUTORIAL_CLOUD};
use crate::config::cloud::MppicConfig;
use crate::foam::mesh_io::Vec3;
use crate::scene::{RunError, RunResult};
use crate::solid::mppic::column::{front_from_top, uniform_positions, wall_box, Column, Grains};
use crate::solid::mppic::Mppic;
use std::time::Instant;

/// CPU time of this process (all threads), s.
pub fn process_cpu_s() -> f64 {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes the timespec it is given.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut t) };
    if rc != 0 {
        return f64::NAN;
    }
    t.tv_sec as f64 + 1e-9 * t.tv_nsec as f64
}

/// Run the column with `nxy` x `nxy` cells for `end` seconds.
pub fn run(nxy: usize, end: f64, e: Option<f64>, seed: u64) -> RunResult<SedimentationRun> {
    run_text(TUTORIAL_CLOUD, nxy, end, e, seed)
}

/// As [`run`] with the parcels sorted by cell every step, as the solid engine sorts them when MPPIC
/// acts (the benchmark: the same memory order as `rarefoam run`).
pub fn run_sorted(nxy: usize, end: f64, seed: u64) -> RunResult<SedimentationRun> {
    run_impl(TUTORIAL_CLOUD, nxy, end, None, seed, true)
}

/// As [`run`] with the cloud properties given as text.
pub fn run_text(
    text: &str,
    nxy: usize,
    end: f64,
    e: Option<f64>,
    seed: u64,
) -> RunResult<SedimentationRun> {
    run_impl(text, nxy, end, e, seed, false)
}

fn run_impl(
    text: &str,
    nxy: usize,
    end: f64,
    e: Option<f64>,
    seed: u64,
    sort_by_cell: bool,
) -> RunResult<SedimentationRun> {
    let (dict, e_wall) = cloud_dict(text, e)?;
    let (lo, hi) = column_box(nxy);
    let mesh = wall_box([nxy, nxy, NZ], lo, hi);
    let mppic = MppicConfig::read(&dict)?.map(|c| Mppic::from_config(&c, &mesh));
    let parcels = column_parcels(nxy);
    let pos = uniform_positions(parcels, lo, hi, seed);
    let mut col = Column::new(
        &mesh,
        &pos,
        Grains {
            d: D,
            rho: RHO,
            n_particle: N_PARTICLE,
        },
        Vec3::new(0.0, 0.0, -G),
        e_wall,
        DT,
        mppic,
    )?;
    col.seed = seed;
    col.sort_by_cell = sort_by_cell;
    let steps = (end / DT).round() as usize;
    let mut out = SedimentationRun {
        parcels,
        steps,
        alpha0: column_alpha0(parcels, nxy),
        ..Default::default()
    };
    let mut rec = Recorder::new();
    let t0 = Instant::now();
    let c0 = process_cpu_s();
    for s in 1..=steps {
        col.step(&mesh)?;
        let t = s as f64 * DT;
        let max_alpha = col.mppic.as_ref().map_or(0.0, |m| m.max_alpha());
        out.max_alpha = out.max_alpha.max(max_alpha);
        if s % 10 == 0 {
            let prof = col.layer_profile(&mesh, nxy * nxy, NZ);
            rec.record(&mut out, s, t, &prof, max_alpha);
        }
        if col
            .velocity
            .iter()
            .any(|u| !u.iter().all(|x| x.is_finite()))
        {
            return Err(RunError::Watchdog {
                phase: "solid",
                time: t,
                step: s as u64,
                message: "a parcel velocity is not finite".to_string(),
                cause: "the packing correction diverged".to_string(),
            });
        }
    }
    out.run_time_s = t0.elapsed().as_secs_f64();
    out.cpu_s = process_cpu_s() - c0;
    out.airborne = rec.airborne();
    out.lost = parcels - col.len();
    out.final_profile = col.layer_profile(&mesh, nxy * nxy, NZ);
    out.final_top = front_from_top(&out.final_profile, H / NZ as f64, 0.5 * ALPHA_CP);
    out.move_s = col.move_time.as_secs_f64();
    if let Some(m) = &col.mppic {
        out.mppic_timings = m
            .timings()
            .into_iter()
            .map(|(k, d)| (k, d.as_secs_f64()))
            .collect();
    }
    Ok(out)
}
