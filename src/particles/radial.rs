//! The radial clone/delete of the 2-D axisymmetric mode with radial weighting (physics.md 7.2),
//! one decision for the gas (src/dsmc/gas.rs, src/dsmc/axisym.rs) and the solid
//! (src/solid/cloud.rs, `reweigh`).
//!
//! A particle that moved from a cell of weight `w_old` into one of weight `w_new` becomes
//! [`copies`]`(w_old / w_new, u)` particles ([`decide`]): none (it is deleted), itself, or itself
//! and clones. A clone is its original with z mirrored about the cell's mid-plane and v_z (the
//! azimuthal velocity) flipped ([`mirror`]): z is no coordinate of the axisymmetric flow (the
//! tracker never changes it), but the collisions' sub-cells see it, so a clone is not its
//! original's twin. Each engine draws `u` from its own stream and removes the deleted particles
//! its own way (the gas marks them [`super::sort::GONE`] for its next sort, the solid drops them
//! with its keep flags).

use crate::foam::mesh_io::Vec3;
use crate::mesh::axisym::copies;

/// The clone/delete decision for particle `i`, whose weight changed by `ratio = w_old / w_new`,
/// with the uniform draw `u` in [0, 1): returns whether the particle stays; a particle that
/// becomes `m > 1` particles also pushes `(i, m - 1)` (the clones to make) onto `clones`.
#[inline]
pub fn decide(i: u32, ratio: f64, u: f64, clones: &mut Vec<(u32, u32)>) -> bool {
    match copies(ratio, u) {
        0 => false,
        1 => true,
        m => {
            clones.push((i, (m - 1) as u32));
            true
        }
    }
}

/// The position and velocity of a clone of the particle at `x` with velocity `u` in a cell whose
/// centre lies at `z = zc`: z mirrored about `zc`, v_z flipped.
#[inline]
pub fn mirror(mut x: Vec3, mut u: Vec3, zc: f64) -> (Vec3, Vec3) {
    x.z = 2.0 * zc - x.z;
    u.z = -u.z;
    (x, u)
}
