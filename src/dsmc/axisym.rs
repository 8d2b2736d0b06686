//! The gas engine's side of the 2-D axisymmetric mode (docs/dsmc.md, "Axisymmetric gas").
//!
//! The mesh side is in [`crate::mesh::axisym`]: with `constant/axisymmetricProperties` the
//! [`TrackMesh`] is in the 2-D axisymmetric mode (x the axis, y the radius, one cell thick in z
//! with empty front and back), `TrackMesh::track` follows the curved meridional path and rotates
//! position and velocity back, `mesh.density_volumes()` are the volumes of revolution `2 pi r_c A`
//! and `mesh.radial_weight(c)` is the cell weight `1 + f r_c / r_max`.
//!
//! What the gas does with it (all in one place, [`AxiGas`], so that the move, the collisions, the
//! sampling, the inflow and the initialisation use the same numbers):
//! * a simulator in cell `c` stands for `Fn w_c` real molecules over the cell's volume of
//!   revolution `V_c`: the per-cell factor `Fn w_c / V_c` ([`AxiGas::real_per_volume`]) turns
//!   simulator sums into densities (sampling, output) and is the `Fn / V` of the NTC pair count;
//! * wall fluxes (`q`, `fD`) and inflow fluxes go through the faces' areas of revolution
//!   `2 pi r_f L` ([`AxiGas::bface_area`]);
//! * after the move, a simulator that changed cell becomes [`crate::mesh::axisym::copies`]`(w_old
//!   / w_new, u)` simulators (clone or delete); clones flip v_z (physics.md 7.2);
//! * entering and initial simulators are placed with a point density proportional to r in the
//!   meridional plane (uniform per unit volume of revolution), by rejection.
//!
//! Without the axisymmetric mode every factor is the 3-D one, computed with the same floating
//! point operations as before, so 3-D runs are unchanged bit for bit.

use crate::foam::mesh_io::Vec3;
use crate::mesh::axisym::revolution_area;
use crate::mesh::track::TrackMesh;
use crate::particles::radial;

/// Per-cell and per-face factors of the gas in the current mesh mode.
#[derive(Clone, Debug, Default)]
pub struct AxiGas {
    /// The 2-D axisymmetric mode is on.
    pub active: bool,
    /// Radial weighting is on (cell weights differ from 1).
    pub weighted: bool,
    /// Per cell: `Fn w_c / V_c`, real molecules per simulator per unit volume (`V_c` the volume
    /// of revolution in the axisymmetric mode, the cell volume otherwise).
    pub real_per_volume: Vec<f64>,
    /// Per cell: the radial weight `w_c` (1 everywhere without weighting).
    pub weight: Vec<f64>,
    /// Per boundary face: the area fluxes go through (area of revolution `2 pi r_f L` in the
    /// axisymmetric mode, `|S_f|` otherwise).
    pub bface_area: Vec<f64>,
    /// Per move chunk: (index in the chunk, extra copies) of the simulators to clone, reused.
    pub clones: Vec<Vec<(u32, u32)>>,
}

/// Sum over the cells of `density(c) V_c / w_c`: the simulators a fill of these densities makes
/// per unit of `nEquivalentParticles` (memory checks).
pub fn simulator_volume(mesh: &TrackMesh, density: impl Fn(usize) -> f64) -> f64 {
    let v = mesh.density_volumes();
    (0..mesh.n_cells())
        .map(|c| density(c) * v[c] / mesh.radial_weight(c))
        .sum()
}

impl AxiGas {
    /// The factors of `mesh` for a gas of `n_equivalent` real molecules per simulator.
    pub fn new(mesh: &TrackMesh, n_equivalent: f64) -> AxiGas {
        let n_cells = mesh.n_cells();
        let n_int = mesh.mesh.n_internal_faces();
        let nb = mesh.mesh.n_faces() - n_int;
        let vols = mesh.density_volumes();
        let weight: Vec<f64> = (0..n_cells).map(|c| mesh.radial_weight(c)).collect();
        // `fnum * 1.0 / v` is `fnum / v` exactly: 3-D runs keep their bits.
        let real_per_volume = (0..n_cells)
            .map(|c| n_equivalent * weight[c] / vols[c])
            .collect();
        let active = mesh.axi.is_some();
        // Areas of revolution for the side faces in the axisymmetric mode; front and back
        // (empty) faces keep the 3-D area (nothing crosses them).
        let bface_area = (n_int..n_int + nb)
            .map(|f| {
                let rev = active
                    .then(|| revolution_area(&mesh.mesh, &mesh.geom, f))
                    .flatten();
                rev.unwrap_or_else(|| mesh.geom.face_areas[f].norm())
            })
            .collect();
        AxiGas {
            active,
            weighted: weight.iter().any(|&w| w != 1.0),
            real_per_volume,
            weight,
            bface_area,
            clones: Vec::new(),
        }
    }

    /// The weight of cell `c`.
    #[inline]
    pub fn w(&self, c: usize) -> f64 {
        self.weight[c]
    }

    /// Make `clones` hold at least `n` empty lists.
    pub fn clear_clones(&mut self, n: usize) {
        if self.clones.len() < n {
            self.clones.resize_with(n, Vec::new);
        }
        for c in &mut self.clones[..n] {
            c.clear();
        }
    }
}

/// The volume of revolution of a tet of an extruded cell of the axisymmetric mode, relative to
/// its 3-D volume: `2 pi ybar / thickness` would need the thickness; the caller scales the tets
/// of a cell by `V_rev / sum(vol ybar)` instead, which is exact (`y` is linear over a tet, so
/// `int y dV = vol ybar`) and sums to the cell's volume of revolution.
#[inline]
pub fn tet_y_moment(a: &Vec3, b: &Vec3, c: &Vec3, d: &Vec3, vol: f64) -> f64 {
    vol * 0.25 * (a.y + b.y + c.y + d.y).max(0.0)
}

/// Append the clones the move asked for (`lists[k]`: (index within chunk `k` of `chunk`
/// simulators, extra copies)), in chunk order: exact copies with v_z (the azimuthal velocity)
/// flipped, so that a clone and its original collide differently (physics.md 7.2). The arrays
/// grow by amortised reallocation only.
pub fn append_clones(
    p: &mut super::particles::Particles,
    lists: &[Vec<(u32, u32)>],
    chunk: usize,
    mesh: &TrackMesh,
) {
    let st = p.vib_stride;
    for (k, list) in lists.iter().enumerate() {
        for &(i, m) in list {
            let id = k * chunk + i as usize;
            // The clone's z mirrored about the cell's mid-plane ([`radial::mirror`]): the
            // collisions' sub-cells (octants about the cell centre) see it, so the clone is
            // not its original's sub-cell partner (a clone pair collides with relative
            // velocity 2 v_z only).
            let zc = mesh.geom.cell_centres[p.tet[id].cell as usize].z;
            for _ in 0..m {
                let (x, u) = radial::mirror(p.position[id], p.velocity[id], zc);
                p.position.push(x);
                p.velocity.push(u);
                p.tet.push(p.tet[id]);
                p.species.push(p.species[id]);
                p.erot.push(p.erot[id]);
                if st > 0 {
                    p.vib.extend_from_within(id * st..(id + 1) * st);
                }
            }
        }
    }
}
