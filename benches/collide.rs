//! Collision throughput of `CollisionModel::collide_cell` on one core, in a 0-D box built like
//! SPARTA's `bench/in.collide`: argon VSS (d 4.11e-10 m, omega 0.81, alpha 1.4, T_ref 273.15 K) at
//! 273.15 K, n = 7.07043e22 m^-3, F_N = 7.07043e6, cells of (1e-5 m)^3 (10 molecules per cell),
//! dt = 7e-9 s; also 20 per cell (F_N halved), and the LB-VHS water model with three quantised
//! modes for comparison. Rates are per CPU-second of the thread. Only the collision phase is timed (one stream per cell, the octant sort,
//! the NTC loop), as the engine calls it. `cargo bench --bench collide [-- quick]`.
use rarefoam::dsmc::collision::*;
use rarefoam::rng::{stream, Purpose};
use rarefoam::verification::dsmc::collision_box::*;
use std::time::Instant;

/// CPU time of this thread, s (`/proc/thread-self/schedstat`, first field in ns): the machine is
/// shared, so wall time would count other processes' time slices.
fn cpu_time() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| {
            s.split_whitespace()
                .next()
                .and_then(|x| x.parse::<f64>().ok())
        })
        .map(|ns| ns * 1e-9)
        .unwrap_or(f64::NAN)
}

#[allow(clippy::too_many_arguments)]
fn run(label: &str, text: &str, ppc: usize, cells: usize, steps: u64, t: f64, dt: f64, n: f64) {
    let (table, model) = build(text).unwrap();
    let pop = Population {
        fractions: &[1.0],
        cells,
        ppc,
        n,
    };
    let mut b = Box0D::new(table, model, &pop, Temperatures::equal(t), 1);
    b.shuffle = false;
    // Cell volume 1e-15 m^3: F_N/V = n/ppc either way.
    let stride = b.table.vib_stride;
    let mut coll = 0u64;
    let go = |b: &mut Box0D, s0: u64, k: u64| {
        let mut c_acc = 0;
        for s in s0..s0 + k {
            for c in 0..b.cells {
                let r = c * ppc..(c + 1) * ppc;
                let mut rng = stream(1, s, Purpose::GasCollide, c as u64);
                c_acc += b.model.collide_cell(
                    &b.table,
                    CellParticles {
                        position: &b.position[r.clone()],
                        velocity: &mut b.velocity[r.clone()],
                        erot: &mut b.erot[r.clone()],
                        vib: &mut b.vib[r.start * stride..r.end * stride],
                        vib_stride: stride,
                        species: &b.species[r],
                        cell_centre: Vec3::zeros(),
                    },
                    b.weight_over_volume,
                    dt,
                    &mut b.state[c],
                    &mut rng,
                );
            }
        }
        c_acc
    };
    go(&mut b, 0, 5); // warm-up: the cell maxima settle
    let start = Instant::now();
    let cpu0 = cpu_time();
    coll += go(&mut b, 5, steps);
    let wall_clock = start.elapsed().as_secs_f64();
    let wall = cpu_time() - cpu0;
    let ps = (b.len() as u64 * steps) as f64;
    println!(
        "{label}: {} molecules, {} per cell, {steps} steps: {:.3} s CPU ({wall_clock:.3} s wall); {:.3e} collisions/s, {:.1} ns/collision, \
         {:.3e} particle-steps/s (collision phase only), {:.4} collisions per particle-step",
        b.len(),
        ppc,
        wall,
        coll as f64 / wall,
        wall * 1e9 / coll as f64,
        ps / wall,
        coll as f64 / ps
    );
}

fn main() {
    let quick = std::env::args().any(|a| a == "quick");
    let small = std::env::args().any(|a| a == "small");
    let (cells, steps) = if quick {
        (20_000, 10)
    } else if small {
        (2_000, 2000)
    } else {
        (100_000, 40)
    };
    let ar = properties_text(&[AR_SPARTA], "VariableSoftSphere", "Tref 273.15;");
    let ar_vhs = properties_text(&[AR_SPARTA], "VariableHardSphere", "Tref 273.15;");
    let n = 7.07043e22;
    run(
        "argon VSS (SPARTA in.collide)",
        &ar,
        10,
        cells,
        steps,
        273.15,
        7e-9,
        n,
    );
    run(
        "argon VSS, 20 per cell",
        &ar,
        20,
        cells / 2,
        steps,
        273.15,
        7e-9,
        n,
    );
    run("argon VHS", &ar_vhs, 10, cells, steps, 273.15, 7e-9, n);
    let h2o = properties_text(
        &[H2O_BIRD_VIB],
        "LarsenBorgnakkeVariableHardSphere",
        "Tref 273; relaxationCollisionNumber 5; vibrationalRelaxation constant; vibrationalRelaxationCollisionNumber 50;",
    );
    // Same collisions per particle-step as the argon box (nu dt ~ 0.14).
    run(
        "H2O LB-VHS, 3 quantised modes",
        &h2o,
        10,
        cells,
        steps,
        1000.0,
        7e-9,
        3.0e22,
    );
}
