//! Averaging methods: how parcel values become mesh fields and how those fields are read back at
//! a parcel (`solution { averagingMethod basic | dual; }`, OpenFOAM's `AveragingMethods`).
//!
//! A field lives on "slots": the cells for `basic`; the cells followed by the mesh points for
//! `dual`. Each slot has a measure (a volume) such that the sum over slots of measure x value is
//! the integral of the field; the deposit of a parcel is split over the slots of its tet with
//! weights that sum to one, so the integral of an averaged field is exactly the sum of the parcel
//! values (mass is conserved exactly, up to round-off).
//!
//! Every parcel's weights are computed once per averaging update ([`Stencil`]), then the deposits
//! and interpolations of all fields reuse them. Deposits run serially in parcel order (a fixed
//! order of sums: the same result for any number of threads); per-parcel work runs in parallel.

pub mod basic;
pub mod dual;

use crate::config::cloud::mppic::AveragingMethod;
use crate::config::Keyword as _;
use crate::foam::mesh_io::Vec3;
use crate::mesh::locate::Tet;
use crate::mesh::track::TrackMesh;

/// OpenFOAM's `SMALL` (double precision).
pub const SMALL: f64 = 1.0e-15;

/// Where a parcel's deposit goes and with which weights (barycentric in its tet for `dual`):
/// 64 bytes, one cache line (the passes over the parcels stream the stencils).
///
/// Dual, a face of at most 4 points (every face of a hex mesh): `pts` are the face's points in
/// its order (a triangle padded with its first point at zero weight) and `w` the weights of the
/// cell and of those points (the face-centre share plus the edge weight), so a deposit or a read
/// touches the cell and 4 points only. A face of more points: `pts` = (face, a, b,
/// [`Stencil::LONG_FACE`]) and `w` = the barycentric weights (cell centre, face centre, a, b, 0),
/// the face-centre weight shared through the face's point list. The weights sum to 1.
/// Basic: the cell, weight 1.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(64))]
pub struct Stencil {
    pub cell: u32,
    /// Dual: the tet's index in the precomputed tables (inverse, face and edge points).
    pub tet: u32,
    pub pts: [u32; 4],
    pub w: [f64; 5],
}

impl Stencil {
    /// The marker in `pts[3]` of a stencil on a face of more than 4 points (no point index).
    pub const LONG_FACE: u32 = u32::MAX;

    /// Whether the face has more than 4 points (`pts` = face, a, b, marker).
    #[inline]
    pub fn long_face(&self) -> bool {
        self.pts[3] == Self::LONG_FACE
    }
}

/// The averaging method of a cloud (a closed set).
#[derive(Clone, Debug)]
pub enum Averaging {
    Basic(basic::Basic),
    Dual(dual::Dual),
}

impl Averaging {
    /// The method's tables on the mesh.
    pub fn new(method: AveragingMethod, mesh: &TrackMesh) -> Averaging {
        match method {
            AveragingMethod::Basic => Averaging::Basic(basic::Basic::new(mesh)),
            AveragingMethod::Dual => Averaging::Dual(dual::Dual::new(mesh)),
        }
    }

    pub fn method(&self) -> AveragingMethod {
        match self {
            Averaging::Basic(_) => AveragingMethod::Basic,
            Averaging::Dual(_) => AveragingMethod::Dual,
        }
    }

    pub fn name(&self) -> &'static str {
        self.method().keyword()
    }

    /// Number of slots of a field.
    pub fn n_slots(&self) -> usize {
        match self {
            Averaging::Basic(b) => b.inv_measure.len(),
            Averaging::Dual(d) => d.inv_measure.len(),
        }
    }

    /// Slot measures (volumes, m^3).
    pub fn measure(&self) -> &[f64] {
        match self {
            Averaging::Basic(b) => &b.measure,
            Averaging::Dual(d) => &d.measure,
        }
    }

    /// 1 / measure of every slot.
    pub fn inv_measure(&self) -> &[f64] {
        match self {
            Averaging::Basic(b) => &b.inv_measure,
            Averaging::Dual(d) => &d.inv_measure,
        }
    }

    /// The weights of a parcel at `x` in tet `tet`.
    #[inline]
    pub fn stencil(&self, mesh: &TrackMesh, x: &Vec3, tet: &Tet) -> Stencil {
        match self {
            Averaging::Basic(_) => Stencil {
                cell: tet.cell,
                tet: 0,
                pts: [0; 4],
                w: [1.0, 0.0, 0.0, 0.0, 0.0],
            },
            Averaging::Dual(d) => d.stencil(mesh, x, tet),
        }
    }

    /// [`Averaging::stencil`] with the parcel's tet of the previous update as a hint (the same
    /// stencil, found faster when the parcel is well inside that tet; see `Dual::stencil_hint`).
    #[inline]
    pub fn stencil_hint(&self, mesh: &TrackMesh, x: &Vec3, tet: &Tet, hint: u32) -> Stencil {
        match self {
            Averaging::Dual(d) => d.stencil_hint(mesh, x, tet, hint),
            Averaging::Basic(_) => self.stencil(mesh, x, tet),
        }
    }

    /// Ask the cache for what [`Averaging::stencil_hint`] reads first with hint `hint`, or a
    /// gradient at a stencil of tet `hint` (the tet's inverse; a hint; nothing for `basic`).
    #[inline(always)]
    pub fn prefetch_hint(&self, hint: u32) {
        if let Averaging::Dual(d) = self {
            d.prefetch_tet(hint);
        }
    }

    /// Add `v` (K components) with the parcel's weights into `data` (raw sums, not yet divided).
    #[inline(always)]
    pub fn scatter<const K: usize>(
        &self,
        mesh: &TrackMesh,
        s: &Stencil,
        v: [f64; K],
        data: &mut [[f64; K]],
    ) {
        match self {
            Averaging::Basic(_) => {
                let d = &mut data[s.cell as usize];
                for k in 0..K {
                    d[k] += v[k];
                }
            }
            Averaging::Dual(dl) => dl.scatter(mesh, s, v, data),
        }
    }

    /// The field's value at the parcel.
    #[inline(always)]
    pub fn gather<const K: usize>(
        &self,
        mesh: &TrackMesh,
        s: &Stencil,
        data: &[[f64; K]],
    ) -> [f64; K] {
        match self {
            Averaging::Basic(_) => data[s.cell as usize],
            Averaging::Dual(dl) => dl.gather(mesh, s, data),
        }
    }

    /// Gradient of scalar component `k` of `data` at the parcel at `x`. For `basic` it is the cell's
    /// Gauss gradient, which [`Averaging::cell_gradients`] must have filled into `cell_grad`.
    #[inline]
    pub fn grad<const K: usize>(
        &self,
        mesh: &TrackMesh,
        s: &Stencil,
        data: &[[f64; K]],
        k: usize,
        cell_grad: &[Vec3],
    ) -> Vec3 {
        match self {
            Averaging::Basic(_) => cell_grad[s.cell as usize],
            Averaging::Dual(dl) => dl.grad(mesh, s, data, k),
        }
    }

    /// For `basic`: the Gauss gradient (linear face interpolation, zero-gradient boundaries) of
    /// component `k` of `data` into `out` (resized to the number of cells). Nothing for `dual`.
    pub fn cell_gradients<const K: usize>(
        &self,
        mesh: &TrackMesh,
        data: &[[f64; K]],
        k: usize,
        out: &mut Vec<Vec3>,
    ) {
        if let Averaging::Basic(b) = self {
            b.gauss_grad(mesh, data, k, out);
        }
    }

    /// Divide raw sums by the slot measures (OpenFOAM's `average()`).
    pub fn average<const K: usize>(&self, data: &mut [[f64; K]]) {
        for (d, im) in data.iter_mut().zip(self.inv_measure()) {
            for x in d.iter_mut() {
                *x *= im;
            }
        }
    }
}

/// Divide every component by `max(weight, SMALL)` (OpenFOAM's `average(weight)`, the weight an
/// already averaged field).
pub fn divide_by<const K: usize>(data: &mut [[f64; K]], weight: &[f64]) {
    for (d, w) in data.iter_mut().zip(weight) {
        let iw = 1.0 / w.max(SMALL);
        for x in d.iter_mut() {
            *x *= iw;
        }
    }
}

/// Zero a field of `n` slots, reusing its allocation.
pub fn reset<const K: usize>(data: &mut Vec<[f64; K]>, n: usize) {
    data.clear();
    data.resize(n, [0.0; K]);
}
