//! The closed periodic argon box of the solid cases that need a DSMC gas (`fm-drag-sphere`,
//! `fm-heat-sphere`, `two-way-balance`, `stiff-drag`, and the tests and benchmarks of the coupled
//! step): an argon box with cyclic patches on all six sides, so the gas is closed and uniform,
//! with VHS collisions, written into a temporary folder, meshed by the built-in blockMesh, filled
//! by dsmcInitialise with a drifting Maxwellian and built into a `Scene` that the cases step
//! phase by phase; optionally with a cloud of parcels at given points.
//!
//! Statistical errors are batch means: the run's steps are cut into [`BLOCKS`] consecutive
//! blocks (each several collision times long, so the blocks are nearly independent), and the
//! standard error of a mean is the scatter of the block means over sqrt(BLOCKS). Tolerances are
//! [`K_SIGMA`] of those (the t distribution with 15 degrees of freedom puts 0.1 % beyond 4.07).

use crate::dsmc::gas::Gas;
use crate::foam::case::{Case, RunTime};
use crate::foam::mesh_io::Vec3;
use crate::scene::{RunResult, Scene};
use crate::solid::SolidCloud;
use crate::verification::case_files::{header_unlocated as header, write_files};
use std::fs;
use std::path::Path;

/// Batch-means blocks per run.
pub const BLOCKS: usize = 16;
/// Standard errors allowed.
pub const K_SIGMA: f64 = 4.5;
/// Argon (Bird 1994, table A1), as the DSMC tests use it.
pub const AR_MASS: f64 = 66.3e-27;
/// Temperature of the gas at the start, K.
pub const T_GAS: f64 = 300.0;
/// Number density of the gas, m^-3.
pub const N_GAS: f64 = 1e20;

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
    let mut files = gas_files(o);
    if let Some((cloud, points)) = &o.cloud {
        files.extend(cloud_files(cloud, points));
    }
    write_files(dir, &files)?;
    crate::apps::block_mesh::command(dir, None)?;
    crate::apps::dsmc_initialise::command(dir)?;
    let case = Case::open(dir)?;
    let rt = RunTime::start(&case)?;
    let scene = Scene::build(&case, &rt)?;
    Ok((case, scene))
}

/// The mesh, control and gas files of the box.
fn gas_files(o: &PeriodicBox) -> Vec<(&'static str, String)> {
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
    vec![
        (
            "system/blockMeshDict",
            format!(
                "{}scale {l};\nvertices ( (0 0 0) (1 0 0) (1 1 0) (0 1 0) (0 0 1) (1 0 1) (1 1 1) (0 1 1) );\n\
                 blocks ( hex (0 1 2 3 4 5 6 7) ({n} {n} {n}) simpleGrading (1 1 1) );\n\
                 boundary (\n{patches});\n",
                header("dictionary", "blockMeshDict")
            ),
        ),
        (
            "system/controlDict",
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
            "constant/dsmcProperties",
            format!(
                "{}nEquivalentParticles {n_eq:e};\nWallInteractionModel SpecularReflection;\n\
                 BinaryCollisionModel VariableHardSphere;\nVariableHardSphereCoeffs {{ Tref 273; }}\n\
                 InflowBoundaryModel none;\ntypeIdList (Ar);\n\
                 moleculeProperties {{ Ar {{ mass {AR_MASS:e}; diameter 4.17e-10; internalDegreesOfFreedom 0; omega 0.81; }} }}\n",
                header("dictionary", "dsmcProperties")
            ),
        ),
        (
            "system/dsmcInitialiseDict",
            format!(
                "{}numberDensities {{ Ar {N_GAS:e}; }}\ntemperature {T_GAS};\nvelocity ({} {} {});\n",
                header("dictionary", "dsmcInitialiseDict"),
                u.x,
                u.y,
                u.z
            ),
        ),
        (
            "0/boundaryT",
            format!(
                "{}dimensions [0 0 0 1 0 0 0];\ninternalField uniform 0;\nboundaryField {{\n{bt}}}\n",
                header("volScalarField", "boundaryT")
            ),
        ),
        (
            "0/boundaryU",
            format!(
                "{}dimensions [0 1 -1 0 0 0 0];\ninternalField uniform (0 0 0);\nboundaryField {{\n{bt}}}\n",
                header("volVectorField", "boundaryU")
            ),
        ),
    ]
}

/// `constant/kinematicCloudProperties` (`cloud` under a header) and `constant/parcelPositions`.
fn cloud_files(cloud: &str, points: &[Vec3]) -> [(&'static str, String); 2] {
    let mut s = format!(
        "{}{}\n(\n",
        header("vectorField", "parcelPositions"),
        points.len()
    );
    for p in points {
        s.push_str(&format!("({:e} {:e} {:e})\n", p.x, p.y, p.z));
    }
    s.push_str(")\n");
    [
        (
            "constant/kinematicCloudProperties",
            format!(
                "{}{cloud}",
                header("dictionary", "kinematicCloudProperties")
            ),
        ),
        ("constant/parcelPositions", s),
    ]
}

/// The scene's gas.
pub fn gas_of(s: &Scene) -> &Gas {
    s.gas.as_ref().expect("the case has a gas")
}

/// The scene's solid cloud.
pub fn solid_of(s: &Scene) -> &SolidCloud {
    s.cloud.as_ref().expect("the case has a cloud")
}

/// The scene's gas-parcel coupling.
pub fn coupling_of(s: &Scene) -> &crate::coupling::Coupling {
    s.coupling
        .as_ref()
        .expect("the case has a gas-parcel coupling")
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
