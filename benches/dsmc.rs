//! DSMC benchmark: particle-steps per second per core of the whole gas step (inflow, move, sort,
//! collisions, sampling; no writes) on SPARTA's collisional box (tutorials/benchmarks/collideBox:
//! argon VSS, 40 x 50 x 50 cells, 10 particles per cell, 1M particles), with and without
//! collisions, on 1 and 2 threads; and the ratio to Debian's dsmcFoam measured in the same run on
//! the same tutorial (freeSpacePeriodic, both on one core, CPU time of each process).
//!
//! `cargo bench --bench dsmc`. Knobs (environment): `DSMC_BENCH_STEPS` (steps on the box,
//! default 20), `DSMC_BENCH_THREADS` (comma-separated, default "1,2"), `DSMC_BENCH_CASES`
//! (comma-separated, "collide,free" by default), `DSMC_BENCH_FOAM_STEPS` (steps of
//! freeSpacePeriodic for the dsmcFoam ratio, default 200; 0 skips it).
//!
//! Each box run also prints the per-stage timings of its time loop (the scene's `Timer`):
//! wall and process CPU seconds of inflow, move, sort, collide and sample, and CPU / wall, the
//! threads' parallel efficiency in each phase (2 at best with 2 threads on an idle machine).
//!
//! Per core means particle-steps / (CPU seconds of the process), so that other load on the
//! machine does not count against us; the wall-clock rate is printed beside it. Each box case is
//! run twice, for N and 2N steps: the whole-run rate (of the 2N run) includes the start-up
//! (reading the mesh and the state, building the tracking mesh); the step rate, `(ps_2N -
//! ps_N) / (cpu_2N - cpu_N)`, is that of the time loop alone, which is what SPARTA reports
//! (`Particle-moves/CPU/sec` of its run loop).

use rarefoam::run::{run_case_with_hook, RunOptions};
use rarefoam::scene::{Scene, Stage, Timer};
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;
use std::time::Instant;

/// The scene's stage timer after the last step of the run in progress (set by
/// [`keep_timings`]).
static TIMINGS: Mutex<Option<Timer>> = Mutex::new(None);

fn keep_timings(scene: &mut Scene, _step: u64) {
    *TIMINGS.lock().unwrap() = Some(scene.timer.clone());
}

fn env<T: std::str::FromStr>(key: &str, default: T) -> T {
    std::env::var(key)
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

/// User + system CPU seconds of this process (all threads), from getrusage (microseconds).
fn cpu_seconds() -> f64 {
    // SAFETY: getrusage only writes the struct it is given.
    let mut r: libc::rusage = unsafe { std::mem::zeroed() };
    unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut r) };
    let t = |v: libc::timeval| v.tv_sec as f64 + 1e-6 * v.tv_usec as f64;
    t(r.ru_utime) + t(r.ru_stime)
}

fn copy_dir(from: &Path, to: &Path) {
    fs::create_dir_all(to).unwrap();
    for e in fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let p = e.path();
        let t = to.join(e.file_name());
        if p.is_dir() {
            copy_dir(&p, &t);
        } else if p.extension().is_some_and(|x| x == "gz") {
            let out = Command::new("sh")
                .arg("-c")
                .arg(format!(
                    "gunzip -c '{}' > '{}'",
                    p.display(),
                    t.with_extension("").display()
                ))
                .status()
                .unwrap();
            assert!(out.success());
        } else {
            fs::copy(&p, &t).unwrap();
        }
    }
}

fn set(path: &Path, key: &str, value: &str) {
    let t = fs::read_to_string(path).unwrap();
    let t: Vec<String> = t
        .lines()
        .map(|l| {
            if l.split_whitespace().next() == Some(key) {
                format!("{key} {value};")
            } else {
                l.to_string()
            }
        })
        .collect();
    fs::write(path, t.join("\n") + "\n").unwrap();
}

/// A copy of the initialised case `from` set to run `steps` steps: the start time directory
/// `0` (the 1M particles) hard-linked, not copied (a run only writes new time directories);
/// the rest copied.
fn run_copy(from: &Path, to: &Path, steps: usize) {
    fs::create_dir_all(to).unwrap();
    for e in fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let t = to.join(e.file_name());
        if e.file_name() == "0" {
            link_dir(&e.path(), &t);
        } else if e.path().is_dir() {
            copy_dir(&e.path(), &t);
        } else {
            fs::copy(e.path(), &t).unwrap();
        }
    }
    set_steps(to, steps);
}

fn link_dir(from: &Path, to: &Path) {
    fs::create_dir_all(to).unwrap();
    for e in fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let t = to.join(e.file_name());
        if e.path().is_dir() {
            link_dir(&e.path(), &t);
        } else if fs::hard_link(e.path(), &t).is_err() {
            fs::copy(e.path(), &t).unwrap();
        }
    }
}

fn set_steps(dir: &Path, steps: usize) {
    let cd = dir.join("system/controlDict");
    let text = fs::read_to_string(&cd).unwrap();
    let dt: f64 = text
        .lines()
        .find(|l| l.starts_with("deltaT"))
        .and_then(|l| l.split_whitespace().nth(1))
        .map(|v| v.trim_end_matches(';').parse().unwrap())
        .unwrap();
    set(&cd, "endTime", &format!("{:e}", steps as f64 * dt));
    set(&cd, "writeControl", "timeStep");
    set(&cd, "writeInterval", &format!("{}", steps * 10));
}

fn prepare(src: &Path, dir: &Path, steps: usize, collisions: Option<&str>) {
    copy_dir(src, dir);
    set_steps(dir, steps);
    if let Some(c) = collisions {
        set(
            &dir.join("constant/dsmcProperties"),
            "BinaryCollisionModel",
            c,
        );
    }
    rarefoam::apps::block_mesh::command(dir, None).unwrap();
    rarefoam::apps::dsmc_initialise::command(dir).unwrap();
}

/// Run the prepared case; (particle-steps, wall s, cpu s).
fn run(dir: &Path, threads: usize) -> (f64, f64, f64) {
    let opts = RunOptions {
        threads: Some(threads),
        quiet: true,
    };
    let mut sink = std::io::sink();
    let c0 = cpu_seconds();
    let t0 = Instant::now();
    *TIMINGS.lock().unwrap() = None;
    let s = run_case_with_hook(dir, &opts, &mut sink, Some(keep_timings)).unwrap();
    let wall = t0.elapsed().as_secs_f64();
    (s.particle_steps, wall, cpu_seconds() - c0)
}

/// The per-phase line of the last run's gas timings.
fn phase_line() -> String {
    let Some(t) = TIMINGS.lock().unwrap().clone() else {
        return "no gas timings".into();
    };
    let stages = [
        Stage::Inflow,
        Stage::GasMove,
        Stage::Sort,
        Stage::GasCollide,
        Stage::GasSample,
    ];
    let (mut tw, mut tc) = (0.0f64, 0.0f64);
    let mut parts = Vec::new();
    for (k, s) in stages.into_iter().enumerate() {
        let (w, c) = (t.wall(s).as_secs_f64(), t.cpu(s).as_secs_f64());
        tw += w;
        tc += c;
        if k > 0 || w > 0.0 {
            parts.push(format!(
                "{} {w:.3}/{c:.3} ({:.2})",
                s.name(),
                c / w.max(1e-12)
            ));
        }
    }
    format!(
        "phases wall/CPU s (CPU/wall): {}; step {tw:.3}/{tc:.3} ({:.2})",
        parts.join(", "),
        tc / tw.max(1e-12)
    )
}

fn main() {
    let steps: usize = env("DSMC_BENCH_STEPS", 20);
    let threads: String = env("DSMC_BENCH_THREADS", "1,2".to_string());
    let foam_steps: usize = env("DSMC_BENCH_FOAM_STEPS", 200);
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let tmp = tempfile::tempdir().unwrap();
    let bx = root.join("tutorials/benchmarks/collideBox");
    println!(
        "DSMC benchmark ({} steps; per core = particle-steps / CPU seconds)",
        steps
    );
    let cases: String = env("DSMC_BENCH_CASES", "collide,free".to_string());
    for (key, label, model) in [
        ("collide", "collide (VSS)", None),
        ("free", "free (no collisions)", Some("none")),
    ] {
        if !cases.split(',').any(|c| c.trim() == key) {
            continue;
        }
        // One initialised case per model (1M particles), hard-linked into every run.
        let template = tmp.path().join(format!("box-{key}"));
        prepare(&bx, &template, steps, model);
        for t in threads
            .split(',')
            .filter_map(|s| s.trim().parse::<usize>().ok())
        {
            let mut res = Vec::new();
            let mut phases = String::new();
            for k in [1, 2] {
                let dir = tmp.path().join(format!("box-{key}-{t}-{k}"));
                run_copy(&template, &dir, k * steps);
                res.push(run(&dir, t));
                phases = phase_line();
                let _ = fs::remove_dir_all(&dir);
            }
            let (ps1, _, cpu1) = res[0];
            let (ps, wall, cpu) = res[1];
            println!(
                "  collideBox {label:<22} {t} threads: step {:.3e} particle-steps/s/core (CPU), \
                 whole run {:.3e} per core (CPU), {:.3e} particle-steps/s wall ({ps:.3e} \
                 particle-steps, {wall:.1} s wall, {cpu:.2} s CPU; {:.2} s CPU for half the steps)",
                (ps - ps1) / (cpu - cpu1).max(1e-9),
                ps / cpu.max(1e-9),
                ps / wall,
                cpu1
            );
            println!("    {} steps, {phases}", 2 * steps);
        }
        let _ = fs::remove_dir_all(&template);
    }
    if foam_steps == 0 {
        return;
    }
    let tut = Path::new(
        "/usr/share/doc/openfoam-examples/examples/discreteMethods/dsmcFoam/freeSpacePeriodic",
    );
    let have_foam = Command::new("sh")
        .arg("-c")
        .arg("command -v dsmcFoam")
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    if !tut.is_dir() || !have_foam {
        println!("  dsmcFoam ratio: skipped (Debian's dsmcFoam or its tutorials not installed)");
        return;
    }
    // Ours, one thread.
    let ours = tmp.path().join("fsp-ours");
    prepare(tut, &ours, foam_steps, None);
    let (ps, wall, cpu) = run(&ours, 1);
    let ours_rate = ps / cpu.max(1e-9);
    // Theirs: blockMesh + dsmcInitialise untimed, dsmcFoam timed by its own CPU time.
    let theirs = tmp.path().join("fsp-theirs");
    copy_dir(tut, &theirs);
    let cd = theirs.join("system/controlDict");
    set(&cd, "endTime", &format!("{:e}", foam_steps as f64 * 1e-6));
    set(
        &cd,
        "writeInterval",
        &format!("{:e}", foam_steps as f64 * 1e-5),
    );
    let sh = |cmd: &str| {
        Command::new("bash")
            .arg("-c")
            .arg(format!(
                "export WM_PROJECT_DIR=${{WM_PROJECT_DIR:-/usr/share/openfoam}}; cd '{}' && {cmd}",
                theirs.display()
            ))
            .output()
            .unwrap()
    };
    assert!(
        sh("blockMesh > log.blockMesh 2>&1 && dsmcInitialise > log.init 2>&1")
            .status
            .success()
    );
    // `time -p` of the shell: user + sys of dsmcFoam alone.
    let out = sh("{ time -p dsmcFoam > log.dsmcFoam 2>&1; } 2>&1");
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    let get = |k: &str| -> f64 {
        text.lines()
            .find(|l| l.starts_with(k))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|v| v.parse().ok())
            .unwrap_or(f64::NAN)
    };
    let foam_cpu = get("user") + get("sys");
    let log = fs::read_to_string(theirs.join("log.dsmcFoam")).unwrap_or_default();
    let foam_ps: f64 = log
        .lines()
        .filter_map(|l| l.split("Number of dsmc particles        =").nth(1))
        .filter_map(|v| v.trim().parse::<f64>().ok())
        .sum();
    let foam_rate = foam_ps / foam_cpu;
    println!(
        "  freeSpacePeriodic, {foam_steps} steps, 1 core: rarefoam {ours_rate:.3e} particle-steps/s/core \
         ({ps:.3e} in {cpu:.1} s CPU, {wall:.1} s wall), dsmcFoam {foam_rate:.3e} \
         ({foam_ps:.3e} in {foam_cpu:.1} s CPU incl. start-up and writes): ratio {:.2}",
        ours_rate / foam_rate
    );
}
