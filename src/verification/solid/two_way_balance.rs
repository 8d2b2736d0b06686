//! `rarefoam verify two-way-balance`: in the closed periodic argon box ([`super::periodic_box`])
//! with a parcel at rest in every cell, the momentum and energy the gas loses in the solid steps
//! equal what the parcels gain: on average for twoWayIndirect (the parcels get the Gallis cell
//! sum, the gas the sampled deflections), exactly for twoWayDirect (each deflected simulator's
//! change goes to its parcel).

use super::periodic_box::{
    cell_centres, coupled_cloud, coupling_of, gas_of, periodic_scene, solid_of,
};
use super::periodic_box::{PeriodicBox, K_SIGMA};
use crate::dsmc::gas::Gas;
use crate::foam::mesh_io::Vec3;
use crate::scene::{RunError, RunResult, Stage, StepContext};
use crate::solid::SolidCloud;
use crate::verification::case_files::TempCase;
use crate::verification::report::{CaseReport, Rung};
use std::time::Instant;

/// Result of a coupled balance run.
#[derive(Clone, Debug, Default)]
pub struct Balance {
    /// Momentum (x) and energy the gas lost to the parcels in the solid steps.
    pub gas_loss_p: f64,
    pub gas_loss_e: f64,
    /// The square root of the sums of the squared per-simulator changes (the standard deviation
    /// of the gas loss about its expectation, the deflections being independent).
    pub sigma_p: f64,
    pub sigma_e: f64,
    /// Momentum (x) and energy (kinetic + thermal, all grains) the parcels gained.
    pub gain_p: f64,
    pub gain_e: f64,
    /// Total (gas + parcels) momentum (x) and energy change over the run, and the largest
    /// per-step |gas loss - parcels' gain| (momentum x, energy).
    pub total_dp: f64,
    pub total_de: f64,
    pub worst_step_p: f64,
    pub worst_step_e: f64,
    /// Scales: the gas's total |momentum| (x) and energy.
    pub gas_p: f64,
    pub gas_e: f64,
    pub deflections: u64,
    pub work: f64,
    pub wall_s: f64,
}

fn totals(gas: &Gas, s: &SolidCloud) -> (f64, f64, f64, f64) {
    let w = gas.props.n_equivalent;
    let sp = &gas.species().species;
    let (mut pg, mut eg) = (0.0, 0.0);
    for j in 0..gas.p.len() {
        let m = sp[gas.p.species[j] as usize].mass;
        pg += w * m * gas.p.velocity[j].x;
        eg += w * (0.5 * m * gas.p.velocity[j].norm_squared() + gas.p.erot[j]);
    }
    let p = &s.parcels;
    let (mut ps, mut es) = (0.0, 0.0);
    for i in 0..p.len() {
        let m = p.grain_mass(i) * p.n_particle[i];
        ps += m * p.velocity[i].x;
        es += m * (0.5 * p.velocity[i].norm_squared() + p.cp[i] * p.temperature[i]);
    }
    (pg, eg, ps, es)
}

/// A closed periodic argon box drifting at 300 m/s with a parcel of `w_s` grains at rest at the
/// centre of each of its 5^3 cells, `coupling` twoWayIndirect or twoWayDirect.
pub fn balance_run(
    coupling: &str,
    simulators: f64,
    steps: usize,
    w_s: f64,
    seed: u64,
) -> RunResult<Balance> {
    let tmp = TempCase::new("balance");
    let dt = 2e-6;
    let o = PeriodicBox {
        cells: 5,
        size: 0.05,
        simulators,
        velocity: Vec3::new(300.0, 0.0, 0.0),
        dt,
        steps,
        cloud: Some((
            coupled_cloud(coupling, w_s, 1e-5, 3000.0, ""),
            cell_centres(5, 0.05),
        )),
        seed,
    };
    let clock = Instant::now();
    let (_case, mut scene) = periodic_scene(&tmp.0, &o)?;
    if scene.gas.is_none() || scene.cloud.is_none() {
        return Err(RunError::Other(
            "two-way-balance: expected a gas and a solid phase".into(),
        ));
    }
    let mut b = Balance::default();
    let mut before = Snapshot::default();
    let mut first = None;
    let (mut var_p, mut var_e) = (0.0, 0.0);
    for step in 1..=steps as u64 {
        let ctx = StepContext {
            seed,
            step,
            time: (step - 1) as f64 * dt,
            dt,
        };
        // The gas stages and the first step's injection, then the exchange and the rest.
        scene.step_until(Stage::Coupling, &ctx)?;
        if first.is_none() {
            first = Some(totals(gas_of(&scene), solid_of(&scene)));
        }
        before.take(gas_of(&scene));
        let (ip, ie) = {
            let k = coupling_of(&scene);
            (k.stats.gas_impulse.x, k.stats.gas_energy)
        };
        scene.step_from(Stage::Coupling, &ctx)?;
        let g = gas_of(&scene);
        let (dp, de) = gas_change(g, &before, &mut var_p, &mut var_e);
        b.work += g.p.len() as f64;
        let k = coupling_of(&scene);
        let (gp, ge) = (k.stats.gas_impulse.x - ip, k.stats.gas_energy - ie);
        b.gas_loss_p -= dp;
        b.gas_loss_e -= de;
        b.gain_p += gp;
        b.gain_e += ge;
        b.worst_step_p = b.worst_step_p.max((dp + gp).abs());
        b.worst_step_e = b.worst_step_e.max((de + ge).abs());
        b.deflections = k.stats.deflections;
    }
    let (pg0, eg0, ps0, es0) = first.unwrap_or_default();
    let (pg1, eg1, ps1, es1) = totals(gas_of(&scene), solid_of(&scene));
    b.total_dp = (pg1 + ps1) - (pg0 + ps0);
    b.total_de = (eg1 + es1) - (eg0 + es0);
    b.gas_p = pg0.abs();
    b.gas_e = eg0;
    b.sigma_p = var_p.sqrt();
    b.sigma_e = var_e.sqrt();
    b.wall_s = clock.elapsed().as_secs_f64();
    Ok(b)
}

/// The simulators' velocities and rotational energies before the solid step.
#[derive(Default)]
struct Snapshot {
    velocity: Vec<Vec3>,
    erot: Vec<f64>,
}

impl Snapshot {
    fn take(&mut self, g: &Gas) {
        self.velocity.clear();
        self.velocity.extend_from_slice(&g.p.velocity);
        self.erot.clear();
        self.erot.extend_from_slice(&g.p.erot);
    }
}

/// The gas's momentum (x) and energy change since `before`, the squares of the per-simulator
/// changes added to `var_p` and `var_e`.
fn gas_change(g: &Gas, before: &Snapshot, var_p: &mut f64, var_e: &mut f64) -> (f64, f64) {
    let (v0, r0) = (&before.velocity, &before.erot);
    let w = g.props.n_equivalent;
    let sp = &g.species().species;
    let (mut dp, mut de) = (0.0, 0.0);
    for j in 0..g.p.len() {
        let m = sp[g.p.species[j] as usize].mass;
        let a = w * m * (g.p.velocity[j].x - v0[j].x);
        let e = w
            * (0.5 * m * (g.p.velocity[j].norm_squared() - v0[j].norm_squared()) + g.p.erot[j]
                - r0[j]);
        dp += a;
        de += e;
        *var_p += a * a;
        *var_e += e * e;
    }
    (dp, de)
}

/// `two-way-balance`: momentum and energy, twoWayIndirect (conserving on average) and
/// twoWayDirect (conserving exactly).
pub fn two_way_balance(quick: bool) -> RunResult<Vec<CaseReport>> {
    let ladder: &[(f64, usize)] = if quick {
        &[(8000.0, 40), (16000.0, 80)]
    } else {
        &[(8000.0, 40), (16000.0, 80), (64000.0, 160), (128000.0, 320)]
    };
    let mut out = Vec::new();
    for coupling in ["twoWayIndirect", "twoWayDirect"] {
        let mut rp = Vec::new();
        let mut re = Vec::new();
        for (k, &(n, steps)) in ladder.iter().enumerate() {
            let b = balance_run(coupling, n, steps, 1e5, 300 + k as u64)?;
            let label = format!("simulators={n} steps={steps} deflections={}", b.deflections);
            let (tp, te) = if coupling == "twoWayDirect" {
                // Exact per deflection: round-off of the sums (1e-9 of the gas's total momentum
                // and energy, which the per-simulator sums carry).
                (1e-9 * b.gas_p / b.gain_p, 1e-9 * b.gas_e / b.gain_e.abs())
            } else {
                (
                    K_SIGMA * b.sigma_p / b.gain_p,
                    K_SIGMA * b.sigma_e / b.gain_e.abs(),
                )
            };
            let vp = b.gas_loss_p / b.gain_p;
            let ve = b.gas_loss_e / b.gain_e;
            rp.push(Rung {
                label: label.clone(),
                work: b.work,
                run_time_s: b.wall_s,
                value: vp,
                error: (vp - 1.0).abs(),
                tolerance: tp,
            });
            re.push(Rung {
                label,
                work: b.work,
                run_time_s: b.wall_s,
                value: ve,
                error: (ve - 1.0).abs(),
                tolerance: te,
            });
        }
        for (what, rungs) in [("momentum (x)", rp), ("energy", re)] {
            let pass = rungs.iter().all(|r| r.error <= r.tolerance);
            out.push(CaseReport {
                case: "two-way-balance".into(),
                quantity: format!("gas {what} loss / parcels' gain, {coupling}"),
                expected: 1.0,
                unit: "1".into(),
                rungs,
                pass,
                notes: vec![
                    "closed periodic argon box (5^3 cells, n = 1e20 m^-3, 300 K, drift 300 m/s \
                     along x, VHS), a parcel of 1e5 grains (10 um, 3000 kg/m3, 150 K) at rest \
                     in every cell; eps 0.1, alpha 0.89"
                        .into(),
                    if coupling == "twoWayDirect" {
                        "direct: each deflected simulator's momentum and energy change goes to \
                         its parcel, so the balance is exact; tolerance: round-off (1e-9 of the \
                         gas's total momentum and energy over the parcels' gain)"
                            .into()
                    } else {
                        "indirect: the parcels get the Gallis cell sum, the gas the sampled \
                         deflections (physics.md 2.1: equal on average); tolerance 4.5 sqrt(sum \
                         of the squared per-simulator changes) over the parcels' gain"
                            .into()
                    },
                ],
            });
        }
    }
    Ok(out)
}
