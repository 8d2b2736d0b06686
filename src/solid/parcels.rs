//! The solid parcels, column-wise (struct of arrays, declared with the particle core's
//! [`columns!`]).

use crate::foam::mesh_io::Vec3;
use crate::mesh::locate::Tet;
use crate::particles::columns::columns;
use crate::particles::sort::CellSort;

columns! {
    /// Parcels: one entry per parcel in every column.
    #[derive(Clone, Debug, Default)]
    pub struct Parcels / Parcel / Buffers {
        pub position: Vec3 => v3,
        pub velocity: Vec3 => v3,
        pub tet: Tet => tet,
        /// Grain diameter, m.
        pub d: f64 => f,
        /// Grain density, kg/m3.
        pub rho: f64 => f,
        /// Grain temperature, K (0 when the cloud has no T0: not evolved, not written).
        pub temperature: f64 => f,
        /// Grain specific heat, J/(kg K).
        pub cp: f64 => f,
        /// Real grains per parcel.
        pub n_particle: f64 => f,
        /// Time since injection, s.
        pub age: f64 => f,
        /// False once stuck to a wall (OpenFOAM's `active`).
        pub active: bool => b,
        /// Unique parcel label (OpenFOAM's `origId`).
        pub orig_id: i64 => i,
        /// Index of the injector that made the parcel (written as `typeId`).
        pub type_id: i64 => i,
    }
}

/// The buffers the columns are permuted through (one per column type).
#[derive(Default, Debug, Clone)]
pub struct Buffers {
    pub v3: Vec<Vec3>,
    pub tet: Vec<Tet>,
    pub f: Vec<f64>,
    pub b: Vec<bool>,
    pub i: Vec<i64>,
}

/// Reused buffers for sorting and permuting the columns (no allocation per step once grown).
#[derive(Default, Debug, Clone)]
pub struct Scratch {
    pub buffers: Buffers,
    /// The order of the last sort ([`CellSort::order`]).
    pub cells: CellSort,
    /// Cell offsets after sorting: parcels of cell c are `cell_start[c]..cell_start[c+1]`.
    pub cell_start: Vec<u32>,
}

impl Parcels {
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
        let (what, cause) = if bad_u == Some(i) {
            (
                "velocity",
                "a force or MPPIC correction too large for the time step",
            )
        } else {
            (
                "temperature",
                "a heat input out of all proportion to the grain's heat capacity (Cp0, rho0, \
                 the diameter, T0) or to the time step",
            )
        };
        Some((
            format!(
                "parcel {i} (origId {}) in cell {} has a non-finite {what}: velocity ({} {} {}) \
                 m/s, temperature {t} K",
                self.orig_id[i], self.tet[i].cell, u.x, u.y, u.z
            ),
            cause,
        ))
    }

    /// Mass of one grain of parcel i.
    #[inline]
    pub fn grain_mass(&self, i: usize) -> f64 {
        self.rho[i] * std::f64::consts::PI * self.d[i].powi(3) / 6.0
    }

    /// Sort the parcels by cell (the particle core's stable counting sort: the order within a
    /// cell is kept, so the result does not depend on threads), filling `s.cell_start` and
    /// `s.cells` (the order, for what is kept per parcel elsewhere).
    pub fn sort_by_cell(&mut self, n_cells: usize, s: &mut Scratch) {
        if s.cells.sort(&self.tet, n_cells, &mut s.cell_start) {
            return;
        }
        self.permute(s.cells.order(), &mut s.buffers);
    }
}
