//! `rarefoam dsmcInitialise`: open the case, read constant/dsmcProperties and
//! system/dsmcInitialiseDict, fill the start time with gas ([`crate::dsmc::init::fill`]) and write
//! it; with `--fromFields`, re-seed the start time from its macroscopic fields
//! ([`crate::dsmc::init::fill_cells`]).

use crate::config::gas::averaging::Averaging;
use crate::config::gas::initialise::InitialiseDict;
use crate::config::gas::DsmcProperties;
use crate::dsmc::axisym::simulator_volume;
use crate::dsmc::boundary::BoundaryData;
use crate::dsmc::gas::{Accumulators, Gas};
use crate::dsmc::init::{fill, fill_cells, CellState};
use crate::dsmc::{build_gas, check_memory, check_memory_for, io};
use crate::foam::case::{write_time_dict, Case, RunTime, TimeWriter};
use crate::foam::error::{FoamError, Result};
use crate::foam::field_io::{FieldKind, VolField};
use crate::foam::mesh_io::Vec3;
use crate::scene::{RunError, RunResult};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The `dsmcInitialise` command: fill the start time of the case and write it.
pub fn command(case_dir: &Path) -> RunResult<String> {
    let case = Case::open(case_dir)?;
    let Some(props) = DsmcProperties::read_case(case.root())? else {
        return Err(RunError::Foam(FoamError::file(
            case.constant_dir().join("dsmcProperties"),
            "dsmcInitialise needs constant/dsmcProperties",
        )));
    };
    let seed = case.control.seed;
    let mesh = Arc::new(crate::scene::read_mesh(&case)?);
    let init = InitialiseDict::read(&case, &props)?;
    let rt = RunTime::start(&case)?;
    let start_dir = case.time_dir(rt.start_dir().unwrap_or(rt.name()));
    let bdata = BoundaryData::read(&start_dir, &mesh)?.with_inflow(&props, &mesh)?;
    check_memory_for(&props, &mesh, &init)?;
    let (p, coll) = fill(&mesh, &props, &init, seed, rt.index().max(0) as u64);
    let n = p.len();
    let mut gas = Gas::new(mesh.clone(), props, bdata, p, coll, Averaging::default());
    write_start_time(&case, &rt, &mut gas)?;
    let mut msg = String::new();
    msg.push_str(&format!(
        "dsmcInitialise: time {}: {n} particles ({:.6e} molecules), temperature {} K, \
         velocity ({} {} {})\n",
        rt.name(),
        n as f64 * gas.props.n_equivalent,
        init.temperature,
        init.velocity.x,
        init.velocity.y,
        init.velocity.z
    ));
    for (s, nd) in &init.densities {
        msg.push_str(&format!(
            "    {:<12} number density {nd:e} m^-3\n",
            gas.props.species.species[*s].name
        ));
    }
    Ok(msg)
}

/// A per-cell field of the start time: the first of `names` that exists, checked against the
/// number of cells; returns the file and the values (`n_comp` per cell).
fn read_cell_field(
    dir: &Path,
    names: &[&str],
    kind: FieldKind,
    n_cells: usize,
) -> Result<Option<(PathBuf, Vec<f64>)>> {
    for name in names {
        let path = dir.join(name);
        if !path.is_file() && !path.with_extension("gz").is_file() {
            continue;
        }
        let f = VolField::read(&path)?;
        if f.kind != kind {
            return Err(FoamError::file(
                &path,
                format!(
                    "must be a {}, not a {}",
                    kind.vol_class(),
                    f.kind.vol_class()
                ),
            ));
        }
        let d = f.internal_data();
        if let Some(m) = d.n_elements() {
            if m != n_cells {
                return Err(FoamError::file(
                    &path,
                    format!("{m} values for {n_cells} cells"),
                ));
            }
        }
        let v = d.expand(n_cells);
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            return Err(FoamError::file(
                &path,
                format!("cell {}: the value is not finite", i / kind.n_comp()),
            ));
        }
        return Ok(Some((path, v)));
    }
    Ok(None)
}

/// `rarefoam dsmcInitialise --fromFields`: re-seed the start time from its macroscopic fields
/// with the current `nEquivalentParticles` of constant/dsmcProperties.
///
/// Per cell: number density `rhoNMean` (else `rhoN`), velocity `UMean`, translational
/// temperature `translationalT`, internal temperature `internalT` (else the translational one;
/// not needed when no species has internal energy), and the species fractions of the cell's
/// particles in the time (the domain-wide fractions for a cell without particles). A cell of
/// zero density is left empty; a negative density, or a non-positive temperature where the
/// density is positive, is an error naming the file and the cell. The cell is filled as
/// dsmcInitialise fills it ([`fill_cells`], `stream(seed, step, Initialise, c)`). The time
/// directory is rewritten atomically: the new cloud, its instantaneous fields and a fresh
/// `uniform/dsmcState` (accumulators reset: a new averaging window); dsmcSigmaTcRMax, the NTC
/// and inflow remainders, the window bookkeeping and the counters are kept; the mean fields read
/// stay in the directory (the record of what was re-seeded) until the next write.
pub fn command_from_fields(case_dir: &Path) -> RunResult<String> {
    let case = Case::open(case_dir)?;
    let Some(props) = DsmcProperties::read_case(case.root())? else {
        return Err(RunError::Foam(FoamError::file(
            case.constant_dir().join("dsmcProperties"),
            "dsmcInitialise --fromFields needs constant/dsmcProperties",
        )));
    };
    let seed = case.control.seed;
    let mesh = Arc::new(crate::scene::read_mesh(&case)?);
    let rt = RunTime::start(&case)?;
    let dir = case.time_dir(rt.start_dir().unwrap_or(rt.name()));
    let n_cells = mesh.n_cells();
    let fields = StartFields::read(&dir, &props, n_cells)?;
    fields.check()?;
    // The old gas: its particles give the composition; its collision state and counters stay.
    let Some(mut gas) = build_gas(&case, &mesh, &rt)? else {
        return Err(missing_field(&dir, "gas"));
    };
    let comp = Composition::of(&gas, n_cells, &dir)?;
    // Sum of n V_c / w_c (volumes of revolution and weights in the axisymmetric mode).
    let vol = simulator_volume(&mesh, |c| fields.rho[c]);
    check_memory(vol / gas.props.n_equivalent, &mesh, &gas.props.path)?;
    let p = fill_cells(
        &mesh,
        &gas.props,
        seed,
        rt.index().max(0) as u64,
        |c, st| fields.cell_state(&comp, c, st),
    );
    let n_old = gas.len();
    gas.replace_particles(p);
    let nb = gas.wall_q.len();
    gas.acc = Accumulators::new(n_cells, comp.ns, nb);
    gas.wall_q.fill(0.0);
    gas.wall_fd.fill(Vec3::zeros());
    write_start_time(&case, &rt, &mut gas)?;
    Ok(format!(
        "dsmcInitialise --fromFields: time {}: {} particles (were {n_old}), nEquivalentParticles \
         {:e}, {:.6e} molecules, from {}\n",
        rt.name(),
        gas.len(),
        gas.props.n_equivalent,
        gas.len() as f64 * gas.props.n_equivalent,
        fields.rho_path.display()
    ))
}

/// Sample the gas and write it into the start time with its `uniform/time`, atomically.
fn write_start_time(case: &Case, rt: &RunTime, gas: &mut Gas) -> RunResult<()> {
    gas.sample_now();
    let opts = case.control.write_options();
    let w = TimeWriter::begin(case.root(), rt.name())?;
    io::write(gas, &w, &opts, rt.index(), false)?;
    write_time_dict(&w, rt, opts.precision)?;
    w.commit()?;
    Ok(())
}

fn missing_field(dir: &Path, what: &str) -> RunError {
    RunError::Foam(FoamError::file(
        dir,
        format!(
            "dsmcInitialise --fromFields: the start time has no {what} field (run the case to a \
             write first)"
        ),
    ))
}

/// The macroscopic fields of the start time that `--fromFields` fills the cells from.
struct StartFields {
    rho_path: PathBuf,
    /// Number density per cell (m^-3).
    rho: Vec<f64>,
    /// Velocity, 3 per cell.
    u: Vec<f64>,
    t_path: PathBuf,
    /// Translational temperature per cell.
    t: Vec<f64>,
    /// Internal temperature per cell, when a species has internal energy and the field exists.
    t_int: Option<(PathBuf, Vec<f64>)>,
}

impl StartFields {
    fn read(dir: &Path, props: &DsmcProperties, n_cells: usize) -> RunResult<StartFields> {
        let (rho_path, rho) =
            read_cell_field(dir, &["rhoNMean", "rhoN"], FieldKind::Scalar, n_cells)?
                .ok_or_else(|| missing_field(dir, "rhoNMean (nor rhoN)"))?;
        let (_, u) = read_cell_field(dir, &["UMean"], FieldKind::Vector, n_cells)?
            .ok_or_else(|| missing_field(dir, "UMean"))?;
        let (t_path, t) = read_cell_field(dir, &["translationalT"], FieldKind::Scalar, n_cells)?
            .ok_or_else(|| missing_field(dir, "translationalT"))?;
        let internal = props
            .species
            .species
            .iter()
            .any(|s| s.rot_dof > 0.0 || !s.vib_theta.is_empty());
        let t_int = if internal {
            read_cell_field(dir, &["internalT"], FieldKind::Scalar, n_cells)?
        } else {
            None
        };
        Ok(StartFields {
            rho_path,
            rho,
            u,
            t_path,
            t,
            t_int,
        })
    }

    /// No negative density; positive temperatures where the density is positive.
    fn check(&self) -> RunResult<()> {
        let (rho, t) = (&self.rho, &self.t);
        for c in 0..rho.len() {
            if rho[c] < 0.0 {
                return Err(RunError::Foam(FoamError::file(
                    &self.rho_path,
                    format!("cell {c}: negative number density {}", rho[c]),
                )));
            }
            if rho[c] > 0.0 {
                if t[c] <= 0.0 {
                    return Err(RunError::Foam(FoamError::file(
                        &self.t_path,
                        format!(
                            "cell {c}: temperature {} K where the number density is {} m^-3 \
                             (must be positive)",
                            t[c], rho[c]
                        ),
                    )));
                }
                if let Some((p, ti)) = &self.t_int {
                    if ti[c] <= 0.0 {
                        return Err(RunError::Foam(FoamError::file(
                            p,
                            format!(
                                "cell {c}: internal temperature {} K where the number density is \
                                 {} m^-3 (must be positive)",
                                ti[c], rho[c]
                            ),
                        )));
                    }
                }
            }
        }
        Ok(())
    }

    /// What cell `c` is filled with: its density split by the species fractions of its
    /// particles (the domain's for a cell without particles), its temperatures and velocity.
    fn cell_state(&self, comp: &Composition, c: usize, st: &mut CellState) {
        let (rho, t, u) = (&self.rho, &self.t, &self.u);
        let ns = comp.ns;
        let k = &comp.cells[c * ns..(c + 1) * ns];
        let kt: f64 = k.iter().sum();
        let (w, wt) = if kt > 0.0 {
            (k, kt)
        } else {
            (&comp.total[..], comp.all.max(1.0))
        };
        st.densities.clear();
        if rho[c] > 0.0 {
            st.densities.extend(
                w.iter()
                    .enumerate()
                    .filter(|(_, &x)| x > 0.0)
                    .map(|(s, &x)| (s, rho[c] * x / wt)),
            );
        }
        st.temperature = t[c];
        st.internal_temperature = self.t_int.as_ref().map_or(t[c], |(_, ti)| ti[c]);
        st.velocity = Vec3::new(u[3 * c], u[3 * c + 1], u[3 * c + 2]);
    }
}

/// The species composition of the old gas: particles per cell and species, in the domain per
/// species, and in all.
struct Composition {
    ns: usize,
    cells: Vec<f64>,
    total: Vec<f64>,
    all: f64,
}

impl Composition {
    fn of(gas: &Gas, n_cells: usize, dir: &Path) -> RunResult<Composition> {
        let ns = gas.n_species();
        let mut cells = vec![0.0f64; n_cells * ns];
        let mut total = vec![0.0f64; ns];
        for (tet, &s) in gas.p.tet.iter().zip(&gas.p.species) {
            cells[tet.cell as usize * ns + s as usize] += 1.0;
            total[s as usize] += 1.0;
        }
        let all: f64 = total.iter().sum();
        if all == 0.0 && ns > 1 {
            return Err(RunError::Foam(FoamError::file(
                dir,
                "dsmcInitialise --fromFields: the start time holds no particles to take the \
                 species composition from",
            )));
        }
        if all == 0.0 {
            total[0] = 1.0;
        }
        Ok(Composition {
            ns,
            cells,
            total,
            all,
        })
    }
}
