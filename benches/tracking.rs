//! Tracking benchmark: particle moves and crossings per second on a ~1M-cell axis-aligned hex box,
//! the same box rotated (a general hex mesh: planar faces, not axis-aligned), SPARTA's
//! free-molecular box (40 x 50 x 50 cells, 1e6 particles, specular walls) and a polyhedral mesh
//! (Debian's polyDualMesh of a blockMesh box), single thread and two threads, for each tracking
//! path (`auto`: boxes, face planes, tets as the cells allow; `planar`: face planes and tets;
//! `off`: tets only); and the time to locate 1e6 random points in the 1M-cell mesh.
//!
//! `cargo bench --bench tracking`. Knobs (environment): `TRACKING_BENCH_CELLS` (cells per side of
//! the hex box, default 100), `TRACKING_BENCH_N` (particles, default 5e6), `TRACKING_BENCH_STEPS`
//! (default 4), `TRACKING_BENCH_CFL` (displacement per step in cell sizes, default 0.5: DSMC keeps
//! it below one), `TRACKING_BENCH_DUAL` (blockMesh cells per side before polyDualMesh, default 40;
//! 0 skips it), `TRACKING_BENCH_THREADS` (comma-separated, default "1,2"), `TRACKING_BENCH_PATHS`
//! (comma-separated of auto, planar, off; default "auto,planar,off"), `TRACKING_BENCH_MESHES`
//! (comma-separated of box, rotated, sparta, dual; default all), `TRACKING_BENCH_SPARTA_N`
//! (particles in the SPARTA box, default 1e6).
//!
//! The particles are sorted by cell before every step (the DSMC time step sorts them by cell for
//! the collisions); only the moves are timed.

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use rarefoam::foam::mesh_io::{PolyMesh, Vec3};
use rarefoam::mesh::generate::hex_box;
use rarefoam::mesh::track::fast::FastPath;
use rarefoam::mesh::track::{Outcome, Particles, TrackMesh};
use rayon::prelude::*;
use std::time::Instant;

fn env<T: std::str::FromStr>(key: &str, default: T) -> T {
    std::env::var(key)
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

/// CPU time of this process's threads in seconds: the sum over /proc/self/task/*/schedstat of the
/// time on a CPU (nanoseconds; the clock ticks of /proc/self/stat are too coarse for a 30 ms step).
/// On a shared machine the moves per CPU-second are the per-core speed; the wall-clock rate also
/// counts the time the threads waited for a core.
fn cpu_seconds() -> f64 {
    let mut ns = 0u64;
    if let Ok(dir) = std::fs::read_dir("/proc/self/task") {
        for e in dir.flatten() {
            let s = std::fs::read_to_string(e.path().join("schedstat")).unwrap_or_default();
            ns += s
                .split_whitespace()
                .next()
                .and_then(|v| v.parse::<u64>().ok())
                .unwrap_or(0);
        }
    }
    ns as f64 * 1e-9
}

fn bbox(mesh: &PolyMesh) -> (Vec3, Vec3) {
    let mut lo = Vec3::repeat(f64::INFINITY);
    let mut hi = Vec3::repeat(f64::NEG_INFINITY);
    for p in &mesh.points {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    (lo, hi)
}

fn particles(tm: &TrackMesh, n: usize, speed: f64, seed: u64) -> Particles {
    let (lo, hi) = bbox(&tm.mesh);
    let chunk = 1 << 16;
    // Candidates uniform in the bounding box; those outside the mesh are dropped below.
    let cand: Vec<(Vec3, Vec3)> = (0..n.div_ceil(chunk))
        .into_par_iter()
        .flat_map_iter(|c| {
            let mut rng = Pcg64::seed_from_u64(seed ^ (c as u64).wrapping_mul(0x9E37_79B9));
            let m = chunk.min(n - c * chunk);
            (0..m)
                .map(|_| {
                    let x = Vec3::new(
                        rng.gen_range(lo.x..hi.x),
                        rng.gen_range(lo.y..hi.y),
                        rng.gen_range(lo.z..hi.z),
                    );
                    let u = Vec3::new(
                        rng.gen_range(-1.0..1.0),
                        rng.gen_range(-1.0..1.0),
                        rng.gen_range(-1.0..1.0),
                    ) * speed;
                    (x, u)
                })
                .collect::<Vec<_>>()
        })
        .collect();
    // Sort by a 64^3 bin of the bounding box (z, y, x major to minor) before locating, then by
    // cell: a DSMC step sorts its particles by cell, which gives the tracking its memory locality.
    let key = |x: &Vec3| -> u64 {
        let b = |d: usize| (((x[d] - lo[d]) / (hi[d] - lo[d]) * 64.0) as u64).min(63);
        (b(2) << 12) | (b(1) << 6) | b(0)
    };
    let mut cand = cand;
    cand.par_sort_unstable_by_key(|(x, _)| key(x));
    let inside: Vec<(Vec3, Vec3)> = cand
        .into_par_iter()
        .filter(|(x, _)| tm.locate(x).is_ok())
        .collect();
    let (pos, vel): (Vec<Vec3>, Vec<Vec3>) = inside.into_iter().unzip();
    let mut p = Particles::default();
    tm.place(&mut p, &pos, &vel).unwrap();
    sort_by_cell(&mut p);
    p
}

/// Counting sort of the particles by cell (what the time step does after the move).
fn sort_by_cell(p: &mut Particles) {
    let mut order: Vec<usize> = (0..p.len()).collect();
    order.par_sort_by_key(|&i| p.tet[i].cell);
    p.position = order.iter().map(|&i| p.position[i]).collect();
    p.velocity = order.iter().map(|&i| p.velocity[i]).collect();
    p.tet = order.iter().map(|&i| p.tet[i]).collect();
}

fn bench_mesh(name: &str, mut tm: TrackMesh, n_candidates: usize, k: &Knobs) {
    let (steps, cfl, threads, paths) = (k.steps, k.cfl, &k.threads, &k.paths);
    for kind in tm.boundary.kinds.iter_mut() {
        *kind = rarefoam::mesh::boundary::PatchKind::Symmetry;
    }
    let vol: f64 = tm.geom.cell_volumes.iter().sum();
    let h = (vol / tm.n_cells() as f64).cbrt();
    // |u| averages ~0.96 for u uniform in [-1,1]^3: dt = cfl * h.
    let dt = cfl * h;
    let t = Instant::now();
    // Candidates in the bounding box scaled by its volume over the mesh's, so that about
    // `n_candidates` particles land inside (the rotated box fills a third of its bounding box).
    let (lo, hi) = bbox(&tm.mesh);
    let bvol = (hi - lo).iter().product::<f64>();
    let n_candidates = (n_candidates as f64 * bvol / vol).round() as usize;
    let base = particles(&tm, n_candidates, 1.0, 7);
    let n = base.len();
    println!(
        "{name}: {} cells, {n} particles (of {} candidates in the bounding box) placed in {:.2} s",
        tm.n_cells(),
        n_candidates,
        t.elapsed().as_secs_f64()
    );
    for &path in paths.iter() {
        tm.set_fast_path(path);
        let mut reference: Option<Vec<Vec3>> = None;
        for &th in threads.iter() {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(th)
                .build()
                .unwrap();
            let mut p = base.clone();
            let mut o = vec![Outcome::Done; p.len()];
            let (secs, cpu, crossings) = pool.install(|| {
                // One warm-up step (not timed).
                tm.move_all(&mut p, dt, &mut o).unwrap();
                let mut secs = 0.0;
                let mut cpu = 0.0;
                let mut c = 0;
                for _ in 0..steps {
                    sort_by_cell(&mut p);
                    // Let the sort's idle workers go to sleep before the CPU clock starts.
                    std::thread::sleep(std::time::Duration::from_millis(20));
                    let c0 = cpu_seconds();
                    let t = Instant::now();
                    c += tm.move_all(&mut p, dt, &mut o).unwrap();
                    secs += t.elapsed().as_secs_f64();
                    cpu += cpu_seconds() - c0;
                }
                (secs, cpu, c)
            });
            let moves = (n * steps) as f64;
            println!(
                "{name}: path {path:?} (tet/planar/box cells {:?}): {th} thread(s): {:.3e} moves/s \
                 wall ({:.3e} per core), {:.3e} moves per CPU-second, {:.3e} crossings/s wall, \
                 {:.3e} crossings per CPU-second, {:.2} crossings per move, {:.2} s wall, {:.2} s \
                 CPU for {steps} steps",
                tm.fast.counts,
                moves / secs,
                moves / secs / th as f64,
                moves / cpu,
                crossings as f64 / secs,
                crossings as f64 / cpu,
                crossings as f64 / moves,
                secs,
                cpu
            );
            match &reference {
                None => reference = Some(p.position.clone()),
                Some(r) => assert!(*r == p.position, "results differ between thread counts"),
            }
        }
    }
}

/// The benchmark's knobs (see the module documentation).
struct Knobs {
    side: usize,
    n: usize,
    steps: usize,
    cfl: f64,
    dual: usize,
    threads: Vec<usize>,
    paths: Vec<FastPath>,
    meshes: Vec<String>,
    sparta_n: usize,
}

impl Knobs {
    fn from_env() -> Knobs {
        Knobs {
            side: env("TRACKING_BENCH_CELLS", 100),
            n: env("TRACKING_BENCH_N", 5_000_000),
            steps: env("TRACKING_BENCH_STEPS", 4),
            cfl: env("TRACKING_BENCH_CFL", 0.5),
            dual: env("TRACKING_BENCH_DUAL", 40),
            threads: env("TRACKING_BENCH_THREADS", "1,2".to_string())
                .split(',')
                .filter_map(|s| s.trim().parse().ok())
                .collect(),
            paths: env("TRACKING_BENCH_PATHS", "auto,planar,off".to_string())
                .split(',')
                .map(|s| match s.trim() {
                    "auto" => FastPath::Auto,
                    "planar" => FastPath::Planar,
                    "off" => FastPath::Off,
                    other => {
                        panic!("TRACKING_BENCH_PATHS: unknown path '{other}' (auto, planar, off)")
                    }
                })
                .collect(),
            meshes: env(
                "TRACKING_BENCH_MESHES",
                "box,rotated,sparta,dual".to_string(),
            )
            .split(',')
            .map(|s| s.trim().to_string())
            .collect(),
            sparta_n: env("TRACKING_BENCH_SPARTA_N", 1_000_000),
        }
    }

    fn wants(&self, mesh: &str) -> bool {
        self.meshes.iter().any(|m| m == mesh)
    }
}

fn main() {
    let k = Knobs::from_env();
    if k.wants("box") || k.wants("rotated") {
        bench_boxes(&k);
    }
    if k.wants("sparta") {
        // SPARTA's free-molecular benchmark box: 40 x 50 x 50 cells, specular walls.
        let mut mesh = hex_box([40, 50, 50], Vec3::zeros(), Vec3::new(0.8, 1.0, 1.0));
        for p in mesh.patches.iter_mut() {
            p.patch_type = "symmetryPlane".into();
        }
        let tm = TrackMesh::new(mesh).unwrap();
        bench_mesh("SPARTA free-molecular box 40x50x50", tm, k.sparta_n, &k);
    }
    if k.dual > 0 && k.wants("dual") {
        let Some(mesh) = dual_mesh(k.dual) else {
            println!("polyDualMesh not installed: polyhedral benchmark skipped");
            return;
        };
        let tm = TrackMesh::new(mesh).unwrap();
        let n_dual = (k.n / 5).max(1);
        bench_mesh(&format!("polyDualMesh of {}^3", k.dual), tm, n_dual, &k);
    }
}

/// The hex box (and point location in it) and the same box rotated.
fn bench_boxes(k: &Knobs) {
    let side = k.side;
    let t = Instant::now();
    let mut mesh = hex_box([side; 3], Vec3::zeros(), Vec3::repeat(1.0));
    for p in mesh.patches.iter_mut() {
        p.patch_type = "symmetryPlane".into();
    }
    let tm = TrackMesh::new(mesh.clone()).unwrap();
    println!(
        "hex box {side}^3: {} cells, TrackMesh built in {:.2} s",
        tm.n_cells(),
        t.elapsed().as_secs_f64()
    );
    bench_locate(&tm, &k.threads);
    if k.wants("box") {
        bench_mesh(&format!("hex box {side}^3"), tm, k.n, k);
    } else {
        drop(tm);
    }
    if k.wants("rotated") {
        // The same box rotated about (1, 2, 3) by 0.7 rad: every face planar, none
        // axis-aligned (a general hex mesh for the face-plane path).
        let r = nalgebra::Rotation3::from_axis_angle(
            &nalgebra::Unit::new_normalize(Vec3::new(1.0, 2.0, 3.0)),
            0.7,
        );
        for p in mesh.points.iter_mut() {
            *p = r * *p;
        }
        let tm = TrackMesh::new(mesh).unwrap();
        bench_mesh(&format!("rotated hex box {side}^3"), tm, k.n, k);
    }
}

/// Point location: 1e6 random points.
fn bench_locate(tm: &TrackMesh, threads: &[usize]) {
    let mut rng = Pcg64::seed_from_u64(1);
    let pts: Vec<Vec3> = (0..1_000_000)
        .map(|_| Vec3::new(rng.gen(), rng.gen(), rng.gen()))
        .collect();
    for &th in threads {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(th)
            .build()
            .unwrap();
        let t = Instant::now();
        let found = pool.install(|| pts.par_iter().filter(|x| tm.locate(x).is_ok()).count());
        println!(
            "locate 1e6 random points in {} cells, {th} thread(s): {:.2} s ({found} found)",
            tm.n_cells(),
            t.elapsed().as_secs_f64()
        );
        assert_eq!(found, pts.len());
    }
}

/// Debian's polyDualMesh of a blockMesh box of `dual`^3 cells (`None` without OpenFOAM).
fn dual_mesh(dual: usize) -> Option<PolyMesh> {
    if !std::path::Path::new("/usr/bin/polyDualMesh").exists() {
        return None;
    }
    let dir = tempfile::tempdir().unwrap();
    let case = dir.path();
    std::fs::create_dir_all(case.join("system")).unwrap();
    std::fs::write(
        case.join("system/controlDict"),
        "FoamFile { version 2.0; format ascii; class dictionary; object controlDict; }\n\
         application blockMesh; startFrom startTime; startTime 0; stopAt endTime; endTime 1;\n\
         deltaT 1; writeControl timeStep; writeInterval 1; writeFormat binary;\n\
         writePrecision 17; writeCompression off; timeFormat general; timePrecision 6;\n",
    )
    .unwrap();
    std::fs::write(
        case.join("system/fvSchemes"),
        "FoamFile { version 2.0; format ascii; class dictionary; object fvSchemes; }\n\
         ddtSchemes { default Euler; } gradSchemes { default Gauss linear; }\n\
         divSchemes { default none; } laplacianSchemes { default Gauss linear corrected; }\n\
         interpolationSchemes { default linear; } snGradSchemes { default corrected; }\n",
    )
    .unwrap();
    std::fs::write(
        case.join("system/fvSolution"),
        "FoamFile { version 2.0; format ascii; class dictionary; object fvSolution; }\n",
    )
    .unwrap();
    std::fs::write(
        case.join("system/blockMeshDict"),
        format!(
            "FoamFile {{ version 2.0; format ascii; class dictionary; object blockMeshDict; }}\n\
             convertToMeters 1;\n\
             vertices ( (0 0 0) (1 0 0) (1 1 0) (0 1 0) (0 0 1) (1 0 1) (1 1 1) (0 1 1) );\n\
             blocks ( hex (0 1 2 3 4 5 6 7) ({dual} {dual} {dual}) simpleGrading (1 1 1) );\n\
             edges (); boundary ( walls {{ type wall; faces ( (0 4 7 3) (1 2 6 5) (0 1 5 4)\n\
             (3 7 6 2) (0 3 2 1) (4 5 6 7) ); }} ); mergePatchPairs ();\n"
        ),
    )
    .unwrap();
    for (tool, args) in [
        ("blockMesh", vec![]),
        ("polyDualMesh", vec!["80", "-overwrite"]),
    ] {
        let out = std::process::Command::new(format!("/usr/bin/{tool}"))
            .args(&args)
            .current_dir(case)
            .env("WM_PROJECT_DIR", "/usr/share/openfoam")
            .output()
            .unwrap();
        assert!(out.status.success(), "{tool} failed");
    }
    Some(PolyMesh::read(&case.join("constant/polyMesh")).unwrap())
}
