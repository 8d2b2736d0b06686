//! The solid parcels, column-wise (struct of arrays).
#![allow(clippy::needless_range_loop)]

use crate::foam::mesh_io::Vec3;
use crate::mesh::locate::Tet;
use crate::particles::sort::{permute, CellSort};

/// Parcels: one entry per parcel in every column.
#[derive(Clone, Debug, Default)]
pub struct Parcels {
    pub position: Vec<Vec3>,
    pub velocity: Vec<Vec3>,
    pub tet: Vec<Tet>,
    /// Grain diameter, m.
    pub d: Vec<f64>,
    /// Grain density, kg/m3.
    pub rho: Vec<f64>,
    /// Grain temperature, K (0 when the cloud has no T0: not evolved, not written).
    pub temperature: Vec<f64>,
    /// Grain specific heat, J/(kg K).
    pub cp: Vec<f64>,
    /// Real grains per parcel.
    pub n_particle: Vec<f64>,
    /// Time since injection, s.
    pub age: Vec<f64>,
    /// False once stuck to a wall (OpenFOAM's `active`).
    pub active: Vec<bool>,
    /// Unique parcel label (OpenFOAM's `origId`).
    pub orig_id: Vec<i64>,
    /// Index of the injector that made the parcel (written as `typeId`).
    pub type_id: Vec<i64>,
}

/// A parcel's values, for pushing.
#[derive(Clone, Copy, Debug)]
pub struct Parcel {
    pub position: Vec3,
    pub velocity: Vec3,
    pub tet: Tet,
    pub d: f64,
    pub rho: f64,
    pub temperature: f64,
    pub cp: f64,
    pub n_particle: f64,
    pub age: f64,
    pub active: bool,
    pub orig_id: i64,
    pub type_id: i64,
}

/// Reused buffers for sorting and permuting the columns (no allocation per step once grown).
#[derive(Default, Debug, Clone)]
pub struct Scratch {
    pub v3: Vec<Vec3>,
    pub tet: Vec<Tet>,
    pub f: Vec<f64>,
    pub b: Vec<bool>,
    pub i: Vec<i64>,
    /// The order of the last sort ([`CellSort::order`]).
    pub cells: CellSort,
    /// Cell offsets after sorting: parcels of cell c are `cell_start[c]..cell_start[c+1]`.
    pub cell_start: Vec<u32>,
}

impl Parcels {
    pub fn len(&self) -> usize {
        self.position.len()
    }
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    pub fn push(&mut self, p: Parcel) {
        self.position.push(p.position);
        self.velocity.push(p.velocity);
        self.tet.push(p.tet);
        self.d.push(p.d);
        self.rho.push(p.rho);
        self.temperature.push(p.temperature);
        self.cp.push(p.cp);
        self.n_particle.push(p.n_particle);
        self.age.push(p.age);
        self.active.push(p.active);
        self.orig_id.push(p.orig_id);
        self.type_id.push(p.type_id);
    }

    /// The watchdog's check (issue 7): the first parcel whose velocity or temperature is NaN or
    /// infinite, as (message naming the parcel and its cell, likely cause).
    pub fn first_non_finite(&self) -> Option<(String, &'static str)> {
        let bad_u = self
            .velocity
            .iter()
            .position(|u| !u.iter().all(|c| c.is_finite()));
        let bad_t = self.temperature.iter().position(|t| !t.is_finite());
        let i = match (bad_u, bad_t) {
            (Some(a), Some(b)) => a.min(b),
            (a, b) => a.or(b)?,
        };
        let (u, t) = (self.velocity[i], self.temperature[i]);
        let what = if bad_u == Some(i) {
            "velocity"
        } else {
            "temperature"
        };
        Some((
            format!(
                "parcel {i} (origId {}) in cell {} has a non-finite {what}: velocity ({} {} {}) \
                 m/s, temperature {t} K",
                self.orig_id[i], self.tet[i].cell, u.x, u.y, u.z
            ),
            if what == "velocity" {
                "a force or MPPIC correction too large for the time step"
            } else {
                "a heat input out of all proportion to the grain's heat capacity (Cp0, rho0, \
                 the diameter, T0) or to the time step"
            },
        ))
    }

    /// Mass of one grain of parcel i.
    #[inline]
    pub fn grain_mass(&self, i: usize) -> f64 {
        self.rho[i] * std::f64::consts::PI * self.d[i].powi(3) / 6.0
    }

    /// Keep the parcels whose `keep` flag is set, in order (in place).
    pub fn retain(&mut self, keep: &[bool]) {
        let n = self.len();
        assert_eq!(keep.len(), n);
        let mut j = 0;
        for i in 0..n {
            if keep[i] {
                if i != j {
                    self.position[j] = self.position[i];
                    self.velocity[j] = self.velocity[i];
                    self.tet[j] = self.tet[i];
                    self.d[j] = self.d[i];
                    self.rho[j] = self.rho[i];
                    self.temperature[j] = self.temperature[i];
                    self.cp[j] = self.cp[i];
                    self.n_particle[j] = self.n_particle[i];
                    self.age[j] = self.age[i];
                    self.active[j] = self.active[i];
                    self.orig_id[j] = self.orig_id[i];
                    self.type_id[j] = self.type_id[i];
                }
                j += 1;
            }
        }
        self.truncate(j);
    }

    fn truncate(&mut self, n: usize) {
        self.position.truncate(n);
        self.velocity.truncate(n);
        self.tet.truncate(n);
        self.d.truncate(n);
        self.rho.truncate(n);
        self.temperature.truncate(n);
        self.cp.truncate(n);
        self.n_particle.truncate(n);
        self.age.truncate(n);
        self.active.truncate(n);
        self.orig_id.truncate(n);
        self.type_id.truncate(n);
    }

    /// Sort the parcels by cell (the particle core's stable counting sort: the order within a
    /// cell is kept, so the result does not depend on threads), filling `s.cell_start` and
    /// `s.cells` (the order, for what is kept per parcel elsewhere).
    pub fn sort_by_cell(&mut self, n_cells: usize, s: &mut Scratch) {
        if s.cells.sort(&self.tet, n_cells, &mut s.cell_start) {
            return;
        }
        let order = s.cells.order();
        permute(&mut self.position, order, &mut s.v3);
        permute(&mut self.velocity, order, &mut s.v3);
        permute(&mut self.tet, order, &mut s.tet);
        permute(&mut self.d, order, &mut s.f);
        permute(&mut self.rho, order, &mut s.f);
        permute(&mut self.temperature, order, &mut s.f);
        permute(&mut self.cp, order, &mut s.f);
        permute(&mut self.n_particle, order, &mut s.f);
        permute(&mut self.age, order, &mut s.f);
        permute(&mut self.active, order, &mut s.b);
        permute(&mut self.orig_id, order, &mut s.i);
        permute(&mut self.type_id, order, &mut s.i);
    }
}
