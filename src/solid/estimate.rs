//! What a cloud's injectors will make, estimated before the run starts (`rarefoam check`, the
//! start of `rarefoam run`), and the refusal of a cloud that cannot fit in memory: the paper's
//! dust layer at its number density with 25 grains per parcel asks for billions of parcels,
//! which must be a named error, not memory exhaustion.
//!
//! The estimate sums over the cells whose centre lies in the region: `n V_c / (nParticle w_c)`
//! parcels for a number density, `alpha V_c / (nParticle w_c <pi d^3/6>)` for a volume
//! fraction (`V_c` the volume of revolution and `w_c` the radial weight in the axisymmetric
//! mode), with the mean grain volume of the size distribution from 4096 draws of a stream of
//! its own (the run's streams are untouched). Exact for a manual injection; for a fill it is
//! the fill's expectation up to the cells the region's edge cuts.

use crate::config::cloud::{FillAmount, Injection, InjectionKind};
use crate::mesh::track::TrackMesh;
use crate::rng::{stream, Purpose};

/// Peak bytes per parcel: the columns (position, velocity, tet, diameter, density,
/// temperature, specific heat, grains, age, flags and ids: about 140 B), the sort scratch and
/// permutation (about 40 B), the MPPIC stencil and averages (about 80 B) and the transient
/// copies of a write (about 60 B).
pub const PEAK_BYTES_PER_PARCEL: usize = 320;

/// The parcels injector `inj` will make on `mesh` (an estimate for a fill, see the module).
pub fn parcels(inj: &Injection, mesh: &TrackMesh) -> f64 {
    let (region, amount) = match &inj.kind {
        InjectionKind::Manual { positions, .. } => return positions.len() as f64,
        InjectionKind::Region { region, amount } => (region, amount),
    };
    let per_volume = match amount {
        FillAmount::NumberDensity(n) => n / inj.n_particle,
        FillAmount::VolumeFraction(a) => a / (inj.n_particle * mean_grain_volume(inj)),
    };
    let vols = mesh.density_volumes();
    (0..mesh.n_cells())
        .filter(|&c| region.contains(&mesh.geom.cell_centres[c], c))
        .map(|c| per_volume * vols[c] / mesh.radial_weight(c))
        .sum()
}

/// The mean of `pi d^3 / 6` over the injector's size distribution (4096 draws).
fn mean_grain_volume(inj: &Injection) -> f64 {
    const DRAWS: usize = 4096;
    let mut rng = stream(0, 0, Purpose::Other, 0);
    let sum: f64 = (0..DRAWS)
        .map(|_| {
            let d = inj.size.sample(&mut rng);
            std::f64::consts::PI * d * d * d / 6.0
        })
        .sum();
    sum / DRAWS as f64
}
