//! `rarefoam verify couette-fm` and `fourier-fm`: free-molecular shear stress and heat flux
//! between two diffuse parallel plates (physics.md 8, rows 5 and 6).
//!
//! The gap: argon between `MaxwellianThermal` walls at y = 0 (`lower`) and y = L (`upper`),
//! cyclic in x and z, no collisions (`BinaryCollisionModel none`: the free-molecular limit).
//! Every molecule in the gap was last re-emitted by one of the walls, so the steady state is two
//! half-Maxwellians: v_y > 0 from the lower wall (its temperature and velocity), v_y < 0 from the
//! upper one. With n the number density in the gap (the simulators times nEquivalentParticles
//! over the volume; the box is closed, so it is constant):
//!
//! * Couette (both walls at T, sliding at -U/2 and +U/2 along x, through `boundaryU`): each wall
//!   receives the flux `n c_bar / 4` (c_bar = sqrt(8 k T / (pi m))) of molecules carrying the other
//!   wall's mean tangential velocity, so the shear stress is `tau = rho c_bar U / 4` for any U (the
//!   normal motion does not depend on the tangential drift).
//! * Fourier (walls at rest at T1 and T2): zero net flux gives `n1 sqrt(T1) = n2 sqrt(T2)` for
//!   the two streams' densities, and each molecule carries 2 k T of translational energy from its
//!   wall: `q = 2 n sqrt(T1 T2) / (sqrt(T1) + sqrt(T2)) sqrt(k / (2 pi m)) 2 k (T2 - T1)`.
//!
//! Measured: the force density `fD` (x) and heat flux `q` the wall model records on the wall faces
//! each step, averaged over the faces of each wall and over the steps, the two walls combined as
//! (lower - upper) / 2 (they are equal and opposite). The gas starts in the free-molecular steady
//! state itself (dsmcInitialise's Maxwellian, each molecule then assigned to the wall its v_y
//! points away from: the tangential drift of that wall added for Couette; for Fourier the
//! velocities redrawn from the two half-Maxwellians with the stream densities above), so no
//! start-up transient biases the average (molecules with tiny v_y would take arbitrarily long to
//! forget a wrong start).
//!
//! Statistical error: batch means. The steps are cut into 20 batches, each much longer than the
//! crossing time L / c_bar (about 10 steps: 1000 steps give batches of 5 crossings); the standard error of the mean is the standard
//! deviation of the batch means over sqrt(20). The tolerance of each rung is 4 of those. The
//! ladder raises the number of simulators; the error falls as work^-1/2.

use crate::dsmc::models::KB;
use crate::foam::case::{Case, RunTime};
use crate::foam::mesh_io::Vec3;
use crate::rng::{stream, Purpose};
use crate::scene::{RunError, RunResult, StepContext};
use crate::verification::case_files::{header, write_files};
use crate::verification::report::{all_within, CaseReport, Rung};
use rand::Rng as _;
use rand_distr::{Distribution, StandardNormal};
use std::f64::consts::PI;
use std::fs;
use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

pub const M_AR: f64 = 66.3e-27;
/// Number density in the gap, m^-3.
pub const N_GAP: f64 = 1e20;
/// Gap width, m (also the x and z extent of the periodic box).
pub const GAP: f64 = 0.01;
pub const DT: f64 = 2.5e-6;

/// Which problem.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Plates {
    /// Walls at `t`, sliding at -u/2 (lower) and +u/2 (upper) along x.
    Couette { t: f64, u: f64 },
    /// Walls at rest at `t1` (lower) and `t2` (upper).
    Fourier { t1: f64, t2: f64 },
}

impl Plates {
    /// The closed form (see the module documentation): shear stress (Pa) or heat flux (W/m^2)
    /// into the lower wall, for number density `n`.
    pub fn expected(&self, n: f64) -> f64 {
        match *self {
            Plates::Couette { t, u } => {
                let cbar = (8.0 * KB * t / (PI * M_AR)).sqrt();
                n * M_AR * cbar * u / 4.0
            }
            Plates::Fourier { t1, t2 } => {
                2.0 * n * (t1 * t2).sqrt() / (t1.sqrt() + t2.sqrt())
                    * (KB / (2.0 * PI * M_AR)).sqrt()
                    * 2.0
                    * KB
                    * (t2 - t1)
            }
        }
    }
}

/// One run's result.
#[derive(Clone, Debug)]
pub struct PlatesResult {
    pub measured: f64,
    pub expected: f64,
    /// Standard error of `measured` (batch means).
    pub sigma: f64,
    pub particles: usize,
    pub work: f64,
    pub wall_s: f64,
}

/// Write the plates case: `wall_u` are the boundaryU values of the lower and upper walls.
pub fn write_plates(
    dir: &Path,
    plates: Plates,
    n_eq: f64,
    steps: u64,
    wall_u: [[f64; 3]; 2],
) -> RunResult<()> {
    let (tl, tu) = match plates {
        Plates::Couette { t, .. } => (t, t),
        Plates::Fourier { t1, t2 } => (t1, t2),
    };
    let [ul, uu] = wall_u;
    let cyc = "xPeriodic_half0 { type cyclic; } xPeriodic_half1 { type cyclic; } zPeriodic_half0 { type cyclic; } zPeriodic_half1 { type cyclic; }";
    write_files(
        dir,
        &[
            (
                "system/blockMeshDict",
                format!(
                    "{}scale {GAP:e};\nvertices ( (0 0 0) (1 0 0) (1 1 0) (0 1 0) (0 0 1) (1 0 1) (1 1 1) (0 1 1) );\n\
                     blocks ( hex (0 1 2 3 4 5 6 7) (2 8 2) simpleGrading (1 1 1) );\n\
                     boundary (\n\
                       lower {{ type wall; faces ( (0 1 5 4) ); }}\n\
                       upper {{ type wall; faces ( (3 7 6 2) ); }}\n\
                       xPeriodic_half0 {{ type cyclic; neighbourPatch xPeriodic_half1; faces ( (1 2 6 5) ); }}\n\
                       xPeriodic_half1 {{ type cyclic; neighbourPatch xPeriodic_half0; faces ( (0 4 7 3) ); }}\n\
                       zPeriodic_half0 {{ type cyclic; neighbourPatch zPeriodic_half1; faces ( (4 5 6 7) ); }}\n\
                       zPeriodic_half1 {{ type cyclic; neighbourPatch zPeriodic_half0; faces ( (0 3 2 1) ); }}\n\
                     );\n",
                    header("dictionary", "system", "blockMeshDict")
                ),
            ),
            (
                "system/controlDict",
                format!(
                    "{}application dsmcFoam;\nstartFrom startTime;\nstartTime 0;\nstopAt endTime;\nendTime {:e};\n\
                     deltaT {DT:e};\nwriteControl timeStep;\nwriteInterval {steps};\npurgeWrite 0;\nwriteFormat ascii;\n\
                     writePrecision 12;\nwriteCompression off;\ntimeFormat general;\ntimePrecision 6;\n\
                     runTimeModifiable false;\nseed 5;\n",
                    header("dictionary", "system", "controlDict"),
                    steps as f64 * DT
                ),
            ),
            (
                "constant/dsmcProperties",
                format!(
                    "{}nEquivalentParticles {n_eq:e};\nWallInteractionModel MaxwellianThermal;\n\
                     BinaryCollisionModel none;\nInflowBoundaryModel none;\ntypeIdList (Ar);\n\
                     moleculeProperties {{ Ar {{ mass {M_AR:e}; diameter 4.17e-10; internalDegreesOfFreedom 0; omega 0.81; }} }}\n",
                    header("dictionary", "constant", "dsmcProperties")
                ),
            ),
            (
                "system/dsmcInitialiseDict",
                format!(
                    "{}numberDensities {{ Ar {N_GAP:e}; }}\ntemperature {tl};\nvelocity (0 0 0);\n",
                    header("dictionary", "system", "dsmcInitialiseDict")
                ),
            ),
            (
                "0/boundaryT",
                format!(
                    "{}dimensions [0 0 0 1 0 0 0];\ninternalField uniform 0;\nboundaryField {{ lower {{ type fixedValue; value uniform {tl}; }} upper {{ type fixedValue; value uniform {tu}; }} {cyc} }}\n",
                    header("volScalarField", "0", "boundaryT")
                ),
            ),
            (
                "0/boundaryU",
                format!(
                    "{}dimensions [0 1 -1 0 0 0 0];\ninternalField uniform (0 0 0);\nboundaryField {{ lower {{ type fixedValue; value uniform ({} {} {}); }} upper {{ type fixedValue; value uniform ({} {} {}); }} {cyc} }}\n",
                    header("volVectorField", "0", "boundaryU"),
                    ul[0], ul[1], ul[2], uu[0], uu[1], uu[2]
                ),
            ),
        ],
    )
}

/// The wall velocities of a problem (lower, upper).
pub fn wall_velocities(p: Plates) -> [[f64; 3]; 2] {
    match p {
        Plates::Couette { u, .. } => [[-0.5 * u, 0.0, 0.0], [0.5 * u, 0.0, 0.0]],
        Plates::Fourier { .. } => [[0.0; 3]; 2],
    }
}

/// Put the gas in the free-molecular steady state (module documentation): each molecule belongs
/// to the wall its v_y points away from (stream `(seed, 0, Other, molecule)`).
fn start_in_steady_state(velocity: &mut [Vec3], p: Plates, seed: u64) {
    for (i, u) in velocity.iter_mut().enumerate() {
        let mut rng = stream(seed, 0, Purpose::Other, i as u64);
        match p {
            Plates::Couette { u: du, .. } => {
                u.x += if u.y > 0.0 { -0.5 * du } else { 0.5 * du };
            }
            Plates::Fourier { t1, t2 } => {
                let p_lower = t2.sqrt() / (t1.sqrt() + t2.sqrt());
                let (t, sign) = if rng.gen::<f64>() < p_lower {
                    (t1, 1.0)
                } else {
                    (t2, -1.0)
                };
                let s = (KB * t / M_AR).sqrt();
                let g: [f64; 3] = [
                    StandardNormal.sample(&mut rng),
                    StandardNormal.sample(&mut rng),
                    StandardNormal.sample(&mut rng),
                ];
                *u = Vec3::new(g[0] * s, sign * g[1].abs() * s, g[2] * s);
            }
        }
    }
}

/// Run the plates with about `n_particles` simulators for `steps` steps in `dir` (removed first).
pub fn run_plates(dir: &Path, p: Plates, n_particles: f64, steps: u64) -> RunResult<PlatesResult> {
    let _ = fs::remove_dir_all(dir);
    let n_eq = N_GAP * GAP.powi(3) / n_particles;
    write_plates(dir, p, n_eq, steps, wall_velocities(p))?;
    crate::apps::block_mesh::command(dir, None)?;
    crate::apps::dsmc_initialise::command(dir)?;
    let t0 = Instant::now();
    let case = Case::open(dir)?;
    let mesh = Arc::new(crate::scene::read_mesh(&case)?);
    let rt = RunTime::start(&case)?;
    let Some(mut g) = crate::dsmc::build_gas(&case, &mesh, &rt)? else {
        return Err(RunError::Other("plates: no gas".into()));
    };
    let seed = 5;
    start_in_steady_state(&mut g.p.velocity, p, seed);
    let n_int = mesh.mesh.n_internal_faces();
    let faces_of = |name: &str| -> Vec<usize> {
        let pt = mesh.mesh.patches.iter().find(|q| q.name == name);
        pt.map(|q| (q.start_face - n_int..q.start_face - n_int + q.n_faces).collect())
            .unwrap_or_default()
    };
    let (lower, upper) = (faces_of("lower"), faces_of("upper"));
    let n_particles = g.p.len();
    let n = n_particles as f64 * n_eq / GAP.powi(3);
    let batches = 20u64;
    let per = (steps / batches).max(1);
    let mut means = Vec::new();
    let mut acc = 0.0;
    let mut work = 0.0;
    for step in 1..=per * batches {
        let ctx = StepContext {
            seed,
            step,
            time: (step - 1) as f64 * DT,
            dt: DT,
        };
        g.evolve(&ctx)?;
        work += g.p.len() as f64;
        let val = |faces: &[usize]| -> f64 {
            let s: f64 = faces
                .iter()
                .map(|&b| match p {
                    Plates::Couette { .. } => g.wall_fd[b].x,
                    Plates::Fourier { .. } => g.wall_q[b],
                })
                .sum();
            s / faces.len() as f64
        };
        acc += 0.5 * (val(&lower) - val(&upper));
        if step % per == 0 {
            means.push(acc / per as f64);
            acc = 0.0;
        }
    }
    if g.p.len() != n_particles {
        return Err(RunError::Other(format!(
            "plates: the closed box lost particles ({n_particles} -> {})",
            g.p.len()
        )));
    }
    let b = means.len() as f64;
    let mean = means.iter().sum::<f64>() / b;
    let var = means.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (b - 1.0);
    Ok(PlatesResult {
        measured: mean,
        expected: p.expected(n),
        sigma: (var / b).sqrt(),
        particles: n_particles,
        work,
        wall_s: t0.elapsed().as_secs_f64(),
    })
}

fn ladder(
    name: &str,
    quantity: &str,
    unit: &str,
    p: Plates,
    quick: bool,
) -> RunResult<Vec<CaseReport>> {
    let sizes: &[f64] = if quick {
        &[5e3, 1e4, 2e4]
    } else {
        &[1e4, 4e4, 1.6e5]
    };
    let steps = 1000;
    let mut rungs = Vec::new();
    let mut expected = 0.0;
    for &np in sizes {
        let dir = std::env::temp_dir().join(format!(
            "rarefoam-verify-{name}-{}-{np}",
            std::process::id()
        ));
        let r = run_plates(&dir, p, np, steps);
        let _ = fs::remove_dir_all(&dir);
        let r = r?;
        expected = r.expected;
        rungs.push(Rung {
            label: format!("particles={} steps={steps}", r.particles),
            work: r.work,
            run_time_s: r.wall_s,
            value: r.measured / r.expected,
            error: (r.measured / r.expected - 1.0).abs(),
            tolerance: 4.0 * r.sigma / r.expected.abs(),
        });
    }
    let pass = all_within(&rungs);
    Ok(vec![CaseReport {
        case: name.into(),
        quantity: format!("{quantity} / closed form (expected {expected:.6e} {unit})"),
        expected: 1.0,
        unit: "1".into(),
        rungs,
        pass,
        notes: vec![
            "tolerance 4 standard errors from 20 batch means of the per-step wall flux".into(),
            "started in the free-molecular steady state: no start-up transient".into(),
        ],
    }])
}

/// `couette-fm`: walls at 300 K sliding at -+100 m/s.
pub fn couette_fm(quick: bool) -> RunResult<Vec<CaseReport>> {
    ladder(
        "couette-fm",
        "free-molecular shear stress between diffuse plates (rho c_bar U / 4)",
        "Pa",
        Plates::Couette { t: 300.0, u: 200.0 },
        quick,
    )
}

/// `fourier-fm`: walls at rest at 200 K and 400 K.
pub fn fourier_fm(quick: bool) -> RunResult<Vec<CaseReport>> {
    ladder(
        "fourier-fm",
        "free-molecular heat flux between diffuse plates at 200 K and 400 K",
        "W/m^2",
        Plates::Fourier {
            t1: 200.0,
            t2: 400.0,
        },
        quick,
    )
}
