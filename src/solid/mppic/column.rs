//! A verification harness for the MPPIC models: parcels in a closed box of walls under gravity, in
//! vacuum, stepped as OpenFOAM's `MPPICCloud::motion` does. It is not the solid engine (that is
//! `src/solid/`, with injection, wall models and output): it is the smallest loop that exercises the
//! packing physics, used by the tests, the `sedimentation` verification case and the benchmark.
//!
//! One step:
//! 1. every parcel moves by `u dt` (walls: the normal velocity is reversed and scaled by the
//!    restitution `e`, the move goes on with what is left of the step), then `u += g dt`
//!    (OpenFOAM's order: the move uses the velocity of the start of the step);
//! 2. damping: averages, correction `u_c`, every parcel moves by `u_c dt` (walls reflect the
//!    correction displacement) and `u += u_c`;
//! 3. packing: the same;
//! 4. isotropy: averages, new velocities.

use super::{Mppic, ParcelsView};
use crate::foam::mesh_io::Vec3;
use crate::mesh::generate::hex_box;
use crate::mesh::locate::Tet;
use crate::mesh::track::{Outcome, TrackError, TrackMesh};
use crate::particles::sort::{permute, CellSort};
use crate::rng::{stream, Purpose};
use rand::Rng;
use rayon::prelude::*;
use std::time::{Duration, Instant};

/// A box of hexahedra with every boundary patch a wall.
pub fn wall_box(n: [usize; 3], lo: Vec3, hi: Vec3) -> TrackMesh {
    let mut m = hex_box(n, lo, hi);
    for p in &mut m.patches {
        p.patch_type = "wall".to_string();
    }
    TrackMesh::new(m).expect("hex_box is a valid mesh")
}

/// Parcels, column-wise, and the stepping state.
pub struct Column {
    pub position: Vec<Vec3>,
    pub velocity: Vec<Vec3>,
    pub tet: Vec<Tet>,
    pub d: Vec<f64>,
    pub rho: Vec<f64>,
    pub n_particle: Vec<f64>,
    pub g: Vec3,
    /// Wall restitution (normal), 0..1.
    pub e_wall: f64,
    pub dt: f64,
    pub seed: u64,
    pub step_index: u64,
    pub mppic: Option<Mppic>,
    /// Sort the parcels by cell after the normal move, as the solid engine does when MPPIC acts
    /// (`src/solid/cloud.rs`): the benchmark sets it to time what `rarefoam run` runs. Off by
    /// default (the tests compare parcels by index).
    pub sort_by_cell: bool,
    cells: CellSort,
    start: Vec<u32>,
    tmp_v3: Vec<Vec3>,
    tmp_tet: Vec<Tet>,
    tmp_f: Vec<f64>,
    corr: Vec<Vec3>,
    vout: Vec<Vec3>,
    /// Wall time of the moves (normal and correction tracking).
    pub move_time: Duration,
}

/// Uniform random positions in the box `[lo, hi]` (stream `Purpose::Initialise`, index 0).
pub fn uniform_positions(n: usize, lo: Vec3, hi: Vec3, seed: u64) -> Vec<Vec3> {
    let mut r = stream(seed, 0, Purpose::Initialise, 0);
    let e = hi - lo;
    (0..n)
        .map(|_| {
            let u: [f64; 3] = [r.gen(), r.gen(), r.gen()];
            // Stay a hair inside the walls.
            let f = |k: usize| lo[k] + e[k] * (1e-9 + (1.0 - 2e-9) * u[k]);
            Vec3::new(f(0), f(1), f(2))
        })
        .collect()
}

/// What every parcel of a column is: diameter (m), density (kg/m3) and grains per parcel.
#[derive(Clone, Copy, Debug)]
pub struct Grains {
    pub d: f64,
    pub rho: f64,
    pub n_particle: f64,
}

impl Column {
    /// Parcels at `positions`, at rest, all of the same `grains`.
    pub fn new(
        mesh: &TrackMesh,
        positions: &[Vec3],
        grains: Grains,
        g: Vec3,
        e_wall: f64,
        dt: f64,
        mppic: Option<Mppic>,
    ) -> Result<Column, TrackError> {
        let mut parts = crate::mesh::track::Particles::default();
        let zeros = vec![Vec3::zeros(); positions.len()];
        mesh.place(&mut parts, positions, &zeros)?;
        let n = positions.len();
        let Grains { d, rho, n_particle } = grains;
        Ok(Column {
            position: parts.position,
            velocity: parts.velocity,
            tet: parts.tet,
            d: vec![d; n],
            rho: vec![rho; n],
            n_particle: vec![n_particle; n],
            g,
            e_wall,
            dt,
            seed: 1,
            step_index: 0,
            mppic,
            sort_by_cell: false,
            cells: CellSort::default(),
            start: Vec::new(),
            tmp_v3: Vec::new(),
            tmp_tet: Vec::new(),
            tmp_f: Vec::new(),
            corr: vec![Vec3::zeros(); n],
            vout: vec![Vec3::zeros(); n],
            move_time: Duration::ZERO,
        })
    }

    pub fn len(&self) -> usize {
        self.position.len()
    }

    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    pub fn view(&self) -> ParcelsView<'_> {
        ParcelsView {
            position: &self.position,
            tet: &self.tet,
            velocity: &self.velocity,
            d: &self.d,
            rho: &self.rho,
            n_particle: &self.n_particle,
        }
    }

    /// Move parcel by `u dt` with walls; `u` is reflected at walls.
    fn track_with_walls(
        mesh: &TrackMesh,
        x: &mut Vec3,
        u: &mut Vec3,
        t: &mut Tet,
        dt: f64,
        e: f64,
        id: usize,
    ) -> Result<(), TrackError> {
        let mut fraction = 1.0;
        for _ in 0..1000 {
            let (o, _) = mesh.track(x, u, t, dt, fraction, id)?;
            match o {
                Outcome::Done => return Ok(()),
                Outcome::Wall {
                    face, fraction: f, ..
                }
                | Outcome::Left {
                    face, fraction: f, ..
                } => {
                    let s = mesh.geom.face_areas[face as usize];
                    let nhat = s / s.norm();
                    let un = u.dot(&nhat);
                    if un > 0.0 {
                        *u -= nhat * ((1.0 + e) * un);
                    }
                    fraction = f;
                }
            }
        }
        Ok(())
    }

    fn move_all(&mut self, mesh: &TrackMesh, correction: bool) -> Result<(), TrackError> {
        let t0 = Instant::now();
        let (dt, e) = (self.dt, self.e_wall);
        let corr = &self.corr;
        self.position
            .par_iter_mut()
            .zip(self.velocity.par_iter_mut())
            .zip(self.tet.par_iter_mut())
            .enumerate()
            .with_min_len(2048)
            .try_for_each(|(i, ((x, u), t))| {
                if correction {
                    let mut uc = corr[i];
                    Self::track_with_walls(mesh, x, &mut uc, t, dt, e, i)?;
                    *u += corr[i];
                    Ok(())
                } else {
                    Self::track_with_walls(mesh, x, u, t, dt, e, i)
                }
            })?;
        self.move_time += t0.elapsed();
        Ok(())
    }

    /// One step (see the module documentation).
    pub fn step(&mut self, mesh: &TrackMesh) -> Result<(), TrackError> {
        self.step_index += 1;
        self.move_all(mesh, false)?;
        let gdt = self.g * self.dt;
        self.velocity.par_iter_mut().for_each(|u| *u += gdt);
        let Some(mut m) = self.mppic.take() else {
            return Ok(());
        };
        if self.sort_by_cell && m.acts() {
            self.sort(mesh);
            m.parcels_permuted(self.cells.order());
        }
        let dt = self.dt;
        if m.damping.is_some() {
            m.update_averages(mesh, &self.view());
            let mut corr = std::mem::take(&mut self.corr);
            m.damping_correction(mesh, &self.view(), dt, &mut corr);
            self.corr = corr;
            self.move_all(mesh, true)?;
        }
        if m.packing.is_some() {
            m.update_averages_for_packing(mesh, &self.view());
            let mut corr = std::mem::take(&mut self.corr);
            m.packing_correction(mesh, &self.view(), dt, &mut corr);
            self.corr = corr;
            self.move_all(mesh, true)?;
        }
        if m.isotropy.is_some() {
            m.update_averages(mesh, &self.view());
            let mut vout = std::mem::take(&mut self.vout);
            m.isotropy(
                mesh,
                &self.view(),
                &mut vout,
                dt,
                self.seed,
                self.step_index,
            );
            self.velocity.copy_from_slice(&vout);
            self.vout = vout;
        }
        self.mppic = Some(m);
        Ok(())
    }

    /// Stable counting sort of the parcels by cell (the particle core's, as the engine's
    /// `Parcels::sort_by_cell`).
    fn sort(&mut self, mesh: &TrackMesh) {
        let t0 = Instant::now();
        if !self.cells.sort(&self.tet, mesh.n_cells(), &mut self.start) {
            let order = self.cells.order();
            permute(&mut self.position, order, &mut self.tmp_v3);
            permute(&mut self.velocity, order, &mut self.tmp_v3);
            permute(&mut self.tet, order, &mut self.tmp_tet);
            permute(&mut self.d, order, &mut self.tmp_f);
            permute(&mut self.rho, order, &mut self.tmp_f);
            permute(&mut self.n_particle, order, &mut self.tmp_f);
        }
        self.move_time += t0.elapsed();
    }

    /// Layer-averaged volume fraction of a box mesh with `nz` layers of `nxy` cells (cells
    /// ordered layer by layer, as `hex_box` numbers them).
    pub fn layer_profile(&self, mesh: &TrackMesh, nxy: usize, nz: usize) -> Vec<f64> {
        let mut vol = vec![0.0; nz];
        let mut cellv = vec![0.0; nz];
        for i in 0..self.len() {
            let c = self.tet[i].cell as usize;
            vol[c / nxy] += self.n_particle[i] * super::parcel_volume(self.d[i]);
        }
        for (c, v) in mesh.geom.cell_volumes.iter().enumerate() {
            cellv[c / nxy] += v;
        }
        vol.iter().zip(&cellv).map(|(a, b)| a / b).collect()
    }
}

/// Height where a layer profile (layers of height `dz` from z = 0), read from the top down, first
/// exceeds `threshold` (linear interpolation between layer centres); the tool
/// `tools/sedimentation_mppicfoam.py` uses the same definition.
pub fn front_from_top(profile: &[f64], dz: f64, threshold: f64) -> f64 {
    let nz = profile.len();
    for k in (0..nz).rev() {
        if profile[k] > threshold {
            if k + 1 == nz {
                return nz as f64 * dz;
            }
            let (a0, a1) = (profile[k], profile[k + 1]);
            return (k as f64 + 0.5) * dz + (a0 - threshold) / (a0 - a1) * dz;
        }
    }
    0.0
}

/// Height where a profile, read from the bottom up, first falls below `threshold`.
pub fn front_from_bottom(profile: &[f64], dz: f64, threshold: f64) -> f64 {
    for k in 0..profile.len() {
        if profile[k] < threshold {
            if k == 0 {
                return 0.0;
            }
            let (a0, a1) = (profile[k - 1], profile[k]);
            return (k as f64 - 0.5) * dz + (a0 - threshold) / (a0 - a1) * dz;
        }
    }
    profile.len() as f64 * dz
}
