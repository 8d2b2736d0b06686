//! Gas simulators stored column-wise, and their sort by cell.
//!
//! Per particle: position (24 B), velocity (24 B), tet (12 B), species (2 B), rotational energy
//! (8 B) and `vib_stride` vibrational levels (2 B each): 70 B for a species without vibration.
//! The order comes from the particle core's counting sort ([`crate::particles::sort`]); the
//! columns are gathered one at a time through one reusable pool of 24 B per particle, so the
//! sort adds 28 B per particle (4 B of destination index and the pool), kept between steps.

use crate::foam::mesh_io::Vec3;
use crate::mesh::locate::Tet;
pub use crate::particles::sort::GONE;
use crate::particles::sort::{permute, CellSort, PAR_MIN};
use rayon::prelude::*;

#[derive(Clone, Debug, Default)]
pub struct Particles {
    pub position: Vec<Vec3>,
    pub velocity: Vec<Vec3>,
    pub tet: Vec<Tet>,
    pub species: Vec<u16>,
    pub erot: Vec<f64>,
    /// `vib_stride` levels per particle.
    pub vib: Vec<u16>,
    pub vib_stride: usize,
}

/// Reusable buffers of the sort: the destination order (4 B per particle) and one pool of 24 B
/// per particle that every column is gathered through (the two 24 B columns by swapping, the
/// narrower ones by gathering into the pool viewed as that column's type and copying back), so
/// the sort keeps 28 B per particle between steps (more only for species with more than 12
/// vibrational modes, whose levels need more than 24 B).
#[derive(Default, Debug)]
pub struct SortScratch {
    /// The order (the particle core's counting sort).
    cells: CellSort,
    pool: Vec<Vec3>,
    /// Addresses of the column and pool buffers this sort allocated with the huge-page advice
    /// ([`fresh_huge`]); a large buffer not in the list is moved into such one by the sort.
    advised: Vec<usize>,
}

impl Particles {
    pub fn new(vib_stride: usize) -> Self {
        Particles {
            vib_stride,
            ..Default::default()
        }
    }
    pub fn len(&self) -> usize {
        self.position.len()
    }
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }
    pub fn reserve(&mut self, n: usize) {
        self.position.reserve(n);
        self.velocity.reserve(n);
        self.tet.reserve(n);
        self.species.reserve(n);
        self.erot.reserve(n);
        self.vib.reserve(n * self.vib_stride);
    }
    pub fn push(&mut self, x: Vec3, u: Vec3, tet: Tet, species: u16, erot: f64, vib: &[u16]) {
        self.position.push(x);
        self.velocity.push(u);
        self.tet.push(tet);
        self.species.push(species);
        self.erot.push(erot);
        debug_assert_eq!(vib.len(), self.vib_stride);
        self.vib.extend_from_slice(vib);
    }
    /// Append all particles of `o` (same stride).
    pub fn append(&mut self, o: &Particles) {
        self.position.extend_from_slice(&o.position);
        self.velocity.extend_from_slice(&o.velocity);
        self.tet.extend_from_slice(&o.tet);
        self.species.extend_from_slice(&o.species);
        self.erot.extend_from_slice(&o.erot);
        self.vib.extend_from_slice(&o.vib);
    }
    pub fn clear(&mut self) {
        self.position.clear();
        self.velocity.clear();
        self.tet.clear();
        self.species.clear();
        self.erot.clear();
        self.vib.clear();
    }

    /// Drop the particles marked [`GONE`] and sort the rest by cell, keeping the order within a
    /// cell (stable); `cell_start` (length n_cells + 1) receives where each cell's particles begin.
    /// The result depends only on the particle order before the call, never on threads
    /// ([`CellSort::sort`]).
    pub fn sort_by_cell(&mut self, n_cells: usize, cell_start: &mut Vec<u32>, s: &mut SortScratch) {
        let n = self.len();
        if s.cells.sort(&self.tet, n_cells, cell_start) {
            return;
        }
        let order = s.cells.order();
        // The two 24 B columns by swapping with the pool.
        ensure_huge_pool(&mut s.pool, n, &mut s.advised);
        permute(&mut self.position, order, &mut s.pool);
        ensure_huge_pool(&mut s.pool, n, &mut s.advised);
        permute(&mut self.velocity, order, &mut s.pool);
        gather_narrow(self, order, &mut s.pool, &mut s.advised);
        let now = [
            self.position.as_ptr() as usize,
            self.velocity.as_ptr() as usize,
            self.tet.as_ptr() as usize,
            self.species.as_ptr() as usize,
            self.erot.as_ptr() as usize,
            self.vib.as_ptr() as usize,
            s.pool.as_ptr() as usize,
        ];
        s.advised.retain(|a| now.contains(a));
    }

    /// Bytes per particle of the stored state (without the sort scratch).
    pub fn bytes_per_particle(vib_stride: usize) -> usize {
        24 + 24 + 12 + 2 + 8 + 2 * vib_stride
    }
}

/// Buffers from this size on are allocated with the transparent-huge-page advice.
const HUGE_MIN_BYTES: usize = 4 << 20;
const HUGE_PAGE: usize = 2 << 20;

/// An empty vector of capacity `cap` whose memory the kernel is asked to back with transparent
/// huge pages (`madvise(MADV_HUGEPAGE)`, before any page is touched), recorded in `advised`.
/// The sort's gathers and the collision pass walk ~25 MB columns for 1M particles: with 4 KiB
/// pages most of their accesses miss the TLB (docs/collisions.md, "Implementation and speed"). Only a
/// hint: the contents and the results are the same with or without it.
fn fresh_huge<T>(cap: usize, advised: &mut Vec<usize>) -> Vec<T> {
    let v: Vec<T> = Vec::with_capacity(cap);
    let bytes = v.capacity() * std::mem::size_of::<T>();
    #[cfg(target_os = "linux")]
    {
        let start = v.as_ptr() as usize;
        let a = start.div_ceil(HUGE_PAGE) * HUGE_PAGE;
        let end = (start + bytes) / HUGE_PAGE * HUGE_PAGE;
        if end > a {
            // SAFETY: madvise only changes the kernel's paging policy of this range, which
            // lies inside the vector's allocation; it never changes memory contents.
            unsafe { libc::madvise(a as *mut libc::c_void, end - a, libc::MADV_HUGEPAGE) };
        }
    }
    let _ = bytes;
    advised.push(v.as_ptr() as usize);
    v
}

/// Whether a buffer of (at least) `bytes` is large and was not allocated by [`fresh_huge`].
fn wants_huge<T>(v: &Vec<T>, bytes: usize, advised: &[usize]) -> bool {
    bytes.max(v.capacity() * std::mem::size_of::<T>()) >= HUGE_MIN_BYTES
        && !advised.contains(&(v.as_ptr() as usize))
}

/// Replace a large pool not allocated by [`fresh_huge`] (the first sorts: the pool is empty, or
/// an old column read from disk) by a fresh advised one for `n` particles; the old one is
/// dropped first, so memory never holds both.
fn ensure_huge_pool(pool: &mut Vec<Vec3>, n: usize, advised: &mut Vec<usize>) {
    if wants_huge(pool, n * std::mem::size_of::<Vec3>(), advised) {
        *pool = Vec::new();
        *pool = fresh_huge(n, advised);
    }
}

/// Copy `src` into `col` through a fresh advised buffer of `col`'s capacity if `col` is large
/// and not advised yet (the old buffer dropped first); returns whether it did.
fn migrate_huge<T: Copy>(col: &mut Vec<T>, src: &[T], advised: &mut Vec<usize>) -> bool {
    if !wants_huge(col, 0, advised) {
        return false;
    }
    let cap = col.capacity().max(src.len());
    *col = Vec::new();
    *col = fresh_huge(cap, advised);
    col.extend_from_slice(src);
    true
}

/// Gather the tet, species and rotational-energy columns (22 B per particle) in one pass into
/// three regions of the pool viewed as those types, then copy them back in one pass; then the
/// vibrational levels ([`gather_copy`]).
fn gather_narrow(p: &mut Particles, order: &[u32], pool: &mut Vec<Vec3>, advised: &mut Vec<usize>) {
    const TET: usize = std::mem::size_of::<Tet>();
    const {
        assert!(8 + TET + 2 <= std::mem::size_of::<Vec3>());
        assert!(std::mem::align_of::<Tet>() <= 8 && std::mem::align_of::<Vec3>() >= 8);
    };
    let kept = order.len();
    if pool.len() < kept {
        pool.resize(kept, Vec3::zeros());
    }
    let base = pool.as_mut_ptr() as *mut u8;
    // SAFETY: the pool holds at least 24 * kept bytes, aligned to 8; the three regions
    // [0, 8k), [8k, (8 + TET)k), [(8 + TET)k, (10 + TET)k) are disjoint, inside it and aligned
    // for their types (8k is a multiple of 8, (8 + TET)k of 2). The types are plain data, so
    // the views are valid whatever the pool held; they are written before they are read and
    // end before the pool is used again.
    let (er, tt, sp): (&mut [f64], &mut [Tet], &mut [u16]) = unsafe {
        (
            std::slice::from_raw_parts_mut(base as *mut f64, kept),
            std::slice::from_raw_parts_mut(base.add(8 * kept) as *mut Tet, kept),
            std::slice::from_raw_parts_mut(base.add((8 + TET) * kept) as *mut u16, kept),
        )
    };
    let (oe, ot, os) = (&p.erot[..], &p.tet[..], &p.species[..]);
    let get = |(((e, t), s), &i): (((&mut f64, &mut Tet), &mut u16), &u32)| {
        let i = i as usize;
        *e = oe[i];
        *t = ot[i];
        *s = os[i];
    };
    if kept < PAR_MIN {
        er.iter_mut()
            .zip(tt.iter_mut())
            .zip(sp.iter_mut())
            .zip(order)
            .for_each(get);
    } else {
        er.par_iter_mut()
            .zip(tt.par_iter_mut())
            .zip(sp.par_iter_mut())
            .zip(order.par_iter())
            .with_min_len(8192)
            .for_each(get);
    }
    // The first sort of a large cloud moves each column into an advised buffer (a serial copy,
    // once); later sorts copy back in parallel.
    let moved = [
        migrate_huge(&mut p.erot, er, advised),
        migrate_huge(&mut p.tet, tt, advised),
        migrate_huge(&mut p.species, sp, advised),
    ];
    if moved.iter().any(|&m| m) {
        if !moved[0] {
            p.erot.truncate(kept);
            p.erot.copy_from_slice(er);
        }
        if !moved[1] {
            p.tet.truncate(kept);
            p.tet.copy_from_slice(tt);
        }
        if !moved[2] {
            p.species.truncate(kept);
            p.species.copy_from_slice(sp);
        }
    } else if kept < PAR_MIN {
        p.erot.truncate(kept);
        p.tet.truncate(kept);
        p.species.truncate(kept);
        p.erot.copy_from_slice(er);
        p.tet.copy_from_slice(tt);
        p.species.copy_from_slice(sp);
    } else {
        const B: usize = 8192;
        p.erot.truncate(kept);
        p.tet.truncate(kept);
        p.species.truncate(kept);
        p.erot
            .par_chunks_mut(B)
            .zip(p.tet.par_chunks_mut(B))
            .zip(p.species.par_chunks_mut(B))
            .zip(er.par_chunks(B).zip(tt.par_chunks(B)).zip(sp.par_chunks(B)))
            .for_each(|(((de, dt), ds), ((se, st), ss))| {
                de.copy_from_slice(se);
                dt.copy_from_slice(st);
                ds.copy_from_slice(ss);
            });
    }
    if p.vib_stride > 0 {
        gather_copy(&mut p.vib, p.vib_stride, order, pool, advised);
    }
}

/// Column types that may be gathered through the pool: plain data, every bit pattern valid,
/// alignment at most the pool's (8).
trait Plain: Copy + Send + Sync {}
impl Plain for Tet {}
impl Plain for f64 {}
impl Plain for u16 {}

/// Gather a column of `stride` values per particle through the pool viewed as `[T]`, then copy
/// the result back into the column (which keeps its allocation).
fn gather_copy<T: Plain>(
    col: &mut Vec<T>,
    stride: usize,
    order: &[u32],
    pool: &mut Vec<Vec3>,
    advised: &mut Vec<usize>,
) {
    const { assert!(std::mem::align_of::<T>() <= std::mem::align_of::<Vec3>()) };
    let kept = order.len();
    let len = kept * stride;
    let words = (len * std::mem::size_of::<T>()).div_ceil(std::mem::size_of::<Vec3>());
    if pool.len() < words {
        pool.resize(words, Vec3::zeros());
    }
    // SAFETY: the pool holds at least `len` values of `T` (size checked above, alignment by the
    // assertion); `T` is plain data, so the view is valid whatever the pool held, and it is
    // written before it is read. The view ends before the pool is used again.
    let view: &mut [T] =
        unsafe { std::slice::from_raw_parts_mut(pool.as_mut_ptr() as *mut T, len) };
    let old = &col[..];
    if kept < PAR_MIN {
        if stride == 1 {
            for (d, &i) in view.iter_mut().zip(order) {
                *d = old[i as usize];
            }
        } else {
            for (d, &i) in view.chunks_exact_mut(stride).zip(order) {
                d.copy_from_slice(&old[i as usize * stride..(i as usize + 1) * stride]);
            }
        }
        if !migrate_huge(col, view, advised) {
            col.truncate(len);
            col.copy_from_slice(view);
        }
    } else {
        if stride == 1 {
            view.par_iter_mut()
                .zip(order.par_iter())
                .with_min_len(8192)
                .for_each(|(d, &i)| *d = old[i as usize]);
        } else {
            view.par_chunks_mut(stride)
                .zip(order.par_iter())
                .with_min_len(8192)
                .for_each(|(d, &i)| {
                    d.copy_from_slice(&old[i as usize * stride..(i as usize + 1) * stride])
                });
        }
        if !migrate_huge(col, view, advised) {
            col.truncate(len);
            col.par_chunks_mut(8192 * stride)
                .zip(view.par_chunks(8192 * stride))
                .for_each(|(d, s)| d.copy_from_slice(s));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The parallel passes (a cloud above `PAR_MIN`, 1 to 5 threads, 3 vibrational levels)
    /// give the permutation of a reference stable sort, and a second sort of the sorted cloud
    /// changes nothing.
    #[test]
    fn parallel_sort_matches_a_stable_sort() {
        let n = 3 * PAR_MIN + 17;
        let n_cells = 5000;
        let mut p = Particles::new(3);
        let mut x = 12345u64;
        for i in 0..n {
            // A linear congruential sequence: cells in no order, some particles gone.
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let c = (x >> 33) as u32 % (n_cells as u32 + 50);
            let cell = if c >= n_cells as u32 { GONE } else { c };
            let f = i as f64;
            p.push(
                Vec3::new(f, -f, 2.0 * f),
                Vec3::new(3.0 * f, f + 0.5, -f),
                Tet {
                    cell,
                    face: i as u32,
                    pt: 7,
                },
                (i % 65536) as u16,
                0.25 * f,
                &[i as u16, (i >> 16) as u16, 9],
            );
        }
        let mut want: Vec<usize> = (0..n).filter(|&i| p.tet[i].cell != GONE).collect();
        want.sort_by_key(|&i| p.tet[i].cell);
        for threads in [1, 2, 5] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let mut q = p.clone();
            let mut cs = Vec::new();
            let mut s = SortScratch::default();
            pool.install(|| q.sort_by_cell(n_cells, &mut cs, &mut s));
            assert_eq!(q.len(), want.len());
            for (k, &i) in want.iter().enumerate() {
                assert_eq!(q.tet[k], p.tet[i]);
                assert_eq!(q.position[k], p.position[i]);
                assert_eq!(q.velocity[k], p.velocity[i]);
                assert_eq!(q.species[k], p.species[i]);
                assert_eq!(q.erot[k], p.erot[i]);
                assert_eq!(q.vib[3 * k..3 * k + 3], p.vib[3 * i..3 * i + 3]);
            }
            for c in 0..n_cells {
                for k in cs[c] as usize..cs[c + 1] as usize {
                    assert_eq!(q.tet[k].cell as usize, c);
                }
            }
            assert_eq!(cs[n_cells] as usize, want.len());
            let before = q.clone();
            pool.install(|| q.sort_by_cell(n_cells, &mut cs, &mut s));
            assert_eq!(q.tet, before.tet);
            assert_eq!(q.position, before.position);
            assert_eq!(q.vib, before.vib);
        }
    }

    #[test]
    fn sort_is_stable_and_drops_gone() {
        let mut p = Particles::new(1);
        let cells = [2u32, 0, GONE, 2, 1, 0];
        for (i, &c) in cells.iter().enumerate() {
            p.push(
                Vec3::new(i as f64, 0.0, 0.0),
                Vec3::zeros(),
                Tet {
                    cell: c,
                    face: 0,
                    pt: 0,
                },
                i as u16,
                i as f64,
                &[i as u16],
            );
        }
        let mut cs = Vec::new();
        let mut s = SortScratch::default();
        p.sort_by_cell(3, &mut cs, &mut s);
        assert_eq!(cs, vec![0, 2, 3, 5]);
        assert_eq!(p.species, vec![1, 5, 4, 0, 3]);
        assert_eq!(p.vib, vec![1, 5, 4, 0, 3]);
        assert_eq!(p.erot, vec![1.0, 5.0, 4.0, 0.0, 3.0]);
        assert_eq!(p.position[4].x, 3.0);
    }
}
