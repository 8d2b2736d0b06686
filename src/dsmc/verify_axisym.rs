//! Axisymmetric gas with radial weighting: the cases of `rarefoam verify axisymCollisionRate`
//! and `axisymUniform`, and the case writer and measurements `tests/dsmc_axisym.rs` uses.
//!
//! The domain is the meridional rectangle x in [0, L], r in [0, R], one cell thick in z with
//! empty front and back (the 2-D axisymmetric mode, `constant/axisymmetricProperties` with
//! `radialExtent R` and a `maxRadialWeightingFactor`), argon (VHS, d_ref 4.17e-10 m, omega 0.81,
//! T_ref 273 K) at 300 K and 1e20 m^-3. The ends and the outer cylinder are specular walls (or
//! FreeStream `patch`es), the axis a symmetryPlane (never reached: r >= 0).
//!
//! * **axisymCollisionRate**: the NTC pair count must use the cell's real-molecule weight
//!   `Fn w_c / V_c` (V_c the volume of revolution). In equilibrium the expected number of accepted
//!   collisions of a cell in a step, given its N_c simulators, is `1/2 N_c (N_c - 1) (Fn w_c / V_c)
//!   <sigma_T c_r> dt` with `<sigma_T c_r> = 4 d_ref^2 sqrt(pi k T_ref / m) (T / T_ref)^(1 - omega)`
//!   (physics.md 6.1: nu = n <sigma_T c_r>). Measured: the accepted collisions of the run over the
//!   sum of that expectation over the cells and steps (T the gas temperature of the step), after
//!   20 warm-up steps in which `dsmcSigmaTcRMax` grows to the cells' largest sigma_T c_r. Its
//!   statistical error is that of a count, 1/sqrt(collisions) (the acceptances are Bernoulli
//!   given the candidates: the true error is a little below); tolerance 4 sigma. Omitting the
//!   weight would give a ratio near 1/5 with factor 10.
//! * **axisymUniform**: a stationary gas in the closed specular cylinder must stay uniform per
//!   unit volume of revolution, whatever the weights (the classic failure of radial weighting is a
//!   density dip or pile-up near the axis). Per radial bin, the time-averaged real number density
//!   over the whole domain's; the error is the largest |bin / domain - 1| and its sigma the
//!   standard error from independent replicas (seeds): clones are correlated with their
//!   originals, so a Poisson error would be wrong.

use super::gas::Gas;
use super::particles::Particles;
use crate::foam::case::{Case, RunTime};
use crate::mesh::track::TrackMesh;
use crate::scene::{RunError, RunResult, StepContext};
use crate::verify::{CaseReport, Rung};
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

/// Boltzmann constant, J/K (CODATA 2018, exact).
const KB: f64 = 1.380649e-23;
/// Argon (Bird 1994, Table A1: VHS d_ref 4.17e-10 m at T_ref 273 K, omega 0.81, m 66.3e-27 kg).
pub const AR_MASS: f64 = 66.3e-27;
pub const AR_D: f64 = 4.17e-10;
pub const AR_OMEGA: f64 = 0.81;
pub const T_REF: f64 = 273.0;

/// An axisymmetric argon case (see the module documentation).
#[derive(Clone, Debug)]
pub struct AxiCase {
    /// Cells along x and r.
    pub cells: [usize; 2],
    pub length: f64,
    pub radius: f64,
    pub thickness: f64,
    pub n_eq: f64,
    /// Number density of dsmcInitialise (0: vacuum) and of the FreeStream, m^-3.
    pub density: f64,
    pub init_density: f64,
    pub temperature: f64,
    /// FreeStream drift and initial velocity (x axial, y radial, z azimuthal), m/s.
    pub velocity: [f64; 3],
    pub dt: f64,
    pub end_steps: usize,
    pub write_steps: usize,
    /// `maxRadialWeightingFactor` (radialExtent is `radius`); `None`: no axisymmetricProperties
    /// (a plain 3-D slab).
    pub max_factor: Option<f64>,
    /// `none` or `VariableHardSphere`.
    pub collision: String,
    pub wall_model: String,
    /// Patch types of the x = 0 end, the x = L end and the outer cylinder: `wall`, `patch` or
    /// `symmetryPlane`.
    pub xlo: String,
    pub xhi: String,
    pub outer: String,
    pub seed: u64,
}

impl Default for AxiCase {
    fn default() -> Self {
        AxiCase {
            cells: [10, 16],
            length: 0.1,
            radius: 0.1,
            thickness: 0.01,
            n_eq: 1e13,
            density: 1e20,
            init_density: 1e20,
            temperature: 300.0,
            velocity: [0.0; 3],
            dt: 5e-6,
            end_steps: 10,
            write_steps: 5,
            max_factor: Some(10.0),
            collision: "VariableHardSphere".into(),
            wall_model: "SpecularReflection".into(),
            xlo: "wall".into(),
            xhi: "wall".into(),
            outer: "wall".into(),
            seed: 1,
        }
    }
}

fn header(class: &str, location: &str, object: &str) -> String {
    format!(
        "FoamFile\n{{\n    version 2.0;\n    format ascii;\n    class {class};\n    location \"{location}\";\n    object {object};\n}}\n"
    )
}

fn io<T>(r: std::io::Result<T>, p: &Path) -> RunResult<T> {
    r.map_err(|e| RunError::Other(format!("{}: {e}", p.display())))
}

/// The mean of 1 / w over the cylinder for `w = 1 + f r / R` (continuous): the simulators per
/// unit of `n V / Fn`, `2 (1/f - ln(1 + f) / f^2)`.
pub fn mean_inverse_weight(f: f64) -> f64 {
    if f <= 0.0 {
        1.0
    } else {
        2.0 * (1.0 / f - (1.0 + f).ln() / (f * f))
    }
}

/// `nEquivalentParticles` giving about `n` simulators at the initial density.
pub fn n_eq_for(o: &AxiCase, n: f64) -> f64 {
    let v = std::f64::consts::PI * o.radius * o.radius * o.length;
    o.density * v * mean_inverse_weight(o.max_factor.unwrap_or(0.0)) / n
}

/// Write the case files (system/, constant/, 0/).
pub fn write_case(dir: &Path, o: &AxiCase) -> RunResult<()> {
    for d in ["system", "constant", "0"] {
        io(fs::create_dir_all(dir.join(d)), dir)?;
    }
    let (l, r, t) = (o.length, o.radius, o.thickness);
    let [nx, ny] = o.cells;
    let any_patch = [&o.xlo, &o.xhi, &o.outer].iter().any(|s| *s == "patch");
    let inflow = if any_patch {
        format!(
            "InflowBoundaryModel FreeStream;\nFreeStreamCoeffs {{ numberDensities {{ Ar {:e}; }} }}\n",
            o.density
        )
    } else {
        "InflowBoundaryModel none;\n".into()
    };
    let [u, v, w] = o.velocity;
    let bc = |kind: &str, t_or_u: bool| -> String {
        match kind {
            "symmetryPlane" => "type symmetryPlane;".into(),
            "wall" if !t_or_u => "type noSlip;".into(),
            "patch" if !t_or_u => format!("type fixedValue; value uniform ({u} {v} {w});"),
            _ => format!("type fixedValue; value uniform {};", o.temperature),
        }
    };
    let fields = |t_or_u: bool| {
        format!(
            "boundaryField {{\n  xlo {{ {} }}\n  xhi {{ {} }}\n  outer {{ {} }}\n  axis {{ type symmetryPlane; }}\n  frontAndBack {{ type empty; }}\n}}\n",
            bc(&o.xlo, t_or_u),
            bc(&o.xhi, t_or_u),
            bc(&o.outer, t_or_u)
        )
    };
    let mut files = vec![
        (
            "system/blockMeshDict",
            format!(
                "{}scale 1;\nvertices ( (0 0 0) ({l} 0 0) ({l} {r} 0) (0 {r} 0) (0 0 {t}) ({l} 0 {t}) ({l} {r} {t}) (0 {r} {t}) );\n\
                 blocks ( hex (0 1 2 3 4 5 6 7) ({nx} {ny} 1) simpleGrading (1 1 1) );\n\
                 boundary (\n  xlo {{ type {}; faces ((0 4 7 3)); }}\n  xhi {{ type {}; faces ((1 2 6 5)); }}\n  \
                 outer {{ type {}; faces ((3 7 6 2)); }}\n  axis {{ type symmetryPlane; faces ((0 1 5 4)); }}\n  \
                 frontAndBack {{ type empty; faces ((0 3 2 1) (4 5 6 7)); }}\n);\n",
                header("dictionary", "system", "blockMeshDict"),
                o.xlo,
                o.xhi,
                o.outer
            ),
        ),
        (
            "system/controlDict",
            format!(
                "{}application rarefoam;\nstartFrom latestTime;\nstartTime 0;\nstopAt endTime;\nendTime {:e};\n\
                 deltaT {:e};\nwriteControl timeStep;\nwriteInterval {};\npurgeWrite 0;\nwriteFormat ascii;\n\
                 writePrecision 12;\nwriteCompression off;\ntimeFormat general;\ntimePrecision 8;\n\
                 runTimeModifiable false;\nseed {};\n",
                header("dictionary", "system", "controlDict"),
                o.end_steps as f64 * o.dt,
                o.dt,
                o.write_steps,
                o.seed
            ),
        ),
        (
            "constant/dsmcProperties",
            format!(
                "{}nEquivalentParticles {:e};\nWallInteractionModel {};\nMixedDiffuseSpecularCoeffs {{ diffuseFraction 0.5; }}\n\
                 BinaryCollisionModel {};\nVariableHardSphereCoeffs {{ Tref {T_REF}; }}\n{inflow}\
                 typeIdList (Ar);\nmoleculeProperties {{ Ar {{ mass {AR_MASS:e}; diameter {AR_D:e}; internalDegreesOfFreedom 0; omega {AR_OMEGA}; }} }}\n",
                header("dictionary", "constant", "dsmcProperties"),
                o.n_eq,
                o.wall_model,
                o.collision
            ),
        ),
        (
            "system/dsmcInitialiseDict",
            format!(
                "{}numberDensities {{ Ar {:e}; }}\ntemperature {};\nvelocity ({u} {v} {w});\n",
                header("dictionary", "system", "dsmcInitialiseDict"),
                o.init_density,
                o.temperature
            ),
        ),
        (
            "0/boundaryT",
            format!(
                "{}dimensions [0 0 0 1 0 0 0];\ninternalField uniform 0;\n{}",
                header("volScalarField", "0", "boundaryT"),
                fields(true)
            ),
        ),
        (
            "0/boundaryU",
            format!(
                "{}dimensions [0 1 -1 0 0 0 0];\ninternalField uniform (0 0 0);\n{}",
                header("volVectorField", "0", "boundaryU"),
                fields(false)
            ),
        ),
    ];
    if let Some(f) = o.max_factor {
        files.push((
            "constant/axisymmetricProperties",
            format!(
                "{}radialExtent {r:e};\nmaxRadialWeightingFactor {f};\n",
                header("dictionary", "constant", "axisymmetricProperties")
            ),
        ));
    }
    for (f, text) in files {
        let p = dir.join(f);
        io(fs::write(&p, text), &p)?;
    }
    Ok(())
}

/// Mesh (built-in blockMesh) and initialise (dsmcInitialise) a written case.
pub fn prepare(dir: &Path) -> RunResult<()> {
    crate::apps::block_mesh::command(dir, None)?;
    crate::apps::dsmc_initialise::command(dir)?;
    Ok(())
}

/// A case opened in memory: the gas of its start time, stepped by [`Opened::step`].
pub struct Opened {
    pub gas: Gas,
    pub seed: u64,
    pub time: f64,
    pub step: u64,
    pub dt: f64,
}

impl Opened {
    pub fn open(dir: &Path) -> RunResult<Opened> {
        let case = Case::open(dir)?;
        let rt = RunTime::start(&case)?;
        let mesh: Arc<TrackMesh> = Arc::new(crate::scene::read_mesh(&case)?);
        let seed = crate::run::run_seed(&case)?;
        let gas = super::build_gas(&case, &mesh, &rt)?
            .ok_or_else(|| RunError::Other("the case has no gas".into()))?;
        Ok(Opened {
            gas,
            seed,
            time: rt.value(),
            step: rt.index().max(0) as u64,
            dt: rt.delta_t(),
        })
    }

    /// One step of the gas, as `rarefoam run` takes it.
    pub fn step(&mut self) -> RunResult<()> {
        let ctx = StepContext {
            seed: self.seed,
            step: self.step + 1,
            time: self.time,
            dt: self.dt,
        };
        self.gas.evolve(&ctx)?;
        self.step += 1;
        self.time += self.dt;
        Ok(())
    }
}

/// Real molecules per radial bin (`bins` equal bins of r over [0, radius], cells by their centroid
/// radius) and the bins' volumes of revolution.
pub fn radial_bins(g: &Gas, bins: usize, radius: f64) -> (Vec<f64>, Vec<f64>) {
    let vols = super::axisym::cell_volumes(&g.mesh);
    let r = g
        .mesh
        .cell_radii()
        .unwrap_or_else(|| g.mesh.geom.cell_centres.iter().map(|c| c.y).collect());
    let mut real = vec![0.0; bins];
    let mut vol = vec![0.0; bins];
    for c in 0..g.mesh.n_cells() {
        let b = ((r[c] / radius * bins as f64) as usize).min(bins - 1);
        let n = (g.cell_start[c + 1] - g.cell_start[c]) as f64;
        real[b] += n * g.axi.real_per_volume[c] * vols[c];
        vol[b] += vols[c];
    }
    (real, vol)
}

/// The translational temperature of the whole gas, each simulator counted with its cell's
/// weight (single species of mass `m`).
pub fn temperature(g: &Gas, m: f64) -> f64 {
    let (mut sw, mut su, mut se) = (0.0, crate::foam::mesh_io::Vec3::zeros(), 0.0);
    for c in 0..g.mesh.n_cells() {
        let w = g.axi.w(c);
        for i in g.cell_start[c] as usize..g.cell_start[c + 1] as usize {
            let u = g.p.velocity[i];
            sw += w;
            su += u * w;
            se += w * u.norm_squared();
        }
    }
    if sw == 0.0 {
        return 0.0;
    }
    let um = su / sw;
    m * (se / sw - um.norm_squared()) / (3.0 * KB)
}

/// `<sigma_T c_r>` of a VHS argon gas in equilibrium at `t` (physics.md 6.1, nu / n).
pub fn sigma_cr_mean(t: f64) -> f64 {
    4.0 * AR_D
        * AR_D
        * (std::f64::consts::PI * KB * T_REF / AR_MASS).sqrt()
        * (t / T_REF).powf(1.0 - AR_OMEGA)
}

/// What [`collision_rate`] measured.
#[derive(Clone, Debug)]
pub struct RateResult {
    /// Accepted collisions over the run.
    pub collisions: f64,
    /// Their expectation given the cell populations (see the module documentation).
    pub expected: f64,
    /// Collisions per simulator and second over the kinetic-theory rate at the initial density
    /// (not conditioned on the cell populations: includes their fluctuations).
    pub nu_ratio: f64,
    pub particle_steps: f64,
    pub particles: usize,
    pub wall_s: f64,
}

/// The collision-rate measurement in a closed specular cylinder of `n` simulators, `warmup`
/// steps not counted then `steps` counted, weighting factor `factor`, seed `seed`, in `dir`
/// (created and removed). The warm-up lets `dsmcSigmaTcRMax` grow from dsmcInitialise's
/// estimate to the largest `sigma_T c_r` of the cell's pairs: until then a candidate above it is
/// accepted with probability 1 instead of its ratio, and the rate is low (by 2-3 % over the first
/// 40 steps in this case).
pub fn collision_rate(
    dir: &Path,
    n: f64,
    warmup: usize,
    steps: usize,
    factor: f64,
    seed: u64,
) -> RunResult<RateResult> {
    let mut o = AxiCase {
        max_factor: Some(factor),
        seed,
        ..Default::default()
    };
    o.n_eq = n_eq_for(&o, n);
    let _ = fs::remove_dir_all(dir);
    write_case(dir, &o)?;
    let t0 = Instant::now();
    let r = (|| {
        prepare(dir)?;
        let mut g = Opened::open(dir)?;
        let particles = g.gas.len();
        let (mut k, mut e, mut ps, mut nsum) = (0.0, 0.0, 0.0, 0.0);
        for s in 0..warmup + steps {
            ps += g.gas.len() as f64;
            g.step()?;
            if s < warmup {
                continue;
            }
            let gas = &g.gas;
            let t = temperature(gas, AR_MASS);
            let sc = sigma_cr_mean(t);
            let mut pairs = 0.0;
            for c in 0..gas.mesh.n_cells() {
                let nc = (gas.cell_start[c + 1] - gas.cell_start[c]) as f64;
                pairs += 0.5 * nc * (nc - 1.0) * gas.axi.real_per_volume[c];
            }
            e += pairs * sc * g.dt;
            k += gas.last_collisions as f64;
            nsum += gas.len() as f64 * sigma_cr_mean(t) * o.density * g.dt;
        }
        Ok(RateResult {
            collisions: k,
            expected: e,
            nu_ratio: 2.0 * k / nsum,
            particle_steps: ps,
            particles,
            wall_s: t0.elapsed().as_secs_f64(),
        })
    })();
    let _ = fs::remove_dir_all(dir);
    r
}

/// What [`uniform`] measured in one replica.
#[derive(Clone, Debug)]
pub struct UniformResult {
    /// Per radial bin: time-averaged real number density over the domain's.
    pub shape: Vec<f64>,
    /// Time-averaged domain number density over the initial one.
    pub density: f64,
    /// Time-averaged temperature, K.
    pub temperature: f64,
    pub particle_steps: f64,
    pub particles: usize,
}

/// A stationary gas in the closed specular cylinder: `n` simulators, `steps` steps of which the
/// first `skip` are not averaged, weighting factor `factor`, `bins` radial bins. With
/// `clone_delete == false` the weights are kept but no simulator is cloned or deleted on a
/// weight change (the classic mistake, for the negative control of the test).
#[allow(clippy::too_many_arguments)]
pub fn uniform(
    dir: &Path,
    n: f64,
    steps: usize,
    skip: usize,
    factor: f64,
    bins: usize,
    seed: u64,
    clone_delete: bool,
) -> RunResult<UniformResult> {
    let mut o = AxiCase {
        max_factor: Some(factor),
        seed,
        ..Default::default()
    };
    o.n_eq = n_eq_for(&o, n);
    let _ = fs::remove_dir_all(dir);
    write_case(dir, &o)?;
    let r = (|| {
        prepare(dir)?;
        let mut g = Opened::open(dir)?;
        if !clone_delete {
            g.gas.axi.weighted = false;
        }
        let particles = g.gas.len();
        let mut real = vec![0.0; bins];
        let mut vol = vec![0.0; bins];
        let (mut tsum, mut ps, mut count) = (0.0, 0.0, 0.0);
        for s in 0..steps {
            ps += g.gas.len() as f64;
            g.step()?;
            if s < skip {
                continue;
            }
            let (re, v) = radial_bins(&g.gas, bins, o.radius);
            for (a, x) in real.iter_mut().zip(&re) {
                *a += x;
            }
            vol.copy_from_slice(&v);
            tsum += temperature(&g.gas, AR_MASS);
            count += 1.0;
        }
        let total: f64 = real.iter().sum::<f64>() / vol.iter().sum::<f64>();
        Ok(UniformResult {
            shape: (0..bins).map(|b| real[b] / vol[b] / total).collect(),
            density: total / count / o.density,
            temperature: tsum / count,
            particle_steps: ps,
            particles,
        })
    })();
    let _ = fs::remove_dir_all(dir);
    r
}

/// Mean and standard error of the mean.
pub fn mean_se(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1.0).max(1.0);
    (m, (var / n).sqrt())
}

fn tmp(name: &str, k: u64) -> PathBuf {
    std::env::temp_dir().join(format!("rarefoam-verify-{name}-{}-{k}", std::process::id()))
}

/// `rarefoam verify axisymCollisionRate`.
pub fn verify_collision_rate(quick: bool) -> RunResult<Vec<CaseReport>> {
    let ladder: &[f64] = if quick {
        &[2e3, 4e3, 8e3]
    } else {
        &[5e3, 2e4, 8e4]
    };
    let steps = if quick { 40 } else { 100 };
    let mut rungs = Vec::new();
    let mut notes = Vec::new();
    for (i, &n) in ladder.iter().enumerate() {
        let r = collision_rate(&tmp("axirate", i as u64), n, 20, steps, 10.0, 1 + i as u64)?;
        let ratio = r.collisions / r.expected;
        let sigma = 1.0 / r.collisions.sqrt();
        notes.push(format!(
            "{} simulators: {:.0} collisions, measured/expected {ratio:.5} (sigma {sigma:.2e}); \
             collisions per simulator over the kinetic-theory rate at the initial density {:.5}",
            r.particles, r.collisions, r.nu_ratio
        ));
        rungs.push(Rung {
            label: format!("particles={} steps=20+{steps}", r.particles),
            work: r.particle_steps,
            run_time_s: r.wall_s,
            value: ratio,
            error: (ratio - 1.0).abs(),
            tolerance: 4.0 * sigma,
        });
    }
    notes
        .push("tolerance 4/sqrt(collisions): the counting error of the accepted collisions".into());
    let pass = rungs.iter().all(|r| r.error <= r.tolerance);
    Ok(vec![CaseReport {
        case: "axisymCollisionRate".into(),
        quantity: "accepted NTC collisions / kinetic-theory expectation, axisymmetric with \
                   radial weighting factor 10"
            .into(),
        expected: 1.0,
        unit: "1".into(),
        rungs,
        pass,
        notes,
    }])
}

/// `rarefoam verify axisymUniform`.
pub fn verify_uniform(quick: bool) -> RunResult<Vec<CaseReport>> {
    let ladder: &[f64] = if quick {
        &[2e3, 4e3, 8e3]
    } else {
        &[4e3, 1.6e4, 6.4e4]
    };
    let (steps, skip, bins) = (120, 20, 8);
    let replicas = 6;
    let mut rungs = Vec::new();
    let mut notes = Vec::new();
    for (i, &n) in ladder.iter().enumerate() {
        let t0 = Instant::now();
        let mut shapes = vec![Vec::new(); bins];
        let mut work = 0.0;
        let mut particles = 0;
        for k in 0..replicas {
            let r = uniform(
                &tmp("axiuni", (i * 100 + k) as u64),
                n,
                steps,
                skip,
                10.0,
                bins,
                1 + k as u64,
                true,
            )?;
            work += r.particle_steps;
            particles = r.particles;
            for (s, x) in shapes.iter_mut().zip(&r.shape) {
                s.push(*x);
            }
        }
        // The bin with the largest deviation, and its replica standard error.
        let (mut err, mut se_at, mut tmax) = (0.0f64, 0.0, 0.0f64);
        for s in &shapes {
            let (m, se) = mean_se(s);
            if (m - 1.0).abs() > err {
                err = (m - 1.0).abs();
                se_at = se;
            }
            tmax = tmax.max((m - 1.0).abs() / se.max(1e-300));
        }
        notes.push(format!(
            "{particles} simulators x {replicas} replicas: max |bin/domain - 1| {err:.2e} \
             (standard error {se_at:.2e}), max |t| {tmax:.2}"
        ));
        rungs.push(Rung {
            label: format!("particles={particles} replicas={replicas} steps={steps}"),
            work,
            run_time_s: t0.elapsed().as_secs_f64(),
            value: 1.0 + err,
            error: err,
            // Student t with 5 degrees of freedom (6 replicas), two-sided 1e-3 over the 8
            // bins (Bonferroni: 1.25e-4 each): 10.67.
            tolerance: 10.67 * se_at,
        });
    }
    let pass = rungs.iter().all(|r| r.error <= r.tolerance);
    Ok(vec![CaseReport {
        case: "axisymUniform".into(),
        quantity: "largest |radial-bin number density / domain number density - 1| of a \
                   stationary gas, radial weighting factor 10"
            .into(),
        expected: 1.0,
        unit: "1".into(),
        rungs,
        pass,
        notes,
    }])
}

/// An empty particle set of the gas's layout (for tests that clear the domain every step).
pub fn empty_like(g: &Gas) -> Particles {
    Particles::new(g.p.vib_stride)
}
