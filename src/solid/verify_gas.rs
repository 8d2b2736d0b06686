//! `rarefoam verify` cases of the solid phase that need a DSMC gas: `fm-drag-sphere`,
//! `fm-heat-sphere`, `two-way-balance`, `stiff-drag`.
//!
//! Every case runs the real engines: a case directory is written into a temporary folder (an
//! argon box with cyclic patches on all six sides, so the gas is closed and uniform, with VHS
//! collisions), meshed by the built-in blockMesh, filled by dsmcInitialise with a drifting
//! Maxwellian, and stepped through `Scene` phase by phase.
//!
//! Statistical errors are batch means: the run's steps are cut into [`BLOCKS`] consecutive
//! blocks (each several collision times long, so the blocks are nearly independent), and the
//! standard error of a mean is the scatter of the block means over sqrt(BLOCKS). Tolerances are
//! [`K_SIGMA`] of those (the t distribution with 15 degrees of freedom puts 0.1 % beyond 4.07).
#![allow(clippy::needless_range_loop)]

use super::gallis::{
    cell_sum, drag_coefficient, heat_hat, speed_moments, Exchange, GasCell, Surface, K_B,
};
use crate::dsmc::GasPhase;
use crate::foam::case::{Case, RunTime};
use crate::foam::mesh_io::Vec3;
use crate::scene::{Phase, RunError, RunResult, Scene, StepContext};
use crate::verify::{CaseReport, Rung};
use std::fs;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Batch-means blocks per run.
pub const BLOCKS: usize = 16;
/// Standard errors allowed.
pub const K_SIGMA: f64 = 4.5;
/// Argon (Bird 1994, table A1), as the DSMC tests use it.
pub const AR_MASS: f64 = 66.3e-27;
const T_GAS: f64 = 300.0;
const N_GAS: f64 = 1e20;

fn header(class: &str, object: &str) -> String {
    format!(
        "FoamFile\n{{\n    version 2.0;\n    format ascii;\n    class {class};\n    object {object};\n}}\n"
    )
}

fn io<T>(r: std::io::Result<T>, p: &Path) -> RunResult<T> {
    r.map_err(|e| RunError::Other(format!("{}: {e}", p.display())))
}

/// A periodic argon box.
#[derive(Clone, Debug)]
pub struct PeriodicBox {
    pub cells: usize,
    pub size: f64,
    pub simulators: f64,
    pub velocity: Vec3,
    pub dt: f64,
    pub steps: usize,
    /// `constant/kinematicCloudProperties` body (no header) and `constant/parcelPositions`
    /// points, if the case has a cloud.
    pub cloud: Option<(String, Vec<Vec3>)>,
    pub seed: u64,
}

/// Write the case into `dir`, mesh and initialise it, and build its scene.
pub fn periodic_scene(dir: &Path, o: &PeriodicBox) -> RunResult<(Case, Scene)> {
    let _ = fs::remove_dir_all(dir);
    for d in ["system", "constant", "0"] {
        io(fs::create_dir_all(dir.join(d)), dir)?;
    }
    let n = o.cells;
    let l = o.size;
    let n_eq = N_GAS * l * l * l / o.simulators;
    let u = o.velocity;
    let pairs = [
        ("xMin", "xMax", "(0 4 7 3)", "(1 2 6 5)"),
        ("yMin", "yMax", "(0 1 5 4)", "(3 7 6 2)"),
        ("zMin", "zMax", "(0 3 2 1)", "(4 5 6 7)"),
    ];
    let mut patches = String::new();
    let mut bt = String::new();
    for (a, b, fa, fb) in pairs {
        patches.push_str(&format!(
            "  {a} {{ type cyclic; neighbourPatch {b}; faces ({fa}); }}\n  {b} {{ type cyclic; neighbourPatch {a}; faces ({fb}); }}\n"
        ));
        bt.push_str(&format!(
            "  {a} {{ type cyclic; }}\n  {b} {{ type cyclic; }}\n"
        ));
    }
    let mut files = vec![
        (
            "system/blockMeshDict".to_string(),
            format!(
                "{}scale {l};\nvertices ( (0 0 0) (1 0 0) (1 1 0) (0 1 0) (0 0 1) (1 0 1) (1 1 1) (0 1 1) );\n\
                 blocks ( hex (0 1 2 3 4 5 6 7) ({n} {n} {n}) simpleGrading (1 1 1) );\n\
                 boundary (\n{patches});\n",
                header("dictionary", "blockMeshDict")
            ),
        ),
        (
            "system/controlDict".to_string(),
            format!(
                "{}application dsmcFoam;\nstartFrom startTime;\nstartTime 0;\nstopAt endTime;\nendTime {:e};\n\
                 deltaT {:e};\nwriteControl timeStep;\nwriteInterval {};\npurgeWrite 0;\nwriteFormat ascii;\n\
                 writePrecision 12;\nwriteCompression off;\ntimeFormat general;\ntimePrecision 6;\n\
                 runTimeModifiable false;\nseed {};\n",
                header("dictionary", "controlDict"),
                o.steps as f64 * o.dt,
                o.dt,
                o.steps,
                o.seed
            ),
        ),
        (
            "constant/dsmcProperties".to_string(),
            format!(
                "{}nEquivalentParticles {n_eq:e};\nWallInteractionModel SpecularReflection;\n\
                 BinaryCollisionModel VariableHardSphere;\nVariableHardSphereCoeffs {{ Tref 273; }}\n\
                 InflowBoundaryModel none;\ntypeIdList (Ar);\n\
                 moleculeProperties {{ Ar {{ mass {AR_MASS:e}; diameter 4.17e-10; internalDegreesOfFreedom 0; omega 0.81; }} }}\n",
                header("dictionary", "dsmcProperties")
            ),
        ),
        (
            "system/dsmcInitialiseDict".to_string(),
            format!(
                "{}numberDensities {{ Ar {N_GAS:e}; }}\ntemperature {T_GAS};\nvelocity ({} {} {});\n",
                header("dictionary", "dsmcInitialiseDict"),
                u.x,
                u.y,
                u.z
            ),
        ),
        (
            "0/boundaryT".to_string(),
            format!(
                "{}dimensions [0 0 0 1 0 0 0];\ninternalField uniform 0;\nboundaryField {{\n{bt}}}\n",
                header("volScalarField", "boundaryT")
            ),
        ),
        (
            "0/boundaryU".to_string(),
            format!(
                "{}dimensions [0 1 -1 0 0 0 0];\ninternalField uniform (0 0 0);\nboundaryField {{\n{bt}}}\n",
                header("volVectorField", "boundaryU")
            ),
        ),
    ];
    if let Some((cloud, points)) = &o.cloud {
        files.push((
            "constant/kinematicCloudProperties".to_string(),
            format!(
                "{}{cloud}",
                header("dictionary", "kinematicCloudProperties")
            ),
        ));
        let mut s = format!(
            "{}{}\n(\n",
            header("vectorField", "parcelPositions"),
            points.len()
        );
        for p in points {
            s.push_str(&format!("({:e} {:e} {:e})\n", p.x, p.y, p.z));
        }
        s.push_str(")\n");
        files.push(("constant/parcelPositions".to_string(), s));
    }
    for (f, text) in files {
        let p = dir.join(f);
        io(fs::write(&p, text), &p)?;
    }
    crate::apps::block_mesh::command(dir, None)?;
    crate::apps::dsmc_initialise::command(dir)?;
    let case = Case::open(dir)?;
    let rt = RunTime::start(&case)?;
    let scene = Scene::build(&case, &rt)?;
    Ok((case, scene))
}

/// A temporary case folder, removed on drop.
pub struct TempCase(pub PathBuf);
impl TempCase {
    pub fn new(tag: &str) -> TempCase {
        use std::sync::atomic::{AtomicU64, Ordering};
        static N: AtomicU64 = AtomicU64::new(0);
        TempCase(std::env::temp_dir().join(format!(
            "rarefoam-verify-{tag}-{}-{}",
            std::process::id(),
            N.fetch_add(1, Ordering::Relaxed)
        )))
    }
}
impl Drop for TempCase {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.0);
    }
}

fn gas_of(p: &dyn Phase) -> &crate::dsmc::gas::Gas {
    &p.as_any()
        .downcast_ref::<GasPhase>()
        .expect("the first phase is the gas")
        .gas
}

/// Mean and standard error by batch means of a per-step series.
pub fn batch_mean(x: &[f64]) -> (f64, f64) {
    let b = BLOCKS.min(x.len()).max(1);
    let per = x.len() / b;
    let means: Vec<f64> = (0..b)
        .map(|k| x[k * per..(k + 1) * per].iter().sum::<f64>() / per as f64)
        .collect();
    let mean = means.iter().sum::<f64>() / b as f64;
    let var = means.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / (b as f64 - 1.0).max(1.0);
    (mean, (var / b as f64).sqrt())
}

// ------------------------------------------------------------------------------------------
// fm-drag-sphere, fm-heat-sphere

/// The table of physics.md 1.3.
pub const S_TABLE: [f64; 6] = [0.1, 0.5, 1.0, 2.0, 5.0, 10.0];

/// The surfaces and sphere temperatures tried: (label, surface, T_p/T nominal).
pub fn fm_surfaces() -> Vec<(&'static str, Surface, f64)> {
    let diffuse = Surface {
        specular: 0.0,
        accommodation: 1.0,
    };
    vec![
        ("diffuse Tp=T", diffuse, 1.0),
        ("diffuse Tp=T/2", diffuse, 0.5),
        (
            "specular",
            Surface {
                specular: 1.0,
                accommodation: 1.0,
            },
            1.0,
        ),
        (
            "eps=0.2 alpha=0.89 Tp=T/2",
            Surface {
                specular: 0.2,
                accommodation: 0.89,
            },
            0.5,
        ),
    ]
}

/// One run of a fixed sphere (at rest, one in every cell) in the drifting gas: per surface the
/// measured and closed-form force along the drift and the measured and closed-form heat, in
/// units of `pi R^2 n m v_m^3` (heat) and `1/2 n m U^2 pi R^2` (force, i.e. C_D).
#[derive(Clone, Debug)]
pub struct FmResult {
    pub s: f64,
    /// Per surface: (C_D measured, its standard error, C_D closed form, d C_D / d ln T).
    pub drag: Vec<(f64, f64, f64, f64)>,
    /// Per surface: (Q measured, standard error, closed form, incident energy flux, dQ/d ln T),
    /// all over `pi R^2 n m v_m^3 (1-eps) alpha` (zero for the specular surface).
    pub heat: Vec<(f64, f64, f64, f64, f64)>,
    pub simulators: f64,
    pub work: f64,
    pub wall_s: f64,
}

/// Steps before the averaging starts (4 mean collision times): dsmcInitialise's sample of the
/// Maxwellian has per-component variances that differ by O(sqrt(2/N)); the collisions relax
/// that anisotropy, to which the closed forms at the measured (isotropic) T are sensitive at
/// large s.
pub const WARM_UP: usize = 4;

/// Run the fixed-sphere case at speed ratio `s` with `simulators` DSMC simulators for `steps`.
pub fn fm_sphere_run(s: f64, simulators: f64, steps: usize, seed: u64) -> RunResult<FmResult> {
    let vm = (2.0 * K_B * T_GAS / AR_MASS).sqrt();
    let lambda =
        1.0 / (std::f64::consts::SQRT_2 * std::f64::consts::PI * 4.17e-10_f64.powi(2) * N_GAS);
    let cbar = (8.0 * K_B * T_GAS / (std::f64::consts::PI * AR_MASS)).sqrt();
    // dt = the mean collision time, so that a block of steps/16 >= 4 steps spans several
    // correlation times of the cell sums (the molecules' velocities and the gas's stress
    // relax in about one collision time): the block means are then nearly independent.
    let dt = lambda / cbar;
    let tmp = TempCase::new("fm");
    let o = PeriodicBox {
        cells: 5,
        size: 0.05,
        simulators,
        velocity: Vec3::new(s * vm, 0.0, 0.0),
        dt,
        steps,
        cloud: None,
        seed,
    };
    let clock = Instant::now();
    let (_case, mut scene) = periodic_scene(&tmp.0, &o)?;
    let surfaces = fm_surfaces();
    let d = 1e-5;
    let area = std::f64::consts::PI * 0.25 * d * d;
    let mut series_f = vec![Vec::with_capacity(steps); surfaces.len()];
    let mut series_q = vec![Vec::with_capacity(steps); surfaces.len()];
    let mut work = 0.0;
    let (mut u_gas, mut t_gas, mut n_gas) = (0.0, 0.0, 0.0);
    for step in 1..=(WARM_UP + steps) as u64 {
        let ctx = StepContext {
            seed,
            step,
            time: (step - 1) as f64 * dt,
            dt,
        };
        scene.step(&ctx)?;
        let gas = gas_of(&*scene.phases[0]);
        let n_cells = gas.mesh.n_cells();
        work += gas.p.len() as f64;
        if step <= WARM_UP as u64 {
            continue;
        }
        let sp = &gas.species().species;
        let mass: Vec<f64> = sp.iter().map(|s| s.mass).collect();
        let zeta: Vec<f64> = sp.iter().map(|s| s.rot_dof).collect();
        // The gas state (conserved in the closed periodic box by the collisions and the move).
        let np = gas.p.len() as f64;
        let mean = gas.p.velocity.iter().fold(Vec3::zeros(), |a, v| a + v) / np;
        let c2 = gas
            .p
            .velocity
            .iter()
            .map(|v| (v - mean).norm_squared())
            .sum::<f64>()
            / np;
        u_gas = mean.x;
        t_gas = AR_MASS * c2 / (3.0 * K_B);
        let vol: f64 = gas.mesh.geom.cell_volumes.iter().sum();
        n_gas = np * gas.props.n_equivalent / vol;
        for (k, (_, surf, tr)) in surfaces.iter().enumerate() {
            let mut sum = Exchange::default();
            let tp = tr * T_GAS;
            for c in 0..n_cells {
                let r = gas.cell_start[c] as usize..gas.cell_start[c + 1] as usize;
                let cell = GasCell {
                    velocity: &gas.p.velocity[r.clone()],
                    species: &gas.p.species[r.clone()],
                    e_rot: &gas.p.erot[r.clone()],
                    species_mass: &mass,
                    species_zeta: &zeta,
                    weight: gas.props.n_equivalent,
                    volume: gas.mesh.geom.cell_volumes[c],
                };
                let x = cell_sum(&cell, &Vec3::zeros(), d, tp, *surf);
                sum.force += x.force;
                sum.heat_a += x.heat_a - x.heat_b * tp;
            }
            series_f[k].push(sum.force.x / n_cells as f64);
            series_q[k].push(sum.heat_a / n_cells as f64);
        }
    }
    let vm_m = (2.0 * K_B * t_gas / AR_MASS).sqrt();
    let s_m = u_gas / vm_m;
    let fscale = 0.5 * n_gas * AR_MASS * u_gas * u_gas * area;
    let mut drag = Vec::new();
    let mut heat = Vec::new();
    for (k, (_, surf, tr)) in surfaces.iter().enumerate() {
        let tp = tr * T_GAS;
        // The closed forms as functions of the gas temperature (U, n, Tp fixed), for the
        // sensitivity to the finite gas's departure from a Maxwellian at its measured T.
        let cd = |t: f64| drag_coefficient(u_gas / (2.0 * K_B * t / AR_MASS).sqrt(), *surf, tp / t);
        let qh = |t: f64| {
            let v = (2.0 * K_B * t / AR_MASS).sqrt();
            heat_hat(u_gas / v, tp / t) * (v / vm_m).powi(3)
        };
        let h = 1e-4;
        let dlt =
            |f: &dyn Fn(f64) -> f64| (f(t_gas * (1.0 + h)) - f(t_gas * (1.0 - h))) / (2.0 * h);
        let (f, fe) = batch_mean(&series_f[k]);
        drag.push((f / fscale, fe / fscale, cd(t_gas), dlt(&cd)));
        let f_heat = (1.0 - surf.specular) * surf.accommodation;
        let qscale = area * n_gas * AR_MASS * vm_m.powi(3) * f_heat;
        let (q, qe) = batch_mean(&series_q[k]);
        if f_heat > 0.0 {
            heat.push((
                q / qscale,
                qe / qscale,
                qh(t_gas),
                0.5 * speed_moments(s_m).1,
                dlt(&qh),
            ));
        } else {
            heat.push((q, qe, 0.0, 0.0, 0.0));
        }
    }
    Ok(FmResult {
        s,
        drag,
        heat,
        simulators,
        work,
        wall_s: clock.elapsed().as_secs_f64(),
    })
}

fn fm_ladder(quick: bool) -> &'static [(f64, usize)] {
    if quick {
        &[(2000.0, 64), (8000.0, 64)]
    } else {
        &[(4000.0, 64), (16000.0, 128), (64000.0, 256), (64000.0, 512)]
    }
}

fn fm_case(quick: bool, heat: bool) -> RunResult<Vec<CaseReport>> {
    let ladder = fm_ladder(quick);
    let surfaces = fm_surfaces();
    // runs[rung][s]
    let mut runs = Vec::new();
    for (k, &(n, steps)) in ladder.iter().enumerate() {
        let mut row = Vec::new();
        for (j, &s) in S_TABLE.iter().enumerate() {
            row.push(fm_sphere_run(s, n, steps, 100 + 10 * k as u64 + j as u64)?);
        }
        runs.push(row);
    }
    let mut out = Vec::new();
    for (si, (label, surf, _)) in surfaces.iter().enumerate() {
        if heat && surf.specular == 1.0 {
            continue;
        }
        for (j, &s) in S_TABLE.iter().enumerate() {
            let mut rungs = Vec::new();
            for (k, &(n, steps)) in ladder.iter().enumerate() {
                let r = &runs[k][j];
                let (value, error, tolerance) = if heat {
                    // Relative to the incident energy flux <|c|^3>/2: the net heat is the
                    // difference of two fluxes of that size and vanishes near Tp = T at small s,
                    // where a relative error of the net heat would not measure anything.
                    let (q, qe, qc, qin, dq) = r.heat[si];
                    let v = (q - qc) / qin;
                    let _ = dq;
                    (v, v.abs(), K_SIGMA * qe / qin)
                } else {
                    let (f, fe, fc, _) = r.drag[si];
                    (f / fc, (f / fc - 1.0).abs(), K_SIGMA * fe / fc)
                };
                rungs.push(Rung {
                    label: format!("simulators={n} steps={steps}"),
                    work: r.work,
                    run_time_s: r.wall_s,
                    value,
                    error,
                    tolerance,
                });
            }
            let pass = rungs.iter().all(|r| r.error <= r.tolerance)
                && (quick || rungs.last().is_some_and(|r| r.error < 0.01));
            out.push(CaseReport {
                case: if heat { "fm-heat-sphere" } else { "fm-drag-sphere" }.into(),
                quantity: if heat {
                    format!(
                        "(Q - Q_closed)/(incident energy flux), s = {s}, {label} (Q_closed/(pi R^2 \
                         n m v_m^3 (1-eps) alpha) = {:.4} at the nominal state)",
                        heat_hat(s, surfaces[si].2)
                    )
                } else {
                    format!(
                        "C_D/C_D,closed, s = {s}, {label} (C_D,closed = {:.4} at the nominal state)",
                        drag_coefficient(s, *surf, surfaces[si].2)
                    )
                },
                expected: if heat { 0.0 } else { 1.0 },
                unit: "1".into(),
                rungs,
                pass,
                notes: vec![
                    "a sphere at rest in every cell of a closed periodic argon box (VHS \
                     collisions, n = 1e20 m^-3, T = 300 K, drift s v_m along x), Gallis cell sums \
                     (the production cell_sum) time-averaged; closed form of physics.md 1.3 at \
                     the gas's own U and T (conserved by the closed box)"
                        .into(),
                    if heat {
                        "error = |Q - Q_closed| / (the incident energy flux <|c|^3>/2 in the same \
                         units); tolerance 4.5 batch-means standard errors (16 blocks) after 4 \
                         warm-up steps"
                            .into()
                    } else {
                        "error = |C_D/C_D,closed - 1|; tolerance 4.5 batch-means standard \
                         errors (16 blocks) after 4 warm-up steps; the full ladder also requires < 1 % at its top"
                            .into()
                    },
                ],
            });
        }
    }
    Ok(out)
}

/// `fm-drag-sphere`.
pub fn fm_drag_sphere(quick: bool) -> RunResult<Vec<CaseReport>> {
    fm_case(quick, false)
}

/// `fm-heat-sphere`.
pub fn fm_heat_sphere(quick: bool) -> RunResult<Vec<CaseReport>> {
    fm_case(quick, true)
}

// ------------------------------------------------------------------------------------------
// two-way-balance

/// The cloud file of the coupled cases: parcels of `w_s` grains of diameter `d` at rest,
/// free-molecular drag and heat with the given coupling (diffuse, alpha = 0.89).
pub fn coupled_cloud(coupling: &str, w_s: f64, d: f64, rho: f64, extra: &str) -> String {
    format!(
        "solution {{ active true; coupled true; transient yes; }}\n\
         constantProperties {{ rho0 {rho:e}; T0 150; Cp0 800; }}\n\
         subModels {{ particleForces {{ freeMolecularDrag {{ specularFraction 0.1; \
         thermalAccommodation 0.89; coupling {coupling}; {extra} }} }}\n\
         injectionModels {{ m {{ type manualInjection; parcelBasisType fixed; nParticle {w_s:e}; \
         SOI 0; positionsFile \"parcelPositions\"; U0 (0 0 0); sizeDistribution {{ type \
         fixedValue; fixedValueDistribution {{ value {d:e}; }} }} }} }}\n\
         patchInteractionModel standardWallInteraction; standardWallInteractionCoeffs {{ \
         type rebound; e 1; mu 0; }}\nheatTransferModel freeMolecular; }}\n"
    )
}

/// Points at the centres of the cells of an n^3 box of side l.
pub fn cell_centres(n: usize, l: f64) -> Vec<Vec3> {
    let h = l / n as f64;
    let mut v = Vec::new();
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                v.push(Vec3::new(
                    (i as f64 + 0.5) * h,
                    (j as f64 + 0.5) * h,
                    (k as f64 + 0.5) * h,
                ));
            }
        }
    }
    v
}

/// Result of a coupled balance run.
#[derive(Clone, Debug, Default)]
pub struct Balance {
    /// Momentum (x) and energy the gas lost to the parcels in the solid steps.
    pub gas_loss_p: f64,
    pub gas_loss_e: f64,
    /// The square root of the sums of the squared per-simulator changes (the standard deviation
    /// of the gas loss about its expectation, the deflections being independent).
    pub sigma_p: f64,
    pub sigma_e: f64,
    /// Momentum (x) and energy (kinetic + thermal, all grains) the parcels gained.
    pub gain_p: f64,
    pub gain_e: f64,
    /// Total (gas + parcels) momentum (x) and energy change over the run, and the largest
    /// per-step |gas loss - parcels' gain| (momentum x, energy).
    pub total_dp: f64,
    pub total_de: f64,
    pub worst_step_p: f64,
    pub worst_step_e: f64,
    /// Scales: the gas's total |momentum| (x) and energy.
    pub gas_p: f64,
    pub gas_e: f64,
    pub deflections: u64,
    pub work: f64,
    pub wall_s: f64,
}

fn solid_of(p: &dyn Phase) -> &super::SolidCloud {
    p.as_any()
        .downcast_ref::<super::SolidCloud>()
        .expect("the second phase is the solid")
}

fn totals(gas: &crate::dsmc::gas::Gas, s: &super::SolidCloud) -> (f64, f64, f64, f64) {
    let w = gas.props.n_equivalent;
    let sp = &gas.species().species;
    let (mut pg, mut eg) = (0.0, 0.0);
    for j in 0..gas.p.len() {
        let m = sp[gas.p.species[j] as usize].mass;
        pg += w * m * gas.p.velocity[j].x;
        eg += w * (0.5 * m * gas.p.velocity[j].norm_squared() + gas.p.erot[j]);
    }
    let p = &s.parcels;
    let (mut ps, mut es) = (0.0, 0.0);
    for i in 0..p.len() {
        let m = p.grain_mass(i) * p.n_particle[i];
        ps += m * p.velocity[i].x;
        es += m * (0.5 * p.velocity[i].norm_squared() + p.cp[i] * p.temperature[i]);
    }
    (pg, eg, ps, es)
}

/// A closed periodic argon box drifting at 300 m/s with a parcel of `w_s` grains at rest at the
/// centre of each of its 5^3 cells, `coupling` twoWayIndirect or twoWayDirect.
pub fn balance_run(
    coupling: &str,
    simulators: f64,
    steps: usize,
    w_s: f64,
    seed: u64,
) -> RunResult<Balance> {
    let tmp = TempCase::new("balance");
    let dt = 2e-6;
    let o = PeriodicBox {
        cells: 5,
        size: 0.05,
        simulators,
        velocity: Vec3::new(300.0, 0.0, 0.0),
        dt,
        steps,
        cloud: Some((
            coupled_cloud(coupling, w_s, 1e-5, 3000.0, ""),
            cell_centres(5, 0.05),
        )),
        seed,
    };
    let clock = Instant::now();
    let (_case, mut scene) = periodic_scene(&tmp.0, &o)?;
    if scene.phases.len() != 2 {
        return Err(RunError::Other(
            "two-way-balance: expected a gas and a solid phase".into(),
        ));
    }
    let mut b = Balance::default();
    let mut v0: Vec<Vec3> = Vec::new();
    let mut r0: Vec<f64> = Vec::new();
    let mut first = None;
    let (mut var_p, mut var_e) = (0.0, 0.0);
    for step in 1..=steps as u64 {
        let ctx = StepContext {
            seed,
            step,
            time: (step - 1) as f64 * dt,
            dt,
        };
        let mut gas = scene.phases.remove(0);
        gas.step(&ctx, &mut scene.phases)?;
        let mut solid = scene.phases.remove(0);
        if let Some(c) = solid.as_any_mut().downcast_mut::<super::SolidCloud>() {
            // The parcels come with the first step's injection (idempotent within a step).
            c.inject_due(&ctx)?;
        }
        if first.is_none() {
            first = Some(totals(gas_of(&*gas), solid_of(&*solid)));
        }
        {
            let g = gas_of(&*gas);
            v0.clear();
            v0.extend_from_slice(&g.p.velocity);
            r0.clear();
            r0.extend_from_slice(&g.p.erot);
        }
        let (ip, ie) = {
            let s = solid_of(&*solid);
            (s.stats.gas_impulse.x, s.stats.gas_energy)
        };
        let mut others = vec![gas];
        solid.step(&ctx, &mut others)?;
        let gas = others.remove(0);
        let g = gas_of(&*gas);
        let w = g.props.n_equivalent;
        let sp = &g.species().species;
        let (mut dp, mut de) = (0.0, 0.0);
        for j in 0..g.p.len() {
            let m = sp[g.p.species[j] as usize].mass;
            let a = w * m * (g.p.velocity[j].x - v0[j].x);
            let e = w
                * (0.5 * m * (g.p.velocity[j].norm_squared() - v0[j].norm_squared()) + g.p.erot[j]
                    - r0[j]);
            dp += a;
            de += e;
            var_p += a * a;
            var_e += e * e;
        }
        b.work += g.p.len() as f64;
        let s = solid_of(&*solid);
        let (gp, ge) = (s.stats.gas_impulse.x - ip, s.stats.gas_energy - ie);
        b.gas_loss_p -= dp;
        b.gas_loss_e -= de;
        b.gain_p += gp;
        b.gain_e += ge;
        b.worst_step_p = b.worst_step_p.max((dp + gp).abs());
        b.worst_step_e = b.worst_step_e.max((de + ge).abs());
        b.deflections = s.stats.deflections;
        scene.phases.push(gas);
        scene.phases.push(solid);
    }
    let (pg0, eg0, ps0, es0) = first.unwrap_or_default();
    let (pg1, eg1, ps1, es1) = totals(gas_of(&*scene.phases[0]), solid_of(&*scene.phases[1]));
    b.total_dp = (pg1 + ps1) - (pg0 + ps0);
    b.total_de = (eg1 + es1) - (eg0 + es0);
    b.gas_p = pg0.abs();
    b.gas_e = eg0;
    b.sigma_p = var_p.sqrt();
    b.sigma_e = var_e.sqrt();
    b.wall_s = clock.elapsed().as_secs_f64();
    Ok(b)
}

/// `two-way-balance`: momentum and energy, twoWayIndirect (conserving on average) and
/// twoWayDirect (conserving exactly).
pub fn two_way_balance(quick: bool) -> RunResult<Vec<CaseReport>> {
    let ladder: &[(f64, usize)] = if quick {
        &[(8000.0, 40), (16000.0, 80)]
    } else {
        &[(8000.0, 40), (16000.0, 80), (64000.0, 160), (128000.0, 320)]
    };
    let mut out = Vec::new();
    for coupling in ["twoWayIndirect", "twoWayDirect"] {
        let mut rp = Vec::new();
        let mut re = Vec::new();
        for (k, &(n, steps)) in ladder.iter().enumerate() {
            let b = balance_run(coupling, n, steps, 1e5, 300 + k as u64)?;
            let label = format!("simulators={n} steps={steps} deflections={}", b.deflections);
            let (tp, te) = if coupling == "twoWayDirect" {
                // Exact per deflection: round-off of the sums (1e-9 of the gas's total momentum
                // and energy, which the per-simulator sums carry).
                (1e-9 * b.gas_p / b.gain_p, 1e-9 * b.gas_e / b.gain_e.abs())
            } else {
                (
                    K_SIGMA * b.sigma_p / b.gain_p,
                    K_SIGMA * b.sigma_e / b.gain_e.abs(),
                )
            };
            let vp = b.gas_loss_p / b.gain_p;
            let ve = b.gas_loss_e / b.gain_e;
            rp.push(Rung {
                label: label.clone(),
                work: b.work,
                run_time_s: b.wall_s,
                value: vp,
                error: (vp - 1.0).abs(),
                tolerance: tp,
            });
            re.push(Rung {
                label,
                work: b.work,
                run_time_s: b.wall_s,
                value: ve,
                error: (ve - 1.0).abs(),
                tolerance: te,
            });
        }
        for (what, rungs) in [("momentum (x)", rp), ("energy", re)] {
            let pass = rungs.iter().all(|r| r.error <= r.tolerance);
            out.push(CaseReport {
                case: "two-way-balance".into(),
                quantity: format!("gas {what} loss / parcels' gain, {coupling}"),
                expected: 1.0,
                unit: "1".into(),
                rungs,
                pass,
                notes: vec![
                    "closed periodic argon box (5^3 cells, n = 1e20 m^-3, 300 K, drift 300 m/s \
                     along x, VHS), a parcel of 1e5 grains (10 um, 3000 kg/m3, 150 K) at rest \
                     in every cell; eps 0.1, alpha 0.89"
                        .into(),
                    if coupling == "twoWayDirect" {
                        "direct: each deflected simulator's momentum and energy change goes to \
                         its parcel, so the balance is exact; tolerance: round-off (1e-9 of the \
                         gas's total momentum and energy over the parcels' gain)"
                            .into()
                    } else {
                        "indirect: the parcels get the Gallis cell sum, the gas the sampled \
                         deflections (physics.md 2.1: equal on average); tolerance 4.5 sqrt(sum \
                         of the squared per-simulator changes) over the parcels' gain"
                            .into()
                    },
                ],
            });
        }
    }
    Ok(out)
}

// ------------------------------------------------------------------------------------------
// stiff-drag

/// `stiff-drag`: parcels at rest in the drifting periodic gas (300 m/s), oneWay coupling, with
/// a momentum relaxation time (Epstein, physics.md 1.3) 1000 times shorter than the step. The
/// exact exponential integrator (one Newton step of the drag per step, stable for any step)
/// must bring them to the gas velocity without passing it: no step's mean parcel velocity above
/// the gas velocity by more than 4.5 standard errors (the parcels' scatter over the cells, the
/// noise of each cell's zero-force velocity), the last step within 4.5 of them, nothing
/// non-finite.
pub fn stiff_drag(quick: bool) -> RunResult<Vec<CaseReport>> {
    let ladder: &[(f64, usize)] = if quick {
        &[(8000.0, 10), (32000.0, 10)]
    } else {
        &[(8000.0, 10), (32000.0, 20), (128000.0, 40)]
    };
    let (d, dt, u) = (1e-7, 2e-6, 300.0);
    let (eps, alpha, tr) = (0.1, 0.89, 0.5);
    let r = 0.5 * d;
    let cbar = (8.0 * K_B * T_GAS / (std::f64::consts::PI * AR_MASS)).sqrt();
    let beta = 4.0 * std::f64::consts::PI / 3.0
        * r
        * r
        * N_GAS
        * AR_MASS
        * cbar
        * (1.0
            + 4.0 / 9.0 * (1.0 - eps) * (1.0 - alpha)
            + std::f64::consts::PI / 8.0 * (1.0 - eps) * alpha * f64::sqrt(tr));
    let tau = dt / 1000.0;
    let rho = tau * beta / (std::f64::consts::PI * d * d * d / 6.0);
    let mut rungs = Vec::new();
    let mut pass = true;
    for (k, &(n, steps)) in ladder.iter().enumerate() {
        let tmp = TempCase::new("stiff");
        let seed = 500 + k as u64;
        let o = PeriodicBox {
            cells: 5,
            size: 0.05,
            simulators: n,
            velocity: Vec3::new(u, 0.0, 0.0),
            dt,
            steps,
            cloud: Some((
                coupled_cloud("oneWay", 1.0, d, rho, ""),
                cell_centres(5, 0.05),
            )),
            seed,
        };
        let clock = Instant::now();
        let (_case, mut scene) = periodic_scene(&tmp.0, &o)?;
        let mut worst: f64 = 0.0;
        let mut worst_tol: f64 = f64::INFINITY;
        let mut all = Vec::new();
        let mut work = 0.0;
        let mut finite = true;
        let mut u_gas = u;
        for step in 1..=steps as u64 {
            let ctx = StepContext {
                seed,
                step,
                time: (step - 1) as f64 * dt,
                dt,
            };
            scene.step(&ctx)?;
            let g = gas_of(&*scene.phases[0]);
            u_gas = g.p.velocity.iter().map(|v| v.x).sum::<f64>() / g.p.len() as f64;
            work += g.p.len() as f64;
            let s = solid_of(&*scene.phases[1]);
            let v: Vec<f64> = s.parcels.velocity.iter().map(|v| v.x).collect();
            finite &= s.parcels.first_non_finite().is_none();
            let m = v.iter().sum::<f64>() / v.len() as f64;
            let se = (v.iter().map(|x| (x - m).powi(2)).sum::<f64>()
                / (v.len() as f64 - 1.0)
                / v.len() as f64)
                .sqrt();
            // Overshoot (any step above the gas velocity), and at the last step the distance
            // from it (the first step from rest is a Newton step of the nonlinear drag and may
            // land short; the next ones converge).
            let dev = if step == steps as u64 {
                (m - u_gas).abs()
            } else {
                (m - u_gas).max(0.0)
            };
            if worst == 0.0 || dev / se > worst / worst_tol {
                worst = dev;
                worst_tol = K_SIGMA * se;
            }
            all.push(m / u_gas);
        }
        let value = all.iter().sum::<f64>() / all.len() as f64;
        let ok = finite && worst <= worst_tol;
        pass &= ok;
        rungs.push(Rung {
            label: format!("simulators={n} steps={steps} tau/dt=1e-3"),
            work,
            run_time_s: clock.elapsed().as_secs_f64(),
            value,
            error: if finite { worst / u_gas } else { f64::INFINITY },
            tolerance: worst_tol / u_gas,
        });
    }
    Ok(vec![CaseReport {
        case: "stiff-drag".into(),
        quantity: "mean parcel velocity / gas velocity, every step (value: mean over steps)".into(),
        expected: 1.0,
        unit: "1".into(),
        rungs,
        pass,
        notes: vec![format!(
            "100 nm parcels of density {rho:.3e} kg/m3 so that the Epstein relaxation time is \
                 dt/1000 (dt = 2e-6 s), at rest at t = 0 in argon drifting at 300 m/s, oneWay; \
                 error: the worst overshoot of the mean parcel velocity over U, or at the last \
                 step |mean v/U - 1|; tolerance 4.5 standard errors of that step's parcel mean \
                 (over the 125 cells)"
        )],
    }])
}
