//! What the gas phase reads from and writes into a time directory.
//!
//! * The fields dsmcFoam v1912 writes (instantaneous: `rhoN rhoM dsmcRhoN linearKE internalE
//!   iDof momentum q fD dsmcSigmaTcRMax boundaryT boundaryU`; the fieldAverage means `*Mean`; the
//!   dsmcFields `UMean translationalT internalT overallT p`), and ours: `rotationalT`,
//!   `vibrationalT` (when a species vibrates), `Ma`, `meanFreePath`, and the quality fields
//!   `dsmcMfpPerCellSize`, `dsmcCollTimePerDeltaT`, `dsmcParticlesPerCell`.
//! * The cloud `lagrangian/dsmc` as dsmcFoam writes it (`positions`, `coordinates`, `U`, `Ei`,
//!   `typeId`, `origProcId`, `origId`), so foamToVTK and dsmcFoam read it.
//! * `uniform/dsmcState`: everything else a bit-exact continuation needs, in binary (the
//!   particles at full precision with their tets, sigmaTcRMax, NTC remainders, inflow flux
//!   remainders, the averaging sums, counters). A start directory without it (written by
//!   Debian's dsmcInitialise, or by dsmcFoam) is read from `lagrangian/dsmc` and
//!   `dsmcSigmaTcRMax` instead.

use super::gas::{Accumulators, CellSum, Gas};
use super::models::{CellCollisionState, Species, KB};
use super::particles::Particles;
use super::species::vhs_mean_free_path;
use crate::foam::case::{TimeWriter, WriteOptions};
use crate::foam::cloud_io::{Cloud, CloudFieldData};
use crate::foam::dict::Dict;
use crate::foam::error::{FoamError, Result};
use crate::foam::field_io::{FieldData, FieldKind, PatchField, VolField};
use crate::foam::mesh_io::Vec3;
use crate::mesh::locate::Tet;
use crate::mesh::track::TrackMesh;
use std::path::Path;

pub const CLOUD: &str = "dsmc";
pub const STATE_FILE: &str = "uniform/dsmcState";
const MAGIC: &[u8] = b"rarefoam dsmcState 1\n";

const D_NONE: [f64; 7] = [0.0; 7];
const D_NUMBER_DENSITY: [f64; 7] = [0.0, -3.0, 0.0, 0.0, 0.0, 0.0, 0.0];
const D_DENSITY: [f64; 7] = [1.0, -3.0, 0.0, 0.0, 0.0, 0.0, 0.0];
const D_ENERGY_DENSITY: [f64; 7] = [1.0, -1.0, -2.0, 0.0, 0.0, 0.0, 0.0];
const D_MOMENTUM_DENSITY: [f64; 7] = [1.0, -2.0, -1.0, 0.0, 0.0, 0.0, 0.0];
const D_HEAT_FLUX: [f64; 7] = [1.0, 0.0, -3.0, 0.0, 0.0, 0.0, 0.0];
const D_SIGMA_TCR: [f64; 7] = [0.0, 3.0, -1.0, 0.0, 0.0, 0.0, 0.0];
const D_VELOCITY: [f64; 7] = [0.0, 1.0, -1.0, 0.0, 0.0, 0.0, 0.0];
const D_TEMPERATURE: [f64; 7] = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0];
const D_LENGTH: [f64; 7] = [0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
const VSMALL: f64 = 1.0e-300;

/// Boundary of an output field: constraint patches keep their type, the others are
/// `calculated` with the given per-face values (zero when `None`).
fn boundary(
    mesh: &TrackMesh,
    kind: FieldKind,
    values: Option<&dyn Fn(usize) -> Vec<f64>>,
) -> Vec<PatchField> {
    let n_int = mesh.mesh.n_internal_faces();
    mesh.mesh
        .patches
        .iter()
        .map(|p| match p.patch_type.as_str() {
            t @ ("cyclic" | "symmetryPlane" | "symmetry" | "empty" | "wedge") => {
                PatchField::new(&p.name, t)
            }
            _ => {
                let v = match values {
                    Some(f) => {
                        let mut flat = Vec::with_capacity(p.n_faces * kind.n_comp());
                        for i in 0..p.n_faces {
                            flat.extend(f(p.start_face + i - n_int));
                        }
                        let first = flat.get(..kind.n_comp()).map(|s| s.to_vec());
                        let uniform = first.as_ref().is_some_and(|f0| {
                            flat.chunks(kind.n_comp()).all(|c| c == f0.as_slice())
                        });
                        if uniform || flat.is_empty() {
                            FieldData {
                                kind,
                                values: crate::foam::field_io::FieldValues::Uniform(
                                    first.unwrap_or_else(|| vec![0.0; kind.n_comp()]),
                                ),
                            }
                        } else {
                            FieldData {
                                kind,
                                values: crate::foam::field_io::FieldValues::Nonuniform(flat),
                            }
                        }
                    }
                    None => FieldData {
                        kind,
                        values: crate::foam::field_io::FieldValues::Uniform(vec![
                            0.0;
                            kind.n_comp()
                        ]),
                    },
                };
                PatchField::with_value(&p.name, "calculated", v)
            }
        })
        .collect()
}

fn scalar_field(mesh: &TrackMesh, name: &str, dims: [f64; 7], v: Vec<f64>) -> VolField {
    let mut f = VolField::scalar(name, dims, v);
    f.boundary = boundary(mesh, FieldKind::Scalar, None);
    maybe_uniform(&mut f);
    f
}

fn vector_field(mesh: &TrackMesh, name: &str, dims: [f64; 7], v: &[Vec3]) -> VolField {
    let a: Vec<[f64; 3]> = v.iter().map(|x| [x.x, x.y, x.z]).collect();
    let mut f = VolField::vector(name, dims, &a);
    f.boundary = boundary(mesh, FieldKind::Vector, None);
    maybe_uniform(&mut f);
    f
}

/// `uniform X` when every cell holds the same value (as OpenFOAM's `Field::writeEntry`).
fn maybe_uniform(f: &mut VolField) {
    use crate::foam::field_io::FieldValues;
    let n = f.kind.n_comp();
    if let FieldValues::Nonuniform(v) = &f.internal {
        if v.len() >= n {
            let first = v[..n].to_vec();
            if v.chunks(n).all(|c| c == first.as_slice()) {
                f.internal = FieldValues::Uniform(first);
            }
        }
    }
}

/// The per-cell quantities of a set of sums, scaled to densities (`scale` = steps).
struct Densities {
    rho_n: Vec<f64>,
    rho_m: Vec<f64>,
    dsmc_rho_n: Vec<f64>,
    lke: Vec<f64>,
    ie: Vec<f64>,
    idof: Vec<f64>,
    mom: Vec<Vec3>,
    erot: Vec<f64>,
    evib: Vec<f64>,
}

fn densities(g: &Gas, sums: &[CellSum], steps: f64) -> Densities {
    // Fn w_c / V_c (volumes of revolution and radial weights in the axisymmetric mode).
    let real_per_volume = &g.axi.real_per_volume;
    let n = sums.len();
    let mut d = Densities {
        rho_n: Vec::with_capacity(n),
        rho_m: Vec::with_capacity(n),
        dsmc_rho_n: Vec::with_capacity(n),
        lke: Vec::with_capacity(n),
        ie: Vec::with_capacity(n),
        idof: Vec::with_capacity(n),
        mom: Vec::with_capacity(n),
        erot: Vec::with_capacity(n),
        evib: Vec::with_capacity(n),
    };
    for (c, s) in sums.iter().enumerate() {
        let x = CellDensities::of(real_per_volume[c], s, steps);
        d.rho_n.push(x.rho_n);
        d.rho_m.push(x.rho_m);
        d.dsmc_rho_n.push(x.dsmc_rho_n);
        d.lke.push(x.lke);
        d.ie.push(x.ie);
        d.idof.push(x.idof);
        d.mom.push(x.mom);
        d.erot.push(x.erot);
        d.evib.push(x.evib);
    }
    d
}

/// One cell's sums over `steps` steps scaled to densities (`real_per_volume` = `Fn w_c / V_c`):
/// the values of the written fields of that cell (the `probes` function object reads them too).
#[derive(Clone, Copy, Debug)]
pub struct CellDensities {
    pub rho_n: f64,
    pub rho_m: f64,
    pub dsmc_rho_n: f64,
    pub lke: f64,
    pub ie: f64,
    pub idof: f64,
    pub mom: Vec3,
    pub erot: f64,
    pub evib: f64,
}

impl CellDensities {
    pub fn of(real_per_volume: f64, s: &CellSum, steps: f64) -> CellDensities {
        let w = if steps > 0.0 {
            real_per_volume / steps
        } else {
            0.0
        };
        CellDensities {
            rho_n: s.n * w,
            rho_m: s.mass * w,
            dsmc_rho_n: if steps > 0.0 { s.n / steps } else { 0.0 },
            lke: s.lke * w,
            ie: (s.erot + s.evib) * w,
            idof: s.idof * w,
            mom: s.mom * w,
            erot: s.erot * w,
            evib: s.evib * w,
        }
    }

    /// The flow of the cell: (U, T_tr), `None` where it sampled nothing (the fields write 0).
    pub fn flow(&self) -> Option<(Vec3, f64)> {
        flow(self.rho_n, self.rho_m, &self.mom, self.lke)
            .map(|(u, thermal)| (u, translational_t(self.rho_n, thermal)))
    }
}

/// Velocity and thermal (peculiar kinetic) energy density of a cell's means, `None` where it
/// sampled nothing.
fn flow(rho_n: f64, rho_m: f64, mom: &Vec3, lke: f64) -> Option<(Vec3, f64)> {
    if rho_n <= VSMALL || rho_m <= VSMALL {
        return None;
    }
    let u = mom / rho_m;
    Some((u, lke - 0.5 * rho_m * u.norm_squared()))
}

/// `T_tr = 2 E_thermal / (3 k n)`.
fn translational_t(rho_n: f64, thermal: f64) -> f64 {
    2.0 / (3.0 * KB * rho_n) * thermal
}

/// dsmcFields' pressure `p = n k T_tr`.
pub fn pressure(rho_n: f64, t_tr: f64) -> f64 {
    rho_n * KB * t_tr
}

/// Write every field, the cloud and the restart state of the gas into `w` (the `*Mean` fields
/// and those derived from them with `means`).
pub fn write(
    g: &Gas,
    w: &TimeWriter,
    opts: &WriteOptions,
    step_index: i64,
    means: bool,
) -> Result<()> {
    let mut fields = instantaneous_fields(g);
    if means {
        fields.extend(mean_fields(g));
    }
    for f in &fields {
        f.write(w, opts)?;
    }
    g.bdata.field_t.write(w, opts)?;
    g.bdata.field_u.write(w, opts)?;
    write_cloud(g, w, opts)?;
    w.write_file(STATE_FILE, &state_bytes(g, step_index), false)?;
    Ok(())
}

/// The fields of the last step, as dsmcFoam's calculateFields, and the wall fluxes.
fn instantaneous_fields(g: &Gas) -> Vec<VolField> {
    let mesh = &*g.mesh;
    let n_cells = mesh.n_cells();
    let inst = densities(g, &g.inst, 1.0);
    let mut fields = vec![
        scalar_field(mesh, "rhoN", D_NUMBER_DENSITY, inst.rho_n),
        scalar_field(mesh, "rhoM", D_DENSITY, inst.rho_m),
        scalar_field(mesh, "dsmcRhoN", D_NUMBER_DENSITY, inst.dsmc_rho_n),
        scalar_field(mesh, "linearKE", D_ENERGY_DENSITY, inst.lke),
        scalar_field(mesh, "internalE", D_ENERGY_DENSITY, inst.ie),
        scalar_field(mesh, "iDof", D_NUMBER_DENSITY, inst.idof),
        vector_field(mesh, "momentum", D_MOMENTUM_DENSITY, &inst.mom),
        scalar_field(
            mesh,
            "dsmcSigmaTcRMax",
            D_SIGMA_TCR,
            g.coll.iter().map(|c| c.sigma_tc_r_max).collect(),
        ),
    ];
    let wq = |b: usize| vec![g.wall_q[b]];
    let wfd = |b: usize| vec![g.wall_fd[b].x, g.wall_fd[b].y, g.wall_fd[b].z];
    let mut q = scalar_field(mesh, "q", D_HEAT_FLUX, vec![0.0; n_cells]);
    q.boundary = boundary(mesh, FieldKind::Scalar, Some(&wq));
    let mut fd = vector_field(mesh, "fD", D_ENERGY_DENSITY, &vec![Vec3::zeros(); n_cells]);
    fd.boundary = boundary(mesh, FieldKind::Vector, Some(&wfd));
    fields.push(q);
    fields.push(fd);
    fields
}

/// The averaged fields (`*Mean`, the mean wall fluxes) and those derived from them
/// (dsmcFields: velocity, temperatures, pressure, Mach number, the quality fields).
fn mean_fields(g: &Gas) -> Vec<VolField> {
    let mesh = &*g.mesh;
    let n_cells = mesh.n_cells();
    let a = &g.acc;
    let steps = a.steps as f64;
    let m = densities(g, &a.cells, steps);
    let inv = if steps > 0.0 { 1.0 / steps } else { 0.0 };
    let mq = |b: usize| vec![a.q[b] * inv];
    let mfd = |b: usize| {
        let v = a.fd[b] * inv;
        vec![v.x, v.y, v.z]
    };
    let mut q_mean = scalar_field(mesh, "qMean", D_HEAT_FLUX, vec![0.0; n_cells]);
    q_mean.boundary = boundary(mesh, FieldKind::Scalar, Some(&mq));
    let mut fd_mean = vector_field(
        mesh,
        "fDMean",
        D_ENERGY_DENSITY,
        &vec![Vec3::zeros(); n_cells],
    );
    fd_mean.boundary = boundary(mesh, FieldKind::Vector, Some(&mfd));
    let d = Derived::of(g, &m);
    let ppc: Vec<f64> = m.dsmc_rho_n.clone();
    let mut fields = vec![
        scalar_field(mesh, "rhoNMean", D_NUMBER_DENSITY, m.rho_n),
        scalar_field(mesh, "rhoMMean", D_DENSITY, m.rho_m),
        scalar_field(mesh, "dsmcRhoNMean", D_NUMBER_DENSITY, m.dsmc_rho_n),
        scalar_field(mesh, "linearKEMean", D_ENERGY_DENSITY, m.lke),
        scalar_field(mesh, "internalEMean", D_ENERGY_DENSITY, m.ie),
        scalar_field(mesh, "iDofMean", D_NUMBER_DENSITY, m.idof),
        vector_field(mesh, "momentumMean", D_MOMENTUM_DENSITY, &m.mom),
        q_mean,
        fd_mean,
        vector_field(mesh, "UMean", D_VELOCITY, &d.u_mean),
        scalar_field(mesh, "translationalT", D_TEMPERATURE, d.t_tr),
        scalar_field(mesh, "internalT", D_TEMPERATURE, d.t_int),
        scalar_field(mesh, "overallT", D_TEMPERATURE, d.t_all),
        scalar_field(mesh, "p", D_ENERGY_DENSITY, d.p),
        scalar_field(mesh, "rotationalT", D_TEMPERATURE, d.t_rot),
        scalar_field(mesh, "Ma", D_NONE, d.ma),
        scalar_field(mesh, "meanFreePath", D_LENGTH, d.mfp),
        scalar_field(mesh, "dsmcMfpPerCellSize", D_NONE, d.mfp_dx),
        scalar_field(mesh, "dsmcCollTimePerDeltaT", D_NONE, d.tau_dt),
        scalar_field(mesh, "dsmcParticlesPerCell", D_NONE, ppc),
    ];
    if d.has_vib {
        fields.push(scalar_field(mesh, "vibrationalT", D_TEMPERATURE, d.t_vib));
    }
    fields
}

/// The fields derived from the means, per cell, zero where no particle was sampled.
struct Derived {
    u_mean: Vec<Vec3>,
    t_tr: Vec<f64>,
    t_int: Vec<f64>,
    t_all: Vec<f64>,
    p: Vec<f64>,
    t_rot: Vec<f64>,
    ma: Vec<f64>,
    mfp: Vec<f64>,
    mfp_dx: Vec<f64>,
    tau_dt: Vec<f64>,
    /// Whether a species has vibrational modes (then `t_vib` is written).
    has_vib: bool,
    t_vib: Vec<f64>,
}

impl Derived {
    fn of(g: &Gas, m: &Densities) -> Derived {
        let n_cells = g.mesh.n_cells();
        let species = &g.props.species.species;
        let ns = species.len();
        let zero = vec![0.0; n_cells];
        let mut d = Derived {
            u_mean: vec![Vec3::zeros(); n_cells],
            t_tr: zero.clone(),
            t_int: zero.clone(),
            t_all: zero.clone(),
            p: zero.clone(),
            t_rot: zero.clone(),
            ma: zero.clone(),
            mfp: zero.clone(),
            mfp_dx: zero.clone(),
            tau_dt: zero.clone(),
            has_vib: species.iter().any(|s| !s.vib_theta.is_empty()),
            t_vib: zero,
        };
        for c in 0..n_cells {
            let rn = m.rho_n[c];
            let Some((u, thermal)) = flow(rn, m.rho_m[c], &m.mom[c], m.lke[c]) else {
                continue;
            };
            d.u_mean[c] = u;
            d.t_tr[c] = translational_t(rn, thermal);
            if m.idof[c] > VSMALL {
                d.t_int[c] = 2.0 / KB * m.ie[c] / m.idof[c];
                d.t_rot[c] = 2.0 / KB * m.erot[c] / m.idof[c];
            }
            d.t_all[c] = 2.0 / (KB * (3.0 * rn + m.idof[c])) * (thermal + m.ie[c]);
            d.p[c] = pressure(rn, d.t_tr[c]);
            // Mixture means by number for the estimates.
            let counts = &g.acc.species[c * ns..(c + 1) * ns];
            let tot: f64 = counts.iter().sum();
            if tot <= 0.0 {
                continue;
            }
            d.mixture_estimates(g, m, c, counts, u);
            if d.has_vib && m.evib[c] > 0.0 {
                d.t_vib[c] = vibrational_temperature(species, counts, rn, m.evib[c]);
            }
        }
        d
    }

    /// The Mach number, the VHS mean free path and the mean collision time of cell `c` from the
    /// mixture's means by number (`counts` of each species sampled there, `u` its velocity).
    fn mixture_estimates(&mut self, g: &Gas, m: &Densities, c: usize, counts: &[f64], u: Vec3) {
        let species = &g.props.species.species;
        let rn = m.rho_n[c];
        let tot: f64 = counts.iter().sum();
        let mut mbar = 0.0;
        let mut dbar = 0.0;
        let mut wbar = 0.0;
        for (s, &k) in species.iter().zip(counts) {
            mbar += s.mass * k / tot;
            dbar += s.d_ref * k / tot;
            wbar += s.omega * k / tot;
        }
        let zeta = m.idof[c] / rn;
        let gamma = (5.0 + zeta) / (3.0 + zeta);
        let t_tr = self.t_tr[c];
        if t_tr > 0.0 {
            self.ma[c] = u.norm() / (gamma * KB * t_tr / mbar).sqrt();
            let tref = g.props.collision.t_ref.unwrap_or(t_tr);
            let ratio = t_tr / tref;
            let lambda = vhs_mean_free_path(ratio, wbar, dbar, rn);
            self.mfp[c] = lambda;
            self.mfp_dx[c] = lambda / g.cell_size[c];
            // Equilibrium VHS collision frequency (Bird 1994 eq. 4.64 form, physics.md 6.1).
            let nu = 4.0
                * dbar
                * dbar
                * rn
                * (std::f64::consts::PI * KB * tref / mbar).sqrt()
                * ratio.powf(1.0 - wbar);
            let dt = g.last_dt;
            if nu > 0.0 && dt > 0.0 {
                self.tau_dt[c] = 1.0 / nu / dt;
            }
        }
    }
}

/// The temperature whose harmonic-oscillator equilibrium energy is the sampled vibrational
/// energy density `evib` of a cell (number density `rn`, `counts` of each species), by bisection.
fn vibrational_temperature(species: &[Species], counts: &[f64], rn: f64, evib: f64) -> f64 {
    let tot: f64 = counts.iter().sum();
    let per_cell = |t: f64| -> f64 {
        species
            .iter()
            .zip(counts)
            .map(|(s, &k)| {
                k / tot
                    * s.vib_theta
                        .iter()
                        .map(|th| KB * th / ((th / t).exp() - 1.0))
                        .sum::<f64>()
            })
            .sum::<f64>()
            * rn
    };
    let (mut lo, mut hi) = (1e-3f64, 1e6f64);
    for _ in 0..100 {
        let mid = (lo * hi).sqrt();
        if per_cell(mid) > evib {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    (lo * hi).sqrt()
}

/// `lagrangian/dsmc` as dsmcFoam writes it.
pub fn write_cloud(g: &Gas, w: &TimeWriter, opts: &WriteOptions) -> Result<()> {
    let mut c = Cloud::new(CLOUD, "Cloud<dsmcParcel>");
    let p = &g.p;
    let species = &g.props.species.species;
    let st = p.vib_stride;
    c.positions = p.position.clone();
    c.cells = p.tet.iter().map(|t| t.cell as i64).collect();
    c.set_field(
        "U",
        CloudFieldData::Vector(p.velocity.iter().map(|u| [u.x, u.y, u.z]).collect()),
    )?;
    c.set_field(
        "Ei",
        CloudFieldData::Scalar(
            (0..p.len())
                .map(|i| {
                    p.erot[i]
                        + species[p.species[i] as usize]
                            .vibrational_energy(&p.vib[i * st..(i + 1) * st])
                })
                .collect(),
        ),
    )?;
    c.set_field(
        "typeId",
        CloudFieldData::Label(p.species.iter().map(|&s| s as i64).collect()),
    )?;
    c.set_field("origProcId", CloudFieldData::Label(vec![0; p.len()]))?;
    c.set_field(
        "origId",
        CloudFieldData::Label((0..p.len() as i64).collect()),
    )?;
    c.write(w, opts)
}

// ---------------------------------------------------------------------------------------------
// Restart state.

struct Out(Vec<u8>);
impl Out {
    fn u64(&mut self, x: u64) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn f64(&mut self, x: f64) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn u32(&mut self, x: u32) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn u16(&mut self, x: u16) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn v3(&mut self, v: &Vec3) {
        self.f64(v.x);
        self.f64(v.y);
        self.f64(v.z);
    }
}

fn state_bytes(g: &Gas, step_index: i64) -> Vec<u8> {
    let p = &g.p;
    let a = &g.acc;
    let mut o = Out(Vec::with_capacity(
        p.len() * (Particles::bytes_per_particle(p.vib_stride)) + g.coll.len() * 120 + 256,
    ));
    o.0.extend_from_slice(MAGIC);
    for x in [
        p.len() as u64,
        p.vib_stride as u64,
        g.mesh.n_cells() as u64,
        g.n_species() as u64,
        g.wall_q.len() as u64,
        g.inflow_acc.len() as u64,
        step_index as u64,
        a.steps,
        g.period_index,
        g.restart_time_done as u64,
        g.total_collisions,
    ] {
        o.u64(x);
    }
    o.f64(a.time);
    o.f64(g.last_dt);
    for x in &p.position {
        o.v3(x);
    }
    for u in &p.velocity {
        o.v3(u);
    }
    for t in &p.tet {
        o.u32(t.cell);
        o.u32(t.face);
        o.u32(t.pt);
    }
    for &s in &p.species {
        o.u16(s);
    }
    for &e in &p.erot {
        o.f64(e);
    }
    for &v in &p.vib {
        o.u16(v);
    }
    for c in &g.coll {
        o.f64(c.sigma_tc_r_max);
        o.f64(c.remainder);
    }
    for &x in &g.inflow_acc {
        o.f64(x);
    }
    for s in &a.cells {
        o.f64(s.n);
        o.f64(s.mass);
        o.v3(&s.mom);
        o.f64(s.lke);
        o.f64(s.erot);
        o.f64(s.idof);
        o.f64(s.evib);
    }
    for &x in &a.species {
        o.f64(x);
    }
    for &x in &a.collisions {
        o.f64(x);
    }
    for &x in &a.q {
        o.f64(x);
    }
    for x in &a.fd {
        o.v3(x);
    }
    for c in &g.inst {
        o.f64(c.n);
        o.f64(c.mass);
        o.v3(&c.mom);
        o.f64(c.lke);
        o.f64(c.erot);
        o.f64(c.idof);
        o.f64(c.evib);
    }
    for &x in &g.wall_q {
        o.f64(x);
    }
    for x in &g.wall_fd {
        o.v3(x);
    }
    o.0
}

struct In<'a> {
    b: &'a [u8],
    at: usize,
    path: &'a Path,
}
impl In<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8]> {
        if self.at + n > self.b.len() {
            return Err(FoamError::file(
                self.path,
                "the restart state is truncated (an interrupted write?); remove it to restart \
                 from lagrangian/dsmc instead",
            ));
        }
        let s = &self.b[self.at..self.at + n];
        self.at += n;
        Ok(s)
    }
    fn u64(&mut self) -> Result<u64> {
        Ok(u64::from_le_bytes(
            self.take(8)?.try_into().unwrap_or([0; 8]),
        ))
    }
    fn f64(&mut self) -> Result<f64> {
        Ok(f64::from_le_bytes(
            self.take(8)?.try_into().unwrap_or([0; 8]),
        ))
    }
    fn u32(&mut self) -> Result<u32> {
        Ok(u32::from_le_bytes(
            self.take(4)?.try_into().unwrap_or([0; 4]),
        ))
    }
    fn u16(&mut self) -> Result<u16> {
        Ok(u16::from_le_bytes(
            self.take(2)?.try_into().unwrap_or([0; 2]),
        ))
    }
    fn v3(&mut self) -> Result<Vec3> {
        Ok(Vec3::new(self.f64()?, self.f64()?, self.f64()?))
    }
}

/// What `uniform/dsmcState` holds besides what [`Gas::new`] takes.
pub struct RestartState {
    pub particles: Particles,
    pub coll: Vec<CellCollisionState>,
    pub inflow_acc: Vec<f64>,
    pub acc: Accumulators,
    pub inst: Vec<CellSum>,
    pub wall_q: Vec<f64>,
    pub wall_fd: Vec<Vec3>,
    pub period_index: u64,
    pub restart_time_done: bool,
    pub total_collisions: u64,
    pub last_dt: f64,
}

/// Read `uniform/dsmcState` of `time_dir` if it exists; the sizes must match this case.
pub fn read_state(
    time_dir: &Path,
    mesh: &TrackMesh,
    n_species: usize,
    vib_stride: usize,
    n_inflow: usize,
) -> Result<Option<RestartState>> {
    let path = time_dir.join(STATE_FILE);
    if !path.is_file() {
        return Ok(None);
    }
    let bytes = std::fs::read(&path).map_err(|e| FoamError::io(&path, e))?;
    if !bytes.starts_with(MAGIC) {
        return Err(FoamError::file(&path, "not a rarefoam dsmcState file"));
    }
    let mut r = In {
        b: &bytes,
        at: MAGIC.len(),
        path: &path,
    };
    let h = StateHeader::read(&mut r)?;
    let case = StateHeader {
        n_cells: mesh.n_cells(),
        ns: n_species,
        stride: vib_stride,
        nb: mesh.mesh.n_faces() - mesh.mesh.n_internal_faces(),
        ni: n_inflow,
        ..h
    };
    h.check(&case, &path)?;
    if bytes.len() < r.at + h.n * Particles::bytes_per_particle(h.stride) {
        return Err(FoamError::file(&path, "the restart state is truncated"));
    }
    let acc_time = r.f64()?;
    let last_dt = r.f64()?;
    let particles = r.particles(&h, mesh)?;
    let mut coll = Vec::with_capacity(h.n_cells);
    for _ in 0..h.n_cells {
        coll.push(CellCollisionState {
            sigma_tc_r_max: r.f64()?,
            remainder: r.f64()?,
        });
    }
    let mut inflow_acc = Vec::with_capacity(h.ni);
    for _ in 0..h.ni {
        inflow_acc.push(r.f64()?);
    }
    let mut acc = r.accumulators(&h)?;
    acc.time = acc_time;
    let mut inst = vec![CellSum::default(); h.n_cells];
    for s in inst.iter_mut() {
        *s = r.sum()?;
    }
    let mut wall_q = vec![0.0; h.nb];
    for x in wall_q.iter_mut() {
        *x = r.f64()?;
    }
    let mut wall_fd = vec![Vec3::zeros(); h.nb];
    for x in wall_fd.iter_mut() {
        *x = r.v3()?;
    }
    Ok(Some(RestartState {
        particles,
        coll,
        inflow_acc,
        acc,
        inst,
        wall_q,
        wall_fd,
        period_index: h.period_index,
        restart_time_done: h.restart_time_done,
        total_collisions: h.total_collisions,
        last_dt,
    }))
}

/// The header of `uniform/dsmcState`: its sizes and counters.
#[derive(Clone, Copy)]
struct StateHeader {
    /// Particles, vibrational levels per particle, cells, species, boundary faces, inflow
    /// accumulators.
    n: usize,
    stride: usize,
    n_cells: usize,
    ns: usize,
    nb: usize,
    ni: usize,
    acc_steps: u64,
    period_index: u64,
    restart_time_done: bool,
    total_collisions: u64,
}

impl StateHeader {
    fn read(r: &mut In) -> Result<StateHeader> {
        let n = r.u64()? as usize;
        let stride = r.u64()? as usize;
        let n_cells = r.u64()? as usize;
        let ns = r.u64()? as usize;
        let nb = r.u64()? as usize;
        let ni = r.u64()? as usize;
        let _step = r.u64()?;
        Ok(StateHeader {
            n,
            stride,
            n_cells,
            ns,
            nb,
            ni,
            acc_steps: r.u64()?,
            period_index: r.u64()?,
            restart_time_done: r.u64()? != 0,
            total_collisions: r.u64()?,
        })
    }

    /// The sizes match those of the case (`case`).
    fn check(&self, case: &StateHeader, path: &Path) -> Result<()> {
        let sizes = [
            ("cells", self.n_cells, case.n_cells),
            ("species", self.ns, case.ns),
            ("vibrational modes", self.stride, case.stride),
            ("boundary faces", self.nb, case.nb),
            ("inflow accumulators", self.ni, case.ni),
        ];
        for (what, file, case) in sizes {
            if file != case {
                return Err(FoamError::file(
                    path,
                    format!(
                        "the restart state was written for {file} {what}, the case has {case}: \
                         it belongs to another mesh or dsmcProperties; remove it to restart from \
                         lagrangian/dsmc"
                    ),
                ));
            }
        }
        Ok(())
    }
}

impl In<'_> {
    /// The particle columns of the state, their cells, faces and species checked.
    fn particles(&mut self, h: &StateHeader, mesh: &TrackMesh) -> Result<Particles> {
        let (n, stride) = (h.n, h.stride);
        let mut p = Particles::new(stride);
        p.reserve(n);
        for _ in 0..n {
            p.position.push(self.v3()?);
        }
        for _ in 0..n {
            p.velocity.push(self.v3()?);
        }
        for _ in 0..n {
            let t = Tet {
                cell: self.u32()?,
                face: self.u32()?,
                pt: self.u32()?,
            };
            // A fast-path cell records the cell only (`Tet::UNRESOLVED` face).
            if t.cell as usize >= h.n_cells
                || (t.is_resolved() && t.face as usize >= mesh.mesh.n_faces())
            {
                return Err(FoamError::file(
                    self.path,
                    "a particle's cell or face is out of range",
                ));
            }
            p.tet.push(t);
        }
        for _ in 0..n {
            let s = self.u16()?;
            if s as usize >= h.ns {
                return Err(FoamError::file(
                    self.path,
                    "a particle's species is out of range",
                ));
            }
            p.species.push(s);
        }
        for _ in 0..n {
            p.erot.push(self.f64()?);
        }
        for _ in 0..n * stride {
            p.vib.push(self.u16()?);
        }
        Ok(p)
    }

    /// One cell's sums.
    fn sum(&mut self) -> Result<CellSum> {
        Ok(CellSum {
            n: self.f64()?,
            mass: self.f64()?,
            mom: self.v3()?,
            lke: self.f64()?,
            erot: self.f64()?,
            idof: self.f64()?,
            evib: self.f64()?,
        })
    }

    /// The accumulators of the means (their time is read before the particles).
    fn accumulators(&mut self, h: &StateHeader) -> Result<Accumulators> {
        let mut acc = Accumulators::new(h.n_cells, h.ns, h.nb);
        acc.steps = h.acc_steps;
        for s in acc.cells.iter_mut() {
            *s = self.sum()?;
        }
        for x in acc.species.iter_mut() {
            *x = self.f64()?;
        }
        for x in acc.collisions.iter_mut() {
            *x = self.f64()?;
        }
        for x in acc.q.iter_mut() {
            *x = self.f64()?;
        }
        for x in acc.fd.iter_mut() {
            *x = self.v3()?;
        }
        Ok(acc)
    }
}

/// Read the particles of `lagrangian/dsmc` (dsmcFoam's or dsmcInitialise's): each is located
/// in the mesh; the internal energy `Ei` becomes rotational energy (dsmcFoam's species have no
/// vibrational levels).
pub fn read_cloud(
    time_dir: &Path,
    mesh: &TrackMesh,
    n_species: usize,
    vib_stride: usize,
) -> Result<Particles> {
    let mut p = Particles::new(vib_stride);
    let props = time_dir
        .join("uniform")
        .join("lagrangian")
        .join(CLOUD)
        .join("cloudProperties");
    let dir = time_dir.join("lagrangian").join(CLOUD);
    if !dir.is_dir() && !props.is_file() {
        return Ok(p);
    }
    let c = Cloud::read(time_dir, CLOUD, Some((&mesh.mesh, &mesh.geom.cell_centres)))?;
    let n = c.len();
    let u = c.vectors(&dir, "U", true)?.unwrap_or_default();
    let ei = c.scalars(&dir, "Ei", true)?.unwrap_or_default();
    let ty = c.labels(&dir, "typeId", true)?.unwrap_or_default();
    p.reserve(n);
    let zero = vec![0u16; vib_stride];
    for i in 0..n {
        let x = c.positions[i];
        let t = if c.cells[i] >= 0 && mesh.is_in_cell(c.cells[i] as usize, &x) {
            mesh.locator
                .locate(&mesh.mesh, &mesh.cells, &mesh.geom, &x)
                .filter(|t| t.cell as i64 == c.cells[i])
                .or_else(|| mesh.locate(&x).ok())
        } else {
            mesh.locate(&x).ok()
        };
        let Some(t) = t else {
            return Err(FoamError::file(
                &dir,
                format!(
                    "parcel {i} at ({} {} {}) is outside the mesh",
                    x.x, x.y, x.z
                ),
            ));
        };
        if ty[i] < 0 || ty[i] as usize >= n_species {
            return Err(FoamError::file(
                dir.join("typeId"),
                format!(
                    "parcel {i}: typeId {} but dsmcProperties lists {n_species} species",
                    ty[i]
                ),
            ));
        }
        p.push(
            x,
            Vec3::new(u[i][0], u[i][1], u[i][2]),
            t,
            ty[i] as u16,
            ei[i],
            &zero,
        );
    }
    Ok(p)
}

/// Per-cell `dsmcSigmaTcRMax` of a time directory, if the file is there.
pub fn read_sigma_tcr_max(time_dir: &Path, n_cells: usize) -> Result<Option<Vec<f64>>> {
    let path = time_dir.join("dsmcSigmaTcRMax");
    if !path.is_file() && !path.with_extension("gz").is_file() {
        return Ok(None);
    }
    let f = VolField::read(&path)?;
    if f.kind != FieldKind::Scalar {
        return Err(FoamError::file(
            &path,
            "dsmcSigmaTcRMax must be a volScalarField",
        ));
    }
    let v = f.internal_data();
    if let Some(m) = v.n_elements() {
        if m != n_cells {
            return Err(FoamError::file(
                &path,
                format!("{m} values for {n_cells} cells"),
            ));
        }
    }
    Ok(Some(v.expand(n_cells)))
}

/// Particles of the start directory, read from the header of its state or from its
/// cloudProperties (for the memory check before the cloud is read).
pub fn particles_in(dir: &Path) -> Option<f64> {
    if let Ok(b) = std::fs::read(dir.join(STATE_FILE)) {
        if b.len() > 29 {
            let m = MAGIC.len();
            return Some(u64::from_le_bytes(b[m..m + 8].try_into().ok()?) as f64);
        }
    }
    let p = dir.join("uniform/lagrangian/dsmc/cloudProperties");
    let d = Dict::read(&p).ok()?;
    let sub = d.opt_sub_dict("processor0").ok()??;
    sub.lookup_opt::<f64>("particleCount").ok()?
}
