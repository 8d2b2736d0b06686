//! `rarefoam verify inflowFlux`: the FreeStream inflow keeps an open box at the free stream.
//!
//! A 6 x 6 x 6-cell box of 0.1 m, every face a `patch` with FreeStream argon (n = 1e20 m^-3,
//! 300 K, drift 500 m/s along x), no collisions, started at the free stream. After the initial
//! molecules have left (two transit times), the box holds only what the inflow put in, so the
//! mean number density over the last half of the run must equal n: a wrong flux (Bird 1994
//! eq. 4.22) or a wrong entry time within the step changes it. The ladder raises the number of
//! particles; the statistical error of the ratio is at most that of one snapshot, 1/sqrt(N)
//! (Poisson; averaging over the window only lowers it), and the tolerance is 4 of those.

use crate::foam::field_io::VolField;
use crate::scene::{RunError, RunResult};
use crate::verification::case_files::{header, write_files};
use crate::verification::report::{all_within, CaseReport, Rung};
use std::fs;
use std::path::{Path, PathBuf};
use std::time::Instant;

const N_INF: f64 = 1e20;

fn write_case(dir: &Path, n_eq: f64, steps: usize) -> RunResult<()> {
    let dt = 2e-6;
    let files = [
        (
            "system/blockMeshDict",
            format!(
                "{}scale 0.1;\nvertices ( (0 0 0) (1 0 0) (1 1 0) (0 1 0) (0 0 1) (1 0 1) (1 1 1) (0 1 1) );\n\
                 blocks ( hex (0 1 2 3 4 5 6 7) (6 6 6) simpleGrading (1 1 1) );\n\
                 boundary ( open {{ type patch; faces ( (0 4 7 3) (1 2 6 5) (0 1 5 4) (3 7 6 2) (0 3 2 1) (4 5 6 7) ); }} );\n",
                header("dictionary", "system", "blockMeshDict")
            ),
        ),
        (
            "system/controlDict",
            format!(
                "{}application dsmcFoam;\nstartFrom startTime;\nstartTime 0;\nstopAt endTime;\nendTime {:e};\n\
                 deltaT {dt:e};\nwriteControl timeStep;\nwriteInterval {steps};\npurgeWrite 0;\nwriteFormat ascii;\n\
                 writePrecision 12;\nwriteCompression off;\ntimeFormat general;\ntimePrecision 6;\n\
                 runTimeModifiable false;\nseed 1;\n\
                 functions {{ avg {{ type fieldAverage; restartTime {:e}; }} }}\n",
                header("dictionary", "system", "controlDict"),
                steps as f64 * dt,
                steps as f64 * dt / 2.0
            ),
        ),
        (
            "constant/dsmcProperties",
            format!(
                "{}nEquivalentParticles {n_eq:e};\nWallInteractionModel SpecularReflection;\n\
                 BinaryCollisionModel none;\nInflowBoundaryModel FreeStream;\n\
                 FreeStreamCoeffs {{ numberDensities {{ Ar {N_INF:e}; }} }}\ntypeIdList (Ar);\n\
                 moleculeProperties {{ Ar {{ mass 66.3e-27; diameter 4.17e-10; internalDegreesOfFreedom 0; omega 0.81; }} }}\n",
                header("dictionary", "constant", "dsmcProperties")
            ),
        ),
        (
            "system/dsmcInitialiseDict",
            format!(
                "{}numberDensities {{ Ar {N_INF:e}; }}\ntemperature 300;\nvelocity (500 0 0);\n",
                header("dictionary", "system", "dsmcInitialiseDict")
            ),
        ),
        (
            "0/boundaryT",
            format!(
                "{}dimensions [0 0 0 1 0 0 0];\ninternalField uniform 0;\nboundaryField {{ open {{ type fixedValue; value uniform 300; }} }}\n",
                header("volScalarField", "0", "boundaryT")
            ),
        ),
        (
            "0/boundaryU",
            format!(
                "{}dimensions [0 1 -1 0 0 0 0];\ninternalField uniform (0 0 0);\nboundaryField {{ open {{ type fixedValue; value uniform (500 0 0); }} }}\n",
                header("volVectorField", "0", "boundaryU")
            ),
        ),
    ];
    write_files(dir, &files)
}

fn rung(n_particles: f64, steps: usize) -> RunResult<Rung> {
    let dir: PathBuf = std::env::temp_dir().join(format!(
        "rarefoam-verify-inflow-{}-{}",
        std::process::id(),
        n_particles as u64
    ));
    let _ = fs::remove_dir_all(&dir);
    let n_eq = N_INF * 1e-3 / n_particles;
    write_case(&dir, n_eq, steps)?;
    let t0 = Instant::now();
    let result = (|| -> RunResult<Rung> {
        crate::apps::block_mesh::command(&dir, None)?;
        crate::apps::dsmc_initialise::command(&dir)?;
        let opts = crate::run::RunOptions {
            threads: None,
            quiet: true,
        };
        let s = crate::run::run_case(&dir, &opts, &mut std::io::sink())?;
        let last = s
            .written
            .last()
            .cloned()
            .ok_or_else(|| RunError::Other("inflow-flux: nothing written".into()))?;
        let f = VolField::read(&dir.join(&last).join("rhoNMean"))?;
        let v = f.internal_data().expand(216);
        let ratio = v.iter().sum::<f64>() / v.len() as f64 / N_INF;
        let sigma = 1.0 / n_particles.sqrt();
        Ok(Rung {
            label: format!("particles={n_particles:.0} steps={steps}"),
            work: s.particle_steps,
            run_time_s: t0.elapsed().as_secs_f64(),
            value: ratio,
            error: (ratio - 1.0).abs(),
            tolerance: 4.0 * sigma,
        })
    })();
    let _ = fs::remove_dir_all(&dir);
    result
}

/// The `inflow-flux` case.
pub fn inflow_flux(quick: bool) -> RunResult<Vec<CaseReport>> {
    let ladder: &[f64] = if quick {
        &[5e3, 1e4, 2e4]
    } else {
        &[1e4, 4e4, 1.6e5]
    };
    let mut rungs = Vec::new();
    for &n in ladder {
        rungs.push(rung(n, 300)?);
    }
    let pass = all_within(&rungs);
    Ok(vec![CaseReport {
        case: "inflowFlux".into(),
        quantity: "mean number density / free-stream number density in an open box".into(),
        expected: 1.0,
        unit: "1".into(),
        rungs,
        pass,
        notes: vec![
            "tolerance 4/sqrt(N): the Poisson error of one snapshot, an upper bound of the \
             error of the window average"
                .into(),
        ],
    }])
}
