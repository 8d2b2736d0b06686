//! The DSMC gas phase: one step is dsmcFoam's `DSMCCloud::evolve`:
//! inflow (FreeStream) -> move (walls, outflow) -> sort by cell -> collisions (NTC) -> sample.
//!
//! Random numbers: inflow face `f` draws from `stream(seed, step, GasInflow, f)`; the move of
//! the particles `[k*CHUNK, (k+1)*CHUNK)` (in the sorted order of the start of the step) from
//! `stream(seed, step, GasWall, k)`; the collisions of cell `c` from
//! `stream(seed, step, GasCollide, c)`. Every loop that runs in parallel writes only its own
//! particles or cells, and sums that cross threads (wall fluxes, counters) are added in a fixed
//! order, so the result is the same for any number of threads.

use super::boundary::BoundaryData;
use super::models::{CellCollisionState, CellParticles, CollisionModel, Species, SpeciesTable, KB};
use super::particles::{Particles, SortScratch, GONE};
use crate::config::gas::averaging::Averaging;
use crate::config::gas::wall::WallModel;
use crate::config::gas::DsmcProperties;
use crate::context::{RunError, RunResult, StepContext};
use crate::foam::mesh_io::Vec3;
use crate::mesh::geometry::{dot, tangents};
use crate::mesh::locate::Tet;
use crate::mesh::track::{Outcome, TrackMesh};
use crate::particles::radial;
use crate::rng::{stream, Purpose, Rng};
use rand::Rng as _;
use rand_distr::{Distribution, StandardNormal};
use rayon::prelude::*;
use std::sync::Arc;

/// Particles per random stream of the move.
pub const CHUNK: usize = 2048;
/// Wall hits allowed to one particle in one step before the watchdog stops the run.
const MAX_WALL_HITS: usize = 1000;
/// The watchdog's stop for a particle whose velocity or rotational energy is not finite.
fn non_finite_particle(ctx: &StepContext, i: usize, cell: u32, u: Vec3, erot: f64) -> RunError {
    RunError::Watchdog {
        phase: "gas",
        time: ctx.time + ctx.dt,
        step: ctx.step,
        message: format!(
            "cell {cell}: particle {i} has a non-finite velocity or energy ({} {} {}), rotational \
             energy {erot:e} J, at the start of its move",
            u.x, u.y, u.z
        ),
        cause: "a collision or wall model produced an invalid state, or the time step is far \
                too large"
            .into(),
    }
}

/// Watchdog: accepted collisions per particle in one step of one cell beyond which the run stops.
/// A step should be shorter than the mean collision time (`rarefoam check` warns past one); fifty
/// collisions per molecule per step means the time step is wrong, not the gas.
pub const MAX_COLLISIONS_PER_PARTICLE: f64 = 50.0;

/// One wall interaction, recorded by the move and added to the wall fields afterwards.
#[derive(Clone, Copy, Debug)]
struct WallHit {
    bface: u32,
    dq: f64,
    dfd: Vec3,
}

/// Per-cell sums of one step (or summed over the steps of an averaging window).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CellSum {
    pub n: f64,
    pub mass: f64,
    pub mom: Vec3,
    pub lke: f64,
    pub erot: f64,
    pub idof: f64,
    pub evib: f64,
}

impl CellSum {
    fn add(&mut self, o: &CellSum) {
        self.n += o.n;
        self.mass += o.mass;
        self.mom += o.mom;
        self.lke += o.lke;
        self.erot += o.erot;
        self.idof += o.idof;
        self.evib += o.evib;
    }
}

/// Time averages: sums over the steps of the current window.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Accumulators {
    pub steps: u64,
    /// Simulated time summed (fieldAverage's `totalTime`).
    pub time: f64,
    pub cells: Vec<CellSum>,
    /// Particles of each species per cell (`cell * n_species + s`).
    pub species: Vec<f64>,
    /// Accepted collisions per cell.
    pub collisions: Vec<f64>,
    /// Wall heat flux and force density per boundary face.
    pub q: Vec<f64>,
    pub fd: Vec<Vec3>,
}

impl Accumulators {
    pub fn new(n_cells: usize, n_species: usize, n_bfaces: usize) -> Self {
        Accumulators {
            steps: 0,
            time: 0.0,
            cells: vec![CellSum::default(); n_cells],
            species: vec![0.0; n_cells * n_species],
            collisions: vec![0.0; n_cells],
            q: vec![0.0; n_bfaces],
            fd: vec![Vec3::zeros(); n_bfaces],
        }
    }
    pub fn reset(&mut self) {
        self.steps = 0;
        self.time = 0.0;
        self.cells.fill(CellSum::default());
        self.species.fill(0.0);
        self.collisions.fill(0.0);
        self.q.fill(0.0);
        self.fd.fill(Vec3::zeros());
    }
}

/// The gas phase.
pub struct Gas {
    pub mesh: Arc<TrackMesh>,
    pub props: DsmcProperties,
    /// The binary collision model of `props`, built for its species.
    pub collision: CollisionModel,
    pub bdata: BoundaryData,
    pub p: Particles,
    pub cell_start: Vec<u32>,
    pub coll: Vec<CellCollisionState>,
    /// Inflow faces (global face labels) and the flux accumulators (`face * n_species + s`).
    pub inflow_faces: Vec<u32>,
    pub inflow_acc: Vec<f64>,
    /// Instantaneous per-cell sums of the last step.
    pub inst: Vec<CellSum>,
    /// Instantaneous wall fluxes of the last step, per boundary face.
    pub wall_q: Vec<f64>,
    pub wall_fd: Vec<Vec3>,
    pub acc: Accumulators,
    pub averaging: Averaging,
    /// Index of the next averaging period (periodicRestart).
    pub period_index: u64,
    pub restart_time_done: bool,
    pub last_collisions: u64,
    pub last_candidates_per_cell_max: u64,
    pub total_collisions: u64,
    /// Time step of the last step, s.
    pub last_dt: f64,
    /// Cell size for the quality fields: the largest extent of the cell's bounding box along
    /// the solution directions (empty directions of 2-D meshes left out), m.
    pub cell_size: Vec<f64>,
    hits: Vec<Vec<WallHit>>,
    sort: SortScratch,
    inserted: Particles,
    /// Fraction of the step each inserted particle moves in its first step (a uniform random
    /// entry time within the step), and the index of the first inserted particle.
    inserted_fraction: Vec<f64>,
    /// The most simulators the run can hold (`dsmc::particle_budget`, set at the first inflow).
    particle_budget: Option<usize>,
    first_inserted: usize,
    /// What the collision pass sampled this step, for [`Gas::sample`] (see `collide_cells`).
    sampled: Option<Option<usize>>,
    step_collisions: Vec<u64>,
    /// The axisymmetric mode's factors (the 3-D ones without it): volumes and areas of
    /// revolution, radial weights, the clone lists of the move (`super::axisym`).
    pub axi: super::axisym::AxiGas,
}

impl Gas {
    pub fn new(
        mesh: Arc<TrackMesh>,
        props: DsmcProperties,
        bdata: BoundaryData,
        p: Particles,
        coll: Vec<CellCollisionState>,
        averaging: Averaging,
    ) -> Gas {
        let n_cells = mesh.n_cells();
        let n_int = mesh.mesh.n_internal_faces();
        let nb = mesh.mesh.n_faces() - n_int;
        let ns = props.species.species.len();
        let mut bdata = bdata;
        if !bdata.inflow.resolved {
            // Built without `BoundaryData::with_inflow`: resolve here, and report a failure at
            // the first inflow step (this constructor cannot fail).
            let inflow =
                super::inflow::InflowFaces::new(&props.inflow, ns, &mesh, &bdata.t, &bdata.u);
            match inflow {
                Ok(i) => bdata.inflow = i,
                Err(e) => bdata.inflow.error = Some(e.to_string()),
            }
        }
        let inflow_faces = bdata.inflow.faces.clone();
        let n_in = inflow_faces.len();
        let stride = props.species.vib_stride;
        let axi = super::axisym::AxiGas::new(&mesh, props.n_equivalent);
        let mut g = Gas {
            axi,
            collision: CollisionModel::new(&props.collision, &props.species),
            mesh,
            bdata,
            p,
            cell_start: Vec::new(),
            coll,
            inflow_faces,
            inflow_acc: vec![0.0; n_in * ns],
            inst: vec![CellSum::default(); n_cells],
            wall_q: vec![0.0; nb],
            wall_fd: vec![Vec3::zeros(); nb],
            acc: Accumulators::new(n_cells, ns, nb),
            averaging,
            period_index: 1,
            restart_time_done: false,
            last_collisions: 0,
            last_candidates_per_cell_max: 0,
            total_collisions: 0,
            sampled: None,
            last_dt: 0.0,
            cell_size: Vec::new(),
            hits: Vec::new(),
            sort: SortScratch::default(),
            inserted: Particles::new(stride),
            inserted_fraction: Vec::new(),
            particle_budget: None,
            first_inserted: usize::MAX,
            step_collisions: Vec::new(),
            props,
        };
        g.cell_size = cell_sizes(&g.mesh);
        g.p.sort_by_cell(n_cells, &mut g.cell_start, &mut g.sort);
        g
    }

    /// Replace the particles (any order; they are sorted by cell here).
    pub fn replace_particles(&mut self, p: Particles) {
        self.p = p;
        let n_cells = self.mesh.n_cells();
        self.p
            .sort_by_cell(n_cells, &mut self.cell_start, &mut self.sort);
    }

    pub fn n_species(&self) -> usize {
        self.props.species.species.len()
    }

    /// One step of dsmcFoam's `evolve`.
    /// One whole step of the gas alone, its stages in the scene's order (`scene::STEP`): for a gas
    /// stepped without a scene (tests, verification). The scene runs the stages one by one.
    pub fn evolve(&mut self, ctx: &StepContext) -> RunResult<()> {
        self.inflow(ctx)?;
        self.move_particles(ctx)?;
        self.sort();
        self.collide(ctx)?;
        self.sample(ctx)
    }

    /// Inflow (src/dsmc/inflow.rs: FreeStream, NozzleInflow). The new particles are moved with
    /// the others in this step, each for a uniformly random fraction of the step: molecules cross
    /// the face at uniformly distributed times within the step. (dsmcFoam moves them the whole
    /// step, which puts every entering molecule half a step ahead and biases the number in the
    /// domain low by dt / (2 x mean residence time): 1 % in a box crossed in 50 steps, measured
    /// in tests/dsmc_inflow.rs.)
    pub fn inflow(&mut self, ctx: &StepContext) -> RunResult<()> {
        self.last_dt = ctx.dt;
        if self.inflow_faces.is_empty() && self.bdata.inflow.error.is_none() {
            return Ok(());
        }
        self.inserted.clear();
        self.inserted_fraction.clear();
        self.first_inserted = self.p.len();
        let gas = super::inflow::InflowGas {
            mesh: &self.mesh,
            species: &self.props.species,
            n_equivalent: self.props.n_equivalent,
        };
        let budget = *self
            .particle_budget
            .get_or_insert_with(|| super::particle_budget(self.p.len()));
        let mut out = super::inflow::Entering {
            particles: &mut self.inserted,
            fraction: &mut self.inserted_fraction,
            limit: budget.saturating_sub(self.p.len()),
        };
        super::inflow::inject(
            &gas,
            &mut self.bdata.inflow,
            &mut self.inflow_acc,
            ctx,
            &mut out,
        )?;
        self.p.append(&self.inserted);
        Ok(())
    }

    /// Move every particle for one step: walls per the wall model, `patch` faces remove it.
    pub fn move_particles(&mut self, ctx: &StepContext) -> RunResult<()> {
        let n = self.p.len();
        let n_chunks = n.div_ceil(CHUNK);
        if self.hits.len() < n_chunks {
            self.hits.resize_with(n_chunks, Vec::new);
        }
        // Radial weighting: per chunk, the simulators to clone (`super::axisym`).
        self.axi.clear_clones(n_chunks);
        let mesh = &*self.mesh;
        let mover = Mover {
            mesh,
            species: &self.props.species,
            wall: self.props.wall,
            bdata: &self.bdata,
            n_int: mesh.mesh.n_internal_faces(),
            weight: self.props.n_equivalent / ctx.dt,
            first_new: if !self.inflow_faces.is_empty() {
                self.first_inserted.min(n)
            } else {
                n
            },
            new_fraction: &self.inserted_fraction,
            weighted: self.axi.weighted,
            cell_w: &self.axi.weight,
            bface_area: &self.axi.bface_area,
            ctx,
        };
        let clone_lists = &mut self.axi.clones[..n_chunks];
        let stride = self.props.species.vib_stride;
        let p = &mut self.p;
        let vib_chunks: Vec<&mut [u16]> = if stride > 0 {
            p.vib.chunks_mut(CHUNK * stride).collect()
        } else {
            (0..n_chunks).map(|_| &mut [][..]).collect()
        };
        p.position
            .par_chunks_mut(CHUNK)
            .zip(p.velocity.par_chunks_mut(CHUNK))
            .zip(p.tet.par_chunks_mut(CHUNK))
            .zip(p.species.par_chunks(CHUNK))
            .zip(p.erot.par_chunks_mut(CHUNK))
            .zip(vib_chunks.into_par_iter())
            .zip(self.hits[..n_chunks].par_iter_mut().zip(clone_lists))
            .enumerate()
            .try_for_each(|(k, ((((((xs, us), tets), sps), ers), vib), (hits, cl)))| {
                let cols = Chunk {
                    xs,
                    us,
                    tets,
                    sps,
                    ers,
                    vib,
                    stride,
                };
                mover.move_chunk(k, cols, hits, cl)
            })?;
        if self.axi.weighted {
            super::axisym::append_clones(
                &mut self.p,
                &self.axi.clones[..n_chunks],
                CHUNK,
                &self.mesh,
            );
        }
        self.add_wall_hits(n_chunks);
        Ok(())
    }

    /// The wall fluxes of this step: the hits the move recorded, added in chunk order.
    fn add_wall_hits(&mut self, n_chunks: usize) {
        self.wall_q.fill(0.0);
        self.wall_fd.fill(Vec3::zeros());
        for h in self.hits[..n_chunks].iter().flatten() {
            self.wall_q[h.bface as usize] += h.dq;
            self.wall_fd[h.bface as usize] += h.dfd;
        }
    }

    /// Sort the simulators by cell (each cell's particles become one contiguous slice,
    /// `cell_start`): the collisions, the sampling and the coupling read that order.
    pub fn sort(&mut self) {
        let n_cells = self.mesh.n_cells();
        self.p
            .sort_by_cell(n_cells, &mut self.cell_start, &mut self.sort);
    }

    /// The averaging window's reset for this step, then the NTC collisions in every cell.
    /// With a collision model the collision pass also samples every cell right after its
    /// collisions (its particles are then in cache), and [`Gas::sample`] only finishes.
    pub fn collide(&mut self, ctx: &StepContext) -> RunResult<()> {
        self.averaging_window(ctx);
        self.sampled = self.collide_cells(ctx)?;
        Ok(())
    }

    /// NTC collisions in every cell, in parallel over blocks of cells.
    /// With a collision model, also samples every cell after its collisions (as
    /// [`Gas::sample`]'s pass would) and returns `Some(the lowest cell whose sums are not
    /// finite)`; `None` when there are no collisions (nothing sampled).
    fn collide_cells(&mut self, ctx: &StepContext) -> RunResult<Option<Option<usize>>> {
        if self.collision.is_none() {
            self.last_collisions = 0;
            return Ok(None);
        }
        let ns = self.props.species.species.len();
        let n_cells = self.mesh.n_cells();
        let cs = &self.cell_start;
        let bounds = cell_blocks(cs, n_cells);
        let stride = self.p.vib_stride;
        let nb = bounds.len() - 1;
        self.step_collisions.clear();
        self.step_collisions.resize(nb, 0);
        let mut rest = Rest {
            pos: &self.p.position,
            vel: &mut self.p.velocity,
            er: &mut self.p.erot,
            vib: &mut self.p.vib,
            sp: &self.p.species,
            st: &mut self.coll,
            nc: &mut self.step_collisions,
            inst: &mut self.inst,
            acc: &mut self.acc.cells,
            acc_sp: &mut self.acc.species,
        };
        let blocks: Vec<Block> = bounds
            .windows(2)
            .map(|w| rest.take(w[0], w[1], (cs[w[1]] - cs[w[0]]) as usize, ns, stride))
            .collect();
        let collider = Collider {
            model: &self.collision,
            species: &self.props.species,
            // Fn w_c / V_c: the cell's real molecules per simulator over its volume (of
            // revolution, in the axisymmetric mode; `super::axisym`).
            real_per_volume: &self.axi.real_per_volume,
            centres: &self.mesh.geom.cell_centres,
            cs,
            ctx,
            stride,
            ns,
        };
        // The first cell (lowest index, whatever the threads) whose pair count explodes.
        // And the first cell whose sums are not finite.
        let (exploded, bad) = blocks
            .into_par_iter()
            .map(|b| collider.block(b))
            .reduce(|| (None, None), |a, b| (a.0.or(b.0), a.1.or(b.1)));
        self.last_collisions = self.step_collisions.iter().sum();
        self.total_collisions += self.last_collisions;
        if let Some((c, k, n)) = exploded {
            return Err(too_many_collisions(
                ctx,
                c,
                k,
                n,
                self.coll[c].sigma_tc_r_max,
            ));
        }
        // Per-cell collision counts for the collision-time quality field are not kept per
        // cell by the models; the mean collision time is estimated from the rate instead.
        Ok(Some(bad))
    }

    /// The per-cell sums of the particles as they are now (`inst`), without averaging them.
    pub fn sample_now(&mut self) {
        let cs = &self.cell_start;
        let p = &self.p;
        let species = &self.props.species;
        self.inst
            .par_iter_mut()
            .enumerate()
            .with_min_len(256)
            .for_each(|(c, s)| *s = cell_sum(p, species, cs, c));
    }

    /// The averaging window (restartTime, periodicRestart): reset the sums before this step's
    /// sample is added where a window ends.
    fn averaging_window(&mut self, ctx: &StepContext) {
        let t_now = ctx.time + ctx.dt;
        if let Some(rt) = self.averaging.restart_time {
            if !self.restart_time_done && t_now > rt {
                self.acc.reset();
                self.restart_time_done = true;
            }
        }
        if let Some(per) = self.averaging.restart_period {
            if t_now > per * self.period_index as f64 {
                self.acc.reset();
                while t_now > per * self.period_index as f64 {
                    self.period_index += 1;
                }
            }
        }
    }

    /// Sample the per-cell sums of this step and add them to the averages: one parallel pass
    /// over the cells (the cell's sums, their addition to the window's sums, the species counts
    /// and the watchdog's finiteness test), unless the collision pass did it (`sampled`: the
    /// lowest cell whose sums are not finite, if any), the averaging window's reset decided
    /// before.
    pub fn sample(&mut self, ctx: &StepContext) -> RunResult<()> {
        let bad = match self.sampled.take() {
            Some(bad) => bad,
            None => self.sample_cells(),
        };
        self.sample_finish(ctx, bad)
    }

    /// The sampling pass of [`Gas::sample`] alone; returns the lowest cell whose sums are not
    /// finite.
    fn sample_cells(&mut self) -> Option<usize> {
        let cs = &self.cell_start;
        let p = &self.p;
        let species = &self.props.species;
        let ns = species.species.len();
        // Watchdog: a NaN or infinite value anywhere shows in the cell sums; the lowest such
        // cell is reported (whatever the threads).
        let body = |c: usize, s: &mut CellSum, a: &mut CellSum, out: &mut [f64]| {
            let sum = cell_sum(p, species, cs, c);
            *s = sum;
            a.add(&sum);
            if !out.is_empty() {
                for i in cs[c] as usize..cs[c + 1] as usize {
                    out[p.species[i] as usize] += 1.0;
                }
            }
            (!sum_is_finite(&sum)).then_some(c)
        };
        let cells = self.inst.par_iter_mut().zip(self.acc.cells.par_iter_mut());
        if ns > 0 {
            cells
                .zip(self.acc.species.par_chunks_mut(ns))
                .enumerate()
                .with_min_len(256)
                .filter_map(|(c, ((s, a), out))| body(c, s, a, out))
                .min()
        } else {
            cells
                .enumerate()
                .with_min_len(256)
                .filter_map(|(c, (s, a))| body(c, s, a, &mut []))
                .min()
        }
    }

    /// The watchdog's verdict on the sample (`bad`: the lowest cell whose sums are not
    /// finite), then the step's count, time and wall fluxes added to the averages.
    fn sample_finish(&mut self, ctx: &StepContext, bad: Option<usize>) -> RunResult<()> {
        if let Some(c) = bad {
            let i = (self.cell_start[c] as usize..self.cell_start[c + 1] as usize)
                .find(|&i| {
                    !self.p.velocity[i].norm_squared().is_finite() || !self.p.erot[i].is_finite()
                })
                .unwrap_or(self.cell_start[c] as usize);
            return Err(RunError::Watchdog {
                phase: "gas",
                time: ctx.time + ctx.dt,
                step: ctx.step,
                message: format!(
                    "cell {c}: particle {i} has a non-finite velocity or energy ({:?}, {})",
                    self.p.velocity.get(i),
                    self.p.erot.get(i).copied().unwrap_or(f64::NAN)
                ),
                cause: "a collision or wall model produced an invalid state, or the time step is \
                        far too large"
                    .into(),
            });
        }
        self.acc.steps += 1;
        self.acc.time += ctx.dt;
        for (a, q) in self.acc.q.iter_mut().zip(&self.wall_q) {
            *a += q;
        }
        for (a, f) in self.acc.fd.iter_mut().zip(&self.wall_fd) {
            *a += f;
        }
        Ok(())
    }

    /// Particles in the phase.
    pub fn len(&self) -> usize {
        self.p.len()
    }
    pub fn is_empty(&self) -> bool {
        self.p.is_empty()
    }

    /// The species table.
    pub fn species(&self) -> &SpeciesTable {
        &self.props.species
    }
}

/// What the move of every chunk reads: the mesh, the species, the wall model and the walls'
/// state, the weights, and the entry fractions of the particles inserted this step.
struct Mover<'a> {
    mesh: &'a TrackMesh,
    species: &'a SpeciesTable,
    wall: WallModel,
    bdata: &'a BoundaryData,
    n_int: usize,
    /// nEquivalentParticles / dt.
    weight: f64,
    /// The first particle inserted this step, and the fraction of the step each inserted one
    /// moves.
    first_new: usize,
    new_fraction: &'a [f64],
    /// Radial weighting: the cells' weights and the boundary faces' areas (of revolution).
    weighted: bool,
    cell_w: &'a [f64],
    bface_area: &'a [f64],
    ctx: &'a StepContext,
}

/// The columns of one chunk of particles.
struct Chunk<'c> {
    xs: &'c mut [Vec3],
    us: &'c mut [Vec3],
    tets: &'c mut [Tet],
    sps: &'c [u16],
    ers: &'c mut [f64],
    vib: &'c mut [u16],
    stride: usize,
}

/// The state of a molecule that a wall changes.
struct AtWall<'p> {
    sp: &'p Species,
    u: &'p mut Vec3,
    erot: &'p mut f64,
    vib: &'p mut [u16],
}

impl Mover<'_> {
    /// Move chunk `k` (its wall hits into `hits`, the simulators to clone into `clones`).
    #[inline]
    fn move_chunk(
        &self,
        k: usize,
        mut c: Chunk,
        hits: &mut Vec<WallHit>,
        clones: &mut Vec<(u32, u32)>,
    ) -> RunResult<()> {
        let ctx = self.ctx;
        hits.clear();
        let mut rng = stream(ctx.seed, ctx.step, Purpose::GasWall, k as u64);
        // Clone/delete draws: one per simulator that changed cell, in chunk order.
        let mut rw = stream(ctx.seed, ctx.step, Purpose::RadialWeighting, k as u64);
        for i in 0..c.xs.len() {
            let c_old = self.move_one(k * CHUNK + i, &mut c, i, hits, &mut rng)?;
            if self.weighted {
                let c_new = c.tets[i].cell;
                if c_new != GONE && c_new as usize != c_old {
                    let ratio = self.cell_w[c_old] / self.cell_w[c_new as usize];
                    if !radial::decide(i as u32, ratio, rw.gen(), clones) {
                        c.tets[i].cell = GONE;
                    }
                }
            }
        }
        Ok(())
    }

    /// Move particle `i` of the chunk (`id` in the gas) for its step; returns the cell it had
    /// at the start of the step.
    #[inline]
    fn move_one(
        &self,
        id: usize,
        c: &mut Chunk,
        i: usize,
        hits: &mut Vec<WallHit>,
        rng: &mut Rng,
    ) -> RunResult<usize> {
        let ctx = self.ctx;
        // The cell (and weight) the simulator had at the start of the step.
        let c_old = c.tets[i].cell as usize;
        let mut frac = if id >= self.first_new {
            self.new_fraction[id - self.first_new]
        } else {
            1.0
        };
        // Watchdog: a non-finite state would move without a trace (a NaN component makes the
        // exit test pick another face, and a diffuse wall then overwrites the velocity) and
        // corrupt the wall fluxes; stop here instead.
        if !(c.us[i].iter().all(|x| x.is_finite()) && c.ers[i].is_finite()) {
            return Err(non_finite_particle(
                ctx,
                id,
                c.tets[i].cell,
                c.us[i],
                c.ers[i],
            ));
        }
        let mut n_hits = 0usize;
        loop {
            let (out, _) =
                self.mesh
                    .track(&mut c.xs[i], &mut c.us[i], &mut c.tets[i], ctx.dt, frac, id)?;
            match out {
                Outcome::Done => break,
                Outcome::Left { .. } => {
                    c.tets[i].cell = GONE;
                    break;
                }
                Outcome::Wall { face, fraction, .. } => {
                    n_hits += 1;
                    if n_hits > MAX_WALL_HITS {
                        return Err(trapped_particle(ctx, id, n_hits, c.xs[i], face));
                    }
                    frac = fraction;
                    let m = AtWall {
                        sp: &self.species.species[c.sps[i] as usize],
                        u: &mut c.us[i],
                        erot: &mut c.ers[i],
                        vib: &mut c.vib[i * c.stride..(i + 1) * c.stride],
                    };
                    hits.push(self.wall_hit(face as usize, c_old, m, rng));
                }
            }
        }
        Ok(c_old)
    }

    /// The wall model at face `f` for a molecule of cell `c_old`: diffuse re-emission at the
    /// wall's temperature and velocity, or specular reflection; returns the energy and momentum
    /// it gave the wall, per unit area and time.
    #[inline]
    fn wall_hit(&self, f: usize, c_old: usize, m: AtWall, rng: &mut Rng) -> WallHit {
        let b = f - self.n_int;
        let AtWall { sp, u, erot, vib } = m;
        let av = self.mesh.geom.face_areas[f];
        let fa = av.norm();
        let nw = av / fa;
        let pre_e = 0.5 * sp.mass * u.norm_squared() + *erot + sp.vibrational_energy(vib);
        let pre_m = *u * sp.mass;
        let diffuse = match self.wall {
            WallModel::MaxwellianThermal => true,
            WallModel::Specular => false,
            WallModel::Mixed { diffuse_fraction } => diffuse_fraction > rng.gen::<f64>(),
        };
        if diffuse {
            let tw = self.bdata.t[b];
            let (t1, t2) = tangents(&nw);
            let sig = (KB * tw / sp.mass).sqrt();
            let g1: f64 = StandardNormal.sample(rng);
            let g2: f64 = StandardNormal.sample(rng);
            let un = (-2.0 * (1.0 - rng.gen::<f64>()).max(1e-300).ln()).sqrt();
            *u = (t1 * g1 + t2 * g2 - nw * un) * sig + self.bdata.u[b];
            *erot = sp.sample_rotational_energy(tw, rng);
            sp.sample_vibrational_levels(tw, rng, vib);
        } else {
            let un = dot(u, &nw);
            if un > 0.0 {
                *u -= nw * (2.0 * un);
            }
        }
        let post_e = 0.5 * sp.mass * u.norm_squared() + *erot + sp.vibrational_energy(vib);
        let post_m = *u * sp.mass;
        // Fn w / (dt A): the simulator's weight over the face's area (of revolution, in the
        // axisymmetric mode).
        let w = self.weight * self.cell_w[c_old] / self.bface_area[b];
        WallHit {
            bface: b as u32,
            dq: w * (pre_e - post_e),
            dfd: (pre_m - post_m) * w,
        }
    }
}

/// The watchdog's stop for a particle that hits walls without end in one step.
fn trapped_particle(ctx: &StepContext, id: usize, n_hits: usize, x: Vec3, face: u32) -> RunError {
    RunError::Watchdog {
        phase: "gas",
        time: ctx.time,
        step: ctx.step,
        message: format!(
            "particle {id} hit walls {n_hits} times in one step near ({} {} {}) (face {face})",
            x.x, x.y, x.z
        ),
        cause: "a wall face that is not planar or a corner that traps the particle; check the \
                mesh"
            .into(),
    }
}

/// Blocks of whole cells with about 8192 particles each, as the cells that start them (and
/// `n_cells` last), found by bisecting `cs` (the cells' first particles; no pass over the
/// cells: the blocks only group work; every cell's result is its own, so they do not change the
/// results).
fn cell_blocks(cs: &[u32], n_cells: usize) -> Vec<usize> {
    let mut bounds: Vec<usize> = vec![0];
    let n_part = cs[n_cells] as usize;
    let mut next = 8192usize;
    while next < n_part {
        // The first cell that starts at or after particle `next`.
        let c = cs[..n_cells].partition_point(|&s| (s as usize) < next);
        let last = *bounds.last().unwrap_or(&0);
        let c = c.max(last + 1);
        if c >= n_cells {
            break;
        }
        bounds.push(c);
        next = cs[c] as usize + 8192;
    }
    if *bounds.last().unwrap_or(&0) != n_cells {
        bounds.push(n_cells);
    }
    bounds
}

/// The particle columns and per-cell state of one block of cells, from cell `c0` on.
struct Block<'a> {
    c0: usize,
    pos: &'a [Vec3],
    vel: &'a mut [Vec3],
    er: &'a mut [f64],
    vib: &'a mut [u16],
    sp: &'a [u16],
    st: &'a mut [CellCollisionState],
    ncoll: &'a mut u64,
    inst: &'a mut [CellSum],
    acc: &'a mut [CellSum],
    acc_sp: &'a mut [f64],
}

/// The columns not yet given to a block.
struct Rest<'a> {
    pos: &'a [Vec3],
    vel: &'a mut [Vec3],
    er: &'a mut [f64],
    vib: &'a mut [u16],
    sp: &'a [u16],
    st: &'a mut [CellCollisionState],
    nc: &'a mut [u64],
    inst: &'a mut [CellSum],
    acc: &'a mut [CellSum],
    acc_sp: &'a mut [f64],
}

impl<'a> Rest<'a> {
    /// The block of cells `c0..c1` holding `np` particles, split off the front.
    fn take(&mut self, c0: usize, c1: usize, np: usize, ns: usize, stride: usize) -> Block<'a> {
        fn front<'s, T>(s: &mut &'s mut [T], n: usize) -> &'s mut [T] {
            let (a, r) = std::mem::take(s).split_at_mut(n);
            *s = r;
            a
        }
        let (pos, r) = self.pos.split_at(np);
        self.pos = r;
        let (sp, r) = self.sp.split_at(np);
        self.sp = r;
        Block {
            c0,
            pos,
            vel: front(&mut self.vel, np),
            er: front(&mut self.er, np),
            vib: front(&mut self.vib, np * stride),
            sp,
            st: front(&mut self.st, c1 - c0),
            ncoll: &mut front(&mut self.nc, 1)[0],
            inst: front(&mut self.inst, c1 - c0),
            acc: front(&mut self.acc, c1 - c0),
            acc_sp: front(&mut self.acc_sp, (c1 - c0) * ns),
        }
    }
}

/// What the collisions of every block read.
struct Collider<'a> {
    model: &'a CollisionModel,
    species: &'a SpeciesTable,
    real_per_volume: &'a [f64],
    centres: &'a [Vec3],
    cs: &'a [u32],
    ctx: &'a StepContext,
    stride: usize,
    ns: usize,
}

/// A cell whose collisions exploded: (cell, accepted collisions, particles).
type Exploded = (usize, u64, usize);

impl Collider<'_> {
    /// Collide and sample every cell of the block; returns its first exploded cell and its
    /// first cell whose sums are not finite.
    #[inline]
    fn block(&self, mut b: Block) -> (Option<Exploded>, Option<usize>) {
        let mut worst: Option<Exploded> = None;
        let mut bad: Option<usize> = None;
        let base = self.cs[b.c0] as usize;
        let mut total = 0u64;
        for j in 0..b.st.len() {
            let c = b.c0 + j;
            let lo = self.cs[c] as usize - base;
            let hi = self.cs[c + 1] as usize - base;
            // The next particles' velocities and positions (the next cells' candidates and
            // octant pass), whose memory latency this cell's work hides.
            let ahead = hi..(hi + 16).min(b.vel.len());
            prefetch_lines(&b.vel[ahead.clone()]);
            prefetch_lines(&b.pos[ahead]);
            if hi - lo >= 2 {
                let k = self.collide(&mut b, j, lo, hi);
                let n = hi - lo;
                if worst.is_none() && 2.0 * k as f64 > MAX_COLLISIONS_PER_PARTICLE * n as f64 {
                    worst = Some((c, k, n));
                }
                total += k;
            }
            if !self.sample(&mut b, j, lo, hi) && bad.is_none() {
                bad = Some(c);
            }
        }
        *b.ncoll = total;
        (worst, bad)
    }

    /// The NTC collisions of cell `b.c0 + j` (its particles `lo..hi` of the block); returns the
    /// accepted collisions.
    #[inline]
    fn collide(&self, b: &mut Block, j: usize, lo: usize, hi: usize) -> u64 {
        let (c, stride, ctx) = (b.c0 + j, self.stride, self.ctx);
        let mut rng: Option<Rng> = None;
        let cell = CellParticles {
            position: &b.pos[lo..hi],
            velocity: &mut b.vel[lo..hi],
            erot: &mut b.er[lo..hi],
            vib: &mut b.vib[lo * stride..hi * stride],
            vib_stride: stride,
            species: &b.sp[lo..hi],
            cell_centre: self.centres[c],
        };
        self.model.collide_cell_with(
            self.species,
            cell,
            self.real_per_volume[c],
            ctx.dt,
            &mut b.st[j],
            || rng.insert(stream(ctx.seed, ctx.step, Purpose::GasCollide, c as u64)),
        )
    }

    /// Sample cell `b.c0 + j` as it is after its collisions; returns whether its sums are
    /// finite.
    #[inline]
    fn sample(&self, b: &mut Block, j: usize, lo: usize, hi: usize) -> bool {
        let (stride, ns) = (self.stride, self.ns);
        let sum = sum_particles(
            self.species,
            &b.sp[lo..hi],
            &b.vel[lo..hi],
            &b.er[lo..hi],
            &b.vib[lo * stride..hi * stride],
            stride,
        );
        b.inst[j] = sum;
        b.acc[j].add(&sum);
        if ns > 0 {
            let out = &mut b.acc_sp[j * ns..(j + 1) * ns];
            for &s in &b.sp[lo..hi] {
                out[s as usize] += 1.0;
            }
        }
        sum_is_finite(&sum)
    }
}

/// The watchdog's stop for cell `c` whose `k` collisions among `n` particles in one step are
/// too many (`sigma`: its dsmcSigmaTcRMax).
fn too_many_collisions(ctx: &StepContext, c: usize, k: u64, n: usize, sigma: f64) -> RunError {
    RunError::Watchdog {
        phase: "gas",
        time: ctx.time + ctx.dt,
        step: ctx.step,
        message: format!(
            "cell {c}: {k} collisions among its {n} particles in one step ({:.0} per particle; the \
             limit is {MAX_COLLISIONS_PER_PARTICLE}), dsmcSigmaTcRMax {sigma:e} m^3/s",
            2.0 * k as f64 / n as f64,
        ),
        cause: "deltaT is far longer than the mean collision time (run `rarefoam check`: it \
                estimates both), or the gas is far denser than intended (numberDensities, \
                nEquivalentParticles)"
            .into(),
    }
}

/// Ask the cache for the lines of `s` ahead of their use (a hint: no effect on the results).
#[inline(always)]
fn prefetch_lines<T>(s: &[T]) {
    #[cfg(target_arch = "x86_64")]
    {
        let p = s.as_ptr() as *const i8;
        let bytes = std::mem::size_of_val(s);
        let mut off = 0;
        while off < bytes {
            // SAFETY: a prefetch never faults and `p + off` is inside `s`.
            unsafe {
                std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(p.add(off))
            };
            off += 64;
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = s;
}

/// The sums of cell `c`'s particles (`cs`: the cells' first particles).
#[inline]
fn cell_sum(p: &Particles, species: &SpeciesTable, cs: &[u32], c: usize) -> CellSum {
    let (lo, hi) = (cs[c] as usize, cs[c + 1] as usize);
    let stride = p.vib_stride;
    sum_particles(
        species,
        &p.species[lo..hi],
        &p.velocity[lo..hi],
        &p.erot[lo..hi],
        &p.vib[lo * stride..hi * stride],
        stride,
    )
}

/// The sums of one cell's particles, given as their columns.
#[inline]
fn sum_particles(
    species: &SpeciesTable,
    sps: &[u16],
    vel: &[Vec3],
    er: &[f64],
    vib: &[u16],
    stride: usize,
) -> CellSum {
    let mut a = CellSum::default();
    for (i, ((&s, u), &e)) in sps.iter().zip(vel).zip(er).enumerate() {
        let sp = &species.species[s as usize];
        a.n += 1.0;
        a.mass += sp.mass;
        a.mom += u * sp.mass;
        a.lke += 0.5 * sp.mass * u.norm_squared();
        a.erot += e;
        a.idof += sp.internal_dof();
        if stride > 0 {
            a.evib += sp.vibrational_energy(&vib[i * stride..(i + 1) * stride]);
        }
    }
    a
}

/// The watchdog's test of a cell's sums.
#[inline]
fn sum_is_finite(s: &CellSum) -> bool {
    s.lke.is_finite() && s.erot.is_finite() && s.evib.is_finite()
}

/// The cell sizes of [`Gas::cell_size`].
pub fn cell_sizes(mesh: &TrackMesh) -> Vec<f64> {
    let empty = &mesh.boundary.empty_directions;
    (0..mesh.n_cells())
        .map(|c| {
            let mut lo = Vec3::repeat(f64::INFINITY);
            let mut hi = Vec3::repeat(f64::NEG_INFINITY);
            for &f in mesh.cells.get(c) {
                for &pt in mesh.mesh.faces.get(f as usize) {
                    let x = mesh.mesh.points[pt as usize];
                    lo = lo.inf(&x);
                    hi = hi.sup(&x);
                }
            }
            let e = hi - lo;
            let axes = [Vec3::x(), Vec3::y(), Vec3::z()];
            let mut size: f64 = 0.0;
            for (k, a) in axes.iter().enumerate() {
                if empty.iter().any(|d| dot(d, a).abs() > 0.9) {
                    continue;
                }
                size = size.max(e[k]);
            }
            if size == 0.0 {
                e.x.max(e.y).max(e.z)
            } else {
                size
            }
        })
        .collect()
}
