//! MPPIC cost on the paper's sedimentation case (15 x 15 x 40 cells, 162,232 parcels, dual
//! averaging, explicit Harris-Crighton packing with the absolute limiter, stochastic isotropy):
//! microseconds per parcel-step, with the split between averaging, packing, damping, isotropy and
//! the moves (the harness's tracking and the sort by cell).
//!
//! `cargo bench --bench mppic [-- STEPS] [--mppicfoam N] [--unsorted] [--json FILE]`
//! (default 200 steps from rest: the fall, the impact and the start of the bed).
//!
//! - The parcels are sorted by cell every step, as the solid engine (`rarefoam run`) sorts them
//!   when MPPIC acts; `--unsorted` keeps the harness's old order (parcel order of placement).
//! - The rate is CPU time of the process over the steps (all threads; run with
//!   `RAYON_NUM_THREADS=1` for one core); the split is the engine's wall timers (proportions).
//! - `--mppicfoam N` then builds the same case for Debian's MPPICFoam
//!   (`tools/sedimentation_mppicfoam.py`'s case builder, the same models: dual averaging, explicit
//!   Harris-Crighton with the absolute limiter e 0.85, stochastic isotropy with the isotropic time
//!   scale; that builder sets the time scale's e to 0.9, the tutorial 0.85: the same work), runs it for N steps from rest (needs `WM_PROJECT_DIR=/usr/share/openfoam`) and reports
//!   its CPU time per parcel-step, the median difference of successive `ExecutionTime` (CPU)
//!   values of steps 2..N (step 1 holds the start-up), and the ratio to rarefoam: both measured in
//!   the same run, under the same load.
use rarefoam::verification::mppic::{column_run, sedimentation};
use std::process::Command;

fn arg_after(args: &[String], key: &str) -> Option<String> {
    args.iter()
        .position(|a| a == key)
        .and_then(|k| args.get(k + 1).cloned())
}

/// MPPICFoam CPU seconds per step: the median of the successive differences of `ExecutionTime`
/// over steps 2..N.
fn mppicfoam_step_cpu(steps: usize) -> Result<f64, String> {
    let dir = std::env::temp_dir().join(format!("rarefoam-mppic-bench-{}", std::process::id()));
    let end = steps as f64 * sedimentation::DT;
    let build = format!(
        "import sys; sys.path.insert(0, 'tools'); import sedimentation_mppicfoam as s; \
         s.build_case({:?}, dict(limiter='absolute', e_limiter=0.85, isotropy='stochastic'), {end})",
        dir.to_string_lossy()
    );
    let root = env!("CARGO_MANIFEST_DIR");
    let ok = |c: &mut Command, what: &str| -> Result<std::process::Output, String> {
        let o = c.output().map_err(|e| format!("{what}: {e}"))?;
        if !o.status.success() {
            return Err(format!(
                "{what} failed: {}{}",
                String::from_utf8_lossy(&o.stdout),
                String::from_utf8_lossy(&o.stderr)
            ));
        }
        Ok(o)
    };
    ok(
        Command::new("python3")
            .arg("-c")
            .arg(&build)
            .current_dir(root),
        "building the MPPICFoam case (python3 tools/sedimentation_mppicfoam.py, needs numpy)",
    )?;
    let wm = std::env::var("WM_PROJECT_DIR").unwrap_or_else(|_| "/usr/share/openfoam".into());
    ok(
        Command::new("blockMesh")
            .current_dir(&dir)
            .env("WM_PROJECT_DIR", &wm),
        "blockMesh",
    )?;
    let o = ok(
        Command::new("MPPICFoam")
            .current_dir(&dir)
            .env("WM_PROJECT_DIR", &wm),
        "MPPICFoam",
    )?;
    let log = String::from_utf8_lossy(&o.stdout);
    let exec: Vec<f64> = log
        .lines()
        .filter_map(|l| l.trim().strip_prefix("ExecutionTime = "))
        .filter_map(|r| r.split_whitespace().next()?.parse().ok())
        .collect();
    let _ = std::fs::remove_dir_all(&dir);
    if exec.len() < 3 {
        return Err(format!(
            "MPPICFoam log: {} ExecutionTime lines, need at least 3",
            exec.len()
        ));
    }
    let mut d: Vec<f64> = exec.windows(2).map(|w| w[1] - w[0]).collect();
    d.sort_by(f64::total_cmp);
    Ok(d[d.len() / 2])
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let steps: usize = args
        .iter()
        .skip(1)
        .take_while(|a| !a.starts_with("--"))
        .find_map(|a| a.parse().ok())
        .unwrap_or(200);
    let threads = rayon::current_num_threads();
    let sorted = !args.iter().any(|a| a == "--unsorted");
    let end = steps as f64 * sedimentation::DT;
    let r = if sorted {
        column_run::run_sorted(15, end, 1)
    } else {
        column_run::run(15, end, None, 1)
    }
    .expect("run");
    let ps = (r.parcels * r.steps) as f64;
    let us = r.cpu_s / ps * 1e6;
    println!(
        "sedimentation 15x15x40, {} parcels, {} steps, {threads} threads, {}: wall {:.3} s, \
         CPU {:.3} s, {us:.3} CPU us/parcel-step",
        r.parcels,
        r.steps,
        if sorted { "sorted by cell" } else { "unsorted" },
        r.run_time_s,
        r.cpu_s,
    );
    let total: f64 = r.mppic_timings.iter().map(|(_, t)| t).sum::<f64>() + r.move_s;
    for (k, t) in r
        .mppic_timings
        .iter()
        .copied()
        .chain(std::iter::once(("moves", r.move_s)))
    {
        println!(
            "  {k:10} {:8.3} s wall  {:5.1} %  {:.3} CPU us/parcel-step (share of CPU)",
            t,
            100.0 * t / total,
            us * t / total
        );
    }
    if let Some(n) = arg_after(&args, "--mppicfoam") {
        let n: usize = n.parse().expect("--mppicfoam N: a number of steps");
        match mppicfoam_step_cpu(n) {
            Ok(s) => {
                let m = s / r.parcels as f64 * 1e6;
                println!(
                    "MPPICFoam v1912, same case, {n} steps: {s:.3} CPU s per step (median), \
                     {m:.3} CPU us/parcel-step; rarefoam is {:.2}x faster",
                    m / us
                );
            }
            Err(e) => {
                eprintln!("MPPICFoam comparison: {e}");
                std::process::exit(1);
            }
        }
    }
    // `--json FILE`: the layer profiles every 0.05 s, for tools/sedimentation_mppicfoam.py.
    if let Some(f) = arg_after(&args, "--json") {
        let profiles: Vec<serde_json::Value> = r
            .profiles
            .iter()
            .map(|(t, p)| serde_json::json!({"t": t, "profile": p}))
            .collect();
        let j = serde_json::json!({
            "parcels": r.parcels, "steps": r.steps, "run_time_s": r.run_time_s,
            "cpu_s": r.cpu_s, "final_top": r.final_top, "max_alpha": r.max_alpha,
            "profiles": profiles, "timings": r.mppic_timings, "moves_s": r.move_s,
        });
        std::fs::write(&f, serde_json::to_string_pretty(&j).unwrap()).expect("write json");
    }
}
