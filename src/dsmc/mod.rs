//! The DSMC gas engine, compatible with dsmcFoam v1912 cases (`constant/dsmcProperties`,
//! `system/dsmcInitialiseDict`, `boundaryT`, `boundaryU`, `lagrangian/dsmc`). See `docs/dsmc.md`.

pub mod axisym;
pub mod boundary;
pub mod collision;
pub mod gas;
pub mod inflow;
pub mod init;
pub mod io;
pub mod models;
pub mod particles;
pub mod species;

use crate::config::gas::averaging::Averaging;
use crate::config::gas::initialise::InitialiseDict;
use crate::config::gas::wall::WallModel;
use crate::config::gas::{DsmcProperties, Inflow};
use crate::context::{RunError, RunResult, WriteContext};
use crate::foam::case::{Case, RunTime};
use crate::foam::error::{FoamError, Result};
use crate::mesh::track::TrackMesh;
use crate::rng::{stream, Purpose};
use boundary::BoundaryData;
use gas::Gas;
use models::{CellCollisionState, KB};
use particles::Particles;
use rand::Rng as _;
use std::sync::Arc;

/// Peak bytes per particle of a run: the stored state (70 B plus 2 B per vibrational mode), the
/// sort scratch (28 B) and the transient copies made while the cloud is written (about 150 B).
pub const PEAK_BYTES_PER_PARTICLE: usize = 256;

/// Refuse a run that would need more memory than the machine has.
pub fn check_memory(n_particles: f64, mesh: &TrackMesh, what: &std::path::Path) -> Result<()> {
    let need = n_particles * PEAK_BYTES_PER_PARTICLE as f64 + mesh.n_cells() as f64 * 400.0;
    if let Some(avail) = crate::memory::mem_available() {
        if need > avail as f64 {
            return Err(FoamError::file(
                what,
                format!(
                    "the case needs about {:.1} GiB ({:.3e} particles at {} bytes each at peak) \
                     but only {:.1} GiB of memory is available; raise nEquivalentParticles or \
                     coarsen the case",
                    need / 1073741824.0,
                    n_particles,
                    PEAK_BYTES_PER_PARTICLE,
                    avail as f64 / 1073741824.0
                ),
            ));
        }
    }
    Ok(())
}

/// The most simulators the run can hold: the memory available now (at the first inflow) plus
/// what the `current` simulators already use, at the peak bytes per simulator; unlimited where
/// /proc/meminfo cannot be read.
pub fn particle_budget(current: usize) -> usize {
    match crate::memory::mem_available() {
        Some(avail) => (avail as usize / PEAK_BYTES_PER_PARTICLE).saturating_add(current),
        None => usize::MAX,
    }
}

/// The memory check of dsmcInitialise: the number of particles it would create.
pub fn check_memory_for(
    props: &DsmcProperties,
    mesh: &TrackMesh,
    init: &InitialiseDict,
) -> Result<()> {
    // Sum of V_c / w_c (volumes of revolution and radial weights in the axisymmetric mode).
    let vol = axisym::simulator_volume(mesh, |_| 1.0);
    let n: f64 = init.densities.iter().map(|(_, n)| n).sum::<f64>() * vol / props.n_equivalent;
    check_memory(n, mesh, &props.path)
}

/// Build the gas phase of a case from its start time, or `None` when it has no
/// constant/dsmcProperties.
pub fn build_gas(case: &Case, mesh: &Arc<TrackMesh>, run_time: &RunTime) -> RunResult<Option<Gas>> {
    let Some(props) = DsmcProperties::read_case(case.root())? else {
        return Ok(None);
    };
    let seed = case.control.seed;
    let dir = case.time_dir(run_time.start_dir().unwrap_or(run_time.name()));
    if !dir.is_dir() {
        return Err(RunError::Foam(FoamError::file(
            &dir,
            "the start time directory does not exist (run dsmcInitialise first?)",
        )));
    }
    let bdata = BoundaryData::read(&dir, mesh)?.with_inflow(&props, mesh)?;
    let averaging = Averaging::read(case)?;
    let ns = props.species.species.len();
    let stride = props.species.vib_stride;
    let n_inflow = bdata.inflow.faces.len() * ns;
    if let Some(n) = io::particles_in(&dir) {
        check_memory(n, mesh, &dir)?;
    }
    let n_cells = mesh.n_cells();
    let g = if let Some(st) = io::read_state(&dir, mesh, ns, stride, n_inflow)? {
        let mut g = Gas::new(mesh.clone(), props, bdata, st.particles, st.coll, averaging);
        g.inflow_acc = st.inflow_acc;
        g.acc = st.acc;
        g.inst = st.inst;
        g.wall_q = st.wall_q;
        g.wall_fd = st.wall_fd;
        g.period_index = st.period_index;
        g.restart_time_done = st.restart_time_done;
        g.total_collisions = st.total_collisions;
        g.last_dt = st.last_dt;
        g
    } else {
        let p: Particles = io::read_cloud(&dir, mesh, ns, stride)?;
        let Some(sigma) = io::read_sigma_tcr_max(&dir, n_cells)? else {
            return Err(RunError::Foam(FoamError::file(
                dir.join("dsmcSigmaTcRMax"),
                "missing: the start time has no dsmcSigmaTcRMax (nor rarefoam's uniform/dsmcState); \
                 run `rarefoam dsmcInitialise` (or Debian's dsmcInitialise) first",
            )));
        };
        let step = run_time.index().max(0) as u64;
        let coll = (0..n_cells)
            .map(|c| CellCollisionState {
                sigma_tc_r_max: sigma[c],
                remainder: stream(seed, step, Purpose::Initialise, (n_cells + c) as u64).gen(),
            })
            .collect();
        let mut g = Gas::new(mesh.clone(), props, bdata, p, coll, averaging);
        g.sample_now();
        g
    };
    let mut g = g;
    if g.last_dt == 0.0 {
        g.last_dt = run_time.delta_t();
    }
    Ok(Some(g))
}

/// Whether the start time of the case still has to be filled by dsmcInitialise (a case with
/// constant/dsmcProperties whose start time has neither rarefoam's state nor dsmcSigmaTcRMax).
pub fn needs_initialise(case: &Case, run_time: &RunTime) -> bool {
    let dir = case.time_dir(run_time.start_dir().unwrap_or(run_time.name()));
    DsmcProperties::read_case(case.root())
        .map(|p| p.is_some())
        .unwrap_or(false)
        && !dir.join(io::STATE_FILE).is_file()
        && !dir.join("dsmcSigmaTcRMax").is_file()
        && !dir.join("dsmcSigmaTcRMax.gz").is_file()
}

/// For `rarefoam check` on a case not initialised yet: the gas as dsmcInitialise would make it
/// (in memory, after the memory check), so that the estimates are those of the initial state.
pub fn build_preview(
    case: &Case,
    mesh: &Arc<TrackMesh>,
    run_time: &RunTime,
) -> RunResult<Option<Gas>> {
    let Some(props) = DsmcProperties::read_case(case.root())? else {
        return Ok(None);
    };
    let seed = case.control.seed;
    let dir = case.time_dir(run_time.start_dir().unwrap_or(run_time.name()));
    let bdata = BoundaryData::read(&dir, mesh)?.with_inflow(&props, mesh)?;
    let init = InitialiseDict::read(case, &props)?;
    check_memory_for(&props, mesh, &init)?;
    let (p, coll) = init::fill(mesh, &props, &init, seed, run_time.index().max(0) as u64);
    let mut g = Gas::new(mesh.clone(), props, bdata, p, coll, Averaging::read(case)?);
    g.last_dt = run_time.delta_t();
    g.sample_now();
    Ok(Some(g))
}

/// Estimates for `rarefoam check`: per-cell mean free path, mean collision time and particles
/// per cell from the gas as it is (or from the inflow conditions for an empty domain).
pub struct Estimates {
    pub lines: Vec<String>,
    pub warnings: Vec<String>,
}

fn quantiles(v: &mut [f64]) -> (f64, f64, f64) {
    if v.is_empty() {
        return (0.0, 0.0, 0.0);
    }
    v.sort_by(|a, b| a.total_cmp(b));
    (v[0], v[v.len() / 2], v[v.len() - 1])
}

pub fn estimates(g: &Gas) -> Estimates {
    let mut lines = Vec::new();
    let mut warnings = Vec::new();
    let sp = &g.props.species.species;
    let dt = g.last_dt;
    let real_per_volume = &g.axi.real_per_volume;
    // Gas-wide mixture properties by number.
    let mut counts = vec![0.0; sp.len()];
    for &s in &g.p.species {
        counts[s as usize] += 1.0;
    }
    let tot: f64 = counts.iter().sum();
    let (mut mbar, mut dbar, mut wbar) = (0.0, 0.0, 0.0);
    let weights: Vec<f64> = if tot > 0.0 {
        counts.iter().map(|c| c / tot).collect()
    } else if let Some(fs) = g.props.free_stream() {
        let t: f64 = fs.densities.iter().map(|d| d.1).sum();
        let mut w = vec![0.0; sp.len()];
        for &(s, n) in &fs.densities {
            w[s] = n / t;
        }
        w
    } else {
        vec![1.0 / sp.len() as f64; sp.len()]
    };
    for (s, w) in sp.iter().zip(&weights) {
        mbar += s.mass * w;
        dbar += s.d_ref * w;
        wbar += s.omega * w;
    }
    let mut lam = Vec::new();
    let mut tau = Vec::new();
    let mut ppc = Vec::new();
    let mut big_cells = 0usize;
    let mut long_dt = 0usize;
    let mut few = 0usize;
    let mut occupied = 0usize;
    for (c, s) in g.inst.iter().enumerate() {
        ppc.push(s.n);
        if s.n < 10.0 {
            few += 1;
        }
        if s.n < 2.0 {
            continue;
        }
        occupied += 1;
        let n = s.n * real_per_volume[c];
        let u = s.mom / s.mass;
        let t = (2.0 / (3.0 * KB * s.n) * (s.lke - 0.5 * s.mass * u.norm_squared())).max(1e-3);
        let tref = g.props.collision.t_ref.unwrap_or(t);
        let l = (t / tref).powf(wbar - 0.5)
            / (std::f64::consts::SQRT_2 * std::f64::consts::PI * dbar * dbar * n);
        let nu = 4.0
            * dbar
            * dbar
            * n
            * (std::f64::consts::PI * KB * tref / mbar).sqrt()
            * (t / tref).powf(1.0 - wbar);
        lam.push(l);
        tau.push(1.0 / nu);
        if g.cell_size[c] > l {
            big_cells += 1;
        }
        if dt > 1.0 / nu {
            long_dt += 1;
        }
    }
    let n_cells = g.inst.len();
    let (l0, l1, l2) = quantiles(&mut lam);
    let (t0, t1, t2) = quantiles(&mut tau);
    let (p0, p1, p2) = quantiles(&mut ppc);
    let bytes = g.p.len() * (Particles::bytes_per_particle(g.p.vib_stride) + 28);
    lines.push(format!(
        "estimates over {occupied} of {n_cells} cells holding particles (min / median / max):"
    ));
    lines.push(format!(
        "  mean free path        {l0:.3e} / {l1:.3e} / {l2:.3e} m"
    ));
    lines.push(format!(
        "  mean collision time   {t0:.3e} / {t1:.3e} / {t2:.3e} s (deltaT {dt:e} s)"
    ));
    lines.push(format!(
        "  particles per cell    {p0:.1} / {p1:.1} / {p2:.1}"
    ));
    lines.push(format!(
        "  memory                {:.1} MiB for {} particles ({} B each incl. sort scratch), peak \
         while writing about {:.1} MiB",
        bytes as f64 / 1048576.0,
        g.p.len(),
        Particles::bytes_per_particle(g.p.vib_stride) + 28,
        (g.p.len() * PEAK_BYTES_PER_PARTICLE) as f64 / 1048576.0
    ));
    if big_cells > 0 {
        warnings.push(format!(
            "{big_cells} cells are larger than the local mean free path (DSMC wants cells below \
             about a third of it)"
        ));
    }
    if long_dt > 0 {
        warnings.push(format!(
            "deltaT {dt:e} s is longer than the mean collision time in {long_dt} cells"
        ));
    }
    if few > 0 {
        warnings.push(format!(
            "{few} of {n_cells} cells hold fewer than 10 particles (collision statistics suffer; \
             lower nEquivalentParticles)"
        ));
    }
    Estimates { lines, warnings }
}

impl Gas {
    /// Write the gas's fields, cloud and restart state into the time being written, after the
    /// independent point-in-cell test of every simulator.
    pub fn write(&self, ctx: &WriteContext) -> RunResult<()> {
        let g = self;
        if let Some(i) = g.mesh.first_outside(&g.p.position, &g.p.tet) {
            let (x, c) = (g.p.position[i], g.p.tet[i].cell);
            return Err(RunError::Watchdog {
                phase: "gas",
                time: ctx.run_time.value(),
                step: ctx.run_time.index().max(0) as u64,
                message: format!(
                    "particle {i} at ({} {} {}) is not inside cell {c}, the cell it records \
                     (independent point-in-cell test before the write)",
                    x.x, x.y, x.z
                ),
                cause: "a tracking failure on this mesh (round-off at a warped face, or a mesh \
                        defect: run checkMesh); please report it with the case"
                    .into(),
            });
        }
        io::write(self, ctx.writer, &ctx.options, ctx.run_time.index(), true)?;
        Ok(())
    }
    /// Lines for `rarefoam check` and for the start of the log: species, models, inflow,
    /// estimates and warnings. `preview`: the particles are those dsmcInitialise would make.
    pub fn report(&self, preview: bool) -> Vec<String> {
        let g = self;
        let p = &g.props;
        let mut out = vec![format!(
            "gas (DSMC, dsmcFoam-compatible): {} particles{}, nEquivalentParticles {:e}",
            g.len(),
            if preview {
                " (not initialised yet: as dsmcInitialise would make them)"
            } else {
                ""
            },
            p.n_equivalent
        )];
        for s in &p.species.species {
            out.push(format!(
                "  species {:<8} mass {:e} kg, d_ref {:e} m, omega {}, rotational dof {}, {} vibrational modes",
                s.name, s.mass, s.d_ref, s.omega, s.rot_dof, s.vib_theta.len()
            ));
        }
        out.push(format!("  BinaryCollisionModel {}", p.collision.model));
        out.push(format!(
            "  WallInteractionModel {}",
            match p.wall {
                WallModel::Mixed { diffuse_fraction } =>
                    format!("{} (diffuseFraction {diffuse_fraction})", p.wall.keyword()),
                w => w.keyword().to_string(),
            }
        ));
        out.push(match &p.inflow {
            Inflow::FreeStream(fs) => format!(
                "  InflowBoundaryModel FreeStream on {} faces: {}",
                g.inflow_faces.len(),
                fs.densities
                    .iter()
                    .map(|(s, n)| format!("{} {n:e} m^-3", p.species.species[*s].name))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            Inflow::None | Inflow::Nozzle(_) => match &g.bdata.inflow.nozzle_patch {
                None => "  InflowBoundaryModel none".into(),
                Some(patch) => format!(
                    "  InflowBoundaryModel NozzleInflow on patch {patch} ({} faces, {} profile \
                     time(s)): {:.1} simulators enter per step (first profile)",
                    g.inflow_faces.len(),
                    g.bdata.inflow.profiles.len(),
                    g.bdata.inflow.simulators_per_step(
                        &g.mesh,
                        &p.species,
                        p.n_equivalent,
                        g.last_dt
                    )
                ),
            },
        });
        let e = estimates(g);
        out.extend(e.lines);
        out.extend(e.warnings.into_iter().map(|w| format!("warning: {w}")));
        out
    }
}
