//! `rarefoam verify nozzleInflowFlux`: the number and normal-momentum flux of the nozzle inflow
//! against the Maxwellian flux, per face and species, on faces of different n, T and U.
//!
//! A box of 0.1 m, 1 x 2 x 2 cells; its x-min side is the nozzle patch (4 faces), with a
//! `coordinate faceIndex` table of argon and nitrogen (`temperatureModel nonEquilibrium`):
//!
//! | face | n_Ar, n_N2 (m^-3) | T_tr, T_rot (K) | U (m/s) | normal drift |
//! |---|---|---|---|---|
//! | 0 | 1e20, 5e19 | 300, 300 | (500 0 0) | into the domain, s ~ 1.4 (Ar) |
//! | 1 | 2e20, 1e20 | 1000, 400 | (0 300 0) | none (tangential only) |
//! | 2 | 5e19, 2e19 | 200, 200 | (-200 0 100) | out of the domain, s ~ -0.7 |
//! | 3 | 1.5e20, 1e20 | 600, 900 | (2000 0 0) | hypersonic, s ~ 4 |
//!
//! Only the inflow runs (no move): the molecules entering through each face over the steps are
//! counted by face and species, with their normal velocities. Expected values are an independent
//! quadrature of the drifting Maxwellian (Simpson, 40 000 intervals over +-12 sigma), not the
//! erf/exp closed form the code uses, so the closed form is checked too.
//!
//! Statistical error: the number inserted follows the expected flux through a remainder carried
//! from step to step (Bird's scheme, as dsmcFoam): after any number of steps the count differs
//! from the expectation by less than 2 (the last remainder and one Bernoulli draw), so the number
//! flux tolerance is 2/E per face and species (E the expected count). The mean normal velocity of
//! the entering molecules is a sample mean: its standard error is the sample standard deviation
//! over sqrt(N); the tolerance is 4 of those (for 8 face-species pairs, a false alarm rate of
//! about 5e-4).

use crate::dsmc::inflow;
use crate::dsmc::models::KB;
use crate::dsmc::particles::Particles;
use crate::foam::case::{Case, RunTime};
use crate::scene::{RunError, RunResult, StepContext};
use crate::verification::case_files::{header, write_files};
use crate::verification::report::{CaseReport, Rung};
use std::fs;
use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

/// The four faces of the case: (n_Ar, n_N2, T_tr, T_rot, U).
pub const FACES: [(f64, f64, f64, f64, [f64; 3]); 4] = [
    (1e20, 5e19, 300.0, 300.0, [500.0, 0.0, 0.0]),
    (2e20, 1e20, 1000.0, 400.0, [0.0, 300.0, 0.0]),
    (5e19, 2e19, 200.0, 200.0, [-200.0, 0.0, 100.0]),
    (1.5e20, 1e20, 600.0, 900.0, [2000.0, 0.0, 0.0]),
];
pub const M_AR: f64 = 66.3e-27;
pub const M_N2: f64 = 46.5e-27;

/// Write the nozzle box case (see the module documentation).
pub fn write_nozzle_box(dir: &Path, n_eq: f64, dt: f64) -> RunResult<()> {
    let mut rows = String::new();
    for (i, (a, b, t, tr, u)) in FACES.iter().enumerate() {
        rows.push_str(&format!(
            "        ({i} {a:e} {b:e} {t} {tr} {tr} ({} {} {}))\n",
            u[0], u[1], u[2]
        ));
    }
    let bt = "dimensions [0 0 0 1 0 0 0];\ninternalField uniform 0;\nboundaryField { nozzle { type fixedValue; value uniform 300; } walls { type fixedValue; value uniform 300; } }\n";
    let bu = "dimensions [0 1 -1 0 0 0 0];\ninternalField uniform (0 0 0);\nboundaryField { nozzle { type fixedValue; value uniform (0 0 0); } walls { type noSlip; } }\n";
    write_files(
        dir,
        &[
            (
                "system/blockMeshDict",
                format!(
                    "{}scale 0.1;\nvertices ( (0 0 0) (1 0 0) (1 1 0) (0 1 0) (0 0 1) (1 0 1) (1 1 1) (0 1 1) );\n\
                     blocks ( hex (0 1 2 3 4 5 6 7) (1 2 2) simpleGrading (1 1 1) );\n\
                     boundary ( nozzle {{ type patch; faces ( (0 4 7 3) ); }}\n\
                     walls {{ type wall; faces ( (1 2 6 5) (0 1 5 4) (3 7 6 2) (0 3 2 1) (4 5 6 7) ); }} );\n",
                    header("dictionary", "system", "blockMeshDict")
                ),
            ),
            (
                "system/controlDict",
                format!(
                    "{}application dsmcFoam;\nstartFrom startTime;\nstartTime 0;\nstopAt endTime;\nendTime {:e};\n\
                     deltaT {dt:e};\nwriteControl timeStep;\nwriteInterval 100;\npurgeWrite 0;\nwriteFormat ascii;\n\
                     writePrecision 12;\nwriteCompression off;\ntimeFormat general;\ntimePrecision 6;\n\
                     runTimeModifiable false;\nseed 3;\n",
                    header("dictionary", "system", "controlDict"),
                    100.0 * dt
                ),
            ),
            (
                "constant/dsmcProperties",
                format!(
                    "{}nEquivalentParticles {n_eq:e};\nWallInteractionModel SpecularReflection;\n\
                     BinaryCollisionModel none;\nInflowBoundaryModel NozzleInflow;\n\
                     NozzleInflowCoeffs\n{{\n    patch nozzle;\n    species (Ar N2);\n    temperatureModel nonEquilibrium;\n\
                     profile table;\n    coordinate faceIndex;\n    table\n    (\n{rows}    );\n}}\n\
                     typeIdList (Ar N2);\n\
                     moleculeProperties {{ Ar {{ mass {M_AR:e}; diameter 4.17e-10; internalDegreesOfFreedom 0; omega 0.81; }}\n\
                     N2 {{ mass {M_N2:e}; diameter 4.17e-10; internalDegreesOfFreedom 2; omega 0.74; }} }}\n",
                    header("dictionary", "constant", "dsmcProperties")
                ),
            ),
            (
                "system/dsmcInitialiseDict",
                format!(
                    "{}numberDensities {{ Ar 0; N2 0; }}\ntemperature 300;\nvelocity (0 0 0);\n",
                    header("dictionary", "system", "dsmcInitialiseDict")
                ),
            ),
            ("0/boundaryT", format!("{}{bt}", header("volScalarField", "0", "boundaryT"))),
            ("0/boundaryU", format!("{}{bu}", header("volVectorField", "0", "boundaryU"))),
        ],
    )
}

/// Per face and species (`face * 2 + s`): molecules counted, the expected count, the sums of
/// their normal velocity and its square, the expected mean normal velocity, and the sum of the
/// rotational energies.
#[derive(Clone, Debug, Default)]
pub struct FluxTally {
    pub count: Vec<f64>,
    pub expected: Vec<f64>,
    pub sum_cn: Vec<f64>,
    pub sum_cn2: Vec<f64>,
    pub expected_cn: Vec<f64>,
    pub sum_erot: Vec<f64>,
    /// Sums of the tangential velocity components (y, z) and of their squares.
    pub sum_ut: Vec<[f64; 2]>,
    pub sum_ut2: Vec<[f64; 2]>,
    /// Particle-steps of work (molecules inserted).
    pub work: f64,
}

/// `int_0^inf c^k N(c; u, sigma^2) dc` for k = 1, 2 by Simpson's rule over +-12 sigma.
pub fn half_moments(u: f64, sigma: f64) -> (f64, f64) {
    let lo = (u - 12.0 * sigma).max(0.0);
    let hi = u + 12.0 * sigma;
    if hi <= 0.0 {
        return (0.0, 0.0);
    }
    let n = 40_000;
    let h = (hi - lo) / n as f64;
    let norm = 1.0 / (sigma * (2.0 * std::f64::consts::PI).sqrt());
    let (mut m1, mut m2) = (0.0, 0.0);
    for i in 0..=n {
        let c = lo + i as f64 * h;
        let w = if i == 0 || i == n {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        };
        let f = norm * (-(c - u) * (c - u) / (2.0 * sigma * sigma)).exp();
        m1 += w * c * f;
        m2 += w * c * c * f;
    }
    (m1 * h / 3.0, m2 * h / 3.0)
}

/// Build the case in `dir`, run the nozzle inflow alone for `steps` steps and tally it.
pub fn nozzle_flux_run(dir: &Path, n_eq: f64, dt: f64, steps: u64) -> RunResult<FluxTally> {
    let _ = fs::remove_dir_all(dir);
    write_nozzle_box(dir, n_eq, dt)?;
    crate::apps::block_mesh::command(dir, None)?;
    crate::apps::dsmc_initialise::command(dir)?;
    let case = Case::open(dir)?;
    let mesh = Arc::new(crate::scene::read_mesh(&case)?);
    let rt = RunTime::start(&case)?;
    let Some(mut g) = crate::dsmc::build_gas(&case, &mesh, &rt)? else {
        return Err(RunError::Other("nozzle-flux: no gas".into()));
    };
    let faces = g.bdata.inflow.faces.clone();
    if faces.len() != 4 {
        return Err(RunError::Other(format!(
            "nozzle-flux: {} inflow faces, 4 expected",
            faces.len()
        )));
    }
    let nf = faces.len();
    let mut t = FluxTally {
        count: vec![0.0; nf * 2],
        expected: vec![0.0; nf * 2],
        sum_cn: vec![0.0; nf * 2],
        sum_cn2: vec![0.0; nf * 2],
        expected_cn: vec![0.0; nf * 2],
        sum_erot: vec![0.0; nf * 2],
        sum_ut: vec![[0.0; 2]; nf * 2],
        sum_ut2: vec![[0.0; 2]; nf * 2],
        work: 0.0,
    };
    // Faces of the patch in order; face k sits where the table's row k says (faceIndex).
    for (k, &f) in faces.iter().enumerate() {
        let a = mesh.geom.face_areas[f as usize].norm();
        let (na, nn, tt, _, u) = FACES[k];
        for (s, (n, m)) in [(na, M_AR), (nn, M_N2)].into_iter().enumerate() {
            let sigma = (KB * tt / m).sqrt();
            // The nozzle is the x-min side: the inward normal is +x.
            let (m1, m2) = half_moments(u[0], sigma);
            t.expected[k * 2 + s] = n * m1 * a * dt * steps as f64 / n_eq;
            t.expected_cn[k * 2 + s] = m2 / m1;
        }
    }
    let mut out = Particles::new(g.props.species.vib_stride);
    let mut frac = Vec::new();
    for step in 1..=steps {
        out.clear();
        frac.clear();
        let ctx = StepContext {
            seed: 3,
            step,
            time: (step - 1) as f64 * dt,
            dt,
        };
        let gas = inflow::InflowGas {
            mesh: &mesh,
            species: &g.props.species,
            n_equivalent: g.props.n_equivalent,
        };
        let mut entering = inflow::Entering {
            particles: &mut out,
            fraction: &mut frac,
            limit: usize::MAX,
        };
        inflow::inject(
            &gas,
            &mut g.bdata.inflow,
            &mut g.inflow_acc,
            &ctx,
            &mut entering,
        )?;
        for i in 0..out.len() {
            let f = out.tet[i].face;
            let k = faces.iter().position(|&x| x == f).unwrap_or(0);
            let j = k * 2 + out.species[i] as usize;
            let u = out.velocity[i];
            t.count[j] += 1.0;
            t.sum_cn[j] += u.x;
            t.sum_cn2[j] += u.x * u.x;
            t.sum_erot[j] += out.erot[i];
            t.sum_ut[j][0] += u.y;
            t.sum_ut[j][1] += u.z;
            t.sum_ut2[j][0] += u.y * u.y;
            t.sum_ut2[j][1] += u.z * u.z;
        }
        t.work += out.len() as f64;
    }
    Ok(t)
}

/// The `nozzleInflowFlux` case: a ladder of 200, 800, 3200 steps (quick: 50, 200, 800).
pub fn nozzle_inflow_flux(quick: bool) -> RunResult<Vec<CaseReport>> {
    let ladder: &[u64] = if quick {
        &[50, 200, 800]
    } else {
        &[200, 800, 3200]
    };
    let mut number = Vec::new();
    let mut momentum = Vec::new();
    for &steps in ladder {
        let dir = std::env::temp_dir().join(format!(
            "rarefoam-verify-nozzle-{}-{steps}",
            std::process::id()
        ));
        let t0 = Instant::now();
        let r = nozzle_flux_run(&dir, 2.5e11, 1e-6, steps);
        let _ = fs::remove_dir_all(&dir);
        let t = r?;
        let wall = t0.elapsed().as_secs_f64();
        let (mut en, mut tn, mut em, mut tm) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        let (mut tot, mut tot_e) = (0.0, 0.0);
        for j in 0..t.count.len() {
            let (n, e) = (t.count[j], t.expected[j]);
            tot += n;
            tot_e += e;
            en = en.max((n / e - 1.0).abs());
            tn = tn.max(2.0 / e);
            let mean = t.sum_cn[j] / n;
            let var = (t.sum_cn2[j] / n - mean * mean).max(0.0);
            em = em.max((mean / t.expected_cn[j] - 1.0).abs());
            tm = tm.max(4.0 * var.sqrt() / (n.sqrt() * t.expected_cn[j]));
        }
        number.push(Rung {
            label: format!("steps={steps}"),
            work: t.work,
            run_time_s: wall,
            value: tot / tot_e,
            error: en,
            tolerance: tn,
        });
        momentum.push(Rung {
            label: format!("steps={steps}"),
            work: t.work,
            run_time_s: wall,
            value: em,
            error: em,
            tolerance: tm,
        });
    }
    let pass_n = number.iter().all(|r| r.error <= r.tolerance);
    let pass_m = momentum.iter().all(|r| r.error <= r.tolerance);
    Ok(vec![
        CaseReport {
            case: "nozzleInflowFlux".into(),
            quantity: "molecules entering through 4 nozzle faces x 2 species / Maxwellian flux \
                       (value: total ratio; error: worst face-species)"
                .into(),
            expected: 1.0,
            unit: "1".into(),
            rungs: number,
            pass: pass_n,
            notes: vec![
                "expected from a quadrature of the drifting Maxwellian; tolerance 2/E per \
                 face-species: the remainder scheme keeps the count within 2 of the expectation"
                    .into(),
            ],
        },
        CaseReport {
            case: "nozzleInflowMomentum".into(),
            quantity: "mean normal velocity of the entering molecules / <c_n^2>/<c_n> of the \
                       flux-weighted Maxwellian (worst face-species)"
                .into(),
            expected: 0.0,
            unit: "1".into(),
            rungs: momentum,
            pass: pass_m,
            notes: vec!["tolerance 4 standard errors of the sample mean (sample variance)".into()],
        },
    ])
}
