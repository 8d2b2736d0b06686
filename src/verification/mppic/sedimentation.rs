//! `rarefoam verify sedimentation`: the Snider (2001) settling column in vacuum, run through the
//! solid engine exactly as `rarefoam run` runs a case (`run::run_case` on a case directory
//! written from `tutorials/sedimentation`: its blockMeshDict with a smaller cross-section, its
//! controlDict, its kinematicCloudProperties as they are).
//!
//! The case: 0.3 m high, 40 layers, 0.3 mm grains at 2500 kg/m3, 749 grains per parcel, alpha0 =
//! 0.3 at rest, g = 9.8 m/s2, dt = 1e-3 s. The ladder varies the cross-section (3 x 3 cells and
//! 6,489 parcels; 6 x 6 cells and 25,957 parcels in the full ladder): the parcels per cell, and so
//! the noise of the averages, are those of the paper's 15 x 15 case (the paper's case itself is
//! `tutorials/sedimentation`, 162,232 parcels: `cargo bench --bench mppic` times it).
//!
//! Targets (physics.md section 4.2, vacuum variant):
//! - the settled bed top at H alpha0 / alpha_cp = 0.150 m, within one cell layer (7.5 mm), read
//!   where the layer profile first exceeds alpha_cp / 2 from the top;
//! - before the fronts meet (t < 0.175 s), the suspension top at 0.3 - g t^2/2 (read where the
//!   profile exceeds alpha0/2 from the top) and the bed top at alpha0/(alpha_cp - alpha0) g t^2/2
//!   (read where the profile falls below (alpha0 + alpha_cp)/2 from the bottom), within one layer;
//! - the largest cell volume fraction never above 1;
//! - restitution 1.0 bounces higher than 0.85: more solid in flight above the settled bed
//!   (more than one layer above it), averaged over 0.2 < t <= 0.6 s.
//!
//! The engine run writes every 0.01 s up to 0.15 s (the fronts) and every 0.05 s after (a restart
//! at 0.15 s: the second half also checks that a continuation runs); the profiles are read from
//! the written `alpha.kinematicCloud` fields. The same column stepped in memory by the MPPIC
//! harness is [`super::column_run`] (the benchmark and the stability tests).

use crate::foam::case::{time_name, TimeFormat};
use crate::foam::dict::Dict;
use crate::foam::field_io::{FieldValues, VolField};
use crate::foam::mesh_io::Vec3;
use crate::scene::{RunError, RunResult};
use crate::solid::mppic::column::{front_from_bottom, front_from_top, uniform_positions};
use crate::verification::report::{all_within, CaseReport, Rung};
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

/// The tutorial's cloud properties (the verification runs what the tutorial documents).
pub const TUTORIAL_CLOUD: &str =
    include_str!("../../../tutorials/sedimentation/constant/kinematicCloudProperties");
const TUTORIAL_BLOCK_MESH: &str =
    include_str!("../../../tutorials/sedimentation/system/blockMeshDict");
const TUTORIAL_CONTROL: &str = include_str!("../../../tutorials/sedimentation/system/controlDict");
const TUTORIAL_G: &str = include_str!("../../../tutorials/sedimentation/constant/g");

pub const H: f64 = 0.3;
pub const NZ: usize = 40;
pub const D: f64 = 3.0e-4;
pub const RHO: f64 = 2500.0;
pub const N_PARTICLE: f64 = 749.0;
pub const G: f64 = 9.8;
pub const DT: f64 = 1.0e-3;
pub const ALPHA_CP: f64 = 0.6;
/// Parcels of the paper's case (15 x 15 cells).
pub const N_PARCELS_FULL: usize = 162_232;
/// Cell width, m (0.138 m / 15).
pub const DX: f64 = 0.138 / 15.0;

/// One run's record.
#[derive(Clone, Debug, Default)]
pub struct SedimentationRun {
    pub parcels: usize,
    pub steps: usize,
    pub run_time_s: f64,
    /// CPU time of the process over the same steps (all threads), s ([`super::column_run::run`]
    /// only).
    pub cpu_s: f64,
    /// (t, suspension top, bed top, max cell alpha).
    pub series: Vec<(f64, f64, f64, f64)>,
    pub final_profile: Vec<f64>,
    /// Layer profiles every 0.05 s: (t, profile).
    pub profiles: Vec<(f64, Vec<f64>)>,
    pub final_top: f64,
    /// Solid volume per unit area in flight above the settled bed (more than one layer above
    /// H alpha0 / alpha_cp), averaged over 0.2 < t <= end, m: how high and how much the bed bounces.
    pub airborne: f64,
    pub max_alpha: f64,
    pub alpha0: f64,
    pub lost: usize,
    pub mppic_timings: Vec<(&'static str, f64)>,
    pub move_s: f64,
}

/// The cloud properties `text` with every `e <value>;` of the limiter, the time scales and the
/// wall replaced by `e`.
pub fn with_restitution(text: &str, e: f64) -> String {
    let re = regex::Regex::new(r"(?m)^(\s*e\s+)[0-9.eE+-]+;").expect("valid regex");
    re.replace_all(text, format!("${{1}}{e};")).into_owned()
}

/// The tutorial dictionary with every `e <value>;` of the limiter, the time scales and the wall
/// replaced (for the restitution comparison).
pub fn cloud_dict(text: &str, e: Option<f64>) -> RunResult<(Dict, f64)> {
    let text = match e {
        Some(e) => with_restitution(text, e),
        None => text.to_string(),
    };
    let d = Dict::parse_str(
        &text,
        Path::new("tutorials/sedimentation/constant/kinematicCloudProperties"),
    )?;
    // Wall restitution from localInteractionCoeffs (the solid engine's wall model reads the same).
    let sub = d.sub_dict("subModels")?;
    let lic = sub.sub_dict("localInteractionCoeffs")?;
    let patches = lic.value("patches")?.as_named_dicts()?;
    let e_wall = match patches.first() {
        Some((_, pd)) => pd.lookup_closed("e", 0.0, 1.0, "a coefficient of restitution")?,
        None => {
            return Err(RunError::Other(
                "localInteractionCoeffs: no patch entries".to_string(),
            ))
        }
    };
    Ok((d, e_wall))
}

/// The series of a run, from the layer profiles as they come (every 10 steps).
pub(super) struct Recorder {
    /// Layer height, m.
    dz: f64,
    airborne_sum: f64,
    airborne_n: usize,
}

impl Recorder {
    pub(super) fn new() -> Recorder {
        Recorder {
            dz: H / NZ as f64,
            airborne_sum: 0.0,
            airborne_n: 0,
        }
    }

    /// Record the profile `prof` of step `s` (time `t`) whose largest cell alpha is `max_alpha`:
    /// the fronts, the profile every 50 steps, the solid in flight after 0.2 s.
    pub(super) fn record(
        &mut self,
        out: &mut SedimentationRun,
        s: usize,
        t: f64,
        prof: &[f64],
        max_alpha: f64,
    ) {
        let dz = self.dz;
        let alpha0 = out.alpha0;
        let top = front_from_top(prof, dz, 0.5 * alpha0);
        let bed = front_from_bottom(prof, dz, 0.5 * (alpha0 + ALPHA_CP));
        out.series.push((t, top, bed, max_alpha));
        if s.is_multiple_of(50) {
            out.profiles.push((t, prof.to_vec()));
        }
        if t > 0.2 + 1e-9 {
            let h_f = H * alpha0 / ALPHA_CP;
            let above: f64 = prof
                .iter()
                .enumerate()
                .filter(|(k, _)| (*k as f64) * dz > h_f + dz)
                .map(|(_, a)| a * dz)
                .sum();
            self.airborne_sum += above;
            self.airborne_n += 1;
        }
    }

    /// The mean solid volume per unit area in flight, m.
    pub(super) fn airborne(&self) -> f64 {
        self.airborne_sum / self.airborne_n.max(1) as f64
    }
}

/// Parcels of the `nxy` x `nxy` column: the paper's per cell.
pub fn column_parcels(nxy: usize) -> usize {
    (N_PARCELS_FULL as f64 * (nxy * nxy) as f64 / 225.0).round() as usize
}

/// The initial solid volume fraction of `parcels` parcels in the `nxy` x `nxy` column.
pub fn column_alpha0(parcels: usize, nxy: usize) -> f64 {
    let l = DX * nxy as f64;
    parcels as f64 * N_PARTICLE * crate::solid::mppic::parcel_volume(D) / (l * l * H)
}

/// `parcels` uniform random positions in the `nxy` x `nxy` column (centred on the axis, floor at
/// z = 0).
pub fn uniform_column_positions(parcels: usize, nxy: usize, seed: u64) -> Vec<Vec3> {
    let (lo, hi) = column_box(nxy);
    uniform_positions(parcels, lo, hi, seed)
}

/// The corners of the `nxy` x `nxy` column.
pub fn column_box(nxy: usize) -> (Vec3, Vec3) {
    let l = DX * nxy as f64;
    (
        Vec3::new(-0.5 * l, -0.5 * l, 0.0),
        Vec3::new(0.5 * l, 0.5 * l, H),
    )
}

/// The column with `nxy` x `nxy` cells for 0.6 s through the engine (`run::run_case`), with every
/// restitution `e` of the cloud file replaced when given. The case directory is a fresh folder
/// under the system's temporary directory, removed afterwards.
pub fn run_engine(nxy: usize, e: Option<f64>, seed: u64) -> RunResult<SedimentationRun> {
    static COUNT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let dir = std::env::temp_dir().join(format!(
        "rarefoam-sedimentation-{}-{}",
        std::process::id(),
        COUNT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
    ));
    let r = run_engine_in(&dir, nxy, e, seed);
    let _ = std::fs::remove_dir_all(&dir);
    r
}

fn io(dir: &Path, e: std::io::Error) -> RunError {
    RunError::Foam(crate::foam::FoamError::io(dir, e))
}

/// Write `text` to `rel` under `dir`, creating its folder.
fn write(dir: &Path, rel: &str, text: &str) -> RunResult<()> {
    let p = dir.join(rel);
    std::fs::create_dir_all(p.parent().expect("a file in the case")).map_err(|x| io(&p, x))?;
    std::fs::write(&p, text).map_err(|x| io(&p, x))
}

fn run_engine_in(dir: &Path, nxy: usize, e: Option<f64>, seed: u64) -> RunResult<SedimentationRun> {
    let parcels = column_parcels(nxy);
    write_case(dir, nxy, e, parcels, seed)?;
    let control = |end: f64, every: usize, start: &str| {
        TUTORIAL_CONTROL
            .replace("endTime         0.6;", &format!("endTime         {end};"))
            .replace("writeInterval   50;", &format!("writeInterval   {every};"))
            .replace(
                "startFrom       startTime;",
                &format!("startFrom       {start};"),
            )
    };
    let opts = crate::run::RunOptions {
        threads: None,
        quiet: true,
    };
    let t0 = Instant::now();
    let mut sink = std::io::sink();
    write(dir, "system/controlDict", &control(0.15, 10, "startTime"))?;
    crate::run::run_case(dir, &opts, &mut sink)?;
    write(dir, "system/controlDict", &control(0.6, 50, "latestTime"))?;
    crate::run::run_case(dir, &opts, &mut sink)?;
    let run_time_s = t0.elapsed().as_secs_f64();
    let mut out = SedimentationRun {
        parcels,
        steps: (0.6 / DT).round() as usize,
        alpha0: column_alpha0(parcels, nxy),
        run_time_s,
        ..Default::default()
    };
    read_written(dir, nxy, &mut out)?;
    // Parcels at the end (none may be lost in a closed box).
    let state = Dict::read(&dir.join("0.6/uniform/solidState"))?;
    let n_end: usize = state.lookup("parcels")?;
    out.lost = parcels.saturating_sub(n_end);
    Ok(out)
}

/// Write the tutorial case with `nxy` x `nxy` cells, the restitution `e` when given and
/// `parcels` parcels at uniform random positions, and mesh it.
fn write_case(dir: &Path, nxy: usize, e: Option<f64>, parcels: usize, seed: u64) -> RunResult<()> {
    let l = DX * nxy as f64;
    let _ = std::fs::remove_dir_all(dir);
    let block = TUTORIAL_BLOCK_MESH
        .replace("0.069", &format!("{}", 0.5 * l))
        .replace("(15 15 40)", &format!("({nxy} {nxy} 40)"));
    if block == TUTORIAL_BLOCK_MESH {
        return Err(RunError::Other(
            "tutorials/sedimentation/system/blockMeshDict no longer has the half width 0.069 and \
             (15 15 40) cells this verification edits"
                .into(),
        ));
    }
    write(dir, "system/blockMeshDict", &block)?;
    write(dir, "constant/g", TUTORIAL_G)?;
    let cloud = match e {
        Some(e) => with_restitution(TUTORIAL_CLOUD, e),
        None => TUTORIAL_CLOUD.to_string(),
    };
    write(dir, "constant/kinematicCloudProperties", &cloud)?;
    let pos = uniform_column_positions(parcels, nxy, seed);
    let mut t = String::from(
        "FoamFile { version 2.0; format ascii; class vectorField; object kinematicCloudPositions; }\n",
    );
    let _ = writeln!(t, "{parcels}\n(");
    for x in &pos {
        let _ = writeln!(t, "({:e} {:e} {:e})", x.x, x.y, x.z);
    }
    t.push_str(")\n");
    write(dir, "constant/kinematicCloudPositions", &t)?;
    crate::apps::block_mesh::command(dir, None)?;
    Ok(())
}

/// Read the written `alpha.kinematicCloud` fields of the engine run into `out`'s series.
fn read_written(dir: &Path, nxy: usize, out: &mut SedimentationRun) -> RunResult<()> {
    let mut rec = Recorder::new();
    let n_layer = nxy * nxy;
    let steps = out.steps;
    for s in (10..=steps).step_by(10) {
        if s > 150 && s % 50 != 0 {
            continue;
        }
        let t = s as f64 * DT;
        let name = time_name(t, TimeFormat::General, 6);
        let cells = read_alpha(&dir.join(&name), n_layer * NZ)?;
        let max_alpha = cells.iter().copied().fold(0.0, f64::max);
        out.max_alpha = out.max_alpha.max(max_alpha);
        let prof: Vec<f64> = (0..NZ)
            .map(|k| cells[k * n_layer..(k + 1) * n_layer].iter().sum::<f64>() / n_layer as f64)
            .collect();
        rec.record(out, s, t, &prof, max_alpha);
        if s == steps {
            out.final_top = front_from_top(&prof, rec.dz, 0.5 * ALPHA_CP);
            out.final_profile = prof;
        }
    }
    out.airborne = rec.airborne();
    Ok(())
}

/// The `n_cells` values of `alpha.kinematicCloud` in the time folder `time_dir`.
fn read_alpha(time_dir: &Path, n_cells: usize) -> RunResult<Vec<f64>> {
    let f = VolField::read(&time_dir.join("alpha.kinematicCloud"))?;
    let cells: Vec<f64> = match &f.internal {
        FieldValues::Uniform(v) => vec![v[0]; n_cells],
        FieldValues::Nonuniform(v) => v.clone(),
    };
    if cells.len() != n_cells {
        let name = time_dir.file_name().unwrap_or_default().to_string_lossy();
        return Err(RunError::Other(format!(
            "{name}/alpha.kinematicCloud: {} values for {n_cells} cells",
            cells.len(),
        )));
    }
    Ok(cells)
}

/// Kinematic fronts in vacuum: suspension top and bed top at `t`.
pub fn kinematic(t: f64, alpha0: f64) -> (f64, f64) {
    let fall = 0.5 * G * t * t;
    (H - fall, alpha0 / (ALPHA_CP - alpha0) * fall)
}

/// The largest front error against the kinematic solution for t in (t_min, t_max).
pub fn front_errors(r: &SedimentationRun, t_min: f64, t_max: f64) -> (f64, f64) {
    let mut e_top = 0.0f64;
    let mut e_bed = 0.0f64;
    for &(t, top, bed, _) in &r.series {
        if t > t_min && t < t_max {
            let (kt, kb) = kinematic(t, r.alpha0);
            e_top = e_top.max((top - kt).abs());
            e_bed = e_bed.max((bed - kb).abs());
        }
    }
    (e_top, e_bed)
}

/// The rungs of the four quantities measured at each resolution, and the notes.
#[derive(Default)]
struct Ladders {
    bed: Vec<Rung>,
    top: Vec<Rung>,
    front: Vec<Rung>,
    alpha: Vec<Rung>,
    notes: Vec<String>,
}

impl Ladders {
    /// Add the engine run `r` of the `nxy` x `nxy` column.
    fn push(&mut self, nxy: usize, r: &SedimentationRun) {
        let dz = H / NZ as f64;
        let label = format!(
            "{nxy}x{nxy}x{NZ} cells, {} parcels, {} steps",
            r.parcels, r.steps
        );
        let work = (r.parcels * r.steps) as f64;
        let rung = |value: f64, error: f64, tolerance: f64| {
            Rung::new(label.clone(), work, r.run_time_s, value, error, tolerance)
        };
        let h_f = H * r.alpha0 / ALPHA_CP;
        // Bed top: one cell layer (the resolution of the layer profile).
        let err = (r.final_top - h_f).abs();
        self.bed.push(rung(r.final_top, err, dz));
        // Grains above the bed (more than one layer above it) at the end.
        let above: f64 = r
            .final_profile
            .iter()
            .enumerate()
            .filter(|(k, _)| (*k as f64) * dz > h_f + dz)
            .map(|(_, a)| *a)
            .sum::<f64>()
            * dz;
        self.top.push(rung(above, above, 0.01 * r.alpha0 * H));
        let (e_top, e_bed) = front_errors(r, 0.02, 0.15);
        let e = e_top.max(e_bed);
        self.front.push(rung(e, e, dz));
        self.alpha
            .push(rung(r.max_alpha, (r.max_alpha - 1.0).max(0.0), 0.0));
        self.notes.push(format!(
            "{label} (the engine, rarefoam run's code path): suspension-top error {e_top:.4} m, \
             bed-top error {e_bed:.4} m before the fronts meet; settled top {:.4} m; max cell \
             alpha {:.3}; {:.2} us/parcel-step (wall, all threads, writes included)",
            r.final_top,
            r.max_alpha,
            r.run_time_s / work * 1e6,
        ));
    }
}

/// The verification case.
pub fn sedimentation(quick: bool) -> RunResult<Vec<CaseReport>> {
    let ladder: &[usize] = if quick { &[3] } else { &[3, 6] };
    let mut l = Ladders::default();
    for &nxy in ladder {
        let r = run_engine(nxy, None, 1)?;
        l.push(nxy, &r);
    }
    // Restitution: 1.0 bounces higher than 0.85.
    let nxy = 3;
    let a = run_engine(nxy, Some(0.85), 1)?;
    let b = run_engine(nxy, Some(1.0), 1)?;
    let higher = b.airborne > a.airborne;
    l.notes.push(format!(
        "restitution 0.85: solid in flight above the bed, mean over 0.2-0.6 s, {:.3e} m; 1.0: \
         {:.3e} m",
        a.airborne, b.airborne
    ));
    let notes = l.notes;
    let mk = |quantity: &str, expected: f64, unit: &str, rungs: Vec<Rung>, pass: bool| CaseReport {
        case: "sedimentation".to_string(),
        quantity: quantity.to_string(),
        expected,
        unit: unit.to_string(),
        rungs,
        pass,
        notes: notes.clone(),
    };
    let bed_pass = all_within(&l.bed);
    let top_pass = all_within(&l.top);
    let front_pass = all_within(&l.front);
    let alpha_pass = l.alpha.iter().all(|r| r.value <= 1.0);
    let restitution = Rung {
        label: format!("{nxy}x{nxy}x{NZ} cells"),
        work: (a.parcels * a.steps * 2) as f64,
        run_time_s: a.run_time_s + b.run_time_s,
        value: b.airborne - a.airborne,
        error: 0.0,
        tolerance: 0.0,
    };
    Ok(vec![
        mk(
            "settled bed top at t = 0.6 s",
            H * 0.3 / ALPHA_CP,
            "m",
            l.bed,
            bed_pass,
        ),
        mk(
            "solid volume per unit area above the bed + one layer at t = 0.6 s",
            0.0,
            "m",
            l.top,
            top_pass,
        ),
        mk(
            "largest front error vs the kinematic solution, 0.02 < t < 0.15 s",
            0.0,
            "m",
            l.front,
            front_pass,
        ),
        mk(
            "largest cell volume fraction over the run",
            0.6,
            "1",
            l.alpha,
            alpha_pass,
        ),
        mk(
            "solid in flight above the bed (mean over 0.2-0.6 s), e = 1.0 minus e = 0.85",
            0.0,
            "m",
            vec![restitution],
            higher,
        ),
    ])
}
