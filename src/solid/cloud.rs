//! The solid cloud as a phase of the scene: injection, forces, the move with wall interactions,
//! the MPPIC corrections, stochastic collisions, output and restart.
//!
//! One step (time t to t + dt):
//! 1. injectors whose start of injection (SOI) falls before t + dt and that have not injected
//!    yet add their parcels; those move for the part of the step after SOI only (MPPICFoam moves
//!    parcels injected at t = 0 twice in the first step; we move them once);
//! 2. half a kick of the forces (gravity, except inside the excluded region), the move along the
//!    tracks with the wall model at every wall or outflow hit, the other half kick: for a
//!    constant force this is exact (x + u dt + g dt^2/2, u + g dt);
//! 3. with MPPIC, as MPPICFoam's `MPPICCloud::motion`: averages, damping correction and its move,
//!    averages, packing correction and its move, averages, isotropy;
//! 4. stochastic collisions per cell (physics.md 3.2).
//!
//! The scene (`crate::scene`) runs these as separate stages, with the gas-parcel exchange
//! (`crate::coupling`) between the injection and the move.
#![allow(clippy::needless_range_loop)]

use super::collide::{CellParcels, CollideCounts, Collision, SortedCells};
use super::estimate::PEAK_BYTES_PER_PARCEL;
use super::mppic::{Mppic, ParcelsView};
use super::parcels::{Parcel, Parcels, Scratch};
use super::wall_load::{Grains, Hit, WallLoads};
use crate::config::cloud::{CloudConfig, FillAmount, Injection, InjectionKind, Region, WallAction};
use crate::context::{RunError, RunResult, StepContext, WriteContext};
use crate::foam::case::{Case, RunTime};
use crate::foam::mesh_io::Vec3;
use crate::foam::FoamError;
use crate::mesh::locate::Tet;
use crate::mesh::track::{Outcome, TrackError, TrackMesh};
use crate::particles::radial;
use crate::rng::{stream, Purpose};
use rand::Rng as _;
use rayon::prelude::*;
use std::path::Path;
use std::sync::Arc;

/// Wall hits allowed in one move of one parcel before it is reported as trapped.
const MAX_BOUNCES: usize = 10_000;

/// Counters since the start of the run.
#[derive(Clone, Copy, Debug, Default)]
pub struct Stats {
    pub injected: u64,
    pub escaped: u64,
    pub stuck: u64,
    pub bounces: u64,
    pub collide: CollideCounts,
    /// Parcels cloned and deleted on a radial-weight change (axisymmetric mode; this run only,
    /// not part of the restart state).
    pub cloned: u64,
    pub deleted: u64,
}

/// The solid phase.
pub struct SolidCloud {
    pub config: CloudConfig,
    pub mesh: Arc<TrackMesh>,
    pub parcels: Parcels,
    pub mppic: Option<Mppic>,
    /// Per-cell (sigma c_r)max of the stochastic collisions, m3/s.
    pub sigma_cr_max: Vec<f64>,
    /// Whether each injector has injected.
    pub injected: Vec<bool>,
    /// The next origId.
    pub next_id: i64,
    pub stats: Stats,
    /// What the grains gave each patch in the last move (not part of the restart state).
    pub wall_loads: WallLoads,
    /// The parcels each injector will make (`solid::estimate`), for the report.
    pub expected_parcels: Vec<f64>,
    /// Warnings for the log (points dropped, ...).
    pub warnings: Vec<String>,
    scratch: Scratch,
    keep: Vec<bool>,
    u_corr: Vec<Vec3>,
    /// (first, end, fraction of the step left) of the parcels injected this step.
    fresh: Vec<(usize, usize, f64)>,
    /// The step whose injection is done.
    inject_step: Option<u64>,
    /// The volume a cell's stochastic collisions divide the pair count by: `V_c / w_c`, with
    /// `V_c` the volume of revolution and `w_c` the radial weight in the axisymmetric mode (the
    /// cell volume in 3-D), see docs/solid.md "Axisymmetric mode".
    collide_volume: Vec<f64>,
    /// Per parcel: its cell before the move (radial weighting), reused.
    old_cell: Vec<u32>,
    /// (parcel, extra copies) of the clones a move asks for (radial weighting), reused.
    clones: Vec<(u32, u32)>,
    /// Clone/delete on a radial-weight change (true; false only for the tests' negative control,
    /// the classic radial-weighting failure).
    pub clone_delete: bool,
}

/// Build the solid phase of a case from its start time: None without
/// `constant/kinematicCloudProperties`. With the cloud come the gas-parcel coupling's majorants
/// when the start time's state carries them (`io::CouplingCells`).
pub fn build(
    case: &Case,
    mesh: &Arc<TrackMesh>,
    run_time: &RunTime,
) -> RunResult<Option<(SolidCloud, Option<Vec<f64>>)>> {
    let constant = case.constant_dir();
    let file = constant.join("kinematicCloudProperties");
    if !file.is_file() && !file.with_extension("gz").is_file() {
        return Ok(None);
    }
    let config = CloudConfig::read(&constant, "kinematicCloud", mesh)?;
    let mut cloud = SolidCloud::new(config, mesh.clone())?;
    let dir = run_time.start_dir().unwrap_or(run_time.name());
    let majorants = cloud.restart(&case.time_dir(dir), run_time.value())?;
    Ok(Some((cloud, majorants)))
}

impl SolidCloud {
    /// A cloud with no parcels yet (they come with the injectors' SOI).
    pub fn new(config: CloudConfig, mesh: Arc<TrackMesh>) -> RunResult<SolidCloud> {
        let expected_parcels = check_memory(&config, &mesh)?;
        let mppic = config.mppic.as_ref().map(|m| Mppic::from_config(m, &mesh));
        // (sigma c_r)max starts from the largest cross-section any injector can make.
        let s0 = config
            .collisions
            .map(|c| {
                let dmax = config
                    .injections
                    .iter()
                    .map(|i| i.size.max_diameter())
                    .fold(0.0, f64::max);
                std::f64::consts::PI * dmax * dmax * c.initial_relative_speed
            })
            .unwrap_or(0.0);
        let n_cells = mesh.n_cells();
        let n_inj = config.injections.len();
        // `v / 1.0` is `v`: 3-D runs keep their bits.
        let vols = mesh.density_volumes();
        let collide_volume = (0..n_cells)
            .map(|c| vols[c] / mesh.radial_weight(c))
            .collect();
        Ok(SolidCloud {
            config,
            mesh,
            parcels: Parcels::default(),
            mppic,
            sigma_cr_max: vec![s0; n_cells],
            injected: vec![false; n_inj],
            next_id: 0,
            stats: Stats::default(),
            wall_loads: WallLoads::default(),
            expected_parcels,
            warnings: Vec::new(),
            scratch: Scratch::default(),
            keep: Vec::new(),
            u_corr: Vec::new(),
            fresh: Vec::new(),
            inject_step: None,
            collide_volume,
            old_cell: Vec::new(),
            clones: Vec::new(),
            clone_delete: true,
        })
    }

    /// Read the state of the start time directory, if it has one (see `io.rs`); returns the
    /// coupling's majorants when the state carries them.
    pub fn restart(&mut self, time_dir: &Path, time: f64) -> RunResult<Option<Vec<f64>>> {
        let majorants = super::io::restart(self, time_dir, time)?;
        // [mppic hook] the regime switch's per-cell state (mppic/regime.rs).
        if let Some(m) = self.mppic.as_mut() {
            super::io::restart_mppic(m, time_dir)?;
        }
        Ok(majorants)
    }

    fn t0(&self) -> f64 {
        self.config.t0.unwrap_or(0.0)
    }
    fn cp0(&self) -> f64 {
        self.config.cp0.unwrap_or(0.0)
    }

    /// Inject the parcels of injector `k` (positions located in the mesh).
    pub fn inject(&mut self, k: usize, seed: u64) -> RunResult<usize> {
        let inj = self.config.injections[k].clone();
        let mut rng = stream(seed, 0, Purpose::SolidInject, k as u64);
        let start = self.parcels.len();
        match &inj.kind {
            InjectionKind::Manual { .. } => {
                for (x, t) in self.manual_points(&inj)? {
                    let d = inj.size.sample(&mut rng);
                    self.push_parcel(k, x, t, d, &inj);
                }
            }
            InjectionKind::Region { region, amount } => {
                let mut fill = Fill::default();
                match region {
                    Region::CellZone { mask, .. } => {
                        self.fill_cell_zone(mask, amount, &inj, &mut rng, &mut fill)?
                    }
                    _ if self.mesh.axi.is_some() => {
                        let outside =
                            self.fill_meridional(region, amount, &inj, &mut rng, &mut fill);
                        if outside > 0 {
                            self.warnings.push(format!(
                                "injector '{}': the {} extends outside the mesh: {outside} \
                                 parcels fell outside and were dropped (the density inside is \
                                 as given)",
                                inj.name,
                                region.describe()
                            ));
                        }
                    }
                    _ => self.fill_shape(region, amount, &inj, &mut rng, &mut fill),
                }
                // Diameters drawn with the positions (volume-fraction fills need them first).
                for ((x, t), d) in fill.points.iter().zip(fill.diam) {
                    self.push_parcel(k, *x, *t, d, &inj);
                }
            }
        }
        self.stats.injected += (self.parcels.len() - start) as u64;
        Ok(self.parcels.len() - start)
    }

    /// The points of a manual injector that lie in the mesh, located; points outside are an
    /// error, or dropped with a warning under `ignoreOutOfBounds`.
    fn manual_points(&mut self, inj: &Injection) -> RunResult<Vec<(Vec3, Tet)>> {
        let InjectionKind::Manual {
            file,
            positions,
            ignore_out_of_bounds,
            list_line,
        } = &inj.kind
        else {
            return Ok(Vec::new());
        };
        let mesh = &self.mesh;
        let located: Vec<Option<Tet>> = positions.par_iter().map(|x| mesh.locate(x).ok()).collect();
        let outside: Vec<usize> = (0..positions.len())
            .filter(|&i| located[i].is_none())
            .collect();
        if !outside.is_empty() {
            let list: Vec<String> = outside
                .iter()
                .take(5)
                .map(|&i| {
                    let p = positions[i];
                    format!("point {i} ({} {} {})", p.x, p.y, p.z)
                })
                .collect();
            let msg = format!(
                "{} of {} points (the list at line {list_line}, points counted from 0) \
                 are outside the mesh: {}{}",
                outside.len(),
                positions.len(),
                list.join(", "),
                if outside.len() > 5 { ", ..." } else { "" }
            );
            if !ignore_out_of_bounds {
                return Err(FoamError::file(
                    file,
                    format!(
                        "{msg} (injector '{}'; set 'ignoreOutOfBounds true' to drop them)",
                        inj.name
                    ),
                )
                .into());
            }
            self.warnings.push(format!(
                "{}: {msg}: dropped (ignoreOutOfBounds)",
                file.display()
            ));
        }
        Ok(positions
            .iter()
            .zip(located)
            .filter_map(|(x, t)| t.map(|t| (*x, t)))
            .collect())
    }

    /// Fill the cells of a cellZone (`mask`) cell by cell: per cell the grains of the number
    /// density, or grains until the cell's volume fraction is reached.
    fn fill_cell_zone(
        &self,
        mask: &[bool],
        amount: &FillAmount,
        inj: &Injection,
        rng: &mut crate::rng::Rng,
        fill: &mut Fill,
    ) -> RunResult<()> {
        let mesh = &*self.mesh;
        let w = inj.n_particle;
        let pi = std::f64::consts::PI;
        for c in 0..mesh.n_cells() {
            if !mask[c] {
                continue;
            }
            // Axisymmetric mode: the volume of revolution, and parcels of nParticle w_c grains
            // (`wc * 1.0`, `vol`: 3-D bits kept).
            let vol = mesh.density_volumes()[c];
            let wc = w * mesh.radial_weight(c);
            let (lo, hi) = cell_bounds(mesh, c);
            let mut done = 0.0;
            let target = match amount {
                FillAmount::NumberDensity(n) => n * vol / wc,
                FillAmount::VolumeFraction(a) => a * vol,
            };
            let n_target = match amount {
                FillAmount::NumberDensity(_) => (target + rng.gen::<f64>()).floor(),
                FillAmount::VolumeFraction(_) => f64::INFINITY,
            };
            let mut count = 0.0;
            while count < n_target {
                let d = inj.size.sample(rng);
                if let FillAmount::VolumeFraction(_) = amount {
                    if done >= target {
                        break;
                    }
                    done += wc * pi * d.powi(3) / 6.0;
                }
                let p = place_in_cell(mesh, c, (lo, hi), rng).ok_or_else(|| {
                    RunError::Other(format!(
                        "injector '{}': could not place a point inside cell {c} by rejection \
                         from its bounding box",
                        inj.name
                    ))
                })?;
                fill.points.push(p);
                fill.diam.push(d);
                count += 1.0;
            }
        }
        Ok(())
    }

    /// Fill a box or cylinder (3-D): uniform points in the shape until the number of grains or
    /// their volume is reached; points outside the mesh count and are dropped (with a warning).
    fn fill_shape(
        &mut self,
        region: &Region,
        amount: &FillAmount,
        inj: &Injection,
        rng: &mut crate::rng::Rng,
        fill: &mut Fill,
    ) {
        let mesh = &*self.mesh;
        let w = inj.n_particle;
        let pi = std::f64::consts::PI;
        let vol = region.volume(mesh);
        let (n_target, vol_target) = match amount {
            FillAmount::NumberDensity(n) => {
                ((n * vol / w + rng.gen::<f64>()).floor(), f64::INFINITY)
            }
            FillAmount::VolumeFraction(a) => (f64::INFINITY, a * vol),
        };
        let (mut count, mut done, mut outside) = (0.0, 0.0, 0usize);
        while count < n_target && done < vol_target {
            let d = inj.size.sample(rng);
            done += w * pi * d.powi(3) / 6.0;
            count += 1.0;
            let x = region.sample(rng);
            match mesh.locate(&x).ok() {
                Some(t) => {
                    fill.points.push((x, t));
                    fill.diam.push(d);
                }
                None => outside += 1,
            }
        }
        if outside > 0 {
            self.warnings.push(format!(
                "injector '{}': the {} extends outside the mesh: {outside} of \
                 {count} parcels fell outside and were dropped (the density \
                 inside is as given)",
                inj.name,
                region.describe()
            ));
        }
    }

    /// Fill a box or cylinder region in the 2-D axisymmetric mode (docs/solid.md "Axisymmetric
    /// mode"). The region is read in the meridional plane: the ring through (x, r) is inside when
    /// the point (x, r, 0) is, so the region should be axisymmetric about the x axis (a box
    /// containing z = 0, a cylinder along x). Candidates are drawn uniformly in the region's
    /// meridional bounding box (x, r in [r_lo, r_hi]; z uniform in the one-cell-thick slab) and
    /// kept with probability `(r / r_hi) (w_min / w(r))`: the kept points have the density
    /// `r / w(r)`, i.e. uniform per volume of revolution after each stands for `nParticle w`
    /// grains. A number-density fill draws `n / nParticle * A_box 2 pi r_hi / w_min` candidates
    /// (the expected parcel count is then `n/nParticle * int 2 pi r / w dA` over the region); a
    /// volume-fraction fill draws until the grains' volume reaches `alpha V_rev`, `V_rev =
    /// int 2 pi r dA` over the region (midpoint rule on a 512 x 512 grid of the box: exact for
    /// a box and a cylinder along x, whose sections are rectangles). As in 3-D, candidates kept
    /// outside the mesh count towards the target and are dropped. Returns how many were dropped.
    fn fill_meridional(
        &self,
        region: &Region,
        amount: &FillAmount,
        inj: &Injection,
        rng: &mut crate::rng::Rng,
        fill: &mut Fill,
    ) -> usize {
        let mesh = &*self.mesh;
        let (mlo, mhi) = mesh_bounds(mesh);
        let (lo, hi) = match region {
            Region::Box { min, max } => (Vec3::new(min.x, min.y.max(0.0), 0.0), *max),
            Region::Cylinder { p1, p2, radius } => {
                let ea = (p2 - p1).normalize();
                let ext = |k: usize| radius * (1.0 - ea[k] * ea[k]).max(0.0).sqrt();
                (
                    Vec3::new(
                        p1.x.min(p2.x) - ext(0),
                        (p1.y.min(p2.y) - ext(1)).max(0.0),
                        0.0,
                    ),
                    Vec3::new(p1.x.max(p2.x) + ext(0), p1.y.max(p2.y) + ext(1), 0.0),
                )
            }
            Region::CellZone { .. } => return 0,
        };
        let inside = |x: f64, r: f64| region.contains(&Vec3::new(x, r, 0.0), usize::MAX);
        let two_pi = std::f64::consts::TAU;
        let (wx, wr) = (hi.x - lo.x, hi.y - lo.y);
        if !(wx > 0.0 && wr > 0.0) {
            return 0;
        }
        let w_at = |r: f64| mesh.radial.as_ref().map_or(1.0, |rw| rw.weight(r));
        let w_min = (0..mesh.n_cells())
            .map(|c| mesh.radial_weight(c))
            .fold(f64::INFINITY, f64::min)
            .min(w_at(lo.y));
        let envelope = wx * wr * two_pi * hi.y / w_min;
        let pi6 = std::f64::consts::PI / 6.0;
        let (mut outside, mut done) = (0usize, 0.0);
        let (n_cand, vol_target) = match amount {
            FillAmount::NumberDensity(n) => (
                (n / inj.n_particle * envelope + rng.gen::<f64>()).floor() as u64,
                f64::INFINITY,
            ),
            FillAmount::VolumeFraction(a) => {
                const K: usize = 512;
                let (hx, hr) = (wx / K as f64, wr / K as f64);
                let mut v = 0.0;
                for i in 0..K {
                    for j in 0..K {
                        let (x, r) = (lo.x + (i as f64 + 0.5) * hx, lo.y + (j as f64 + 0.5) * hr);
                        if inside(x, r) {
                            v += two_pi * r * hx * hr;
                        }
                    }
                }
                (u64::MAX, a * v)
            }
        };
        let mut k = 0u64;
        while k < n_cand && done < vol_target {
            k += 1;
            let x = Vec3::new(
                lo.x + wx * rng.gen::<f64>(),
                lo.y + wr * rng.gen::<f64>(),
                mlo.z + (mhi.z - mlo.z) * rng.gen::<f64>(),
            );
            let u: f64 = rng.gen();
            if !inside(x.x, x.y) {
                continue;
            }
            let t = mesh.locate(&x).ok();
            let w = t.map_or_else(|| w_at(x.y), |t| mesh.radial_weight(t.cell as usize));
            if u * hi.y * w > x.y * w_min {
                continue;
            }
            let d = inj.size.sample(rng);
            done += inj.n_particle * w * pi6 * d.powi(3);
            match t {
                Some(t) => {
                    fill.points.push((x, t));
                    fill.diam.push(d);
                }
                None => outside += 1,
            }
        }
        outside
    }

    fn push_parcel(&mut self, k: usize, x: Vec3, t: Tet, d: f64, inj: &Injection) {
        let p = Parcel {
            position: x,
            velocity: inj.u0,
            tet: t,
            d,
            rho: self.config.rho0,
            temperature: self.t0(),
            cp: self.cp0(),
            n_particle: inj.n_particle,
            age: 0.0,
            active: true,
            orig_id: self.next_id,
            type_id: k as i64,
        };
        self.next_id += 1;
        self.parcels.push(p);
    }

    /// The MPPIC view of the parcels.
    fn view(p: &Parcels) -> ParcelsView<'_> {
        ParcelsView {
            position: &p.position,
            tet: &p.tet,
            velocity: &p.velocity,
            d: &p.d,
            rho: &p.rho,
            n_particle: &p.n_particle,
        }
    }

    /// Move every active parcel by `dt` times its fraction of the step, with the wall model.
    /// With `correction`, the displacement is `u_corr dt` (the MPPIC corrections), the wall model
    /// acts on `u_corr`, which is then added to the parcel velocity; otherwise the parcel moves
    /// with its own velocity and the forces' half kicks before and after.
    ///
    /// In the axisymmetric mode with radial weighting, a parcel that ends the move in a cell of
    /// another weight is cloned or deleted ([`SolidCloud::reweigh`]); `seed`, `step` and `pass`
    /// (0 the move, 1 and 2 the MPPIC corrections) key its draws.
    fn displace(
        &mut self,
        dt: f64,
        correction: bool,
        seed: u64,
        step: u64,
        pass: u64,
    ) -> RunResult<()> {
        let weighted = !self.mesh.cell_weights.is_empty() && self.clone_delete;
        if weighted {
            self.old_cell.clear();
            self.old_cell
                .extend(self.parcels.tet.iter().map(|t| t.cell));
        }
        let mesh = &*self.mesh;
        let walls = &self.config.walls;
        let gravity = if correction {
            None
        } else {
            self.config.gravity.as_ref()
        };
        let fresh = &self.fresh;
        let n = self.parcels.len();
        self.keep.clear();
        self.keep.resize(n, true);
        let p = &mut self.parcels;
        let (vel, extra): (&mut [Vec3], &mut [Vec3]) = if correction {
            (&mut self.u_corr, &mut p.velocity)
        } else {
            (&mut p.velocity, &mut [])
        };
        let walk = WallWalk {
            mesh,
            walls,
            dt,
            record_hits: !correction,
        };
        type Moved = (u64, u64, u64, Vec<Hit>);
        let res: Result<Moved, TrackError> = p
            .position
            .par_iter_mut()
            .zip(vel.par_iter_mut())
            .zip(p.tet.par_iter_mut())
            .zip(p.active.par_iter_mut())
            .zip(self.keep.par_iter_mut())
            .enumerate()
            .with_min_len(1024)
            .map(|(i, ((((x, u), t), act), keep))| {
                if !*act {
                    return Ok((0, 0, 0, Vec::new()));
                }
                let frac = fresh
                    .iter()
                    .find(|(a, b, _)| i >= *a && i < *b)
                    .map_or(1.0, |r| r.2);
                let kick = gravity.and_then(|g| match &g.exclude {
                    Some(r) if r.contains(x, t.cell as usize) => None,
                    _ => Some(g.g * (0.5 * frac * dt)),
                });
                if let Some(k) = kick {
                    *u += k;
                }
                // A correction move bounces off walls like any move, but the velocity gains the
                // correction as computed, not as reflected (MPPICParcel's tpCorrectTrack:
                // U = U0 + UCorrect after the track); reflecting it too double-counts the wall.
                let orig = *u;
                let m = walk.parcel(i, x, u, t, frac)?;
                match m.end {
                    WallEnd::Stuck => *act = false,
                    WallEnd::Left => *keep = false,
                    WallEnd::Inside => {}
                }
                if *act && *keep {
                    if let Some(k) = kick {
                        *u += k;
                    }
                }
                if correction && *act {
                    *u = orig;
                }
                Ok((
                    (m.end == WallEnd::Left) as u64,
                    (m.end == WallEnd::Stuck) as u64,
                    m.bounces,
                    m.hits,
                ))
            })
            // In parcel order (rayon's reduce keeps it), so the loads are summed in the same
            // order for any number of threads.
            .try_reduce(
                || (0, 0, 0, Vec::new()),
                |mut a, mut b| {
                    a.3.append(&mut b.3);
                    Ok((a.0 + b.0, a.1 + b.1, a.2 + b.2, a.3))
                },
            );
        let (escaped, stuck, bounces, hits) = res?;
        if correction {
            for ((v, c), k) in extra.iter_mut().zip(self.u_corr.iter()).zip(&self.keep) {
                if *k {
                    *v += c;
                }
            }
        }
        if !correction {
            let p = &self.parcels;
            let grains = Grains {
                d: &p.d,
                rho: &p.rho,
                n_particle: &p.n_particle,
            };
            self.wall_loads = WallLoads::tally(&hits, &grains, mesh);
        }
        self.stats.escaped += escaped;
        self.stats.stuck += stuck;
        self.stats.bounces += bounces;
        let (cloned, deleted) = if weighted {
            self.reweigh(seed, step, pass)
        } else {
            (0, 0)
        };
        if escaped > 0 || cloned > 0 || deleted > 0 {
            self.parcels.retain(&self.keep);
            // The corrections were added to the velocities above; the next MPPIC stage refills
            // `u_corr` for the parcels as they are now.
            self.u_corr.clear();
            // Fresh ranges no longer index the right parcels; they are only used in this move.
        }
        Ok(())
    }

    /// Radial weighting after a move (physics.md 7.2, the gas's decision: src/particles/radial.rs):
    /// a parcel that moved from a cell of weight `w_old` into one of weight `w_new` becomes
    /// `copies(w_old / w_new, u)` parcels ([`radial::decide`]), so that its expected number of
    /// real grains (copies times `nParticle w_new`) stays `nParticle w_old`: grains, momentum and
    /// energy are conserved on average. Clones are appended in parcel order (the result does not
    /// depend on threads), with new origIds, v_z (the azimuthal velocity) flipped and z mirrored
    /// about the cell centre so that a clone is no exact twin ([`radial::mirror`]); a deleted
    /// parcel is marked in `keep`. The draw of each parcel comes from its own stream (seed, step,
    /// RadialWeighting, 4 origId + pass): a restart needs no RNG state. Returns (clones made,
    /// parcels deleted).
    fn reweigh(&mut self, seed: u64, step: u64, pass: u64) -> (u64, u64) {
        let mesh = &*self.mesh;
        let p = &mut self.parcels;
        let n = p.len();
        self.clones.clear();
        let mut deleted = 0;
        for i in 0..n {
            let (c_old, c_new) = (self.old_cell[i] as usize, p.tet[i].cell as usize);
            if c_old == c_new || !self.keep[i] || !p.active[i] {
                continue;
            }
            let ratio = mesh.radial_weight(c_old) / mesh.radial_weight(c_new);
            if ratio == 1.0 {
                continue;
            }
            let key = (p.orig_id[i] as u64).wrapping_mul(4).wrapping_add(pass);
            let u: f64 = stream(seed, step, Purpose::RadialWeighting, key).gen();
            if !radial::decide(i as u32, ratio, u, &mut self.clones) {
                self.keep[i] = false;
                deleted += 1;
            }
        }
        let mut cloned = 0;
        for &(i, m) in &self.clones {
            let i = i as usize;
            let zc = mesh.geom.cell_centres[p.tet[i].cell as usize].z;
            for _ in 0..m {
                let (x, u) = radial::mirror(p.position[i], p.velocity[i], zc);
                p.push(Parcel {
                    position: x,
                    velocity: u,
                    tet: p.tet[i],
                    d: p.d[i],
                    rho: p.rho[i],
                    temperature: p.temperature[i],
                    cp: p.cp[i],
                    n_particle: p.n_particle[i],
                    age: p.age[i],
                    active: p.active[i],
                    orig_id: self.next_id,
                    type_id: p.type_id[i],
                });
                self.next_id += 1;
                self.keep.push(true);
                cloned += 1;
            }
        }
        self.stats.cloned += cloned;
        self.stats.deleted += deleted;
        (cloned, deleted)
    }

    /// The MPPIC corrections, in MPPICCloud::motion's order.
    fn mppic_step(&mut self, ctx: &StepContext) -> RunResult<()> {
        let Some(mut m) = self.mppic.take() else {
            return Ok(());
        };
        let mesh = self.mesh.clone();
        let dt = ctx.dt;
        let result = (|| -> RunResult<()> {
            // Without a damping model nothing reads this update: the parcels do not move before
            // the next one.
            if m.damping.is_some() {
                m.update_averages(&mesh, &Self::view(&self.parcels));
            }
            self.u_corr.clear();
            self.u_corr.resize(self.parcels.len(), Vec3::zeros());
            if m.damping_correction(&mesh, &Self::view(&self.parcels), dt, &mut self.u_corr) {
                self.fresh.clear();
                self.displace(dt, true, ctx.seed, ctx.step, 1)?;
            }
            m.update_averages_for_packing(&mesh, &Self::view(&self.parcels));
            self.u_corr.clear();
            self.u_corr.resize(self.parcels.len(), Vec3::zeros());
            if m.packing_correction(&mesh, &Self::view(&self.parcels), dt, &mut self.u_corr) {
                self.fresh.clear();
                self.displace(dt, true, ctx.seed, ctx.step, 2)?;
            }
            m.update_averages(&mesh, &Self::view(&self.parcels));
            let mut out = std::mem::take(&mut self.u_corr);
            out.clear();
            out.extend_from_slice(&self.parcels.velocity);
            if m.isotropy(
                &mesh,
                &Self::view(&self.parcels),
                &mut out,
                dt,
                ctx.seed,
                ctx.step,
            ) {
                self.parcels.velocity.copy_from_slice(&out);
            }
            self.u_corr = out;
            Ok(())
        })();
        self.mppic = Some(m);
        result
    }

    /// Inject the parcels of the injectors whose SOI falls before the end of this step (once per
    /// step: the gas coupling, which comes first, sees them).
    pub fn inject_due(&mut self, ctx: &StepContext) -> RunResult<()> {
        if self.inject_step == Some(ctx.step) {
            return Ok(());
        }
        self.inject_step = Some(ctx.step);
        let (t, dt) = (ctx.time, ctx.dt);
        self.fresh.clear();
        for k in 0..self.config.injections.len() {
            let soi = self.config.injections[k].soi;
            if !self.injected[k] && soi < t + dt {
                let start = self.parcels.len();
                self.inject(k, ctx.seed)?;
                self.injected[k] = true;
                let frac = ((t + dt - soi.max(t)) / dt).clamp(0.0, 1.0);
                self.fresh.push((start, self.parcels.len(), frac));
            }
        }
        Ok(())
    }

    /// The watchdog: a parcel with a NaN or infinite velocity or temperature stops the
    /// run, naming the parcel and its cell.
    pub fn watchdog(&self, ctx: &StepContext) -> RunResult<()> {
        match self.parcels.first_non_finite() {
            Some((message, cause)) => Err(RunError::Watchdog {
                phase: "solid",
                time: ctx.time + ctx.dt,
                step: ctx.step,
                message,
                cause: cause.into(),
            }),
            None => Ok(()),
        }
    }

    /// The cloud's own stages of one step, in the scene's order (`scene::STEP`) without the gas:
    /// for a cloud stepped without a scene (tests, benches). The scene runs them one by one,
    /// with the gas-parcel exchange between the injection and the move.
    pub fn advance(&mut self, ctx: &StepContext) -> RunResult<()> {
        if !self.config.active {
            return Ok(());
        }
        self.inject_due(ctx)?;
        self.move_parcels(ctx)?;
        self.mppic(ctx)?;
        self.collide(ctx)?;
        self.watchdog(ctx)
    }

    /// Age and move every parcel over the step (forces, tracking, walls, radial weighting).
    pub fn move_parcels(&mut self, ctx: &StepContext) -> RunResult<()> {
        let dt = ctx.dt;
        // The gas coupling came before: a non-finite state must not reach the tracker.
        self.watchdog(ctx)?;
        let fresh = self.fresh.clone();
        for (i, a) in self.parcels.age.iter_mut().enumerate() {
            let frac = fresh
                .iter()
                .find(|(a, b, _)| i >= *a && i < *b)
                .map_or(1.0, |r| r.2);
            *a += frac * dt;
        }
        self.displace(dt, false, ctx.seed, ctx.step, 0)
    }

    /// The MPPIC corrections of the step (nothing without MPPIC models).
    pub fn mppic(&mut self, ctx: &StepContext) -> RunResult<()> {
        // [mppic hook] each cell's regime (stochastic or MPPIC) when the switch is on; when MPPIC
        // acts, the parcels sorted by cell first (its passes then walk the mesh data in order:
        // half the time of the random order, docs/mppic.md "Performance").
        if let Some(m) = self.mppic.as_mut() {
            if m.decide_regime(&self.mesh, &Self::view(&self.parcels)) {
                self.parcels
                    .sort_by_cell(self.mesh.n_cells(), &mut self.scratch);
                // The stencil hints follow the parcels (else nearly every tet search misses).
                m.parcels_permuted(self.scratch.cells.order());
            }
        }
        self.mppic_step(ctx)
    }

    /// Stochastic collisions between the parcels of each cell (nothing without a collision
    /// model).
    pub fn collide(&mut self, ctx: &StepContext) -> RunResult<()> {
        let Some(c) = self.config.collisions else {
            return Ok(());
        };
        let n_cells = self.mesh.n_cells();
        self.parcels.sort_by_cell(n_cells, &mut self.scratch);
        if let Some(m) = self.mppic.as_mut() {
            m.parcels_permuted(self.scratch.cells.order());
        }
        let w = self.parcels.n_particle.first().copied().unwrap_or(1.0);
        let p = &mut self.parcels;
        // [mppic hook] with the regime switch, only cells in the stochastic regime collide.
        let dense = self.mppic.as_ref().and_then(|m| m.regime.as_ref());
        let cells = SortedCells {
            parcels: CellParcels {
                u: &mut p.velocity,
                temperature: &mut p.temperature,
                d: &p.d,
                rho: &p.rho,
                cp: &p.cp,
            },
            cell_start: &self.scratch.cell_start,
            volumes: &self.collide_volume,
            sigma_cr_max: &mut self.sigma_cr_max,
        };
        let pass = Collision {
            weight: w,
            dt: ctx.dt,
            e: c.e,
        };
        let counts = super::mppic::regime::collide_cells(
            dense.map(|r| r.mppic.as_slice()),
            cells,
            &pass,
            ctx.seed,
            ctx.step,
        );
        self.stats.collide = self.stats.collide + counts;
        match counts.exploded {
            Some(x) => Err(self.exploded(ctx, &x)),
            None => Ok(()),
        }
    }

    /// The watchdog's error for a cell whose collisions asked for an absurd number of pairs.
    fn exploded(&self, ctx: &StepContext, x: &super::collide::Exploded) -> RunError {
        let i = x.parcel;
        let u = self.parcels.velocity[i];
        RunError::Watchdog {
            phase: "solid",
            time: ctx.time + ctx.dt,
            step: ctx.step,
            message: format!(
                "cell {}: the stochastic collisions ask for {:e} candidate pairs among {} \
                 parcels in one step (more than {} per parcel; (sigma c_r)max {:e} m3/s); its \
                 fastest parcel {i} (origId {}) has velocity ({} {} {})",
                x.cell,
                x.expected,
                x.parcels,
                super::collide::MAX_CANDIDATES_PER_PARCEL,
                x.sigma_cr_max,
                self.parcels.orig_id[i],
                u.x,
                u.y,
                u.z
            ),
            cause: "an initialRelativeSpeed (stochasticHardSphereCoeffs) or a parcel speed out \
                    of all proportion, a deltaT far longer than the solid-solid collision time, \
                    or nParticle far larger than intended"
                .into(),
        }
    }
}

/// The located points of a region fill and their diameters.
#[derive(Default)]
struct Fill {
    points: Vec<(Vec3, Tet)>,
    diam: Vec<f64>,
}

/// A point uniform in cell `c` by rejection from its bounding box `(lo, hi)` (per volume of
/// revolution in the axisymmetric mode: accepted with probability r / r_hi, the point density
/// proportional to r), located; `None` after 10 001 rejected tries.
fn place_in_cell(
    mesh: &TrackMesh,
    c: usize,
    (lo, hi): (Vec3, Vec3),
    rng: &mut crate::rng::Rng,
) -> Option<(Vec3, Tet)> {
    for _ in 0..=10_000 {
        let x = Vec3::new(
            lo.x + (hi.x - lo.x) * rng.gen::<f64>(),
            lo.y + (hi.y - lo.y) * rng.gen::<f64>(),
            lo.z + (hi.z - lo.z) * rng.gen::<f64>(),
        );
        let radial_ok = mesh.axi.is_none() || rng.gen::<f64>() * hi.y <= x.y;
        let located = if mesh.is_in_cell(c, &x) {
            mesh.locate(&x).ok()
        } else {
            None
        };
        if let Some(t) = located.filter(|_| radial_ok) {
            return Some((x, t));
        }
    }
    None
}

fn mesh_bounds(mesh: &TrackMesh) -> (Vec3, Vec3) {
    let mut lo = Vec3::repeat(f64::INFINITY);
    let mut hi = Vec3::repeat(f64::NEG_INFINITY);
    for x in &mesh.mesh.points {
        lo = lo.inf(x);
        hi = hi.sup(x);
    }
    (lo, hi)
}

fn cell_bounds(mesh: &TrackMesh, c: usize) -> (Vec3, Vec3) {
    let mut lo = Vec3::repeat(f64::INFINITY);
    let mut hi = Vec3::repeat(f64::NEG_INFINITY);
    for &f in mesh.cells.get(c) {
        for &p in mesh.mesh.faces.get(f as usize) {
            let x = mesh.mesh.points[p as usize];
            lo = lo.inf(&x);
            hi = hi.sup(&x);
        }
    }
    (lo, hi)
}

impl SolidCloud {
    /// Parcels now in the cloud.
    pub fn particle_count(&self) -> usize {
        self.parcels.len()
    }

    /// Write the cloud, its cell fields and its restart state into the time being written,
    /// with the coupling's per-cell state when there is a coupling.
    pub fn write(&self, coupling: super::io::CouplingCells, ctx: &WriteContext) -> RunResult<()> {
        if let Some(i) = self
            .mesh
            .first_outside(&self.parcels.position, &self.parcels.tet)
        {
            let (x, c) = (self.parcels.position[i], self.parcels.tet[i].cell);
            return Err(RunError::Watchdog {
                phase: "solid",
                time: ctx.run_time.value(),
                step: ctx.run_time.index().max(0) as u64,
                message: format!(
                    "parcel {i} (origId {}) at ({} {} {}) is not inside cell {c}, the cell it \
                     records (independent point-in-cell test before the write)",
                    self.parcels.orig_id[i], x.x, x.y, x.z
                ),
                cause: "a tracking failure on this mesh (round-off at a warped face, or a mesh \
                        defect: run checkMesh); please report it with the case"
                    .into(),
            });
        }
        super::io::write(self, coupling, ctx)?;
        // [mppic hook] the regime switch's per-cell state (mppic/regime.rs).
        if let Some(m) = &self.mppic {
            super::mppic::write_state(m, ctx)?;
        }
        Ok(())
    }
    /// Lines for `rarefoam check` and for the start of the log: models, injectors, warnings.
    pub fn report(&self) -> Vec<String> {
        let c = &self.config;
        let mut out = vec![format!(
            "solid cloud '{}': {} parcels, {} injectors, rho0 {} kg/m3, walls {}",
            c.name,
            self.parcels.len(),
            c.injections.len(),
            c.rho0,
            c.patch_interaction
        )];
        for (i, n) in c.injections.iter().zip(&self.expected_parcels) {
            out.push(format!(
                "  injector '{}': {} at SOI {} s, nParticle {}, size {}; about {:.0} parcels \
                 ({:.1} MiB)",
                i.name,
                match &i.kind {
                    InjectionKind::Manual { positions, .. } =>
                        format!("manualInjection of {} points", positions.len()),
                    InjectionKind::Region { region, amount } =>
                        format!("regionFill of the {} ({amount:?})", region.describe()),
                },
                i.soi,
                i.n_particle,
                i.size.describe(),
                n,
                n * PEAK_BYTES_PER_PARCEL as f64 / 1048576.0
            ));
        }
        if let Some(g) = &c.gravity {
            out.push(format!(
                "  gravity ({} {} {}) m/s2{}",
                g.g.x,
                g.g.y,
                g.g.z,
                g.exclude.as_ref().map_or(String::new(), |r| format!(
                    ", off inside the {}",
                    r.describe()
                ))
            ));
        }
        if let Some(col) = &c.collisions {
            out.push(format!(
                "  stochastic collisions: stochasticHardSphere, e = {}",
                col.e
            ));
        }
        match &self.mppic {
            Some(m) => out.extend(m.report().into_iter().map(|l| format!("  {l}"))),
            None => out.push("  MPPIC: off".into()),
        }
        if let Some(d) = &c.drag {
            out.push(format!(
                "  free-molecular drag and heat (Gallis et al. 2001): specular fraction {}, \
                 accommodation {}, {} coupling, heat transfer {}",
                d.specular_fraction, d.accommodation, d.coupling, c.heat_transfer
            ));
        }
        out.extend(c.notes.iter().map(|n| format!("  note: {n}")));
        out.extend(self.warnings.iter().map(|n| format!("  warning: {n}")));
        out
    }
}

/// How a parcel's move ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum WallEnd {
    /// In the domain (after any rebounds).
    Inside,
    /// Stuck to a wall (`stick`): deactivated, velocity zero.
    Stuck,
    /// Out through a patch without a wall model (`escape`, or an open patch).
    Left,
}

/// One parcel's move: how it ended, its rebounds and (for the walls' loads) its hits.
struct WallMoved {
    end: WallEnd,
    bounces: u64,
    hits: Vec<Hit>,
}

/// The move of parcels through the mesh with the patches' wall models.
struct WallWalk<'a> {
    mesh: &'a TrackMesh,
    walls: &'a [Option<WallAction>],
    dt: f64,
    /// Record the wall hits (a real move; an MPPIC correction move gives the walls nothing).
    record_hits: bool,
}

impl WallWalk<'_> {
    /// Move parcel `i` over the fraction `frac` of the step, rebounding, sticking or leaving
    /// at the patches it reaches.
    fn parcel(
        &self,
        i: usize,
        x: &mut Vec3,
        u: &mut Vec3,
        t: &mut Tet,
        frac: f64,
    ) -> Result<WallMoved, TrackError> {
        let mesh = self.mesh;
        let mut m = WallMoved {
            end: WallEnd::Inside,
            bounces: 0,
            hits: Vec::new(),
        };
        // The parcel stands for its grains at the weight of the cell it starts from (a change
        // of weight is settled after the move, by `reweigh`).
        let start_cell = t.cell;
        let hit = |patch: usize, before: Vec3, after: Vec3| Hit {
            parcel: i as u32,
            cell: start_cell,
            patch: patch as u32,
            before,
            after,
        };
        let mut f = frac;
        loop {
            let (out, _) = mesh.track(x, u, t, self.dt, f, i)?;
            let (patch, face, left) = match out {
                Outcome::Done => return Ok(m),
                Outcome::Wall {
                    patch,
                    face,
                    fraction,
                }
                | Outcome::Left {
                    patch,
                    face,
                    fraction,
                } => (patch as usize, face as usize, fraction),
            };
            match self.walls[patch] {
                Some(WallAction::Rebound { e, mu }) => {
                    let a = mesh.geom.face_areas[face];
                    let nw = a / a.norm();
                    let un = u.dot(&nw);
                    let ut = *u - nw * un;
                    let before = *u;
                    if un > 0.0 {
                        *u -= nw * ((1.0 + e) * un);
                    }
                    *u -= ut * mu;
                    if self.record_hits {
                        m.hits.push(hit(patch, before, *u));
                    }
                    f = left;
                    m.bounces += 1;
                    if m.bounces as usize > MAX_BOUNCES {
                        return Err(TrackError::TooManyCrossings {
                            particle: i,
                            cell: t.cell as usize,
                            crossings: m.bounces as usize,
                            limit: MAX_BOUNCES,
                            position: *x,
                        });
                    }
                }
                Some(WallAction::Stick) => {
                    if self.record_hits {
                        m.hits.push(hit(patch, *u, Vec3::zeros()));
                    }
                    *u = Vec3::zeros();
                    m.end = WallEnd::Stuck;
                    return Ok(m);
                }
                Some(WallAction::Escape) | None => {
                    m.end = WallEnd::Left;
                    return Ok(m);
                }
            }
        }
    }
}

/// The parcels every injector will make; an error naming the injectors when they cannot fit in
/// the memory the machine has (before a single parcel is made).
fn check_memory(config: &CloudConfig, mesh: &TrackMesh) -> RunResult<Vec<f64>> {
    let n: Vec<f64> = config
        .injections
        .iter()
        .map(|i| super::estimate::parcels(i, mesh))
        .collect();
    let total: f64 = n.iter().sum();
    let need = total * PEAK_BYTES_PER_PARCEL as f64;
    let Some(avail) = crate::memory::mem_available() else {
        return Ok(n);
    };
    if need <= avail as f64 {
        return Ok(n);
    }
    let list: Vec<String> = config
        .injections
        .iter()
        .zip(&n)
        .map(|(i, k)| {
            format!(
                "'{}' about {k:.3e} parcels of nParticle {}",
                i.name, i.n_particle
            )
        })
        .collect();
    Err(FoamError::file(
        &config.path,
        format!(
            "the injectors would make about {total:.3e} parcels ({}), {:.1} GiB at {} bytes each \
             at peak, but only {:.1} GiB of memory is available: raise nParticle (grains per \
             parcel) or fill a smaller region",
            list.join(", "),
            need / 1073741824.0,
            PEAK_BYTES_PER_PARCEL,
            avail as f64 / 1073741824.0
        ),
    )
    .into())
}
