//! Output and restart of the solid cloud.
//!
//! Written into every time directory:
//! * `lagrangian/<cloud>/` as OpenFOAM's kinematic/thermo parcels write it (so Debian's foamToVTK
//!   reads it): `positions` and `coordinates`, `U`, `d`, `dTarget`, `rho`, `nParticle`, `age`,
//!   `active`, `typeId`, `origId`, `origProcId`, and `T`, `Cp` when the cloud has a temperature;
//! * cell fields `alpha.<cloud>` (solid volume fraction), `nParcels.<cloud>`, `U.<cloud>` and
//!   `T.<cloud>` (grain-mass-weighted means; zero in empty cells); in the axisymmetric mode a
//!   parcel counts `nParticle` times its cell's radial weight in grains and `alpha` divides by
//!   the volume of revolution (`nParticle` is written unweighted, as the restart reads it);
//! * `uniform/solidState`: everything else a bit-exact continuation needs: the next origId, which
//!   injectors have injected, the per-cell (sigma c_r)max, and every parcel column exactly
//!   (shortest round-trip decimal form, tets included, so that the restart neither re-locates nor
//!   rounds).
//!
//! A start time with `uniform/solidState` restarts exactly; one with only a cloud (e.g. written
//! by MPPICFoam) is read from `lagrangian/<cloud>/` and every parcel located in the mesh.
#![allow(clippy::needless_range_loop)]

use super::cloud::SolidCloud;
use super::mppic::Mppic;
use super::parcels::Parcel;
use crate::context::{RunResult, WriteContext};
use crate::foam::cloud_io::{Cloud, CloudFieldData};
use crate::foam::field_io::{FieldData, PatchField, VolField};
use crate::foam::format::{foam_header, FOOTER};
use crate::foam::mesh_io::Vec3;
use crate::foam::{Dict, FoamError};
use crate::mesh::boundary::PatchKind;
use crate::mesh::locate::Tet;
use std::fmt::Write as _;
use std::path::Path;

const STATE: &str = "uniform/solidState";

fn boundary_for(cloud: &SolidCloud, vector: bool) -> Vec<PatchField> {
    let b = &cloud.mesh.boundary;
    b.names
        .iter()
        .zip(&b.kinds)
        .zip(&cloud.mesh.mesh.patches)
        .map(|((n, k), p)| match k {
            PatchKind::Empty => PatchField::new(n, "empty"),
            PatchKind::Wedge => PatchField::new(n, "wedge"),
            PatchKind::Cyclic { .. } => PatchField::new(n, "cyclic"),
            PatchKind::Symmetry => PatchField::new(n, &p.patch_type),
            _ => PatchField::with_value(
                n,
                "calculated",
                if vector {
                    FieldData::uniform_vector([0.0; 3])
                } else {
                    FieldData::uniform_scalar(0.0)
                },
            ),
        })
        .collect()
}

/// Cell fields: volume fraction, parcel count, mean velocity and temperature.
pub fn cell_fields(cloud: &SolidCloud) -> (Vec<f64>, Vec<f64>, Vec<[f64; 3]>, Vec<f64>) {
    let n = cloud.mesh.n_cells();
    let p = &cloud.parcels;
    let mut alpha = vec![0.0; n];
    let mut count = vec![0.0; n];
    let mut mass = vec![0.0; n];
    let mut mom = vec![Vec3::zeros(); n];
    let mut heat = vec![0.0; n];
    for i in 0..p.len() {
        let c = p.tet[i].cell as usize;
        // Real grains: nParticle times the cell's radial weight (1 in 3-D).
        let v = std::f64::consts::PI * p.d[i].powi(3) / 6.0
            * (p.n_particle[i] * cloud.mesh.radial_weight(c));
        alpha[c] += v;
        count[c] += 1.0;
        let m = v * p.rho[i];
        mass[c] += m;
        mom[c] += p.velocity[i] * m;
        heat[c] += p.temperature[i] * m;
    }
    // Volumes of revolution in the axisymmetric mode.
    let vol = cloud.mesh.density_volumes();
    let mut u = vec![[0.0; 3]; n];
    let mut t = vec![0.0; n];
    for c in 0..n {
        alpha[c] /= vol[c];
        if mass[c] > 0.0 {
            let m = mom[c] / mass[c];
            u[c] = [m.x, m.y, m.z];
            t[c] = heat[c] / mass[c];
        }
    }
    if let Some(m) = &cloud.mppic {
        let a = m.alpha();
        if a.len() == n {
            alpha.copy_from_slice(a);
        }
    }
    (alpha, count, u, t)
}

fn push_list<T>(s: &mut String, key: &str, v: &[T], f: impl Fn(&mut String, &T)) {
    let _ = write!(s, "{key} {}\n(\n", v.len());
    for x in v {
        f(s, x);
        s.push('\n');
    }
    s.push_str(");\n");
}

/// The per-cell state of the gas-parcel coupling (`crate::coupling`) that the cloud's files
/// carry: the `Knp.<cloud>` field and, in `uniform/solidState`, the deflections' majorants (a
/// restart finds the cloud and its coupling in one file). Empty slices are not written.
#[derive(Clone, Copy, Debug, Default)]
pub struct CouplingCells<'a> {
    /// Particle Knudsen number per cell.
    pub kn: &'a [f64],
    /// Per-cell (sigma c_r)max of the gas deflections, m3/s.
    pub gas_sigma_cr_max: &'a [f64],
}

/// Write the cloud, the cell fields and the restart state into the time being written.
pub fn write(cloud: &SolidCloud, coupling: CouplingCells, ctx: &WriteContext) -> RunResult<()> {
    let w = ctx.writer;
    let opts = ctx.options;
    let p = &cloud.parcels;
    let name = &cloud.config.name;
    let n = p.len();
    let thermal = cloud.config.t0.is_some();

    let mut c = Cloud::new(name, "Cloud<basicKinematicMPPICParcel>");
    c.positions = p.position.clone();
    c.cells = p.tet.iter().map(|t| t.cell as i64).collect();
    c.particle_count = Some(cloud.next_id);
    let v3 = |v: &[Vec3]| CloudFieldData::Vector(v.iter().map(|x| [x.x, x.y, x.z]).collect());
    c.set_field("origProcId", CloudFieldData::Label(vec![0; n]))?;
    c.set_field("origId", CloudFieldData::Label(p.orig_id.clone()))?;
    c.set_field(
        "active",
        CloudFieldData::Label(p.active.iter().map(|&a| a as i64).collect()),
    )?;
    c.set_field("typeId", CloudFieldData::Label(p.type_id.clone()))?;
    c.set_field("nParticle", CloudFieldData::Scalar(p.n_particle.clone()))?;
    c.set_field("d", CloudFieldData::Scalar(p.d.clone()))?;
    c.set_field("dTarget", CloudFieldData::Scalar(p.d.clone()))?;
    c.set_field("U", v3(&p.velocity))?;
    c.set_field("rho", CloudFieldData::Scalar(p.rho.clone()))?;
    c.set_field("age", CloudFieldData::Scalar(p.age.clone()))?;
    if thermal {
        c.set_field("T", CloudFieldData::Scalar(p.temperature.clone()))?;
        c.set_field("Cp", CloudFieldData::Scalar(p.cp.clone()))?;
    }
    c.write_with_mesh(w, &opts, &cloud.mesh.mesh, &cloud.mesh.geom.cell_centres)?;

    let (alpha, count, u, t) = cell_fields(cloud);
    let dimless = [0.0; 7];
    let mut f = VolField::scalar(&format!("alpha.{name}"), dimless, alpha);
    f.boundary = boundary_for(cloud, false);
    f.write(w, &opts)?;
    let mut f = VolField::scalar(&format!("nParcels.{name}"), dimless, count);
    f.boundary = boundary_for(cloud, false);
    f.write(w, &opts)?;
    let mut f = VolField::vector(
        &format!("U.{name}"),
        [0.0, 1.0, -1.0, 0.0, 0.0, 0.0, 0.0],
        &u,
    );
    f.boundary = boundary_for(cloud, true);
    f.write(w, &opts)?;
    if thermal {
        let mut f = VolField::scalar(&format!("T.{name}"), [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0], t);
        f.boundary = boundary_for(cloud, false);
        f.write(w, &opts)?;
    }

    if !coupling.kn.is_empty() {
        let mut f = VolField::scalar(&format!("Knp.{name}"), dimless, coupling.kn.to_vec());
        f.boundary = boundary_for(cloud, false);
        f.write(w, &opts)?;
    }

    // The exact state.
    let mut s = foam_header(
        "dictionary",
        Some(&format!("{}/uniform", w.name())),
        "solidState",
        false,
        None,
    );
    let _ = writeln!(s, "cloud {name};\nnextId {};\nparcels {n};", cloud.next_id);
    let inj: Vec<&str> = cloud
        .config
        .injections
        .iter()
        .zip(&cloud.injected)
        .filter(|(_, d)| **d)
        .map(|(i, _)| i.name.as_str())
        .collect();
    let _ = writeln!(s, "injected ({});", inj.join(" "));
    let st = cloud.stats;
    let _ = writeln!(
        s,
        "counters ({} {} {} {} {} {});",
        st.injected, st.escaped, st.stuck, st.bounces, st.collide.candidates, st.collide.collisions
    );
    push_list(&mut s, "sigmaCrMax", &cloud.sigma_cr_max, |s, x| {
        let _ = write!(s, "{x:e}");
    });
    if !coupling.gas_sigma_cr_max.is_empty() {
        push_list(
            &mut s,
            "gasSigmaCrMax",
            coupling.gas_sigma_cr_max,
            |s, x| {
                let _ = write!(s, "{x:e}");
            },
        );
    }
    let vec_item = |s: &mut String, x: &Vec3| {
        let _ = write!(s, "({:e} {:e} {:e})", x.x, x.y, x.z);
    };
    let sc = |s: &mut String, x: &f64| {
        let _ = write!(s, "{x:e}");
    };
    push_list(&mut s, "position", &p.position, vec_item);
    push_list(&mut s, "U", &p.velocity, vec_item);
    push_list(&mut s, "tet", &p.tet, |s, t| {
        let _ = write!(s, "({} {} {})", t.cell, t.face, t.pt);
    });
    push_list(&mut s, "d", &p.d, sc);
    push_list(&mut s, "rho", &p.rho, sc);
    push_list(&mut s, "T", &p.temperature, sc);
    push_list(&mut s, "Cp", &p.cp, sc);
    push_list(&mut s, "nParticle", &p.n_particle, sc);
    push_list(&mut s, "age", &p.age, sc);
    push_list(&mut s, "active", &p.active, |s, a| {
        s.push_str(if *a { "1" } else { "0" })
    });
    push_list(&mut s, "origId", &p.orig_id, |s, a| {
        let _ = write!(s, "{a}");
    });
    push_list(&mut s, "typeId", &p.type_id, |s, a| {
        let _ = write!(s, "{a}");
    });
    s.push_str(FOOTER);
    w.write_file(STATE, s.as_bytes(), opts.compress)?;
    Ok(())
}

fn scalars(d: &Dict, key: &str, n: usize) -> crate::foam::Result<Vec<f64>> {
    let v = d.value(key)?.as_scalar_list()?;
    check_len(d, key, v.len(), n)?;
    Ok(v)
}
fn labels(d: &Dict, key: &str, n: usize) -> crate::foam::Result<Vec<i64>> {
    let v = d.value(key)?.as_label_list()?;
    check_len(d, key, v.len(), n)?;
    Ok(v)
}
fn vectors(d: &Dict, key: &str, n: usize) -> crate::foam::Result<Vec<Vec3>> {
    let v = d.value(key)?.as_vector_list()?;
    check_len(d, key, v.len(), n)?;
    Ok(v.into_iter().map(|p| Vec3::new(p[0], p[1], p[2])).collect())
}
fn check_len(d: &Dict, key: &str, got: usize, n: usize) -> crate::foam::Result<()> {
    if got != n {
        return Err(FoamError::at_key(
            &d.value(key)?.loc,
            key,
            format!("{got} values for {n} parcels (or cells)"),
        ));
    }
    Ok(())
}

/// Restart from the time directory `dir` (nothing there: a fresh start). Returns the coupling's
/// deflection majorants when the state carries them ([`CouplingCells`]).
pub fn restart(cloud: &mut SolidCloud, dir: &Path, time: f64) -> RunResult<Option<Vec<f64>>> {
    let state = dir.join(STATE);
    if state.is_file() || state.with_extension("gz").is_file() {
        return restart_exact(cloud, &state);
    }
    restart_from_cloud(cloud, dir, time)?;
    Ok(None)
}

/// The bit-exact restart from `uniform/solidState`; returns the gas majorants if written.
fn restart_exact(cloud: &mut SolidCloud, state: &Path) -> RunResult<Option<Vec<f64>>> {
    let d = Dict::read(state)?;
    let n: usize = d.lookup("parcels")?;
    cloud.next_id = d.lookup("nextId")?;
    mark_injected(cloud, &d)?;
    let c = labels(&d, "counters", 6)?;
    cloud.stats.injected = c[0] as u64;
    cloud.stats.escaped = c[1] as u64;
    cloud.stats.stuck = c[2] as u64;
    cloud.stats.bounces = c[3] as u64;
    cloud.stats.collide.candidates = c[4] as u64;
    cloud.stats.collide.collisions = c[5] as u64;
    cloud.sigma_cr_max = scalars(&d, "sigmaCrMax", cloud.mesh.n_cells())?;
    let gas_sigma_cr_max = if d.contains("gasSigmaCrMax") {
        Some(scalars(&d, "gasSigmaCrMax", cloud.mesh.n_cells())?)
    } else {
        None
    };
    push_state_parcels(cloud, &d, n)?;
    Ok(gas_sigma_cr_max)
}

/// The state's `injected` list: those injectors do not inject again.
fn mark_injected(cloud: &mut SolidCloud, d: &Dict) -> RunResult<()> {
    let injected = d.value("injected")?.as_list()?;
    for v in injected.iter() {
        let name = v.as_text()?;
        match cloud.config.injections.iter().position(|i| i.name == name) {
            Some(k) => cloud.injected[k] = true,
            None => {
                return Err(FoamError::at_key(
                    &v.loc,
                    "injected",
                    format!("no injector '{name}' in kinematicCloudProperties"),
                )
                .into())
            }
        }
    }
    Ok(())
}

/// The `n` parcels of the state, exactly as written (tets included).
fn push_state_parcels(cloud: &mut SolidCloud, d: &Dict, n: usize) -> RunResult<()> {
    let position = vectors(d, "position", n)?;
    let u = vectors(d, "U", n)?;
    let tets = d.value("tet")?.as_list()?;
    check_len(d, "tet", tets.len(), n)?;
    let ds = scalars(d, "d", n)?;
    let rho = scalars(d, "rho", n)?;
    let t = scalars(d, "T", n)?;
    let cp = scalars(d, "Cp", n)?;
    let np = scalars(d, "nParticle", n)?;
    let age = scalars(d, "age", n)?;
    let active = labels(d, "active", n)?;
    let orig = labels(d, "origId", n)?;
    let type_id = labels(d, "typeId", n)?;
    let n_cells = cloud.mesh.n_cells() as i64;
    for i in 0..n {
        let tl = tets[i].as_label_list()?;
        if tl.len() != 3 || tl[0] < 0 || tl[0] >= n_cells || tl[1] < 0 || tl[2] < 0 {
            return Err(FoamError::at_key(
                &tets[i].loc,
                "tet",
                "expected (cell face point) of a cell of this mesh",
            )
            .into());
        }
        cloud.parcels.push(Parcel {
            position: position[i],
            velocity: u[i],
            tet: Tet {
                cell: tl[0] as u32,
                face: tl[1] as u32,
                pt: tl[2] as u32,
            },
            d: ds[i],
            rho: rho[i],
            temperature: t[i],
            cp: cp[i],
            n_particle: np[i],
            age: age[i],
            active: active[i] != 0,
            orig_id: orig[i],
            type_id: type_id[i],
        });
    }
    Ok(())
}

/// The parcel columns of a cloud written without the state (by MPPICFoam, say); the missing
/// ones from the cloud's constant properties.
struct Columns {
    d: Vec<f64>,
    np: Vec<f64>,
    rho: Vec<f64>,
    temp: Vec<f64>,
    cp: Vec<f64>,
    age: Vec<f64>,
    u: Vec<Vec3>,
    orig: Vec<i64>,
    active: Vec<i64>,
    type_id: Vec<i64>,
}

/// Read the columns of `c` (in `here`); a diameter that is not positive is an error.
fn read_columns(cloud: &SolidCloud, c: &Cloud, here: &Path) -> RunResult<Columns> {
    let n = c.len();
    let sf = |key: &str| c.scalars(here, key, false);
    let need = |key: &str| -> crate::foam::Result<Vec<f64>> {
        Ok(c.scalars(here, key, true)?.unwrap_or_default())
    };
    let d = need("d")?;
    let np = need("nParticle")?;
    let rho = sf("rho")?.unwrap_or_else(|| vec![cloud.config.rho0; n]);
    let temp = match (sf("T")?, cloud.config.t0) {
        (Some(t), _) => t,
        (None, Some(t0)) => vec![t0; n],
        (None, None) => vec![0.0; n],
    };
    let cp = sf("Cp")?.unwrap_or_else(|| vec![cloud.config.cp0.unwrap_or(0.0); n]);
    let age = sf("age")?.unwrap_or_else(|| vec![0.0; n]);
    let u: Vec<Vec3> = c
        .vectors(here, "U", true)?
        .unwrap_or_default()
        .iter()
        .map(|p| Vec3::new(p[0], p[1], p[2]))
        .collect();
    let lab = |key: &str| c.labels(here, key, false);
    let orig = lab("origId")?.unwrap_or_else(|| (0..n as i64).collect());
    let active = lab("active")?.unwrap_or_else(|| vec![1; n]);
    let type_id = lab("typeId")?.unwrap_or_else(|| vec![0; n]);
    for (i, &di) in d.iter().enumerate() {
        if di.is_nan() || di <= 0.0 {
            return Err(FoamError::file(
                here.join("d"),
                format!("parcel {i} has diameter {di}: diameters must be positive"),
            )
            .into());
        }
    }
    Ok(Columns {
        d,
        np,
        rho,
        temp,
        cp,
        age,
        u,
        orig,
        active,
        type_id,
    })
}

/// A cloud without our state (e.g. from MPPICFoam): read, and every parcel located.
fn restart_from_cloud(cloud: &mut SolidCloud, dir: &Path, time: f64) -> RunResult<()> {
    let name = cloud.config.name.clone();
    let props = dir
        .join("uniform/lagrangian")
        .join(&name)
        .join("cloudProperties");
    let pos = dir.join("lagrangian").join(&name).join("positions");
    if !props.is_file() && !pos.is_file() && !pos.with_extension("gz").is_file() {
        return Ok(());
    }
    let mesh = cloud.mesh.clone();
    let c = Cloud::read(dir, &name, Some((&mesh.mesh, &mesh.geom.cell_centres)))?;
    let n = c.len();
    let here = dir.join("lagrangian").join(&name);
    let col = read_columns(cloud, &c, &here)?;
    let mut bad = Vec::new();
    for i in 0..n {
        let x = c.positions[i];
        let tet = match mesh.locate(&x) {
            Ok(t) => t,
            Err(_) => {
                bad.push(i);
                continue;
            }
        };
        cloud.parcels.push(Parcel {
            position: x,
            velocity: col.u[i],
            tet,
            d: col.d[i],
            rho: col.rho[i],
            temperature: col.temp[i],
            cp: col.cp[i],
            n_particle: col.np[i],
            age: col.age[i],
            active: col.active[i] != 0,
            orig_id: col.orig[i],
            type_id: col.type_id[i],
        });
    }
    if !bad.is_empty() {
        let x = c.positions[bad[0]];
        return Err(FoamError::file(
            pos,
            format!(
                "{} parcels are outside the mesh, the first parcel {} at ({} {} {})",
                bad.len(),
                bad[0],
                x.x,
                x.y,
                x.z
            ),
        )
        .into());
    }
    cloud.next_id = c
        .particle_count
        .unwrap_or(n as i64)
        .max(col.orig.iter().max().map_or(0, |m| m + 1));
    // Injectors whose SOI is before the restart time have injected.
    for (k, inj) in cloud.config.injections.iter().enumerate() {
        if inj.soi < time {
            cloud.injected[k] = true;
        }
    }
    Ok(())
}

/// Read `uniform/mppicState` (the MPPIC regime switch's per-cell state, `mppic::write_state`) of
/// the start time directory when it exists (a start without it, or a restart of a run without
/// the switch, begins with every cell stochastic).
pub fn restart_mppic(m: &mut Mppic, time_dir: &Path) -> RunResult<()> {
    let Some(r) = m.regime.as_mut() else {
        return Ok(());
    };
    let f = time_dir.join(super::mppic::STATE_FILE);
    if !f.is_file() && !f.with_extension("gz").is_file() {
        return Ok(());
    }
    let d = Dict::read(&f)?;
    let n = r.dense.len();
    let read = |key: &str| -> crate::foam::Result<Vec<i64>> {
        let v = d.value(key)?;
        let l = v.as_label_list()?;
        if l.len() != n {
            return Err(FoamError::at_key(
                &v.loc,
                key,
                format!("{} values for {n} cells", l.len()),
            ));
        }
        Ok(l)
    };
    let (regime, switches) = (read("regime")?, read("regimeSwitches")?);
    r.restore(&regime, &switches);
    Ok(())
}
