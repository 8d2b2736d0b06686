//! The gas engine in the 2-D axisymmetric mode with radial weighting (docs/dsmc.md, "Axisymmetric
//! gas"). Cases from `rarefoam::verification::dsmc::axisym_case`: argon at 300 K and 1e20 m^-3 in
//! the meridional rectangle x in [0, 0.1], r in [0, 0.1] m (10 x 16 cells), weighting factor 10.

#[path = "common/dsmc.rs"]
mod dsmc_common;
use dsmc_common::cell_values;
use rarefoam::math::erf;
use rarefoam::verification::dsmc::axisym_case::*;
use rarefoam::verification::dsmc::axisym_collision_rate::collision_rate;
use rarefoam::verification::dsmc::axisym_uniform::{uniform, UniformRun};
use rarefoam::verification::report::mean_se;
use std::fs;
use std::path::Path;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_rarefoam");

fn rarefoam(dir: &Path, args: &[&str]) -> (bool, String) {
    let out = Command::new(BIN)
        .args(args)
        .arg("-case")
        .arg(dir)
        .output()
        .expect("run rarefoam");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(!text.contains("panicked"), "panic:\n{text}");
    (out.status.success(), text)
}

fn ok(dir: &Path, args: &[&str]) -> String {
    let (s, t) = rarefoam(dir, args);
    assert!(s, "rarefoam {args:?} failed:\n{t}");
    t
}

/// (a) A stationary gas in a closed specular cylinder with weighting factor 10 stays uniform per
/// unit volume of revolution, and at its temperature.
///
/// Statistics: 10 replicas (seeds) of 8000 simulators, 150 steps (5 us each: about three
/// transits of the radius at the mean speed, 25 collision times), averaged over steps 31-150.
/// Per radial bin (8 bins) the time-averaged density over the domain's, its mean over the
/// replicas and the replicas' standard error (clones move with their originals, so the counts
/// are over-dispersed and a Poisson error would be wrong). |t| below Student's 6.40 (9 degrees
/// of freedom, two-sided 1e-3 over the 8 bins, Bonferroni). The domain density (the total
/// number of real molecules is conserved only on average: clone/delete is a martingale) and the
/// temperature: |t| below 4.78 (9 dof, two-sided 1e-3).
/// The test can fail: the same runs with the weights but without clone/delete (the classic
/// mistake) give |t| far above the bound.
#[test]
fn stationary_gas_stays_uniform_with_radial_weighting() {
    let d = tempfile::tempdir().unwrap();
    let bins = 8;
    let replicas = 10;
    let mut shapes = vec![Vec::new(); bins];
    let mut dens = Vec::new();
    let mut temps = Vec::new();
    for k in 0..replicas {
        let run = UniformRun {
            simulators: 8000.0,
            steps: 150,
            skip: 30,
            factor: 10.0,
            bins,
            seed: 100 + k as u64,
            clone_delete: true,
        };
        let r = uniform(&d.path().join(format!("r{k}")), &run).unwrap();
        for (s, x) in shapes.iter_mut().zip(&r.shape) {
            s.push(*x);
        }
        dens.push(r.density);
        temps.push(r.temperature);
    }
    let mut ses = Vec::new();
    let mut tmax = 0.0f64;
    for (b, s) in shapes.iter().enumerate() {
        let (m, se) = mean_se(s);
        let t = (m - 1.0) / se;
        println!("bin {b}: n/n_domain {m:.5} +- {se:.5} (t {t:+.2})");
        tmax = tmax.max(t.abs());
        ses.push(se);
    }
    assert!(tmax < 6.40, "radial profile not uniform: max |t| {tmax:.2}");
    let (md, sd) = mean_se(&dens);
    let (mt, st) = mean_se(&temps);
    println!("domain density / initial {md:.5} +- {sd:.5}; temperature {mt:.3} +- {st:.3} K");
    assert!(
        ((md - 1.0) / sd).abs() < 4.78,
        "density drifted: {md} +- {sd}"
    );
    assert!(
        ((mt - 300.0) / st).abs() < 4.78,
        "temperature drifted: {mt} +- {st}"
    );
    // Negative control: no clone/delete (weights kept).
    let mut tbad = 0.0f64;
    for k in 0..2 {
        let run = UniformRun {
            simulators: 8000.0,
            steps: 150,
            skip: 30,
            factor: 10.0,
            bins,
            seed: 200 + k as u64,
            clone_delete: false,
        };
        let r = uniform(&d.path().join(format!("bad{k}")), &run).unwrap();
        for (x, se) in r.shape.iter().zip(&ses) {
            tbad = tbad.max(((x - 1.0) / se).abs());
        }
    }
    println!("without clone/delete: max |t| {tbad:.1}");
    assert!(
        tbad > 6.40 * 3.0,
        "the test cannot see a missing clone/delete"
    );
}

/// (b) The equilibrium collision rate with weights agrees with kinetic theory (physics.md 6.1):
/// the accepted collisions over their expectation `sum 1/2 N_c (N_c - 1) Fn w_c / V_c <sigma_T
/// c_r> dt`. 30 000 simulators (190 per cell), 20 warm-up steps (dsmcSigmaTcRMax grows to the
/// cells' largest sigma_T c_r; before, the rate is low by 2-3 %), then 100 counted steps, about
/// 2.2e5 collisions: the counting error 1/sqrt(collisions) = 0.21 %, tolerance 4 of those.
/// Without the weight in the pair count each cell would collide 1/w_c (1/1.3 to 1/10.7) as often.
#[test]
fn collision_rate_with_weights_matches_kinetic_theory() {
    let d = tempfile::tempdir().unwrap();
    let r = collision_rate(&d.path().join("c"), 3e4, 20, 100, 10.0, 7).unwrap();
    let ratio = r.collisions / r.expected;
    let sigma = 1.0 / r.collisions.sqrt();
    println!(
        "{} simulators, {} collisions: measured/expected {ratio:.5} (sigma {sigma:.5}); per \
         simulator over nu(n0) {:.5}",
        r.particles, r.collisions, r.nu_ratio
    );
    assert!(r.collisions > 5e4);
    assert!(
        (ratio - 1.0).abs() < 4.0 * sigma,
        "collision rate {ratio} (sigma {sigma})"
    );
}

fn files(dir: &Path) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    fn walk(base: &Path, d: &Path, out: &mut Vec<std::path::PathBuf>) {
        for e in fs::read_dir(d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(base, &p, out);
            } else {
                out.push(p.strip_prefix(base).unwrap().to_path_buf());
            }
        }
    }
    walk(dir, dir, &mut out);
    out.sort();
    out
}

fn copy_dir(a: &Path, b: &Path) {
    fs::create_dir_all(b).unwrap();
    for f in files(a) {
        let t = b.join(&f);
        fs::create_dir_all(t.parent().unwrap()).unwrap();
        fs::copy(a.join(&f), t).unwrap();
    }
}

fn compare_times(a: &Path, b: &Path, time: &str) {
    let fa = files(&a.join(time));
    let fb = files(&b.join(time));
    assert_eq!(fa, fb, "different files in {time}");
    assert!(fa.len() > 20, "too few files written: {fa:?}");
    for f in &fa {
        let x = fs::read(a.join(time).join(f)).unwrap();
        let y = fs::read(b.join(time).join(f)).unwrap();
        assert!(x == y, "{time}/{} differs", f.display());
    }
}

fn set_end(dir: &Path, end: f64) {
    let p = dir.join("system/controlDict");
    let s = fs::read_to_string(&p).unwrap();
    let s: String = s
        .lines()
        .map(|l| {
            if l.starts_with("endTime") {
                format!("endTime {end:e};")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    fs::write(&p, s + "\n").unwrap();
}

/// (c) Restart is byte-exact, and the result is the same for 1 and 2 threads: FreeStream on both
/// ends (drift 300 m/s along the axis), a mixed diffuse/specular outer wall, VHS collisions,
/// weighting factor 10 (clone/delete every step), 12 steps = 6 + restart + 6.
#[test]
fn restart_is_bit_exact_for_1_and_2_threads() {
    let d = tempfile::tempdir().unwrap();
    let base = d.path().join("base");
    let mut o = AxiCase {
        xlo: "patch".into(),
        xhi: "patch".into(),
        outer: "wall".into(),
        wall_model: "MixedDiffuseSpecular".into(),
        velocity: [300.0, 0.0, 0.0],
        end_steps: 12,
        write_steps: 6,
        ..Default::default()
    };
    o.n_eq = n_eq_for(&o, 5000.0);
    write_case(&base, &o).unwrap();
    ok(&base, &["blockMesh"]);
    ok(&base, &["dsmcInitialise"]);
    let full1 = d.path().join("full1");
    let full2 = d.path().join("full2");
    let split = d.path().join("split");
    for c in [&full1, &full2, &split] {
        copy_dir(&base, c);
    }
    ok(&full1, &["run", "--threads", "1"]);
    ok(&full2, &["run", "--threads", "2"]);
    set_end(&split, 6.0 * o.dt);
    ok(&split, &["run", "--threads", "2"]);
    set_end(&split, 12.0 * o.dt);
    ok(&split, &["run", "--threads", "1"]);
    let end = "6e-05";
    assert!(full1.join(end).is_dir(), "{:?}", files(&full1));
    compare_times(&full1, &full2, end);
    compare_times(&full1, &split, end);
    compare_times(&full1, &full2, "3e-05");
    // The fields are densities per unit volume of revolution: the initial rhoN is the
    // initial density within the Poisson error of the cell (the fill is per tet floor +
    // Bernoulli, below Poisson), 5 sigma.
    let vals = cell_values(&base.join("0/rhoN"), 160);
    assert_eq!(vals.len(), 160);
    let counts = cell_values(&base.join("0/dsmcRhoN"), 160);
    let mut worst = 0.0f64;
    for (v, n) in vals.iter().zip(&counts) {
        let t = (v / 1e20 - 1.0) * n.max(1.0).sqrt();
        worst = worst.max(t.abs());
    }
    assert!(
        worst < 5.0,
        "initial rhoN not the initial density: worst |t| {worst}"
    );
}

/// (d) FreeStream on axisymmetric faces: the number of real molecules entering through the
/// x = 0 end (a disc, area pi R^2) and the outer cylinder (2 pi R L) matches the Maxwellian flux
/// n sqrt(kT / 2 pi m) (exp(-s^2) + sqrt(pi) s (1 + erf s)) (Bird 1994 eq. 4.22) through those
/// areas of revolution, and the entry points on the end are distributed in proportion to r.
///
/// Vacuum, no collisions, 1e-8 s steps (a molecule moves 4 um, 1e-3 of a cell, so it stays in
/// the cell it entered); after each step the molecules are counted and removed. Total: the
/// inserted count per face is exact to within one simulator per face (the accumulated flux's
/// remainder), plus the clone/delete noise of the few that changed cell (4 sigma, sigma from the
/// step-to-step spread, which over-estimates it: the remainders make the steps anti-correlated).
/// Distribution: in each end cell (r1..r2) u = (r^2 - r1^2) / (r2^2 - r1^2) is uniform; chi-square
/// over 10 bins below 27.88 (9 dof, p = 1e-3). Against points uniform in r (no r weighting) the
/// same chi-square is huge (the test can fail).
#[test]
fn freestream_flux_through_surfaces_of_revolution() {
    let d = tempfile::tempdir().unwrap();
    let dir = d.path().join("f");
    let mut o = AxiCase {
        xlo: "patch".into(),
        xhi: "wall".into(),
        outer: "patch".into(),
        collision: "none".into(),
        init_density: 0.0,
        velocity: [300.0, 0.0, 0.0],
        dt: 1e-8,
        n_eq: 1e9,
        ..Default::default()
    };
    o.end_steps = 1;
    write_case(&dir, &o).unwrap();
    prepare(&dir).unwrap();
    let mut g = Opened::open(&dir).unwrap();
    assert!(g.gas.axi.active && g.gas.axi.weighted);
    let (nx, ny) = (o.cells[0], o.cells[1]);
    let (dx, dr) = (o.length / nx as f64, o.radius / ny as f64);
    let steps = 100;
    let mut per_step = Vec::new();
    let mut hist = [0.0f64; 10];
    let mut hist_flat = [0.0f64; 10];
    for _ in 0..steps {
        g.step().unwrap();
        let gas = &g.gas;
        let mut real = 0.0;
        for c in 0..gas.mesh.n_cells() {
            let (a, b) = (gas.cell_start[c] as usize, gas.cell_start[c + 1] as usize);
            real += (b - a) as f64 * o.n_eq * gas.axi.w(c);
            let cc = gas.mesh.geom.cell_centres[c];
            let j = (cc.y / dr) as usize;
            if cc.x < dx && j + 1 < ny {
                let (r1, r2) = (j as f64 * dr, (j + 1) as f64 * dr);
                for i in a..b {
                    let r = gas.p.position[i].y;
                    let u = ((r * r - r1 * r1) / (r2 * r2 - r1 * r1)).clamp(0.0, 0.999999);
                    hist[(u * 10.0) as usize] += 1.0;
                    let u = ((r - r1) / (r2 - r1)).clamp(0.0, 0.999999);
                    hist_flat[(u * 10.0) as usize] += 1.0;
                }
            }
        }
        per_step.push(real);
        let empty = empty_like(&g.gas);
        g.gas.replace_particles(empty);
    }
    // Analytic Maxwellian flux (Bird 1994 eq. 4.22).
    let kb = 1.380649e-23;
    let m = AR_MASS;
    let flux = |s: f64| {
        o.density
            * (kb * o.temperature / (2.0 * std::f64::consts::PI * m)).sqrt()
            * ((-s * s).exp() + std::f64::consts::PI.sqrt() * s * (1.0 + erf(s)))
    };
    let mps = (2.0 * kb * o.temperature / m).sqrt();
    let a_end = std::f64::consts::PI * o.radius * o.radius;
    let a_outer = 2.0 * std::f64::consts::PI * o.radius * o.length;
    let expected = (a_end * flux(o.velocity[0] / mps) + a_outer * flux(0.0)) * o.dt * steps as f64;
    let total: f64 = per_step.iter().sum();
    let (_, se) = mean_se(&per_step);
    let sigma = se * steps as f64;
    // One simulator per face of the largest weight, per face (16 + 10 faces).
    let remainder = 26.0 * o.n_eq * 11.0;
    println!(
        "real molecules entered {total:.6e}, expected {expected:.6e} (ratio {:.5}), simulators \
         per step {:.0}, bound {:.2e} + 4 x {sigma:.2e}",
        total / expected,
        total / steps as f64 / (o.n_eq * 8.0),
        remainder
    );
    assert!(
        (total - expected).abs() < remainder + 4.0 * sigma,
        "flux {total:e} against {expected:e}"
    );
    assert!(sigma < 0.01 * expected, "too noisy to test: {sigma:e}");
    let chi2 = |h: &[f64; 10]| {
        let n: f64 = h.iter().sum();
        h.iter()
            .map(|x| (x - n / 10.0).powi(2) / (n / 10.0))
            .sum::<f64>()
    };
    let (c_r, c_flat) = (chi2(&hist), chi2(&hist_flat));
    println!(
        "entry points: {} in the end cells, chi-square in r^2 {c_r:.1}, in r {c_flat:.0}",
        hist.iter().sum::<f64>()
    );
    assert!(hist.iter().sum::<f64>() > 2e4);
    assert!(c_r < 27.88, "entry points not proportional to r: {hist:?}");
    assert!(
        c_flat > 10.0 * 27.88,
        "the test cannot see a wrong radial distribution"
    );
}

/// Bad input: an axisymmetric case whose mesh has y < 0, or a negative weighting factor, is
/// refused by dsmcInitialise, check and run with an error naming the file (no panic).
#[test]
fn bad_axisymmetric_input_is_an_error() {
    let d = tempfile::tempdir().unwrap();
    // y < 0: the block shifted down by 1 cm.
    let c = d.path().join("neg");
    let o = AxiCase::default();
    write_case(&c, &o).unwrap();
    let p = c.join("system/blockMeshDict");
    let s = fs::read_to_string(&p).unwrap().replace(
        "vertices ( (0 0 0) (0.1 0 0) (0.1 0.1 0) (0 0.1 0) (0 0 0.01) (0.1 0 0.01) (0.1 0.1 0.01) (0 0.1 0.01) )",
        "vertices ( (0 -0.01 0) (0.1 -0.01 0) (0.1 0.1 0) (0 0.1 0) (0 -0.01 0.01) (0.1 -0.01 0.01) (0.1 0.1 0.01) (0 0.1 0.01) )",
    );
    assert!(s.contains("-0.01"), "{s}");
    fs::write(&p, s).unwrap();
    ok(&c, &["blockMesh"]);
    for cmd in ["dsmcInitialise", "check", "run"] {
        let (good, text) = rarefoam(&c, &[cmd]);
        assert!(!good, "{cmd} accepted y < 0:\n{text}");
        assert!(
            text.contains("axisymmetricProperties") && text.contains("y < 0"),
            "{cmd}: {text}"
        );
    }
    // A negative weighting factor.
    let c = d.path().join("factor");
    write_case(
        &c,
        &AxiCase {
            max_factor: Some(-1.0),
            ..Default::default()
        },
    )
    .unwrap();
    ok(&c, &["blockMesh"]);
    let (good, text) = rarefoam(&c, &["dsmcInitialise"]);
    assert!(!good, "{text}");
    assert!(text.contains("maxRadialWeightingFactor"), "{text}");
    // Two cells thick in z: not the 2-D axisymmetric mode.
    let c = d.path().join("thick");
    write_case(&c, &AxiCase::default()).unwrap();
    let p = c.join("system/blockMeshDict");
    let s = fs::read_to_string(&p)
        .unwrap()
        .replace("(10 16 1)", "(10 16 2)");
    fs::write(&p, s).unwrap();
    ok(&c, &["blockMesh"]);
    let (good, text) = rarefoam(&c, &["dsmcInitialise"]);
    println!("two cells thick: {text}");
    assert!(!good, "a mesh two cells thick in z was accepted:\n{text}");
    assert!(text.contains("axisymmetricProperties"), "{text}");
}

/// The tutorial tutorials/lunarPSI/axisymmetricPlume runs (200 steps instead of 3200) and the gas
/// next to the nozzle exit has the exit density: the jet (s = U / sqrt(2kT/m) = 5.1) puts
/// n_exit = 2e22 m^-3 into the cells it has filled (the backward half-range flux is exp(-26) of
/// the forward one, and the lateral expansion from the lip reaches 0.2 x 1.5 mm = 0.3 mm in from
/// r = 8.1 mm, outside the rows tested). Mean over the 16 rows r < 6.5 mm of the last cell before
/// the exit plane, against 2e22 within 5 sigma, sigma^2 = sum_j rhoN_j^2 / N_j / 16^2 with N_j the
/// row's simulators (Poisson per cell; the inflow's counts are below Poisson: a bound).
#[test]
fn plume_tutorial_runs_and_fills_the_exit_cells() {
    let d = tempfile::tempdir().unwrap();
    let c = d.path().join("plume");
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("tutorials/lunarPSI/axisymmetricPlume");
    // Only the case's input (not a mesh, a filled start time or time directories a local
    // ./Allrun may have left in the source tree).
    for f in files(&src) {
        let keep = f.starts_with("system")
            || (f.starts_with("constant") && !f.starts_with("constant/polyMesh"))
            || f == Path::new("0/boundaryT")
            || f == Path::new("0/boundaryU");
        if keep {
            let t = c.join(&f);
            fs::create_dir_all(t.parent().unwrap()).unwrap();
            fs::copy(src.join(&f), t).unwrap();
        }
    }
    let p = c.join("system/controlDict");
    let s = fs::read_to_string(&p).unwrap();
    let s = s
        .replace("endTime         8e-06;", "endTime         5e-07;")
        .replace("writeInterval   800;", "writeInterval   200;");
    assert!(s.contains("5e-07"));
    fs::write(&p, s).unwrap();
    ok(&c, &["blockMesh"]);
    ok(&c, &["check"]);
    ok(&c, &["dsmcInitialise"]);
    let log = ok(&c, &["run"]);
    assert!(log.contains("step 200"), "{log}");
    let n_cells = rarefoam::foam::mesh_io::PolyMesh::read(&c.join("constant/polyMesh"))
        .unwrap()
        .n_cells();
    let read = |name: &str| cell_values(&c.join("5e-07").join(name), n_cells);
    let rho = read("rhoN");
    let sims = read("dsmcRhoN");
    // Block A (cells 0..800: i + 40 j, i = 39 next to the exit plane, j = 0..19 up to 8.1 mm).
    let rows: Vec<usize> = (0..16).map(|j| 39 + 40 * j).collect();
    let mean = rows.iter().map(|&c| rho[c]).sum::<f64>() / rows.len() as f64;
    let n: f64 = rows.iter().map(|&c| sims[c]).sum();
    let var: f64 = rows
        .iter()
        .map(|&c| rho[c] * rho[c] / sims[c].max(1.0))
        .sum::<f64>()
        / (rows.len() * rows.len()) as f64;
    let sigma = var.sqrt() / 2e22;
    let rel = (mean / 2e22 - 1.0).abs();
    println!(
        "exit cells: rhoN {mean:.4e} from {n} simulators (relative error {rel:.4}, sigma {sigma:.4})"
    );
    assert!(n > 400.0, "too few simulators to test: {n}");
    assert!(rel < 5.0 * sigma, "exit density {mean:e}, not 2e22");
}
