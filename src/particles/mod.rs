//! The particle core shared by the gas (src/dsmc) and the solid (src/solid): what both engines
//! need of a cloud of particles stored column-wise, written once.
//!
//! * [`columns`]: the columns of a particle store declared once (the `columns!` macro: the
//!   struct of column vectors with len, push, swap_remove, truncate, retain and permute);
//! * [`radial`]: the radial clone/delete decision of the axisymmetric mode and the clones'
//!   mirrored state;
//! * [`sort`]: the one stable counting sort by cell (parallel over chunks of the particles) and
//!   the one permutation of a column;
//! * [`sync`]: the one parallel disjoint-write helper, with its safety contract.

pub mod columns;
pub mod radial;
pub mod sort;
pub mod sync;
