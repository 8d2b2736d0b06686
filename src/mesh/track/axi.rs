//! The walk of the 2-D axisymmetric mode: the meridional path of the 3-D straight line through
//! the cells' side faces (the exit test and the rotation back: [`crate::mesh::axisym`]).
//!
//! A loop of its own rather than a [`super::walk::Family`]: the path is not straight (the velocity
//! turns with the particle at every crossing), and every crossing, boundary faces included, counts
//! towards the stall relocation, which happens in place.

use super::fast::NO_CELL;
use super::walk::{is_zero, reflect, Hit, MoveState, ParticleMut};
use super::{Outcome, TrackError, TrackMesh};
use crate::foam::mesh_io::Vec3;
use crate::mesh::axisym::{remap, Axisymmetric};
use crate::mesh::locate::Tet;

impl TrackMesh {
    /// A move in the 2-D axisymmetric mode, rotated back to the meridional plane at every
    /// crossing and at the end.
    #[inline(never)]
    pub(super) fn track_axi(
        &self,
        axi: &Axisymmetric,
        p: ParticleMut,
        mut st: MoveState,
    ) -> Result<(Outcome, usize), TrackError> {
        let ParticleMut { x, u, tet } = p;
        let mut tau = st.dt * st.f;
        if st.f <= 0.0 || tau.is_nan() || tau <= 0.0 || is_zero(u) {
            return Ok((Outcome::Done, 0));
        }
        let mut cell = tet.cell as usize;
        loop {
            let (t, k) = axi.exit(cell, x, u, tau);
            if k == usize::MAX {
                remap(x, u, tau);
                *tet = Tet::in_cell(cell as u32);
                return Ok((Outcome::Done, st.crossings));
            }
            remap(x, u, t);
            tau -= t;
            if let Some(r) = self.count_crossing(&mut st, t > 0.0, x, cell)? {
                cell = r.cell as usize;
                continue;
            }
            let next = axi.next[k];
            if next != NO_CELL {
                cell = next as usize;
                continue;
            }
            match self.boundary_hit(axi.face[k] as usize, tau / st.dt)? {
                Hit::End(o) => {
                    *tet = Tet::in_cell(cell as u32);
                    return Ok((o, st.crossings));
                }
                Hit::Reflect => {
                    // The surface of revolution's normal at the meridional point.
                    let [nx, ny, _] = axi.planes[k];
                    reflect(u, &Vec3::new(nx, ny, 0.0));
                }
                Hit::Cyclic {
                    partner,
                    translation,
                } => {
                    *x += translation;
                    cell = self.mesh.owner[partner] as usize;
                }
            }
        }
    }
}
