//! `coupling twoWayDirect` (Burt & Boyd 2004; physics.md 2.1, 2.2): the sampled deflections of
//! the gas simulators act on both phases, the parcel receiving exactly the opposite of each
//! simulator's change, so momentum (and, with heat transfer, energy) is conserved to round-off.
//!
//! Parcels are taken in order, each with its own stream (seed, step, `Coupling`, origId); the
//! per-cell (sigma c_r)max as for `twoWayIndirect`.

use super::{knudsen_field, species_mass_zeta, start_sigma_cr_max, CellGasMut, Coupling, Sampling};
use crate::context::{RunResult, StepContext};
use crate::dsmc::gas::Gas;
use crate::foam::mesh_io::Vec3;
use crate::rng::{stream, Purpose};
use crate::solid::gallis::deflect_indirect;
use crate::solid::SolidCloud;
use rand::Rng as _;
use std::f64::consts::PI;

/// The parcel side of the direct scheme ([`deflect_cell`]).
pub struct DirectParcel<'a> {
    pub velocity: &'a mut Vec3,
    pub temperature: &'a mut f64,
    pub d: f64,
    /// Mass of one grain, kg.
    pub grain_mass: f64,
    /// Specific heat, J/(kg K); 0 without heat transfer (the temperature then stays).
    pub cp: f64,
    /// Real grains in the parcel.
    pub n_particle: f64,
}

/// The direct exchange over the step `ctx`.
pub fn exchange(
    c: &mut Coupling,
    gas: &mut Gas,
    cloud: &mut SolidCloud,
    ctx: &StepContext,
) -> RunResult<()> {
    deflect_gas(c, gas, cloud, ctx);
    let low = knudsen_field(c, gas, cloud);
    c.stats.low_knudsen += low;
    Ok(())
}

/// Every parcel deflects the gas simulators of its cell and takes the opposite change.
fn deflect_gas(c: &mut Coupling, gas: &mut Gas, cloud: &mut SolidCloud, ctx: &StepContext) {
    let mesh = &*cloud.mesh;
    let n_cells = mesh.n_cells();
    let (surface, heat) = (c.surface, c.heat);
    let (mass, zeta) = species_mass_zeta(&gas.props.species.species);
    let w_g = gas.props.n_equivalent;
    let vols = mesh.density_volumes();
    // Each parcel's share is added to the run totals in turn (the totals' rounding is that of a
    // running sum).
    let mut stats = c.stats;
    let majorants = c.deflection_majorants(n_cells);
    let cs = &gas.cell_start;
    let p = &mut cloud.parcels;
    for i in 0..p.len() {
        if !p.active[i] {
            continue;
        }
        let cell = p.tet[i].cell as usize;
        let r = cs[cell] as usize..cs[cell + 1] as usize;
        if r.is_empty() {
            continue;
        }
        let grain_mass = p.grain_mass(i);
        let sigma = PI * 0.25 * p.d[i] * p.d[i];
        let vp = p.velocity[i];
        let smax = &mut majorants[cell];
        start_sigma_cr_max(smax, &gas.p.velocity[r.clone()], &vp, sigma);
        let mut rng = stream(ctx.seed, ctx.step, Purpose::Coupling, p.orig_id[i] as u64);
        let parcel = DirectParcel {
            velocity: &mut p.velocity[i],
            temperature: &mut p.temperature[i],
            d: p.d[i],
            grain_mass,
            cp: if heat { p.cp[i] } else { 0.0 },
            // Real grains and real molecules per simulator in this cell (radial weight w_c in
            // the axisymmetric mode, 1 in 3-D).
            n_particle: p.n_particle[i] * mesh.radial_weight(cell),
        };
        let cell_gas = CellGasMut::of(&mut gas.p, r, (&mass, &zeta), vols[cell]);
        let sampling = Sampling {
            dt: ctx.dt,
            sigma_cr_max: smax,
            surface,
            rng: &mut rng,
        };
        let (h, dp, de) = deflect_cell(parcel, w_g * gas.axi.weight[cell], cell_gas, sampling);
        stats.deflections += h;
        stats.gas_impulse += dp;
        stats.gas_energy += de;
    }
    c.stats = stats;
}

/// The direct scheme in one cell for one parcel: candidates and acceptance as in
/// [`super::two_way_indirect::deflect_cell`]; each deflected simulator (of `w_g` real molecules)
/// is re-emitted from the parcel's surface by the exact geometry of [`deflect_indirect`] (the
/// polynomial angle of Burt & Boyd fits it, physics.md 2.2), and the parcel receives exactly the
/// opposite change: `-w_g m (c' - c)` of momentum, shared by its `n_particle` grains, and the
/// energy the simulator lost (kinetic and rotational) minus the parcel's kinetic gain as heat
/// (`m_p c_p dT`; with `cp = 0`, no heat transfer, the parcel temperature stays). Returns
/// (deflections, momentum and energy given to the parcel's grains).
pub fn deflect_cell(
    parcel: DirectParcel,
    w_g: f64,
    gas: CellGasMut,
    s: Sampling,
) -> (u64, Vec3, f64) {
    let ng = gas.velocity.len();
    let (mut dp, mut de) = (Vec3::zeros(), 0.0);
    if ng == 0 {
        return (0, dp, de);
    }
    let w_s = parcel.n_particle;
    let sigma = PI * 0.25 * parcel.d * parcel.d;
    let expected = w_s * ng as f64 * *s.sigma_cr_max * s.dt / gas.volume;
    let n_cand = (expected + s.rng.gen::<f64>()).floor() as u64;
    let m_all = parcel.grain_mass * w_s;
    let mut hits = 0;
    for _ in 0..n_cand {
        let j = s.rng.gen_range(0..ng);
        let vp = *parcel.velocity;
        let c = gas.velocity[j] - vp;
        let scr = sigma * c.norm();
        if scr > *s.sigma_cr_max {
            *s.sigma_cr_max = scr;
        }
        if scr < *s.sigma_cr_max * s.rng.gen::<f64>() {
            continue;
        }
        let sp = gas.species[j] as usize;
        let m = gas.species_mass[sp];
        let (v_old, r_old) = (gas.velocity[j], gas.e_rot[j]);
        let c2 = deflect_indirect(
            &c,
            m,
            *parcel.temperature,
            gas.species_zeta[sp],
            &mut gas.e_rot[j],
            s.surface,
            s.rng,
        );
        gas.velocity[j] = vp + c2;
        // What the gas lost, the parcel gains.
        let gp = (v_old - gas.velocity[j]) * (w_g * m);
        let ge = w_g
            * (0.5 * m * (v_old.norm_squared() - gas.velocity[j].norm_squared()) + r_old
                - gas.e_rot[j]);
        let v_new = vp + gp / m_all;
        let dke = 0.5 * m_all * (v_new.norm_squared() - vp.norm_squared());
        *parcel.velocity = v_new;
        if parcel.cp > 0.0 {
            *parcel.temperature += (ge - dke) / (m_all * parcel.cp);
        }
        dp += gp;
        de += if parcel.cp > 0.0 { ge } else { dke };
        hits += 1;
    }
    (hits, dp, de)
}
