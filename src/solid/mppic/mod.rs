//! MPPIC (multiphase particle-in-cell) for dense regolith: the sub-models of OpenFOAM's
//! `MPPICCloud`, with MPPICFoam's keywords (`constant/kinematicCloudProperties`):
//!
//! ```text
//! solution  { averagingMethod basic | dual; }
//! subModels
//! {
//!     packingModel   none | explicit | implicit;    explicitCoeffs { ... }  implicitCoeffs { ... }
//!     dampingModel   none | relaxation;             relaxationCoeffs { timeScaleModel { ... } }
//!     isotropyModel  none | stochastic;             stochasticCoeffs { timeScaleModel { ... } }
//! }
//! ```
//!
//! The solid engine (`src/solid/`) moves the parcels and calls this module per step as OpenFOAM's
//! `MPPICCloud::motion` does: after the normal move, [`Mppic::update_averages`] then
//! [`Mppic::damping_correction`] (the engine moves every parcel by `u_corr dt` with walls and adds
//! `u_corr` to its velocity), [`Mppic::update_averages`] then [`Mppic::packing_correction`] (same),
//! [`Mppic::update_averages`] then [`Mppic::isotropy`] (velocities replaced, no move).
//!
//! The keywords are parsed once, into `config::cloud::mppic::MppicConfig` (closed enums, no string
//! match here); [`Mppic::from_config`] builds the models' working state from it. See
//! `docs/mppic.md`.

// Index loops over parallel column arrays (parcels, slots, faces) read clearer than zipped iterators.
#![allow(clippy::needless_range_loop)]

pub mod averaging;
pub mod column;
pub mod damping;
pub mod isotropy;
pub mod packing;
pub mod particle_stress;
pub mod regime;
pub mod time_scale;

use crate::config::cloud::mppic::MppicConfig;
use crate::foam::mesh_io::Vec3;
use crate::mesh::locate::Tet;
use crate::mesh::track::TrackMesh;
use averaging::{divide_by, reset, Averaging, Stencil, SMALL};
use damping::Damping;
use isotropy::Isotropy;
use packing::Packing;
use rayon::prelude::*;
use regime::RegimeSwitch;
use std::time::{Duration, Instant};

/// The parcels, column-wise, as the solid engine holds them.
#[derive(Clone, Copy, Debug)]
pub struct ParcelsView<'a> {
    pub position: &'a [Vec3],
    pub tet: &'a [Tet],
    pub velocity: &'a [Vec3],
    /// Particle diameter, m.
    pub d: &'a [f64],
    /// Particle density, kg/m3.
    pub rho: &'a [f64],
    /// Real particles per parcel.
    pub n_particle: &'a [f64],
}

impl ParcelsView<'_> {
    /// Grains parcel `i` stands for: nParticle times the radial weight of its cell (1 outside the
    /// axisymmetric mode with radial weighting).
    #[inline]
    pub fn grains(&self, mesh: &TrackMesh, i: usize) -> f64 {
        self.n_particle[i] * mesh.radial_weight(self.tet[i].cell as usize)
    }
    pub fn len(&self) -> usize {
        self.position.len()
    }
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }
}

/// Which averages the selected models read.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Needs {
    // (The fields in the order of `covers`.)
    pub u_sqr: bool,
    pub radius: bool,
    pub frequency: bool,
    /// The density average (`Averages::rho`).
    pub rho: bool,
}

impl Needs {
    /// Whether averages computed for `self` hold everything `other` reads.
    fn covers(&self, other: &Needs) -> bool {
        (self.u_sqr || !other.u_sqr)
            && (self.radius || !other.radius)
            && (self.frequency || !other.frequency)
            && (self.rho || !other.rho)
    }
}

/// The averaged fields of the cloud (OpenFOAM's `volumeAverage`, `massAverage`, `rhoAverage`,
/// `uAverage`, `uSqrAverage`, `radiusAverage`, `frequencyAverage`), one value per slot of the
/// averaging method, and every parcel's stencil.
#[derive(Clone, Debug, Default)]
pub struct Averages {
    pub stencil: Vec<Stencil>,
    /// (alpha, u_x, u_y, u_z): volume fraction and mass-weighted mean velocity.
    pub au: Vec<[f64; 4]>,
    /// Mass per unit volume, kg/m3.
    pub mass: Vec<f64>,
    /// Mass-weighted particle density, kg/m3.
    pub rho: Vec<[f64; 1]>,
    /// Mass-weighted mean-square velocity fluctuation |u - u_mean|^2, m2/s2.
    pub u_sqr: Vec<[f64; 1]>,
    /// OpenFOAM's radius average sum(N V) / sum(N V^(2/3)) (= (pi/6)^(1/3) d for one size).
    pub radius: Vec<[f64; 1]>,
    /// Collision-frequency average sum(N f^2) / sum(N f), 1/s.
    pub frequency: Vec<[f64; 1]>,
    /// Cell volume fraction sum(N V) / V_cell (what MPPICFoam reports and writes).
    pub cell_alpha: Vec<f64>,
    pub max_alpha: f64,
    /// The parcel state of the last update (to skip an update of unchanged parcels).
    last_position: Vec<Vec3>,
    last_velocity: Vec<Vec3>,
    last_d: Vec<f64>,
    last_rho: Vec<f64>,
    last_n: Vec<f64>,
    last_cells: Vec<u32>,
    /// The averages the last update computed.
    last_needs: Needs,
    /// Updates skipped because nothing had changed since the last one.
    pub skipped: u64,
    /// Per parcel of the last update: its mass N V rho (kg) and grains N (`ParcelsView::grains`),
    /// computed once by the deposit and read by the later passes (the fluctuation deposit, the
    /// isotropy's velocity averages) instead of recomputing them from four columns.
    pub parcel_mass: Vec<f64>,
    pub parcel_grains: Vec<f64>,
    /// Per slot (alpha, u_x, u_y, u_z, radius): one gather reads the mean velocity and the radius.
    au_r: Vec<[f64; 5]>,
    /// Per parcel: its tet (`Stencil::tet`) in the last update, the hint of the next one
    /// (`Dual::stencil_hint`); permuted with the parcels by [`Mppic::parcels_permuted`].
    hint: Vec<u32>,
    hint_tmp: Vec<u32>,
    /// Per-parcel scratch.
    scratch: Vec<[f64; 3]>,
    scratch1: Vec<[f64; 1]>,
    sums7: Vec<[f64; 7]>,
    sums5: Vec<[f64; 5]>,
    sums3: Vec<[f64; 3]>,
}

/// The MPPIC sub-models of a cloud and their working fields.
#[derive(Clone, Debug)]
pub struct Mppic {
    pub averaging: Averaging,
    pub packing: Option<Packing>,
    pub damping: Option<Damping>,
    pub isotropy: Option<Isotropy>,
    pub needs: Needs,
    pub avg: Averages,
    /// Gravity (m/s2) and carrier density (kg/m3) for the implicit model's gravity flux.
    pub gravity: Option<(Vec3, f64)>,
    /// The per-cell regime switch (`subModels { regimeSwitch { ... } }`), if any: the corrections
    /// then act on the parcels of MPPIC cells only, and nothing is computed while no cell is dense.
    pub regime: Option<RegimeSwitch>,
    time: [Duration; 4],
}

/// What every correction reads: the averaging method, its averages, the mesh and the parcels.
#[derive(Clone, Copy)]
pub struct Inputs<'a> {
    pub method: &'a Averaging,
    pub avg: &'a Averages,
    pub mesh: &'a TrackMesh,
    pub p: &'a ParcelsView<'a>,
}

impl Mppic {
    /// The models of the parsed configuration, their working state on `mesh`. The implicit
    /// packing model's `applyGravity` carries the configuration's gravity with a carrier density
    /// of 0 in the buoyancy factor (1 - rho_c / rho_p): exact in vacuum, and a gas rarefied
    /// enough for DSMC (well below 1 kg/m3) is under 1e-3 of a grain's density.
    pub fn from_config(c: &MppicConfig, mesh: &TrackMesh) -> Mppic {
        let mut m = Mppic::new(
            Averaging::new(c.averaging, mesh),
            c.packing.as_ref().map(|p| Packing::new(p, mesh)),
            c.damping.as_ref().map(Damping::new),
            c.isotropy.as_ref().map(Isotropy::new),
        );
        m.regime = c
            .regime
            .as_ref()
            .map(|r| RegimeSwitch::from_config(r, mesh));
        if let Some(g) = c.gravity {
            m.set_gravity(g, 0.0);
        }
        m
    }

    /// Assemble from models built in code.
    pub fn new(
        averaging: Averaging,
        packing: Option<Packing>,
        damping: Option<Damping>,
        isotropy: Option<Isotropy>,
    ) -> Mppic {
        // A full update computes the density average whatever the models read.
        let mut needs = Needs {
            rho: true,
            ..Needs::default()
        };
        let mut ts = Vec::new();
        if let Some(d) = &damping {
            ts.push(d.time_scale());
        }
        if let Some(i) = &isotropy {
            ts.push(i.time_scale());
            needs.u_sqr = true;
        }
        if damping.is_some() {
            needs.u_sqr = true;
        }
        for t in ts {
            if t.needs_frequency() {
                needs.frequency = true;
                needs.radius = true;
            } else {
                needs.radius = true;
                needs.u_sqr = true;
            }
        }
        if let Some(p) = &packing {
            if p.needs_usqr() {
                needs.u_sqr = true;
            }
        }
        Mppic {
            averaging,
            packing,
            damping,
            isotropy,
            needs,
            avg: Averages::default(),
            gravity: None,
            regime: None,
            time: [Duration::ZERO; 4],
        }
    }

    /// Whether the packing model's correction carries gravity (`implicit` with `applyGravity`).
    pub fn packing_applies_gravity(&self) -> bool {
        matches!(&self.packing, Some(packing::Packing::Implicit(p)) if p.coeffs.apply_gravity)
    }

    /// Gravity and carrier density for the implicit model's `applyGravity` (the solid engine sets
    /// them from `constant/g` and the gas; 0 carrier density in vacuum).
    pub fn set_gravity(&mut self, g: Vec3, rho_carrier: f64) {
        self.gravity = Some((g, rho_carrier));
    }

    /// Lines for the log and `rarefoam check`.
    pub fn report(&self) -> Vec<String> {
        let mut v = vec![format!("MPPIC: averagingMethod {}", self.averaging.name())];
        if let Some(p) = &self.packing {
            v.push(format!("MPPIC: packingModel {}", p.describe()));
            if let (true, Some((g, _))) = (self.packing_applies_gravity(), self.gravity) {
                v.push(format!(
                    "MPPIC: applyGravity: the packing correction carries gravity ({} {} {}) m/s2 \
                     (constant/g)",
                    g.x, g.y, g.z
                ));
            }
        }
        if let Some(d) = &self.damping {
            v.push(format!(
                "MPPIC: dampingModel relaxation ({})",
                d.time_scale().name()
            ));
        }
        if let Some(i) = &self.isotropy {
            v.push(format!(
                "MPPIC: isotropyModel stochastic ({})",
                i.time_scale().name()
            ));
        }
        v
    }

    /// With a regime switch: each cell's regime from its volume fraction (once per step, after the
    /// normal move; [`regime`]). Returns whether any cell is in the MPPIC regime (always true
    /// without a switch).
    pub fn decide_regime(&mut self, mesh: &TrackMesh, p: &ParcelsView) -> bool {
        match &mut self.regime {
            Some(r) => r.decide(mesh, p) > 0,
            None => true,
        }
    }

    /// Whether the MPPIC models act this step: false only with a regime switch and no dense cell
    /// (then every call below returns at once, nothing is deposited or allocated).
    pub fn acts(&self) -> bool {
        self.regime.as_ref().is_none_or(|r| r.n_dense > 0)
    }

    /// Zero the corrections of parcels outside the MPPIC regime.
    fn mask_corrections(&self, p: &ParcelsView, out: &mut [Vec3]) {
        if let Some(r) = &self.regime {
            out[..p.len()]
                .par_iter_mut()
                .zip(p.tet.par_iter())
                .with_min_len(MIN_LEN)
                .for_each(|(o, t)| {
                    if !r.is_mppic(t.cell) {
                        *o = Vec3::zeros();
                    }
                });
        }
    }

    /// The regime switch's part of the restart state (`uniform/mppicState`), if there is a switch.
    pub fn state_text(&self) -> Option<String> {
        self.regime.as_ref().map(|r| r.state_text())
    }

    /// The parcels were reordered (the sort by cell): parcel `k` is the former parcel `order[k]`.
    /// Only the stencil hints follow them (the averages are recomputed before they are read);
    /// without this call the hints of a sorted cloud belong to other parcels and nearly all miss
    /// (the tet search then runs for every parcel).
    pub fn parcels_permuted(&mut self, order: &[u32]) {
        let a = &mut self.avg;
        if a.hint.is_empty() {
            // No update yet (or the models never acted): nothing to reorder, nothing allocated.
            return;
        }
        a.hint_tmp.clear();
        a.hint_tmp.extend(
            order
                .iter()
                .map(|&k| a.hint.get(k as usize).copied().unwrap_or(u32::MAX)),
        );
        std::mem::swap(&mut a.hint, &mut a.hint_tmp);
    }

    /// Recompute every average from the parcels (OpenFOAM's `updateAverages`).
    /// An update with exactly the parcels (positions, cells, velocities, sizes, densities,
    /// counts) of the previous one is skipped: the averages are a function of those alone (the
    /// engine's update before damping, when damping is off, equals the one before packing).
    pub fn update_averages(&mut self, mesh: &TrackMesh, p: &ParcelsView) {
        self.update(mesh, p, self.needs);
    }

    /// [`Mppic::update_averages`] for a [`Mppic::packing_correction`] that follows: the fluctuation
    /// and collision-frequency averages (a second deposit) are computed only when the packing
    /// model reads them (`Lun`); else `u_sqr` and `frequency` are zero until the next full update.
    /// Likewise the density average (read by the implicit model and `Lun` only) and the radius
    /// average (read by the time scales only): without them the deposit has 5 components, not 7.
    /// The parcels then move by the correction, so the update before the isotropy or damping
    /// model is a full one anyway.
    pub fn update_averages_for_packing(&mut self, mesh: &TrackMesh, p: &ParcelsView) {
        let u_sqr = self.packing.as_ref().is_some_and(|k| k.needs_usqr());
        let lean = Needs {
            u_sqr,
            radius: false,
            frequency: false,
            rho: self.packing.as_ref().is_some_and(|k| k.needs_rho()),
        };
        self.update(mesh, p, lean);
    }

    fn update(&mut self, mesh: &TrackMesh, p: &ParcelsView, needs: Needs) {
        if !self.acts() {
            return;
        }
        let t0 = Instant::now();
        let a = &mut self.avg;
        let same = a.au.len() == self.averaging.n_slots()
            && a.last_needs.covers(&needs)
            && a.last_position.as_slice() == p.position
            && a.last_velocity.as_slice() == p.velocity
            && a.last_d.as_slice() == p.d
            && a.last_rho.as_slice() == p.rho
            && a.last_n.as_slice() == p.n_particle
            && a.last_cells.len() == p.len()
            && a.last_cells.iter().zip(p.tet).all(|(c, t)| *c == t.cell);
        if same {
            a.skipped += 1;
        } else {
            update_averages(&self.averaging, needs, mesh, p, a);
            a.last_needs = needs;
            let copy = |dst: &mut Vec<Vec3>, src: &[Vec3]| {
                dst.clear();
                dst.extend_from_slice(src);
            };
            copy(&mut a.last_position, p.position);
            copy(&mut a.last_velocity, p.velocity);
            for (dst, src) in [
                (&mut a.last_d, p.d),
                (&mut a.last_rho, p.rho),
                (&mut a.last_n, p.n_particle),
            ] {
                dst.clear();
                dst.extend_from_slice(src);
            }
            a.last_cells.clear();
            a.last_cells.extend(p.tet.iter().map(|t| t.cell));
        }
        self.time[0] += t0.elapsed();
    }

    /// Damping correction velocities into `out` (one per parcel); false when there is no damping
    /// model. Call after [`Mppic::update_averages`].
    pub fn damping_correction(
        &mut self,
        mesh: &TrackMesh,
        p: &ParcelsView,
        dt: f64,
        out: &mut [Vec3],
    ) -> bool {
        if !self.acts() {
            return false;
        }
        let Some(d) = &mut self.damping else {
            return false;
        };
        let t0 = Instant::now();
        let x = Inputs {
            method: &self.averaging,
            avg: &self.avg,
            mesh,
            p,
        };
        d.correct(&x, dt, out);
        self.mask_corrections(p, out);
        self.time[2] += t0.elapsed();
        true
    }

    /// Packing correction velocities into `out`; false when there is no packing model.
    pub fn packing_correction(
        &mut self,
        mesh: &TrackMesh,
        p: &ParcelsView,
        dt: f64,
        out: &mut [Vec3],
    ) -> bool {
        if !self.acts() {
            return false;
        }
        let Some(pk) = &mut self.packing else {
            return false;
        };
        let t0 = Instant::now();
        let x = Inputs {
            method: &self.averaging,
            avg: &self.avg,
            mesh,
            p,
        };
        pk.correct(&x, dt, self.gravity, out);
        self.mask_corrections(p, out);
        self.time[1] += t0.elapsed();
        true
    }

    /// New velocities of every parcel after the return to isotropy into `velocity_out`; false (and
    /// `velocity_out` untouched) when there is no isotropy model.
    pub fn isotropy(
        &mut self,
        mesh: &TrackMesh,
        p: &ParcelsView,
        velocity_out: &mut [Vec3],
        dt: f64,
        seed: u64,
        step: u64,
    ) -> bool {
        if !self.acts() {
            return false;
        }
        let Some(iso) = &mut self.isotropy else {
            return false;
        };
        let t0 = Instant::now();
        let x = Inputs {
            method: &self.averaging,
            avg: &self.avg,
            mesh,
            p,
        };
        iso.apply(&x, velocity_out, dt, seed, step);
        if let Some(r) = &self.regime {
            // Parcels of stochastic cells keep their velocity.
            velocity_out[..p.len()]
                .par_iter_mut()
                .zip(p.velocity.par_iter().zip(p.tet.par_iter()))
                .with_min_len(MIN_LEN)
                .for_each(|(o, (u, t))| {
                    if !r.is_mppic(t.cell) {
                        *o = *u;
                    }
                });
        }
        self.time[3] += t0.elapsed();
        true
    }

    /// A warning when the step is too long for the packing model to hold the bed: parcels that move
    /// more than one cell per step (the packing stress then acts on averages a cell behind), or a
    /// cell volume fraction above 1. `None` when all is well. Call after an averaging update.
    pub fn step_warning(&self, mesh: &TrackMesh, p: &ParcelsView, dt: f64) -> Option<String> {
        let h = mesh
            .geom
            .cell_volumes
            .iter()
            .fold(f64::INFINITY, |a, v| a.min(v.cbrt()));
        let u_max = p
            .velocity
            .par_iter()
            .map(|u| u.norm())
            .reduce(|| 0.0, f64::max);
        let mut w = Vec::new();
        if u_max * dt > h {
            w.push(format!(
                "parcels move up to {:.2} cell widths per step (|u| = {u_max:.3} m/s, deltaT =                  {dt:e} s, cell {h:.3e} m): the packing correction lags the bed; set deltaT below                  {:.2e} s",
                u_max * dt / h,
                h / u_max
            ));
        }
        if self.avg.max_alpha > 1.0 {
            w.push(format!(
                "a cell volume fraction is {:.3} > 1: the packing model cannot hold close packing                  at deltaT = {dt:e} s; reduce deltaT",
                self.avg.max_alpha
            ));
        }
        if let Some(pk) = &self.packing {
            // The volume-weighted mean cell volume fraction of the solid (a bed at close packing
            // gives alpha_packed (1 + 1/n), n the parcels per cell, from the counting noise).
            let (mut s1, mut s2) = (0.0, 0.0);
            for (a, v) in self.avg.cell_alpha.iter().zip(mesh.density_volumes()) {
                s1 += a * v;
                s2 += a * a * v;
            }
            let mean = if s1 > 0.0 { s2 / s1 } else { 0.0 };
            let ap = pk.alpha_packed();
            if mean > ap + 0.05 {
                let hint = match pk {
                    Packing::Explicit(_) => {
                        "the explicit model only stops compaction, it does not expand an \
                         over-packed bed: start the bed below alphaPacked or use packingModel \
                         implicit"
                    }
                    Packing::Implicit(_) => "reduce deltaT",
                };
                w.push(format!(
                    "the bed is above close packing (mean volume fraction of the solid {mean:.3} \
                     > alphaPacked {ap}): {hint}"
                ));
            }
        }
        if w.is_empty() {
            None
        } else {
            Some(format!("MPPIC: {}", w.join("; ")))
        }
    }

    /// Cell volume fraction sum(N V) / V_cell of the last averaging update.
    /// Empty while the models do not act (a regime switch with no dense cell).
    pub fn alpha(&self) -> &[f64] {
        if !self.acts() {
            return &[];
        }
        &self.avg.cell_alpha
    }

    /// The largest cell volume fraction of the last averaging update.
    pub fn max_alpha(&self) -> f64 {
        self.avg.max_alpha
    }

    /// Wall time spent in averaging, packing, damping and isotropy since the start.
    pub fn timings(&self) -> Vec<(&'static str, Duration)> {
        vec![
            ("averaging", self.time[0]),
            ("packing", self.time[1]),
            ("damping", self.time[2]),
            ("isotropy", self.time[3]),
        ]
    }
}

/// Parcel mass and volume.
#[inline]
pub fn parcel_volume(d: f64) -> f64 {
    std::f64::consts::PI / 6.0 * d * d * d
}

/// (pi/6)^(2/3).
const PI6_23: f64 = 0.649_629_514_953_459;

/// How many parcels ahead a pass asks the cache for the tables it will read
/// ([`Averaging::prefetch_hint`]).
pub(crate) const PREFETCH_AHEAD: usize = 4;

/// Minimum parcels per rayon task.
pub(crate) const MIN_LEN: usize = 2048;

/// Every average of `needs` from the parcels: the volume, mass, momentum (and density and
/// radius) deposit, then the fluctuation and collision-frequency deposit.
fn update_averages(
    method: &Averaging,
    needs: Needs,
    mesh: &TrackMesh,
    p: &ParcelsView,
    a: &mut Averages,
) {
    deposit_means(method, needs, mesh, p, a);
    deposit_fluctuations(method, needs, mesh, p, a);
}

/// The stencils, the volume fraction, mass, mean velocity (and with `needs.rho` or
/// `needs.radius` the density and radius averages), and the cell volume fractions.
fn deposit_means(
    method: &Averaging,
    needs: Needs,
    mesh: &TrackMesh,
    p: &ParcelsView,
    a: &mut Averages,
) {
    let n = p.len();
    let ns = method.n_slots();
    a.stencil.resize(n, Stencil::default());
    a.hint.resize(n, u32::MAX);
    // Volume, mass, density and momentum, and the cell volume fraction. The update before the
    // packing correction deposits only the volume, mass and momentum when the packing model
    // reads neither the density nor the radius average (`Needs`): the same sums for those.
    a.cell_alpha.clear();
    a.cell_alpha.resize(mesh.n_cells(), 0.0);
    a.parcel_mass.resize(n, 0.0);
    a.parcel_grains.resize(n, 0.0);
    a.au.resize(ns, [0.0; 4]);
    a.mass.resize(ns, 0.0);
    if needs.rho || needs.radius {
        let mut sums = std::mem::take(&mut a.sums7);
        // The last: the radius weight N V^(2/3), V^(2/3) = (pi/6)^(2/3) d^2.
        let value = |i: usize, nv: f64, m: f64, w: f64| {
            let u = p.velocity[i];
            [
                nv,
                m,
                m * p.rho[i],
                m * u.x,
                m * u.y,
                m * u.z,
                w * PI6_23 * p.d[i] * p.d[i],
            ]
        };
        stencil_deposit(method, mesh, p, a, &mut sums, value);
        method.average(&mut sums);
        a.rho.resize(ns, [0.0]);
        a.radius.resize(ns, [0.0]);
        for (k, s) in sums.iter().enumerate() {
            let im = 1.0 / s[1].max(SMALL);
            a.mass[k] = s[1];
            a.rho[k] = [s[2] * im];
            a.au[k] = [s[0], s[3] * im, s[4] * im, s[5] * im];
            a.radius[k] = [s[0] / s[6].max(SMALL)];
        }
        a.sums7 = sums;
    } else {
        let mut sums = std::mem::take(&mut a.sums5);
        let value = |i: usize, nv: f64, m: f64, _w: f64| {
            let u = p.velocity[i];
            [nv, m, m * u.x, m * u.y, m * u.z]
        };
        stencil_deposit(method, mesh, p, a, &mut sums, value);
        method.average(&mut sums);
        for (k, s) in sums.iter().enumerate() {
            let im = 1.0 / s[1].max(SMALL);
            a.mass[k] = s[1];
            a.au[k] = [s[0], s[2] * im, s[3] * im, s[4] * im];
        }
        // Not read until the next full update.
        for x in [&mut a.rho, &mut a.radius] {
            x.clear();
            x.resize(ns, [0.0]);
        }
        a.sums5 = sums;
    }
    let mut max_alpha = 0.0f64;
    let vols = mesh
        .axi
        .as_ref()
        .map_or(&mesh.geom.cell_volumes, |x| &x.cell_volumes);
    for (x, v) in a.cell_alpha.iter_mut().zip(vols) {
        *x /= v;
        max_alpha = max_alpha.max(*x);
    }
    a.max_alpha = max_alpha;
}

/// The mean-square fluctuation (`needs.u_sqr`) and the collision frequency (`needs.frequency`)
/// about the mean velocity of [`deposit_means`]; zero when not needed.
fn deposit_fluctuations(
    method: &Averaging,
    needs: Needs,
    mesh: &TrackMesh,
    p: &ParcelsView,
    a: &mut Averages,
) {
    let n = p.len();
    let ns = method.n_slots();
    if needs.frequency {
        // One pass for both: the mean velocity and radius read once per parcel (one gather of
        // (alpha, u, r): each component is the same weighted sum as a gather of its own field),
        // one deposit of (mass-weighted squared deviation, N f^2, N f).
        a.scratch.resize(n, [0.0; 3]);
        a.au_r.resize(ns, [0.0; 5]);
        for ((x, u), r) in a.au_r.iter_mut().zip(&a.au).zip(&a.radius) {
            *x = [u[0], u[1], u[2], u[3], r[0]];
        }
        let (au_r, mass, grains) = (&a.au_r, &a.parcel_mass, &a.parcel_grains);
        // (mass-weighted squared deviation, N f^2, N f) of parcel `i`.
        let fluct = |i: usize| -> [f64; 3] {
            let st = &a.stencil[i];
            let g = method.gather(mesh, st, au_r);
            let du = p.velocity[i] - Vec3::new(g[1], g[2], g[3]);
            let du2 = du.norm_squared();
            let r = g[4];
            let h = 0.5 * p.d[i] + r;
            let f = if r > 0.0 {
                0.75 * g[0] / (r * r * r) * h * h * du2.sqrt()
            } else {
                0.0
            };
            let w = grains[i];
            [mass[i] * du2, w * f * f, w * f]
        };
        gather_deposit(
            method,
            mesh,
            &a.stencil,
            fluct,
            &mut a.scratch,
            &mut a.sums3,
        );
        method.average(&mut a.sums3);
        if needs.u_sqr {
            a.u_sqr.resize(ns, [0.0]);
            for (k, s) in a.sums3.iter().enumerate() {
                a.u_sqr[k] = [s[0] / a.mass[k].max(SMALL)];
            }
        }
    } else if needs.u_sqr {
        // The fluctuation alone: the mean velocity read from `au` (the same weighted sums as
        // the components of the gather above), one component deposited.
        a.scratch1.resize(n, [0.0; 1]);
        let (au, mass) = (&a.au, &a.parcel_mass);
        let fluct = |i: usize| -> [f64; 1] {
            let g = method.gather(mesh, &a.stencil[i], au);
            let du = p.velocity[i] - Vec3::new(g[1], g[2], g[3]);
            [mass[i] * du.norm_squared()]
        };
        gather_deposit(
            method,
            mesh,
            &a.stencil,
            fluct,
            &mut a.scratch1,
            &mut a.u_sqr,
        );
        method.average(&mut a.u_sqr);
        for (x, m) in a.u_sqr.iter_mut().zip(&a.mass) {
            x[0] /= m.max(SMALL);
        }
    }
    if !needs.u_sqr {
        a.u_sqr.clear();
        a.u_sqr.resize(ns, [0.0]);
    }
    if needs.frequency {
        a.frequency.resize(ns, [0.0]);
        for (k, s) in a.sums3.iter().enumerate() {
            a.frequency[k] = [s[1] / s[2].max(SMALL)];
        }
    } else if !a.frequency.is_empty() {
        a.frequency.clear();
        a.frequency.resize(ns, [0.0]);
    }
}

/// Every parcel's stencil (into `a.stencil`, the hints updated) and the deposit of
/// `value(i, N V, mass, N)` with it into `sums` (zeroed and resized first), with the parcel
/// masses, grains and the cell volume sums (`a.cell_alpha`, zeroed by the caller). Deposits in
/// parcel order; on one thread stencil and deposit in one pass (the stencil not read back): the
/// same stencils and the same deposits in the same order as the two passes of more threads.
fn stencil_deposit<const K: usize>(
    method: &Averaging,
    mesh: &TrackMesh,
    p: &ParcelsView,
    a: &mut Averages,
    sums: &mut Vec<[f64; K]>,
    value: impl Fn(usize, f64, f64, f64) -> [f64; K],
) {
    let n = p.len();
    reset(sums, method.n_slots());
    a.stencil.resize(n, Stencil::default());
    a.hint.resize(n, u32::MAX);
    // The parcel's tet of the previous update is a hint (checked: a tet of the parcel's cell
    // that holds it well inside; `Dual::stencil_hint`): the same stencil.
    let stencil = |i: usize, hint: &[u32]| {
        if let Some(&h) = hint.get(i + PREFETCH_AHEAD) {
            method.prefetch_hint(h);
        }
        method.stencil_hint(mesh, &p.position[i], &p.tet[i], hint[i])
    };
    let deposit = |i: usize, s: &Stencil, a: &mut Averages, sums: &mut Vec<[f64; K]>| {
        let v = parcel_volume(p.d[i]);
        let w = p.grains(mesh, i);
        let nv = w * v;
        let m = nv * p.rho[i];
        a.parcel_mass[i] = m;
        a.parcel_grains[i] = w;
        method.scatter(mesh, s, value(i, nv, m, w), sums);
        a.cell_alpha[p.tet[i].cell as usize] += nv;
    };
    if rayon::current_num_threads() == 1 {
        for i in 0..n {
            let s = stencil(i, &a.hint);
            a.hint[i] = s.tet;
            deposit(i, &s, a, sums);
            a.stencil[i] = s;
        }
    } else {
        let hint = &a.hint;
        a.stencil
            .par_iter_mut()
            .enumerate()
            .with_min_len(MIN_LEN)
            .for_each(|(i, s)| *s = stencil(i, hint));
        let stencils = std::mem::take(&mut a.stencil);
        for (i, s) in stencils.iter().enumerate() {
            a.hint[i] = s.tet;
            deposit(i, s, a, sums);
        }
        a.stencil = stencils;
    }
}

/// Deposit `value(i)` of every parcel with its stencil into `sums` (zeroed first, resized to
/// the stencils' slots), in parcel order: on one thread gather and deposit in one pass (the
/// stencil read once), else the values in parallel into `scratch` then the deposits: the same
/// values deposited in the same order.
fn gather_deposit<const K: usize>(
    method: &Averaging,
    mesh: &TrackMesh,
    stencil: &[Stencil],
    value: impl Fn(usize) -> [f64; K] + Sync,
    scratch: &mut Vec<[f64; K]>,
    sums: &mut Vec<[f64; K]>,
) {
    reset(sums, method.n_slots());
    let n = stencil.len();
    if rayon::current_num_threads() == 1 {
        for i in 0..n {
            let v = value(i);
            method.scatter(mesh, &stencil[i], v, sums);
        }
    } else {
        scratch.resize(n, [0.0; K]);
        scratch
            .par_iter_mut()
            .enumerate()
            .with_min_len(MIN_LEN)
            .for_each(|(i, s)| *s = value(i));
        for i in 0..n {
            method.scatter(mesh, &stencil[i], scratch[i], sums);
        }
    }
}

/// Mass-weighted average of `velocity` (deposit, average, divide by the mass average) into `out`
/// as (0, u_x, u_y, u_z), reusing `sums3`. The parcel masses are those of the last averaging
/// update (`Averages::parcel_mass`, the same parcels).
pub(crate) fn velocity_average(
    method: &Averaging,
    mesh: &TrackMesh,
    p: &ParcelsView,
    a: &Averages,
    velocity: &[Vec3],
    sums3: &mut Vec<[f64; 3]>,
    out: &mut Vec<[f64; 4]>,
) {
    reset(sums3, method.n_slots());
    for i in 0..p.len() {
        let m = a.parcel_mass[i];
        let u = velocity[i];
        method.scatter(mesh, &a.stencil[i], [m * u.x, m * u.y, m * u.z], sums3);
    }
    method.average(sums3);
    divide_by(sums3, &a.mass);
    out.clear();
    out.extend(sums3.iter().map(|s| [0.0, s[0], s[1], s[2]]));
}

/// The restart file of the regime switch, in the time directory.
pub const STATE_FILE: &str = "uniform/mppicState";

/// Write `uniform/mppicState` (the regime switch's per-cell state) into the time being written;
/// nothing without a regime switch.
pub fn write_state(m: &Mppic, ctx: &crate::context::WriteContext) -> crate::context::RunResult<()> {
    let Some(body) = m.state_text() else {
        return Ok(());
    };
    let w = ctx.writer;
    let mut s = crate::foam::format::foam_header(
        "dictionary",
        Some(&format!("{}/uniform", w.name())),
        "mppicState",
        false,
        None,
    );
    s.push_str(&body);
    s.push_str(crate::foam::format::FOOTER);
    w.write_file(STATE_FILE, s.as_bytes(), ctx.options.compress)?;
    Ok(())
}
