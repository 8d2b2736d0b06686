//! The one parallel disjoint-write helper: a raw pointer into a buffer that rayon tasks share
//! to write elements no other task writes.
//!
//! Used where a parallel pass writes through an index it computes (the scatter of the cell
//! sort, [`crate::particles::sort`]; the stochastic isotropy, which walks the parcels cell by
//! cell and writes each parcel's slot), so that the output cannot be split into `&mut`
//! chunks beforehand.

/// A pointer to the first element of a buffer that several threads write at the same time.
///
/// # Safety contract (stated once, for every use)
///
/// Whoever writes through [`DisjointWrites::get`] from several tasks guarantees that
///
/// 1. **disjoint indices**: each element is written by at most one task during the parallel
///    pass (for example because every index occurs once in a permutation, or because each task
///    owns a range no other task touches), and every index is inside the buffer;
/// 2. **lifetime**: the buffer outlives the pass and is neither moved, reallocated nor
///    borrowed elsewhere (no `&` or `&mut` to it is used) until the pass has ended;
/// 3. **no reads of written slots**: no task reads an element another task may write during the
///    pass (a task may read back what it wrote itself).
///
/// Under these conditions the writes form no data race, and the pass's result does not depend
/// on the threads. Each `unsafe` block that writes through the pointer names which of the
/// three facts make it hold there.
#[derive(Clone, Copy)]
pub struct DisjointWrites<T>(*mut T);

// SAFETY: the wrapper only carries the address; sharing it is sound under the contract above,
// which every write through it upholds.
unsafe impl<T> Send for DisjointWrites<T> {}
// SAFETY: as for `Send`.
unsafe impl<T> Sync for DisjointWrites<T> {}

impl<T> DisjointWrites<T> {
    /// The pointer to `buf`'s first element, for disjoint writes under the contract.
    pub fn new(buf: &mut [T]) -> Self {
        DisjointWrites(buf.as_mut_ptr())
    }

    /// The raw pointer (a method, so that closures capture the whole wrapper, not its field).
    #[inline]
    pub fn get(&self) -> *mut T {
        self.0
    }
}
