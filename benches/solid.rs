//! Solid-cloud benchmark without gas: parcel-steps per second of the move (gravity, walls with
//! restitution), with and without stochastic collisions, on one and two threads; and the Haff
//! cooling verification ladder with its run times.
//!
//! `cargo bench --bench solid`. Knobs: `SOLID_BENCH_CELLS` (cells per side, default 30),
//! `SOLID_BENCH_DENSITY` (parcels per m3 of the unit box, default 2e5), `SOLID_BENCH_STEPS`
//! (default 20), `SOLID_BENCH_THREADS` (default "1,2"), `SOLID_BENCH_HAFF` (1 runs the full Haff
//! ladder, default 0).

use rarefoam::config::cloud::CloudConfig;
use rarefoam::foam::mesh_io::Vec3;
use rarefoam::mesh::generate::hex_box;
use rarefoam::mesh::track::TrackMesh;
use rarefoam::scene::StepContext;
use rarefoam::solid::SolidCloud;
use std::sync::Arc;
use std::time::Instant;

fn env<T: std::str::FromStr>(key: &str, default: T) -> T {
    std::env::var(key)
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

fn cloud(mesh: &Arc<TrackMesh>, density: f64, collisions: bool) -> SolidCloud {
    let dir = tempfile::tempdir().unwrap();
    let c = dir.path().join("constant");
    std::fs::create_dir_all(&c).unwrap();
    let coll = if collisions {
        "stochasticCollisionModel stochasticHardSphere; stochasticHardSphereCoeffs { e 0.85; \
         initialRelativeSpeed 1; }"
    } else {
        ""
    };
    std::fs::write(
        c.join("kinematicCloudProperties"),
        format!(
            "FoamFile {{ version 2.0; format ascii; class dictionary; object x; }}\n\
             solution {{ active true; coupled false; transient yes; }}\n\
             constantProperties {{ rho0 3100; T0 200; Cp0 2180; }}\n\
             subModels {{ particleForces {{ gravity {{ value (0 0 -1.62); }} }}\n\
             injectionModels {{ f {{ type regionFill; parcelBasisType fixed; nParticle 25; SOI 0; \
             U0 (0 0 0); numberDensity {}; region {{ type box; min (0 0 0); max (1 1 1); }} \
             sizeDistribution {{ type fixedValue; fixedValueDistribution {{ value 2.8e-4; }} }} \
             }} }}\n patchInteractionModel standardWallInteraction; \
             standardWallInteractionCoeffs {{ type rebound; e 0.85; mu 0; }} {coll} }}\n",
            density * 25.0
        ),
    )
    .unwrap();
    let cfg = CloudConfig::read(&c, "kinematicCloud", mesh).unwrap();
    SolidCloud::new(cfg, mesh.clone()).unwrap()
}

fn main() {
    let n = env("SOLID_BENCH_CELLS", 30usize);
    let density = env("SOLID_BENCH_DENSITY", 2e5f64);
    let steps = env("SOLID_BENCH_STEPS", 20u64);
    let threads: Vec<usize> = env("SOLID_BENCH_THREADS", "1,2".to_string())
        .split(',')
        .filter_map(|s| s.parse().ok())
        .collect();
    let mut m = hex_box([n, n, n], Vec3::zeros(), Vec3::new(1.0, 1.0, 1.0));
    for p in &mut m.patches {
        p.patch_type = "wall".into();
    }
    let mesh = Arc::new(TrackMesh::new(m).unwrap());
    // Speeds of a few cells per step: dt such that a parcel at 1 m/s crosses half a cell.
    let dt = 0.5 / n as f64;
    for collisions in [false, true] {
        for &t in &threads {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .unwrap();
            pool.install(|| {
                let mut c = cloud(&mesh, density, collisions);
                let ctx = |s: u64| StepContext {
                    seed: 1,
                    step: s,
                    time: (s - 1) as f64 * dt,
                    dt,
                };
                c.advance(&ctx(1)).unwrap();
                // Random velocities of order 1 m/s (isotropic), seeded.
                let mut r = rarefoam::rng::seeded(3);
                for v in c.parcels.velocity.iter_mut() {
                    *v = rarefoam::solid::collide::isotropic(&mut r);
                }
                let start = Instant::now();
                for s in 2..2 + steps {
                    c.advance(&ctx(s)).unwrap();
                }
                let wall = start.elapsed().as_secs_f64();
                let ps = c.parcels.len() as f64 * steps as f64;
                println!(
                    "solid move{}: {} parcels, {n}^3 cells, {steps} steps, {t} thread(s): {:.3e} \
                     parcel-steps/s ({:.3e} per thread), {:.3} us per parcel-step; bounces {}, \
                     collisions {}",
                    if collisions { " + collisions" } else { "" },
                    c.parcels.len(),
                    ps / wall,
                    ps / wall / t as f64,
                    wall / ps * 1e6 * t as f64,
                    c.stats.bounces,
                    c.stats.collide.collisions
                );
            });
        }
    }
    let quick = env("SOLID_BENCH_HAFF", 0u32) == 0;
    let r = rarefoam::verification::solid::haff::haff_e09(quick).unwrap();
    println!("{}", serde_json::to_string_pretty(&r).unwrap());
}
