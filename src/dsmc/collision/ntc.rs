//! Bird's no-time-counter (NTC) selection of collision pairs in one cell, as dsmcFoam v1912's
//! `NoTimeCounter::collide`:
//!
//! - `N_sel = R + 1/2 N (N - 1) (F_N RWF / V) (sigma_T c_r)_max dt`; `floor(N_sel)` candidate pairs,
//!   the fraction `R` carried to the next step;
//! - the first molecule uniform over the cell; its partner uniform over the molecules of the same
//!   octant about the cell centre when that octant holds another one, else over the whole cell
//!   (never the molecule itself);
//! - a pair collides with probability `sigma_T c_r / (sigma_T c_r)_max`, with the maximum of the
//!   start of the step; a larger `sigma_T c_r` raises the cell's stored maximum for the next step.
//!
//! Scratch memory: a thread-local buffer (octant of each molecule and the molecules sorted by
//! octant) that grows to the largest cell a thread has seen and is then reused, so a call does not
//! allocate.

use super::{CellCollisionState, CellParticles, CollisionModel, Molecule};
use crate::dsmc::species::SpeciesTable;
use crate::rng::Rng;
use rand::Rng as _;
use std::cell::RefCell;

#[derive(Default)]
struct Scratch {
    octant: Vec<u8>,
    order: Vec<u32>,
}

/// Up to this many candidates a cell of at most 64 molecules finds partners from bit masks of
/// the octants instead of sorting the molecules by octant.
const SCAN_MAX_CANDIDATES: u64 = 4;

thread_local! {
    static SCRATCH: RefCell<Scratch> = RefCell::new(Scratch::default());
}

/// Two distinct mutable elements of a slice.
#[inline]
fn two_mut<T>(s: &mut [T], i: usize, j: usize) -> (&mut T, &mut T) {
    debug_assert!(i != j);
    if i < j {
        let (a, b) = s.split_at_mut(j);
        (&mut a[i], &mut b[0])
    } else {
        let (a, b) = s.split_at_mut(i);
        (&mut b[0], &mut a[j])
    }
}

/// Two distinct chunks of `stride` elements.
#[inline]
fn two_chunks_mut<T>(s: &mut [T], stride: usize, i: usize, j: usize) -> (&mut [T], &mut [T]) {
    if stride == 0 {
        return (&mut [], &mut []);
    }
    if i < j {
        let (a, b) = s.split_at_mut(j * stride);
        (&mut a[i * stride..(i + 1) * stride], &mut b[..stride])
    } else {
        let (a, b) = s.split_at_mut(i * stride);
        (&mut b[..stride], &mut a[j * stride..(j + 1) * stride])
    }
}

impl CollisionModel {
    /// Collide the molecules of one cell for one step of `dt` seconds. `weight_over_volume` is
    /// `nEquivalentParticles * RWF / V_cell` (1/m^3). Returns the number of accepted collisions.
    ///
    /// A cell whose stored `sigma_tc_r_max` is not positive (a cell never initialised) starts from
    /// the largest `sigma_T c_r` of its neighbouring pairs (i, i+1), so that it can collide at all.
    /// A non-finite candidate count (infinite maximum, weight or time step) collides nothing and
    /// leaves the state as it is, for the engine's watchdog to report.
    pub fn collide_cell(
        &self,
        table: &SpeciesTable,
        cell: CellParticles,
        weight_over_volume: f64,
        dt: f64,
        state: &mut CellCollisionState,
        rng: &mut Rng,
    ) -> u64 {
        self.collide_cell_with(table, cell, weight_over_volume, dt, state, || rng)
    }

    /// [`CollisionModel::collide_cell`] with the cell's stream made by `rng` only when the cell
    /// has a candidate pair (about a third of the cells of a gas at 10 molecules per cell have
    /// none this step, and a keyed stream costs five 64-bit mixes). The draws are the same.
    pub fn collide_cell_with<'r>(
        &self,
        table: &SpeciesTable,
        cell: CellParticles,
        weight_over_volume: f64,
        dt: f64,
        state: &mut CellCollisionState,
        rng: impl FnOnce() -> &'r mut Rng,
    ) -> u64 {
        if self.is_none() {
            return 0;
        }
        let n = cell.velocity.len();
        assert!(
            cell.position.len() == n
                && cell.erot.len() == n
                && cell.species.len() == n
                && cell.vib.len() == n * cell.vib_stride,
            "collide_cell: the particle columns of a cell must have the same length"
        );
        if n < 2 {
            return 0;
        }
        let Some(sel) = self.select(&cell, weight_over_volume, dt, state) else {
            return 0;
        };
        let rng = rng();
        SCRATCH.with(|scratch| {
            let mut scratch = scratch.borrow_mut();
            let oct = Octants::sort(&cell, sel.candidates, &mut scratch);
            let stride = cell.vib_stride;
            let mut accepted = 0u64;
            for _ in 0..sel.candidates {
                let p = rng.gen_range(0..n);
                let q = oct.partner(p, n, rng);
                let (sp, sq) = (cell.species[p] as usize, cell.species[q] as usize);
                let g2 = (cell.velocity[p] - cell.velocity[q]).norm_squared();
                let sig = self.sigma_tc_r(sp, sq, g2);
                if sig > state.sigma_tc_r_max {
                    state.sigma_tc_r_max = sig;
                }
                if sig > rng.gen::<f64>() * sel.sigma_max {
                    let (vp, vq) = two_mut(cell.velocity, p, q);
                    let (ep, eq) = two_mut(cell.erot, p, q);
                    let (ip, iq) = two_chunks_mut(cell.vib, stride, p, q);
                    self.collide_pair(
                        table,
                        Molecule {
                            species: sp,
                            velocity: vp,
                            erot: ep,
                            vib: ip,
                        },
                        Molecule {
                            species: sq,
                            velocity: vq,
                            erot: eq,
                            vib: iq,
                        },
                        rng,
                    );
                    accepted += 1;
                }
            }
            accepted
        })
    }

    /// The candidate pairs of a cell of `n >= 2` molecules this step, and the maximum
    /// `sigma_T c_r` they are accepted against (the state's, first estimated from neighbouring
    /// molecules when it is not positive); the fraction is carried in `state.remainder`. `None`
    /// when there is no candidate.
    #[inline]
    fn select(
        &self,
        cell: &CellParticles,
        weight_over_volume: f64,
        dt: f64,
        state: &mut CellCollisionState,
    ) -> Option<Selection> {
        let n = cell.velocity.len();
        if state.sigma_tc_r_max.is_nan() || state.sigma_tc_r_max <= 0.0 {
            let mut m = 0.0f64;
            for i in 0..n - 1 {
                let g2 = (cell.velocity[i] - cell.velocity[i + 1]).norm_squared();
                m = m.max(self.sigma_tc_r(
                    cell.species[i] as usize,
                    cell.species[i + 1] as usize,
                    g2,
                ));
            }
            state.sigma_tc_r_max = m;
            if m.is_nan() || m <= 0.0 {
                return None;
            }
        }
        let sigma_max = state.sigma_tc_r_max;
        let nf = n as f64;
        let selected =
            state.remainder + 0.5 * nf * (nf - 1.0) * weight_over_volume * sigma_max * dt;
        if !selected.is_finite() {
            // An infinite maximum or weight: nothing sensible to do here; the engine's watchdog
            // sees the non-finite `sigma_tc_r_max` in the state.
            return None;
        }
        // selected >= 0: truncation is floor (and needs no libm call without SSE4.1).
        let candidates = selected as u64;
        state.remainder = selected - candidates as f64;
        (candidates > 0).then_some(Selection {
            candidates,
            sigma_max,
        })
    }
}

/// The candidate pairs of a cell and the maximum `sigma_T c_r` of their acceptance.
struct Selection {
    candidates: u64,
    sigma_max: f64,
}

/// The molecules of a cell by octant about the cell centre (dsmcFoam: pos0(x) + 2 pos0(y) +
/// 4 pos0(z)). A partner is the `r`-th molecule of its octant in index order: for a cell of up
/// to 64 molecules with a few candidates (the typical cell) found from a bit mask of each
/// octant's molecules, else from the molecules sorted by octant (counting sort). Both give the
/// same molecule.
struct Octants<'s> {
    octant: &'s [u8],
    order: &'s [u32],
    /// The first molecule of each octant in `order` (and the end).
    start: [u32; 9],
    /// The molecules of each octant (read only when the cell has at most 64).
    masks: [u64; 8],
    sorted: bool,
}

impl<'s> Octants<'s> {
    /// The octants of the molecules of `cell`, in `scratch`.
    #[inline]
    fn sort(cell: &CellParticles, candidates: u64, scratch: &'s mut Scratch) -> Octants<'s> {
        let n = cell.velocity.len();
        let Scratch { octant, order } = scratch;
        octant.clear();
        let mut start = [0u32; 9];
        let mut masks = [0u64; 8];
        for (i, x) in cell.position.iter().enumerate() {
            let r = x - cell.cell_centre;
            let o = (r.x >= 0.0) as u8 + 2 * (r.y >= 0.0) as u8 + 4 * (r.z >= 0.0) as u8;
            octant.push(o);
            start[o as usize + 1] += 1;
            // (Only read when n <= 64.)
            masks[o as usize] |= 1u64 << (i & 63);
        }
        for k in 0..8 {
            start[k + 1] += start[k];
        }
        let sorted = candidates > SCAN_MAX_CANDIDATES || n > 64;
        if sorted {
            order.clear();
            order.resize(n, 0);
            let mut fill = start;
            for (i, &o) in octant.iter().enumerate() {
                order[fill[o as usize] as usize] = i as u32;
                fill[o as usize] += 1;
            }
        }
        Octants {
            octant,
            order,
            start,
            masks,
            sorted,
        }
    }

    /// The `r`-th molecule (0-based, index order) of octant `o`.
    #[inline]
    fn member(&self, o: u8, r: usize) -> usize {
        if self.sorted {
            self.order[self.start[o as usize] as usize + r] as usize
        } else {
            let mut m = self.masks[o as usize];
            for _ in 0..r {
                m &= m - 1;
            }
            m.trailing_zeros() as usize
        }
    }

    /// The partner of molecule `p` of the `n`: uniform over the other molecules of its octant
    /// when it has one, else over the whole cell.
    #[inline]
    fn partner(&self, p: usize, n: usize, rng: &mut Rng) -> usize {
        let o = self.octant[p];
        let (lo, hi) = (
            self.start[o as usize] as usize,
            self.start[o as usize + 1] as usize,
        );
        if hi - lo > 1 {
            loop {
                let q = self.member(o, rng.gen_range(lo..hi) - lo);
                if q != p {
                    break q;
                }
            }
        } else {
            loop {
                let q = rng.gen_range(0..n);
                if q != p {
                    break q;
                }
            }
        }
    }
}
