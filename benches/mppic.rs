//! MPPIC cost on the paper's sedimentation case (15 x 15 x 40 cells, 162,232 parcels, dual
//! averaging, explicit Harris-Crighton packing with the absolute limiter, stochastic isotropy):
//! microseconds per parcel-step, with the split between averaging, packing, damping, isotropy and
//! the moves (the harness's tracking). `cargo bench --bench mppic [-- STEPS]` (default 200 steps
//! from rest: the fall, the impact and the start of the bed).
use rarefoam::solid::mppic::verify;

fn main() {
    let steps: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(200);
    let threads = rayon::current_num_threads();
    let r = verify::run(15, steps as f64 * verify::DT, None, 1).expect("run");
    let ps = (r.parcels * r.steps) as f64;
    println!(
        "sedimentation 15x15x40, {} parcels, {} steps, {threads} threads: {:.3} s, {:.3} us/parcel-step",
        r.parcels,
        r.steps,
        r.run_time_s,
        r.run_time_s / ps * 1e6
    );
    for (k, t) in &r.mppic_timings {
        println!("  {k:10} {:8.3} s  {:.3} us/parcel-step", t, t / ps * 1e6);
    }
    println!(
        "  {:10} {:8.3} s  {:.3} us/parcel-step",
        "moves",
        r.move_s,
        r.move_s / ps * 1e6
    );
    // `-- STEPS --json FILE`: the layer profiles every 0.05 s, for tools/sedimentation_mppicfoam.py.
    let args: Vec<String> = std::env::args().collect();
    if let Some(k) = args.iter().position(|a| a == "--json") {
        let profiles: Vec<serde_json::Value> = r
            .profiles
            .iter()
            .map(|(t, p)| serde_json::json!({"t": t, "profile": p}))
            .collect();
        let j = serde_json::json!({
            "parcels": r.parcels, "steps": r.steps, "run_time_s": r.run_time_s,
            "final_top": r.final_top, "max_alpha": r.max_alpha, "profiles": profiles,
            "timings": r.mppic_timings, "moves_s": r.move_s,
        });
        std::fs::write(&args[k + 1], serde_json::to_string_pretty(&j).unwrap())
            .expect("write json");
    }
}
