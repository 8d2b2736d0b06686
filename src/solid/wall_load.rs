//! What the grains give the walls in one move: per patch, the impulse and the kinetic energy
//! the parcels that struck it lost, over all the real grains they stand for. The function
//! object `wallLoads` (src/function_objects/wall_loads.rs) turns them into a force and a power
//! per patch.
//!
//! A parcel's hits are recorded in the parallel move as (parcel, patch, velocity before, after)
//! and summed here in parcel order, so the sums are the same bits for any number of threads.

use crate::foam::mesh_io::Vec3;
use crate::mesh::track::TrackMesh;

/// One wall hit of one parcel: its velocity before and after the wall model (zero after a
/// `stick`).
#[derive(Clone, Copy, Debug)]
pub struct Hit {
    pub parcel: u32,
    /// The cell the parcel started its move from: its radial weight scales the grain count.
    pub cell: u32,
    pub patch: u32,
    pub before: Vec3,
    pub after: Vec3,
}

/// Per patch, over the last move: the impulse given to the wall (N s, the grains' momentum
/// lost) and the kinetic energy the grains lost there (J).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct WallLoads {
    pub impulse: Vec<Vec3>,
    pub energy: Vec<f64>,
}

/// The columns of a parcel a hit needs: its diameter, density and grain count.
pub struct Grains<'a> {
    pub d: &'a [f64],
    pub rho: &'a [f64],
    pub n_particle: &'a [f64],
}

impl WallLoads {
    /// The loads of `hits` (in parcel order) on the patches of `mesh`. In the axisymmetric mode
    /// a parcel stands for its grains around the whole revolution, whose radial impulses cancel:
    /// only the axial (x) component is kept.
    pub fn tally(hits: &[Hit], g: &Grains, mesh: &TrackMesh) -> WallLoads {
        let n_patches = mesh.boundary.names.len();
        let mut w = WallLoads {
            impulse: vec![Vec3::zeros(); n_patches],
            energy: vec![0.0; n_patches],
        };
        let axisymmetric = mesh.axi.is_some();
        for h in hits {
            let i = h.parcel as usize;
            let d = g.d[i];
            let mass = g.rho[i] * std::f64::consts::PI * d * d * d / 6.0;
            let grains = g.n_particle[i] * mesh.radial_weight(h.cell as usize);
            let mut dp = (h.before - h.after) * (mass * grains);
            if axisymmetric {
                dp.y = 0.0;
                dp.z = 0.0;
            }
            let de = 0.5 * mass * grains * (h.before.norm_squared() - h.after.norm_squared());
            w.impulse[h.patch as usize] += dp;
            w.energy[h.patch as usize] += de;
        }
        w
    }
}
