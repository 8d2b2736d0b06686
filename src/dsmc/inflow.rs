//! Gas inflow boundaries: dsmcFoam's `FreeStream` (optionally restricted to named patches) and
//! `NozzleInflow`, a named patch with per-face number densities, temperatures and velocities from
//! a table (radius or face index -> n, T, U, interpolated at each face centre) or from the patch
//! values of field files, optionally varying in time. Their configuration is
//! [`crate::config::gas::free_stream`] and [`crate::config::gas::nozzle`]; here they are resolved
//! on the mesh and molecules enter.
//!
//! Entering molecules (both models, Bird 1994 eqs 4.22 and 12.5): per face and species the number
//! flux of a Maxwellian drifting with velocity `U` through the face,
//!
//! ```text
//! Gamma = n c_mp / (2 sqrt(pi)) [exp(-s^2) + sqrt(pi) s (1 + erf s)],  c_mp = sqrt(2 k T_tr / m),
//! s = U . n_in / c_mp
//! ```
//!
//! (`n_in` the unit normal into the domain) times the face area and the time step, divided by the
//! number of real molecules a simulator stands for, is added to a remainder; its whole part is
//! inserted, and one more with the probability of the fractional part. Positions are uniform on
//! the face (its triangles `(centre, p_i, p_i+1)` chosen by area); the normal velocity is drawn
//! from the flux-weighted distribution `(c_n) exp(-(c_n/c_mp - s)^2)`, `c_n > 0` (Bird's
//! acceptance-rejection, as dsmcFoam), the tangential ones are Maxwellian about the tangential
//! drift; the rotational energy and vibrational levels are drawn from the species' equilibrium at
//! the face's rotational and vibrational temperatures. Each molecule moves a uniformly random
//! fraction of its first step (it crossed the face at a random time within the step).
//!
//! In the 2-D axisymmetric mode (`mesh.axi`) a face stands for the surface it sweeps about the x
//! axis: its flux area is `2 pi r_c A / h` (`r_c` the face centre's radius, `A / h` its length in
//! the (x, r) plane, `h` the mesh thickness at the face), divided by the radial weight of the
//! owner cell (a simulator there stands for that many times `nEquivalentParticles`), and the
//! entry point is drawn with a density proportional to the radius (uniform on the surface of
//! revolution).
//!
//! Random numbers: face `f` draws from `stream(seed, step, GasInflow, f)`, so the inflow is the
//! same for any number of threads and needs no state on restart beyond the remainders.

use super::models::{Species, SpeciesTable, KB};
use super::particles::Particles;
use crate::config::gas::free_stream::{FreeStream, PATCHES};
use crate::config::gas::nozzle::{self, Coordinate, NozzleInflow, OutOfBounds, Profile};
use crate::config::gas::nozzle_profile::Row;
use crate::config::gas::Inflow;
use crate::context::{RunError, RunResult, StepContext};
use crate::foam::error::{FoamError, Loc, Result};
use crate::foam::field_io::VolField;
use crate::foam::mesh_io::Vec3;
use crate::math::erf;
use crate::mesh::axisym::revolution_area;
use crate::mesh::boundary::PatchKind;
use crate::mesh::geometry::{cross, dot};
use crate::mesh::locate::Tet;
use crate::mesh::track::TrackMesh;
use crate::rng::{stream, Purpose, Rng};
use rand::Rng as _;
use rand_distr::{Distribution, StandardNormal};
use std::path::Path;

fn err(loc: &Loc, key: &str, msg: impl Into<String>) -> FoamError {
    FoamError::at_key(loc, key, msg)
}

/// Per-face inflow state: `n[face * n_species + s]`, temperatures (translational, rotational,
/// vibrational) and velocity of each face.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FaceStates {
    pub n: Vec<f64>,
    pub t: Vec<[f64; 3]>,
    pub u: Vec<Vec3>,
}

impl FaceStates {
    fn with_faces(nf: usize, ns: usize) -> FaceStates {
        FaceStates {
            n: vec![0.0; nf * ns],
            t: vec![[0.0; 3]; nf],
            u: vec![Vec3::zeros(); nf],
        }
    }
}

/// The inflow of a gas, resolved on the mesh: which faces inject, and their state.
#[derive(Clone, Debug, Default)]
pub struct InflowFaces {
    /// Whether [`InflowFaces::new`] ran (a gas built without it resolves in `Gas::new`).
    pub resolved: bool,
    /// Inflow faces (global face labels).
    pub faces: Vec<u32>,
    /// The order in which the species of a face are injected (FreeStream: its `numberDensities`
    /// order, as before; nozzle: the species table's order).
    pub order: Vec<usize>,
    /// The state of the faces now (FreeStream: fixed; nozzle: at the middle of the last step).
    pub now: FaceStates,
    /// Nozzle profiles resolved per face, one per time (empty for FreeStream).
    pub times: Vec<f64>,
    pub profiles: Vec<FaceStates>,
    pub clamp: bool,
    pub out_of_bounds_loc: Option<Loc>,
    /// `NozzleInflow` (for reports).
    pub nozzle_patch: Option<String>,
    /// An error found when resolving inside `Gas::new` (which cannot fail), reported at the first
    /// inflow step.
    pub error: Option<String>,
}

/// The patches of a mesh, for messages.
fn patch_list(mesh: &TrackMesh) -> String {
    mesh.mesh
        .patches
        .iter()
        .map(|p| format!("{} ({})", p.name, p.patch_type))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The global face labels of patch `pi`.
fn patch_faces(mesh: &TrackMesh, pi: usize) -> impl Iterator<Item = u32> {
    let p = &mesh.mesh.patches[pi];
    (p.start_face..p.start_face + p.n_faces).map(|f| f as u32)
}

impl InflowFaces {
    /// The inflow of `inflow` on the mesh, for a gas of `n_species` species: the FreeStream
    /// faces (every `patch` patch, or those of `FreeStreamCoeffs/patches`) with the
    /// boundaryT/boundaryU values `bt`, `bu` of the faces, or the nozzle patch with its profiles
    /// interpolated at the face centres. Errors for a patch that does not exist or is not a
    /// `patch`, profile lengths that do not match the patch, radii outside the table ...
    pub fn new(
        inflow: &Inflow,
        n_species: usize,
        mesh: &TrackMesh,
        bt: &[f64],
        bu: &[Vec3],
    ) -> Result<InflowFaces> {
        match inflow {
            Inflow::None => Ok(InflowFaces {
                resolved: true,
                clamp: true,
                ..Default::default()
            }),
            Inflow::FreeStream(fs) => Self::free_stream(fs, n_species, mesh, bt, bu),
            Inflow::Nozzle(nz) => Self::nozzle(nz, n_species, mesh),
        }
    }

    /// FreeStream: fixed states from the boundary data.
    fn free_stream(
        fs: &FreeStream,
        ns: usize,
        mesh: &TrackMesh,
        bt: &[f64],
        bu: &[Vec3],
    ) -> Result<InflowFaces> {
        let n_int = mesh.mesh.n_internal_faces();
        let mut me = InflowFaces {
            resolved: true,
            clamp: true,
            ..Default::default()
        };
        for i in free_stream_patches(fs, mesh)? {
            me.faces.extend(patch_faces(mesh, i));
        }
        me.order = fs.densities.iter().map(|d| d.0).collect();
        me.now = FaceStates::with_faces(me.faces.len(), ns);
        for (k, &f) in me.faces.iter().enumerate() {
            let b = f as usize - n_int;
            for &(s, n) in &fs.densities {
                me.now.n[k * ns + s] = n;
            }
            me.now.t[k] = [bt[b]; 3];
            me.now.u[k] = bu[b];
        }
        Ok(me)
    }

    /// NozzleInflow: the patch's faces and their states at every profile time.
    fn nozzle(nz: &NozzleInflow, ns: usize, mesh: &TrackMesh) -> Result<InflowFaces> {
        let pi = nozzle_patch(nz, mesh)?;
        let mut me = InflowFaces {
            resolved: true,
            faces: patch_faces(mesh, pi).collect(),
            order: (0..ns).collect(),
            nozzle_patch: Some(nz.patch.clone()),
            times: nz.times.clone(),
            clamp: nz.out_of_bounds == OutOfBounds::Clamp,
            out_of_bounds_loc: nz.out_of_bounds_loc.clone(),
            ..Default::default()
        };
        let patch = PatchOf { mesh, pi, ns };
        for prof in &nz.profiles {
            me.profiles.push(patch.resolve(nz, prof)?);
        }
        me.now = me.profiles[0].clone();
        Ok(me)
    }

    /// Simulators entering per step of length `dt` with the faces' state now (for reports).
    pub fn simulators_per_step(
        &self,
        mesh: &TrackMesh,
        species: &SpeciesTable,
        n_equivalent: f64,
        dt: f64,
    ) -> f64 {
        let ns = species.species.len();
        let mut total = 0.0;
        for (k, &f) in self.faces.iter().enumerate() {
            let f = f as usize;
            let a = mesh.geom.face_areas[f];
            if a.norm() <= 0.0 {
                continue;
            }
            let n_in = -a / a.norm();
            let (fa, _) = flux_area(mesh, f);
            for (s, sp) in species.species.iter().enumerate() {
                let nd = self.now.n[k * ns + s];
                if nd > 0.0 {
                    let mps = (2.0 * KB * self.now.t[k][0] / sp.mass).sqrt();
                    total += fa * number_flux(nd, mps, dot(&self.now.u[k], &n_in) / mps) * dt
                        / n_equivalent;
                }
            }
        }
        total
    }

    /// Set [`InflowFaces::now`] for the step starting at `time` of length `dt` (nozzle profiles:
    /// linear in time at the middle of the step).
    pub fn update(&mut self, time: f64, dt: f64) -> RunResult<()> {
        if self.profiles.len() < 2 {
            return Ok(());
        }
        let t = time + 0.5 * dt;
        let last = self.times.len() - 1;
        let (i, w) = if t <= self.times[0] || t >= self.times[last] {
            if !self.clamp && (t < self.times[0] || t > self.times[last]) {
                let msg = format!(
                    "NozzleInflow: the time {t:e} s (middle of the step) is outside the profile \
                     times [{:e}, {:e}] s and outOfBounds is `error`",
                    self.times[0], self.times[last]
                );
                return Err(RunError::Foam(match &self.out_of_bounds_loc {
                    Some(l) => err(l, nozzle::OUT_OF_BOUNDS.name, msg),
                    None => FoamError::file(crate::config::gas::FILE, msg),
                }));
            }
            if t <= self.times[0] {
                (0, 0.0)
            } else {
                (last - 1, 1.0)
            }
        } else {
            let i = self.times.partition_point(|&x| x <= t) - 1;
            (i, (t - self.times[i]) / (self.times[i + 1] - self.times[i]))
        };
        let (a, b) = (&self.profiles[i], &self.profiles[i + 1]);
        for (o, (x, y)) in self.now.n.iter_mut().zip(a.n.iter().zip(&b.n)) {
            *o = (1.0 - w) * x + w * y;
        }
        for (o, (x, y)) in self.now.t.iter_mut().zip(a.t.iter().zip(&b.t)) {
            for k in 0..3 {
                o[k] = (1.0 - w) * x[k] + w * y[k];
            }
        }
        for (o, (x, y)) in self.now.u.iter_mut().zip(a.u.iter().zip(&b.u)) {
            *o = x * (1.0 - w) + y * w;
        }
        Ok(())
    }
}

/// The radial frame of a face centre: (radius, e_radial, e_swirl).
fn radial_frame(mesh: &TrackMesh, fc: &Vec3, origin: &Vec3, axis: &Vec3) -> (f64, Vec3, Vec3) {
    if mesh.axi.is_some() {
        // The 2-D axisymmetric mode: the radius is y, the azimuth z.
        return (fc.y, Vec3::y(), Vec3::z());
    }
    let d = fc - origin;
    let rv = d - axis * dot(&d, axis);
    let r = rv.norm();
    let er = if r > 1e-300 {
        rv / r
    } else {
        crate::mesh::geometry::tangents(axis).0
    };
    (r, er, cross(axis, &er))
}

/// The inflow patches of a free stream: every `patch` patch, or the listed ones (which must
/// exist and be of type `patch`), in the mesh's order.
fn free_stream_patches(fs: &FreeStream, mesh: &TrackMesh) -> Result<Vec<usize>> {
    let Some(list) = &fs.patches else {
        return Ok((0..mesh.mesh.patches.len())
            .filter(|&i| mesh.boundary.kinds[i] == PatchKind::Outflow)
            .collect());
    };
    let mut v = Vec::new();
    for (name, loc) in list {
        let Some(i) = mesh.mesh.patches.iter().position(|p| &p.name == name) else {
            return Err(err(
                loc,
                PATCHES.name,
                format!(
                    "FreeStreamCoeffs/patches: the mesh has no patch '{name}' (patches: {})",
                    patch_list(mesh)
                ),
            ));
        };
        if mesh.boundary.kinds[i] != PatchKind::Outflow {
            return Err(err(
                loc,
                PATCHES.name,
                format!(
                    "FreeStreamCoeffs/patches: patch '{name}' is of type {}; an inflow patch must \
                     be of type `patch`",
                    mesh.mesh.patches[i].patch_type
                ),
            ));
        }
        if !v.contains(&i) {
            v.push(i);
        }
    }
    v.sort_unstable();
    Ok(v)
}

/// The nozzle's patch: it exists and is of type `patch`.
fn nozzle_patch(nz: &NozzleInflow, mesh: &TrackMesh) -> Result<usize> {
    let Some(pi) = mesh.mesh.patches.iter().position(|p| p.name == nz.patch) else {
        return Err(err(
            &nz.patch_loc,
            nozzle::PATCH.name,
            format!(
                "NozzleInflowCoeffs: the mesh has no patch '{}' (patches: {})",
                nz.patch,
                patch_list(mesh)
            ),
        ));
    };
    if mesh.boundary.kinds[pi] != PatchKind::Outflow {
        return Err(err(
            &nz.patch_loc,
            nozzle::PATCH.name,
            format!(
                "NozzleInflowCoeffs: patch '{}' is of type {}; the nozzle patch must be of type \
                 `patch` (molecules reaching it leave the domain)",
                nz.patch, mesh.mesh.patches[pi].patch_type
            ),
        ));
    }
    Ok(pi)
}

/// The nozzle patch `pi` of the mesh, for a gas of `ns` species: where a profile is resolved.
struct PatchOf<'m> {
    mesh: &'m TrackMesh,
    pi: usize,
    ns: usize,
}

impl PatchOf<'_> {
    /// The face states of one profile.
    fn resolve(&self, nz: &NozzleInflow, prof: &Profile) -> Result<FaceStates> {
        match prof {
            Profile::Table(rows) => self.table(nz, rows),
            Profile::Field { time_name } => self.field(nz, time_name),
        }
    }

    /// A table profile: the rows at each face (by index, or interpolated at the face centre's
    /// radius, the velocity turned from the (axial, radial, swirl) frame).
    fn table(&self, nz: &NozzleInflow, rows: &[Row]) -> Result<FaceStates> {
        let (mesh, ns) = (self.mesh, self.ns);
        let p = &mesh.mesh.patches[self.pi];
        let nf = p.n_faces;
        let coord = nz
            .coordinate
            .as_ref()
            .expect("table profiles have a coordinate");
        check_table_fits(nz, coord, rows, mesh, nf)?;
        let mut st = FaceStates::with_faces(nf, ns);
        for k in 0..nf {
            let fc = mesh.geom.face_centres[p.start_face + k];
            let (row, u) = match coord {
                Coordinate::FaceIndex => (rows[k].clone(), rows[k].u),
                Coordinate::Radius { origin, axis } => {
                    let (r, er, es) = radial_frame(mesh, &fc, origin, axis);
                    let row = interpolate(rows, r).ok_or_else(|| {
                        err(
                            &rows[0].loc,
                            nozzle::TABLE.name,
                            format!(
                                "face {k} of patch '{}' (centre {} {} {}) is at radius {r:e} m, \
                                 outside the table's radii [{:e}, {:e}] m",
                                nz.patch,
                                fc.x,
                                fc.y,
                                fc.z,
                                rows[0].x,
                                rows[rows.len() - 1].x
                            ),
                        )
                    })?;
                    let ax = *axis;
                    let u = ax * row.u.x + er * row.u.y + es * row.u.z;
                    (row, u)
                }
            };
            for (j, &s) in nz.species.iter().enumerate() {
                st.n[k * ns + s] = row.n[j];
            }
            st.t[k] = row.t;
            st.u[k] = u;
        }
        Ok(st)
    }

    /// A field profile: the patch values of the fields of time directory `time_name`.
    fn field(&self, nz: &NozzleInflow, time_name: &str) -> Result<FaceStates> {
        let names = nz.fields.as_ref().expect("field profiles have names");
        let dir = nz.case_root.join(time_name);
        let ns = self.ns;
        let nf = self.mesh.mesh.patches[self.pi].n_faces;
        let mut st = FaceStates::with_faces(nf, ns);
        for (j, &s) in nz.species.iter().enumerate() {
            let v = self.values(&dir, &names.n[j], 1)?;
            for (k, &x) in v.iter().enumerate() {
                if x < 0.0 {
                    return Err(self.bad(
                        &dir,
                        &names.n[j],
                        format!("face {k}: negative number density {x}"),
                    ));
                }
                st.n[k * ns + s] = x;
            }
        }
        for k in 0..nf {
            if nz.species.iter().map(|&s| st.n[k * ns + s]).sum::<f64>() <= 0.0 {
                return Err(self.bad(
                    &dir,
                    &names.n[0],
                    format!(
                        "face {k}: zero number density on the inflow patch (every species is 0)"
                    ),
                ));
            }
        }
        for m in 0..3 {
            let v = self.values(&dir, &names.t[m], 1)?;
            for (k, &x) in v.iter().enumerate() {
                if x <= 0.0 {
                    return Err(self.bad(
                        &dir,
                        &names.t[m],
                        format!("face {k}: the temperature must be positive, not {x}"),
                    ));
                }
                st.t[k][m] = x;
            }
        }
        let v = self.values(&dir, &names.u, 3)?;
        for k in 0..nf {
            st.u[k] = Vec3::new(v[3 * k], v[3 * k + 1], v[3 * k + 2]);
        }
        Ok(st)
    }

    /// The finite values (`ncomp` per face) of the patch in field `name` of `dir`.
    fn values(&self, dir: &Path, name: &str, ncomp: usize) -> Result<Vec<f64>> {
        let p = &self.mesh.mesh.patches[self.pi];
        let nf = p.n_faces;
        let path = dir.join(name);
        let f = VolField::read(&path)?;
        let Some(pf) = f.patch_for(&p.name, &p.in_groups) else {
            return Err(FoamError::file(
                &path,
                format!(
                    "boundaryField has no entry for the nozzle patch '{}'",
                    p.name
                ),
            ));
        };
        let Some(v) = pf.value() else {
            return Err(FoamError::file(
                &path,
                format!(
                    "boundaryField/{}: the nozzle patch needs a `value` (uniform or nonuniform \
                     List)",
                    p.name
                ),
            ));
        };
        if v.kind.n_comp() != ncomp {
            return Err(FoamError::file(
                &path,
                format!(
                    "boundaryField/{}/value: {} components where {ncomp} are expected",
                    p.name,
                    v.kind.n_comp()
                ),
            ));
        }
        if let Some(m) = v.n_elements() {
            if m != nf {
                return Err(FoamError::file(
                    &path,
                    format!(
                        "boundaryField/{}/value: {m} values for the {nf} faces of the patch",
                        p.name
                    ),
                ));
            }
        }
        let x = v.expand(nf);
        if let Some(i) = x.iter().position(|x| !x.is_finite()) {
            return Err(FoamError::file(
                &path,
                format!(
                    "boundaryField/{}/value: value {} is not finite",
                    p.name,
                    i / ncomp
                ),
            ));
        }
        Ok(x)
    }

    /// An error about the patch's values in field `name` of `dir`.
    fn bad(&self, dir: &Path, name: &str, msg: String) -> FoamError {
        FoamError::file(
            dir.join(name),
            format!(
                "boundaryField/{}/value: {msg}",
                self.mesh.mesh.patches[self.pi].name
            ),
        )
    }
}

/// A table fits the patch: the radius of the axisymmetric mode is y about the x axis, and a
/// face-index table has one row per face.
fn check_table_fits(
    nz: &NozzleInflow,
    coord: &Coordinate,
    rows: &[Row],
    mesh: &TrackMesh,
    nf: usize,
) -> Result<()> {
    if let Coordinate::Radius { origin, axis } = coord {
        if mesh.axi.is_some() && (cross(axis, &Vec3::x()).norm() > 1e-9 || origin.y != 0.0) {
            return Err(err(
                &nz.patch_loc,
                nozzle::AXIS.name,
                "in the 2-D axisymmetric mode the radius is y: give `origin (0 0 0); axis (1 0 0);` \
                 (the x axis)",
            ));
        }
    }
    if *coord == Coordinate::FaceIndex && rows.len() != nf {
        return Err(err(
            &rows[0].loc,
            nozzle::TABLE.name,
            format!(
                "{} rows for the {nf} faces of patch '{}' (coordinate faceIndex: one row per face)",
                rows.len(),
                nz.patch
            ),
        ));
    }
    Ok(())
}

/// Linear interpolation of the rows at `x` (rows sorted by x); `None` outside the table (a
/// relative round-off of 1e-9 of the largest coordinate is accepted at either end).
pub fn interpolate(rows: &[Row], x: f64) -> Option<Row> {
    let (lo, hi) = (rows[0].x, rows[rows.len() - 1].x);
    let tol = 1e-9 * hi.abs().max(lo.abs()).max(1e-300);
    if x < lo - tol || x > hi + tol {
        return None;
    }
    if rows.len() == 1 || x <= lo {
        return Some(rows[0].clone());
    }
    if x >= hi {
        return Some(rows[rows.len() - 1].clone());
    }
    let i = rows.partition_point(|r| r.x <= x) - 1;
    let (a, b) = (&rows[i], &rows[i + 1]);
    let w = (x - a.x) / (b.x - a.x);
    let mix = |p: f64, q: f64| (1.0 - w) * p + w * q;
    Some(Row {
        x,
        n: a.n.iter().zip(&b.n).map(|(p, q)| mix(*p, *q)).collect(),
        t: [
            mix(a.t[0], b.t[0]),
            mix(a.t[1], b.t[1]),
            mix(a.t[2], b.t[2]),
        ],
        u: a.u * (1.0 - w) + b.u * w,
        loc: a.loc.clone(),
    })
}

/// Number flux per unit area of a Maxwellian (density `n`, most probable speed `c_mp`) drifting
/// with the normal component `s c_mp` into the domain (Bird 1994 eq. 4.22), m^-2 s^-1.
pub fn number_flux(n: f64, c_mp: f64, s: f64) -> f64 {
    let sqrt_pi = std::f64::consts::PI.sqrt();
    n * c_mp * ((-s * s).exp() + sqrt_pi * s * (1.0 + erf(s))) / (2.0 * sqrt_pi)
}

/// Normal momentum flux per unit area (per unit mass) of the molecules entering through a face:
/// `int_{c_n > 0} c_n^2 f dc = n c_mp^2 / (2 sqrt(pi)) [s exp(-s^2) + sqrt(pi) (s^2 + 1/2)
/// (1 + erf s)]`, m^-1 s^-2 (for tests of the velocity distribution).
pub fn normal_momentum_flux(n: f64, c_mp: f64, s: f64) -> f64 {
    let sqrt_pi = std::f64::consts::PI.sqrt();
    n * c_mp * c_mp * (s * (-s * s).exp() + sqrt_pi * (s * s + 0.5) * (1.0 + erf(s)))
        / (2.0 * sqrt_pi)
}

/// The flux area of face `f` (see the module documentation) and, in the axisymmetric mode, the
/// largest radius of its points (for the radius-weighted entry point).
pub fn flux_area(mesh: &TrackMesh, f: usize) -> (f64, f64) {
    let a = mesh.geom.face_areas[f].norm();
    let Some(_) = &mesh.axi else {
        return (a, 0.0);
    };
    let ymax = mesh
        .mesh
        .faces
        .get(f)
        .iter()
        .map(|&l| mesh.mesh.points[l as usize].y)
        .fold(0.0f64, f64::max);
    // A front/back face (normal to z) cannot be an inflow face of the axisymmetric mode.
    let rev = revolution_area(&mesh.mesh, &mesh.geom, f).unwrap_or(0.0);
    let owner = mesh.mesh.owner[f] as usize;
    (rev / mesh.radial_weight(owner), ymax)
}

/// What the inflow reads of the gas: the mesh, the species and the real molecules a simulator
/// stands for.
pub struct InflowGas<'a> {
    pub mesh: &'a TrackMesh,
    pub species: &'a SpeciesTable,
    pub n_equivalent: f64,
}

/// Where the entering molecules go: the particles, and the fraction of the step each moves in
/// its first step.
pub struct Entering<'a> {
    pub particles: &'a mut Particles,
    pub fraction: &'a mut Vec<f64>,
    /// The most particles this step may add (the memory left, `Gas::inflow`); past it the
    /// inflow stops with an error before it allocates.
    pub limit: usize,
}

/// Insert this step's entering molecules of every inflow face into `out`. `acc[face *
/// n_species + s]` are the remainders.
pub fn inject(
    gas: &InflowGas,
    inflow: &mut InflowFaces,
    acc: &mut [f64],
    ctx: &StepContext,
    out: &mut Entering,
) -> RunResult<()> {
    if let Some(e) = &inflow.error {
        return Err(RunError::Other(e.clone()));
    }
    inflow.update(ctx.time, ctx.dt)?;
    let ns = gas.species.species.len();
    let st = &inflow.now;
    for (k, &f) in inflow.faces.iter().enumerate() {
        let Some(face) = EntryFace::new(gas.mesh, f as usize) else {
            continue;
        };
        let [t_tr, t_rot, t_vib] = st.t[k];
        let mut rng = stream(ctx.seed, ctx.step, Purpose::GasInflow, f as u64);
        for &s in &inflow.order {
            let nd = st.n[k * ns + s];
            if nd <= 0.0 {
                continue;
            }
            let beam = Beam::new(gas.species, s, &face, t_tr, st.u[k], [t_rot, t_vib]);
            let a = &mut acc[k * ns + s];
            *a += face.flux_a * number_flux(nd, beam.mps, beam.s_cos) * ctx.dt / gas.n_equivalent;
            let mut ni = a.max(0.0).floor();
            if *a - ni > rng.gen::<f64>() {
                ni += 1.0;
            }
            *a -= ni;
            if out.particles.len() as f64 + ni > out.limit as f64 {
                return Err(RunError::Other(format!(
                    "the inflow would add more than {} simulators in this step (face {f} alone \
                     {ni:e}): past the memory available; raise nEquivalentParticles (now {:e})",
                    out.limit, gas.n_equivalent
                )));
            }
            for _ in 0..ni as u64 {
                face.emit(&beam, &mut rng, out);
            }
        }
    }
    Ok(())
}

/// An inflow face: its geometry and the frame of the entering velocities.
struct EntryFace<'m> {
    mesh: &'m TrackMesh,
    f: usize,
    /// The face's points, centre and area.
    pts: &'m [u32],
    fc: Vec3,
    fa: f64,
    /// The flux area and, in the axisymmetric mode, the largest radius of the points
    /// ([`flux_area`]).
    flux_a: f64,
    ymax: f64,
    /// The unit normal into the domain and two unit tangents.
    n_in: Vec3,
    t1: Vec3,
    t2: Vec3,
}

impl<'m> EntryFace<'m> {
    /// Face `f`; `None` when it has no area (or no flux area) to enter through.
    fn new(mesh: &'m TrackMesh, f: usize) -> Option<EntryFace<'m>> {
        let area_v = mesh.geom.face_areas[f];
        let fa = area_v.norm();
        if fa <= 0.0 {
            return None;
        }
        let (flux_a, ymax) = flux_area(mesh, f);
        if flux_a <= 0.0 {
            return None;
        }
        let n_in = -area_v / fa;
        let fc = mesh.geom.face_centres[f];
        let pts = mesh.mesh.faces.get(f);
        let t1v = fc - mesh.mesh.points[pts[0] as usize];
        let t1 = t1v / t1v.norm();
        let t2v = cross(&n_in, &t1);
        let t2 = t2v / t2v.norm();
        Some(EntryFace {
            mesh,
            f,
            pts,
            fc,
            fa,
            flux_a,
            ymax,
            n_in,
            t1,
            t2,
        })
    }

    /// A uniformly distributed point of the face (its triangles `(centre, p_i, p_i+1)` chosen by
    /// area; in the axisymmetric mode uniform on the surface of revolution), and its triangle.
    #[inline]
    fn sample_point(&self, rng: &mut Rng) -> (Vec3, usize) {
        let points = &self.mesh.mesh.points;
        let (pts, fc, nt) = (self.pts, self.fc, self.pts.len());
        let axi = self.mesh.axi.is_some();
        loop {
            // Triangle by area.
            let sel = rng.gen::<f64>();
            let mut cum = 0.0;
            let mut tri = nt - 1;
            for i in 0..nt {
                let a = points[pts[i] as usize];
                let c = points[pts[(i + 1) % nt] as usize];
                cum += 0.5 * cross(&(a - fc), &(c - fc)).norm() / self.fa;
                if cum >= sel {
                    tri = i;
                    break;
                }
            }
            let a = points[pts[tri] as usize];
            let c = points[pts[(tri + 1) % nt] as usize];
            let s1 = rng.gen::<f64>().sqrt();
            let t = rng.gen::<f64>();
            let x = fc * (1.0 - s1) + a * (s1 * (1.0 - t)) + c * (s1 * t);
            // Axisymmetric: uniform on the surface of revolution (density ~ radius).
            if !axi || x.y >= self.ymax * rng.gen::<f64>() {
                return (x, tri);
            }
        }
    }

    /// One entering molecule of `beam`.
    #[inline]
    fn emit(&self, beam: &Beam, rng: &mut Rng, out: &mut Entering) {
        let (x, tri) = self.sample_point(rng);
        let un = beam.normal_speed(rng);
        let g1: f64 = StandardNormal.sample(rng);
        let g2: f64 = StandardNormal.sample(rng);
        let (t1, t2, uf) = (self.t1, self.t2, beam.uf);
        let u = (t1 * g1 + t2 * g2) * beam.sig
            + t1 * dot(&t1, &uf)
            + t2 * dot(&t2, &uf)
            + self.n_in * (beam.mps * un);
        let sp = beam.sp;
        let erot = sp.sample_rotational_energy(beam.t_int[0], rng);
        let mut vib = [0u16; 16];
        let vib = &mut vib[..beam.stride];
        sp.sample_vibrational_levels(beam.t_int[1], rng, vib);
        // (0, 1]: a particle never stays exactly on the face.
        out.fraction.push(1.0 - rng.gen::<f64>());
        out.particles.push(
            x,
            u,
            Tet {
                cell: self.mesh.mesh.owner[self.f],
                face: self.f as u32,
                pt: tri as u32,
            },
            beam.typ,
            erot,
            vib,
        );
    }
}

/// The molecules of one species entering through one face: a Maxwellian at the translational
/// temperature drifting with `uf`, the internal energy at the rotational and vibrational
/// temperatures `t_int`.
struct Beam<'s> {
    sp: &'s Species,
    typ: u16,
    stride: usize,
    /// The most probable speed, and the drift along the inward normal in units of it.
    mps: f64,
    s_cos: f64,
    /// Constants of the normal speed's acceptance-rejection (Bird 1994 eq. 12.5).
    ca: f64,
    cb: f64,
    scaling: f64,
    /// The standard deviation of a tangential velocity component.
    sig: f64,
    uf: Vec3,
    t_int: [f64; 2],
}

impl<'s> Beam<'s> {
    fn new(
        species: &'s SpeciesTable,
        s: usize,
        face: &EntryFace,
        t_tr: f64,
        uf: Vec3,
        t_int: [f64; 2],
    ) -> Beam<'s> {
        let sp = &species.species[s];
        let mps = (2.0 * KB * t_tr / sp.mass).sqrt();
        let s_cos = dot(&uf, &face.n_in) / mps;
        Beam {
            sp,
            typ: s as u16,
            stride: species.vib_stride,
            mps,
            s_cos,
            ca: s_cos + (s_cos * s_cos + 2.0).sqrt(),
            cb: 0.5 * (1.0 + s_cos * (s_cos - (s_cos * s_cos + 2.0).sqrt())),
            scaling: if s_cos < -3.0 { s_cos.abs() + 1.0 } else { 3.0 },
            sig: (KB * t_tr / sp.mass).sqrt(),
            uf,
            t_int,
        }
    }

    /// The normal speed in units of `mps`, from the flux-weighted distribution
    /// `(c_n) exp(-(c_n/c_mp - s)^2)`, `c_n > 0` (Bird's acceptance-rejection, as dsmcFoam).
    #[inline]
    fn normal_speed(&self, rng: &mut Rng) -> f64 {
        loop {
            let th = self.scaling * (2.0 * rng.gen::<f64>() - 1.0);
            let un = th + self.s_cos;
            let p = if un < 0.0 {
                -1.0
            } else {
                2.0 * un / self.ca * (self.cb - th * th).exp()
            };
            if p >= rng.gen::<f64>() {
                return un;
            }
        }
    }
}
