//! The one stable counting sort by cell and the one permutation of a column.
//!
//! [`CellSort::sort`] computes where each cell's particles begin and the order (`order[k]` =
//! the old index of the particle that goes to slot `k`), dropping the particles marked
//! [`GONE`]; [`permute`] applies that order to one column through a scratch buffer. The gas
//! (src/dsmc/particles.rs, which gathers its narrow columns through one pool to save memory),
//! the parcels (src/solid/parcels.rs), the MPPIC column (src/solid/mppic/column.rs) and the
//! stochastic isotropy (src/solid/mppic/isotropy/stochastic.rs) all sort with it.
//!
//! The permutation of a stable sort is unique, so the result depends only on the particle
//! order before the call, never on the chunks or the threads.

use super::sync::DisjointWrites;
use crate::mesh::locate::Tet;
use rayon::prelude::*;

/// Marks a particle that left the domain (its `tet.cell`): the sort drops it.
pub const GONE: u32 = u32::MAX;

/// Below this many particles the sort's passes and a permutation run on the calling thread: a
/// parallel pass over a small cloud costs more in fork-join latency (a stolen chunk waits for
/// its thread to be scheduled, milliseconds on a loaded machine) than the work itself (~0.1 ms
/// per 64k x 24 B).
pub const PAR_MIN: usize = 1 << 16;

/// The most chunks the counting passes of the sort are split into (each holds one count per
/// cell).
const MAX_SORT_CHUNKS: usize = 16;

/// Cells per block of the parallel prefix pass of the sort.
const PREFIX_BLOCK: usize = 4096;

/// The reusable buffers of the sort and its result, the order (4 B per particle and one count
/// per cell and chunk, kept between steps; the buffers only grow).
#[derive(Clone, Debug, Default)]
pub struct CellSort {
    order: Vec<u32>,
    counts: Vec<u32>,
    kept: usize,
}

impl CellSort {
    /// The order of the last sort: `order()[k]` is the old index of the particle now at `k`
    /// (one entry per kept particle).
    pub fn order(&self) -> &[u32] {
        &self.order[..self.kept]
    }

    /// Sort the particles of cells `tet[i].cell` (those marked [`GONE`] dropped) by cell,
    /// keeping the order within a cell (stable): [`CellSort::order`] receives the order and
    /// `cell_start` (length n_cells + 1) where each cell's particles begin. Returns whether the
    /// order is the identity with nothing dropped (the columns need no permutation).
    ///
    /// A stable counting sort, its passes parallel over `K` contiguous chunks of the particles
    /// (`K` = 1 below [`PAR_MIN`]): each chunk counts its particles per cell; cell `c`'s slots
    /// start, for chunk `k`, after the cell's particles of chunks `0..k` (a prefix pass over
    /// `K x n_cells` counts, parallel over blocks of cells); each chunk then writes the
    /// destination of its particles. The permutation of a stable sort is unique, so it does
    /// not depend on `K` (nor on the threads).
    pub fn sort(&mut self, tet: &[Tet], n_cells: usize, cell_start: &mut Vec<u32>) -> bool {
        let n = tet.len();
        let k_chunks = if n < PAR_MIN {
            1
        } else {
            rayon::current_num_threads().clamp(1, MAX_SORT_CHUNKS)
        };
        let chunk = n.div_ceil(k_chunks).max(1);
        // The counts only grow (each chunk zeroes its own in the parallel pass): no serial fill.
        let n_counts = k_chunks * n_cells;
        if self.counts.len() < n_counts {
            self.counts.resize(n_counts, 0);
        }
        let counts = &mut self.counts[..n_counts];
        let count = |(k, cnt): (usize, &mut [u32])| {
            cnt.fill(0);
            for t in &tet[(k * chunk).min(n)..((k + 1) * chunk).min(n)] {
                if t.cell != GONE {
                    cnt[t.cell as usize] += 1;
                }
            }
        };
        if k_chunks == 1 {
            count((0, &mut counts[..]));
        } else {
            counts
                .par_chunks_mut(n_cells.max(1))
                .enumerate()
                .for_each(count);
        }
        // counts[k][c] becomes the first slot of chunk k's particles of cell c.
        cell_start.resize(n_cells + 1, 0);
        let kept = if k_chunks == 1 {
            // SAFETY: `counts` holds `n_cells` values (one chunk), used by this thread only.
            unsafe {
                prefix_cells(
                    counts.as_mut_ptr(),
                    1,
                    n_cells,
                    0,
                    &mut cell_start[..n_cells],
                    0,
                )
            }
        } else {
            prefix_parallel(counts, k_chunks, n_cells, cell_start)
        };
        cell_start[n_cells] = kept;
        let kept = kept as usize;
        self.kept = kept;
        // order[k] = old index of the particle that goes to k. The buffer only grows: every
        // slot below `kept` is written by the scatter, so it needs no fill.
        if self.order.len() < kept {
            self.order.resize(kept, 0);
        }
        let dst = DisjointWrites::new(&mut self.order[..kept]);
        let scatter = |(k, slot): (usize, &mut [u32])| -> bool {
            let dst = &dst;
            let i0 = (k * chunk).min(n);
            let i1 = ((k + 1) * chunk).min(n);
            let mut identity = true;
            for (i, t) in tet[i0..i1].iter().enumerate() {
                if t.cell != GONE {
                    let j = &mut slot[t.cell as usize];
                    identity &= *j as usize == i0 + i;
                    // SAFETY (DisjointWrites' contract): the slots of all chunks are disjoint
                    // and below `kept` (each is the destination of exactly one kept particle: a
                    // counting sort), `order` is not touched otherwise during the pass, and no
                    // slot is read.
                    unsafe { *dst.get().add(*j as usize) = (i0 + i) as u32 };
                    *j += 1;
                } else {
                    identity = false;
                }
            }
            identity
        };
        let identity = if k_chunks == 1 {
            scatter((0, &mut counts[..]))
        } else {
            counts
                .par_chunks_mut(n_cells.max(1))
                .enumerate()
                .map(scatter)
                .reduce(|| true, |a, b| a & b)
        };
        identity && kept == n
    }
}

/// The serial prefix pass of the sort over cells `c0..c0 + starts.len()`: `starts[c - c0]` is
/// cell `c`'s first slot, counting from `first`; each `counts[k * n_cells + c]` (k <
/// `k_chunks`) is replaced by the first slot of chunk k's particles of cell c. Returns the slot
/// after the last of these cells.
///
/// # Safety
/// `counts` points to `k_chunks * n_cells` values, and no other thread touches those of these
/// cells during the call.
unsafe fn prefix_cells(
    counts: *mut u32,
    k_chunks: usize,
    n_cells: usize,
    c0: usize,
    starts: &mut [u32],
    first: u32,
) -> u32 {
    let mut next = first;
    for (j, st) in starts.iter_mut().enumerate() {
        *st = next;
        for k in 0..k_chunks {
            // SAFETY: inside the array (c0 + j < n_cells, k < k_chunks), by the contract.
            let v = unsafe { &mut *counts.add(k * n_cells + c0 + j) };
            let m = *v;
            *v = next;
            next += m;
        }
    }
    next
}

/// [`prefix_cells`] over all cells in parallel blocks of [`PREFIX_BLOCK`] cells: each block's
/// total (parallel), the blocks' first slots (serial, one value per block), then each block's
/// own pass (parallel). Integer sums: the same slots as the serial pass. Returns the total.
fn prefix_parallel(
    counts: &mut [u32],
    k_chunks: usize,
    n_cells: usize,
    cell_start: &mut [u32],
) -> u32 {
    let n_blocks = n_cells.div_ceil(PREFIX_BLOCK);
    let totals: Vec<u32> = {
        let counts = &*counts;
        (0..n_blocks)
            .into_par_iter()
            .map(|b| {
                let (c0, c1) = (b * PREFIX_BLOCK, ((b + 1) * PREFIX_BLOCK).min(n_cells));
                (0..k_chunks)
                    .map(|k| {
                        counts[k * n_cells + c0..k * n_cells + c1]
                            .iter()
                            .sum::<u32>()
                    })
                    .sum()
            })
            .collect()
    };
    let mut firsts = Vec::with_capacity(n_blocks);
    let mut next = 0u32;
    for t in &totals {
        firsts.push(next);
        next += t;
    }
    let cp = DisjointWrites::new(counts);
    cell_start[..n_cells]
        .par_chunks_mut(PREFIX_BLOCK)
        .zip(firsts.par_iter())
        .enumerate()
        .for_each(|(b, (starts, &first))| {
            let cp = &cp;
            // SAFETY (DisjointWrites' contract, and prefix_cells'): block b reads and writes
            // only the counts of its own cells (`k * n_cells + c` for c in its range), disjoint
            // from every other block's; `counts` is borrowed by nothing else during the pass.
            unsafe { prefix_cells(cp.get(), k_chunks, n_cells, b * PREFIX_BLOCK, starts, first) };
        });
    next
}

/// Apply the order of a sort to a column: `col[k] = old col[order[k]]` (the column takes the
/// length of `order`), gathered into `tmp`, which then holds the old column (its buffer is
/// reused by the next permutation). Parallel from [`PAR_MIN`] particles on.
pub fn permute<T: Copy + Send + Sync>(col: &mut Vec<T>, order: &[u32], tmp: &mut Vec<T>) {
    let old = &col[..];
    tmp.clear();
    if order.len() < PAR_MIN {
        tmp.extend(order.iter().map(|&i| old[i as usize]));
    } else {
        tmp.par_extend(
            order
                .par_iter()
                .with_min_len(8192)
                .map(|&i| old[i as usize]),
        );
    }
    std::mem::swap(col, tmp);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tet(cell: u32) -> Tet {
        Tet {
            cell,
            face: 0,
            pt: 0,
        }
    }

    #[test]
    fn stable_order_and_cell_starts() {
        let tets: Vec<Tet> = [2u32, 0, GONE, 2, 1, 0].into_iter().map(tet).collect();
        let (mut s, mut cs) = (CellSort::default(), Vec::new());
        assert!(!s.sort(&tets, 3, &mut cs));
        assert_eq!(cs, vec![0, 2, 3, 5]);
        assert_eq!(s.order(), &[1, 5, 4, 0, 3]);
        let mut col = vec![10, 11, 12, 13, 14, 15];
        permute(&mut col, s.order(), &mut Vec::new());
        assert_eq!(col, vec![11, 15, 14, 10, 13]);
        let sorted: Vec<Tet> = [0u32, 0, 1, 2].into_iter().map(tet).collect();
        assert!(s.sort(&sorted, 3, &mut cs));
    }
}
