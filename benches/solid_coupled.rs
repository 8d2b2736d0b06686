//! The coupled step: a closed periodic argon box (the verify cases' `periodic_box::periodic_scene`)
//! with a parcel in every cell, stepped with gas alone, gas + oneWay, gas + twoWayIndirect and
//! gas + twoWayDirect. Reports the gas step, the solid step's cost and parcel-steps per second.
//! `cargo bench --bench solid_coupled [-- quick]`.

use rarefoam::foam::mesh_io::Vec3;
use rarefoam::scene::{Stage, StepContext};
use rarefoam::verification::case_files::TempCase;
use rarefoam::verification::solid::periodic_box::*;
use std::time::Instant;

fn main() {
    let quick = std::env::args().any(|a| a == "quick");
    let (cells, sims, steps) = if quick { (10, 2e5, 10) } else { (20, 1e6, 20) };
    let l = 0.05;
    let dt = 2e-6;
    println!("periodic argon box {cells}^3 cells, {sims:e} simulators, {} parcels (one per cell), {steps} steps, {} threads",
        cells * cells * cells, rayon::current_num_threads());
    for coupling in [
        None,
        Some("oneWay"),
        Some("twoWayIndirect"),
        Some("twoWayDirect"),
    ] {
        let tmp = TempCase::new("bench");
        let o = PeriodicBox {
            cells,
            size: l,
            simulators: sims,
            velocity: Vec3::new(300.0, 0.0, 0.0),
            dt,
            steps,
            cloud: coupling.map(|c| {
                (
                    coupled_cloud(c, 1e5, 1e-5, 3000.0, ""),
                    cell_centres(cells, l),
                )
            }),
            seed: 1,
        };
        let (_c, mut scene) = periodic_scene(&tmp.0, &o).expect("case");
        let (mut t_gas, mut t_solid) = (0.0, 0.0);
        let mut parcels = 0usize;
        for step in 1..=steps as u64 {
            let ctx = StepContext {
                seed: 1,
                step,
                time: (step - 1) as f64 * dt,
                dt,
            };
            let c = Instant::now();
            scene.step_until(Stage::Inject, &ctx).expect("gas");
            t_gas += c.elapsed().as_secs_f64();
            if scene.cloud.is_some() {
                let c = Instant::now();
                scene.step_from(Stage::Inject, &ctx).expect("solid");
                t_solid += c.elapsed().as_secs_f64();
                parcels = scene.particle_count() - scene.gas.as_ref().map_or(0, |g| g.len());
            }
        }
        let n = steps as f64;
        println!(
            "{:>15}: gas step {:.2} ms, solid step {:.3} ms ({:.1} % of the gas step), {:.3e} parcel-steps/s",
            coupling.unwrap_or("gas alone"),
            1e3 * t_gas / n,
            1e3 * t_solid / n,
            100.0 * t_solid / t_gas,
            if t_solid > 0.0 { parcels as f64 * n / t_solid } else { 0.0 }
        );
    }
}
