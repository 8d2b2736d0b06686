//! `coupling oneWay`: the gas acts on the parcels, the parcels not on the gas (physics.md 1.2).
//!
//! For each parcel the force, heat and linear relaxation rate are summed over the DSMC
//! simulators of its cell (Gallis et al. 2001, [`crate::solid::gallis::cell_sum`]), optionally
//! scaled by the Loth et al. (2021) transition-regime ratio, and the parcel's velocity and
//! temperature relax exactly over the step ([`advance_velocity`], [`advance_temperature`]):
//! stable for any time step. The same parcel update is the parcel side of `twoWayIndirect`.

use super::{knudsen_field, mean_free_path, species_mass_zeta, Coupling};
use crate::config::cloud::TransitionCorrection;
use crate::context::RunResult;
use crate::dsmc::gas::Gas;
use crate::foam::mesh_io::Vec3;
use crate::solid::gallis::{advance_temperature, advance_velocity, cell_sum, loth_ratio, GasCell};
use crate::solid::SolidCloud;
use rayon::prelude::*;

/// The one-way exchange over a step of `dt`: parcels relax towards the gas of their cell.
pub fn exchange(c: &mut Coupling, gas: &Gas, cloud: &mut SolidCloud, dt: f64) -> RunResult<()> {
    push_parcels(c, gas, cloud, dt);
    // The parcels at Kn_p < 10 were counted by the cell sums.
    knudsen_field(c, gas, cloud);
    Ok(())
}

/// The gas's force and heat on every parcel over `dt` (the cell sums; the gas unchanged); the
/// totals go to the coupling's statistics.
pub(super) fn push_parcels(c: &mut Coupling, gas: &Gas, cloud: &mut SolidCloud, dt: f64) {
    let mesh = &*cloud.mesh;
    let sp = &gas.species().species;
    let (mass, zeta) = species_mass_zeta(sp);
    let weight = gas.props.n_equivalent;
    let surf = c.surface;
    let heat = c.heat;
    let loth = c.transition == TransitionCorrection::Loth;
    let cs = &gas.cell_start;
    let vols = mesh.density_volumes();
    let p = &mut cloud.parcels;
    type Sum = (Vec3, f64, u64);
    let (impulse, energy, low): Sum = p
        .velocity
        .par_iter_mut()
        .zip(p.temperature.par_iter_mut())
        .zip(p.tet.par_iter())
        .zip(p.d.par_iter())
        .zip(p.rho.par_iter())
        .zip(p.cp.par_iter())
        .zip(p.n_particle.par_iter())
        .zip(p.active.par_iter())
        .with_min_len(1024)
        .map(|(((((((v, t), tet), &d), &rho), &cp), &w), &act)| -> Sum {
            if !act {
                return (Vec3::zeros(), 0.0, 0);
            }
            let cell_index = tet.cell as usize;
            let r = cs[cell_index] as usize..cs[cell_index + 1] as usize;
            if r.is_empty() {
                return (Vec3::zeros(), 0.0, 0);
            }
            // A simulator of cell c stands for Fn w_c molecules over the volume of revolution
            // V_c in the axisymmetric mode (`AxiGas`); w_c = 1, V_c the cell volume in 3-D. A
            // parcel stands for nParticle w_c grains.
            let w_c = gas.axi.weight[cell_index];
            let cell = GasCell {
                velocity: &gas.p.velocity[r.clone()],
                species: &gas.p.species[r.clone()],
                e_rot: &gas.p.erot[r.clone()],
                species_mass: &mass,
                species_zeta: &zeta,
                weight: weight * w_c,
                volume: vols[cell_index],
            };
            let mut x = cell_sum(&cell, v, d, *t, surf);
            let mp = rho * std::f64::consts::PI * d * d * d / 6.0;
            let v0 = *v;
            let lambda = mean_free_path(&cell, sp, gas.props.collision.t_ref);
            if loth {
                let k = loth_ratio(&cell, v, *t, lambda / d);
                x.force *= k;
                x.beta_m *= k;
            }
            *v = advance_velocity(&v0, &x.force, x.beta_m, mp, dt);
            let e0 = 0.5 * mp * v0.norm_squared() + mp * cp * *t;
            if heat {
                *t = advance_temperature(*t, x.heat_a, x.heat_b, mp, cp, dt);
            }
            let e1 = 0.5 * mp * v.norm_squared() + mp * cp * *t;
            let w = w * w_c;
            (
                (*v - v0) * (mp * w),
                (e1 - e0) * w,
                (lambda / d < 10.0) as u64,
            )
        })
        .reduce(
            || (Vec3::zeros(), 0.0, 0),
            |a, b| (a.0 + b.0, a.1 + b.1, a.2 + b.2),
        );
    c.stats.gas_impulse += impulse;
    c.stats.gas_energy += energy;
    c.stats.low_knudsen += low;
}
