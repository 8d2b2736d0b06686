//! `coupling twoWayIndirect` (physics.md 2.1, 2.3): the parcels feel the Gallis cell sum, as in
//! [`super::one_way`], and every parcel deflects gas simulators of its cell by sampled
//! collisions with its grains, so that the gas loses on average what the parcels gain.
//!
//! Parcels are taken in order, each with its own stream (seed, step, `Coupling`, origId): the
//! result does not depend on the thread count. A cell's (sigma c_r)max starts, on first use, at
//! the largest sigma c_r over its simulators.

use super::{one_way, species_mass_zeta, start_sigma_cr_max, CellGasMut, Coupling, Sampling};
use crate::context::{RunResult, StepContext};
use crate::dsmc::gas::Gas;
use crate::foam::mesh_io::Vec3;
use crate::rng::{stream, Purpose};
use crate::solid::gallis::deflect_indirect;
use crate::solid::SolidCloud;
use rand::Rng as _;
use std::f64::consts::PI;

/// The parcels of the indirect scheme, as the deflections see them.
#[derive(Clone, Copy, Debug)]
pub struct Sphere {
    pub velocity: Vec3,
    /// Grain diameter, m.
    pub d: f64,
    /// Grain temperature, K.
    pub temperature: f64,
    /// Real grains the parcel stands for in this cell.
    pub grains: f64,
}

/// The indirect exchange over the step `ctx`: the parcels first, then the gas.
pub fn exchange(
    c: &mut Coupling,
    gas: &mut Gas,
    cloud: &mut SolidCloud,
    ctx: &StepContext,
) -> RunResult<()> {
    one_way::exchange(c, gas, cloud, ctx.dt)?;
    deflect_gas(c, gas, cloud, ctx);
    Ok(())
}

/// Every parcel deflects the gas simulators of its cell ([`deflect_cell`]).
fn deflect_gas(c: &mut Coupling, gas: &mut Gas, cloud: &SolidCloud, ctx: &StepContext) {
    let mesh = &*cloud.mesh;
    let n_cells = mesh.n_cells();
    let surface = c.surface;
    let (mass, zeta) = species_mass_zeta(&gas.props.species.species);
    let vols = mesh.density_volumes();
    let majorants = c.deflection_majorants(n_cells);
    let cs = &gas.cell_start;
    let p = &cloud.parcels;
    let mut hits = 0;
    for i in 0..p.len() {
        if !p.active[i] {
            continue;
        }
        let cell = p.tet[i].cell as usize;
        let r = cs[cell] as usize..cs[cell + 1] as usize;
        if r.is_empty() {
            continue;
        }
        let vp = p.velocity[i];
        let smax = &mut majorants[cell];
        start_sigma_cr_max(
            smax,
            &gas.p.velocity[r.clone()],
            &vp,
            PI * 0.25 * p.d[i] * p.d[i],
        );
        let mut rng = stream(ctx.seed, ctx.step, Purpose::Coupling, p.orig_id[i] as u64);
        // The parcel's real grains (nParticle w_c) over the cell's volume (of revolution in the
        // axisymmetric mode) make the grain density each gas molecule sees.
        let sphere = Sphere {
            velocity: vp,
            d: p.d[i],
            temperature: p.temperature[i],
            grains: p.n_particle[i] * mesh.radial_weight(cell),
        };
        let cell_gas = CellGasMut::of(&mut gas.p, r, (&mass, &zeta), vols[cell]);
        let sampling = Sampling {
            dt: ctx.dt,
            sigma_cr_max: smax,
            surface,
            rng: &mut rng,
        };
        hits += deflect_cell(&sphere, cell_gas, sampling);
    }
    c.stats.deflections += hits;
}

/// Two-way coupling in one cell for one parcel (physics.md 2.1): each real gas molecule sees
/// `w_s` real spheres, so `N_cand = floor(w_s N_g (sigma c_r)max dt / V + U)` random simulators
/// are tried, accepted with probability `sigma c_r/(sigma c_r)max` (`sigma = pi R^2`, the
/// molecule's size neglected), and deflected by [`deflect_indirect`]. The parcel's own momentum
/// comes from the one-way sum: the exchange is momentum-conserving on average (expected gas
/// momentum change per step = -w_s F dt). Returns the number deflected.
pub fn deflect_cell(parcel: &Sphere, gas: CellGasMut, s: Sampling) -> u64 {
    let ng = gas.velocity.len();
    if ng == 0 {
        return 0;
    }
    let sigma = PI * 0.25 * parcel.d * parcel.d;
    let expected = parcel.grains * ng as f64 * *s.sigma_cr_max * s.dt / gas.volume;
    let n_cand = (expected + s.rng.gen::<f64>()).floor() as u64;
    let mut hits = 0;
    for _ in 0..n_cand {
        let j = s.rng.gen_range(0..ng);
        let c = gas.velocity[j] - parcel.velocity;
        let scr = sigma * c.norm();
        if scr > *s.sigma_cr_max {
            *s.sigma_cr_max = scr;
        }
        if scr < *s.sigma_cr_max * s.rng.gen::<f64>() {
            continue;
        }
        let sp = gas.species[j] as usize;
        let c2 = deflect_indirect(
            &c,
            gas.species_mass[sp],
            parcel.temperature,
            gas.species_zeta[sp],
            &mut gas.e_rot[j],
            s.surface,
            s.rng,
        );
        gas.velocity[j] = parcel.velocity + c2;
        hits += 1;
    }
    hits
}
