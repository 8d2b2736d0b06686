//! `rarefoam verify stiff-drag`: parcels whose momentum relaxation time is 1000 times shorter
//! than the step, at rest in the drifting periodic argon box ([`super::periodic_box`]), relax to
//! the gas velocity without overshoot under the exact exponential drag integrator.

use super::periodic_box::{cell_centres, coupled_cloud, gas_of, periodic_scene, solid_of};
use super::periodic_box::{PeriodicBox, AR_MASS, K_SIGMA, N_GAS, T_GAS};
use crate::foam::mesh_io::Vec3;
use crate::scene::{RunResult, StepContext};
use crate::solid::gallis::K_B;
use crate::verification::case_files::TempCase;
use crate::verification::report::{CaseReport, Rung};
use std::time::Instant;

/// `stiff-drag`: parcels at rest in the drifting periodic gas (300 m/s), oneWay coupling, with
/// a momentum relaxation time (Epstein, physics.md 1.3) 1000 times shorter than the step. The
/// exact exponential integrator (one Newton step of the drag per step, stable for any step)
/// must bring them to the gas velocity without passing it: no step's mean parcel velocity above
/// the gas velocity by more than 4.5 standard errors (the parcels' scatter over the cells, the
/// noise of each cell's zero-force velocity), the last step within 4.5 of them, nothing
/// non-finite.
pub fn stiff_drag(quick: bool) -> RunResult<Vec<CaseReport>> {
    let ladder: &[(f64, usize)] = if quick {
        &[(8000.0, 10), (32000.0, 10)]
    } else {
        &[(8000.0, 10), (32000.0, 20), (128000.0, 40)]
    };
    let (d, dt, u) = (1e-7, 2e-6, 300.0);
    let (eps, alpha, tr) = (0.1, 0.89, 0.5);
    let r = 0.5 * d;
    let cbar = (8.0 * K_B * T_GAS / (std::f64::consts::PI * AR_MASS)).sqrt();
    let beta = 4.0 * std::f64::consts::PI / 3.0
        * r
        * r
        * N_GAS
        * AR_MASS
        * cbar
        * (1.0
            + 4.0 / 9.0 * (1.0 - eps) * (1.0 - alpha)
            + std::f64::consts::PI / 8.0 * (1.0 - eps) * alpha * f64::sqrt(tr));
    let tau = dt / 1000.0;
    let rho = tau * beta / (std::f64::consts::PI * d * d * d / 6.0);
    let mut rungs = Vec::new();
    let mut pass = true;
    let parcels = StiffParcels { d, rho, dt, u };
    for (k, &(n, steps)) in ladder.iter().enumerate() {
        let (rung, ok) = stiff_drag_rung(&parcels, n, steps, 500 + k as u64)?;
        pass &= ok;
        rungs.push(rung);
    }
    Ok(vec![CaseReport {
        case: "stiff-drag".into(),
        quantity: "mean parcel velocity / gas velocity, every step (value: mean over steps)".into(),
        expected: 1.0,
        unit: "1".into(),
        rungs,
        pass,
        notes: vec![format!(
            "100 nm parcels of density {rho:.3e} kg/m3 so that the Epstein relaxation time is \
                 dt/1000 (dt = 2e-6 s), at rest at t = 0 in argon drifting at 300 m/s, oneWay; \
                 error: the worst overshoot of the mean parcel velocity over U, or at the last \
                 step |mean v/U - 1|; tolerance 4.5 standard errors of that step's parcel mean \
                 (over the 125 cells)"
        )],
    }])
}

/// The parcels of `stiff-drag` and the gas they sit in.
#[derive(Clone, Copy)]
struct StiffParcels {
    /// Diameter, m.
    d: f64,
    /// Density, kg/m^3.
    rho: f64,
    /// Time step, s.
    dt: f64,
    /// Gas drift along x, m/s.
    u: f64,
}

/// One rung: `n` simulators for `steps` steps; the rung and whether it passed.
fn stiff_drag_rung(p: &StiffParcels, n: f64, steps: usize, seed: u64) -> RunResult<(Rung, bool)> {
    let StiffParcels { d, rho, dt, u } = *p;
    let tmp = TempCase::new("stiff");
    let o = PeriodicBox {
        cells: 5,
        size: 0.05,
        simulators: n,
        velocity: Vec3::new(u, 0.0, 0.0),
        dt,
        steps,
        cloud: Some((
            coupled_cloud("oneWay", 1.0, d, rho, ""),
            cell_centres(5, 0.05),
        )),
        seed,
    };
    let clock = Instant::now();
    let (_case, mut scene) = periodic_scene(&tmp.0, &o)?;
    let mut worst: f64 = 0.0;
    let mut worst_tol: f64 = f64::INFINITY;
    let mut all = Vec::new();
    let mut work = 0.0;
    let mut finite = true;
    let mut u_gas = u;
    for step in 1..=steps as u64 {
        let ctx = StepContext {
            seed,
            step,
            time: (step - 1) as f64 * dt,
            dt,
        };
        scene.step(&ctx)?;
        let g = gas_of(&scene);
        u_gas = g.p.velocity.iter().map(|v| v.x).sum::<f64>() / g.p.len() as f64;
        work += g.p.len() as f64;
        let s = solid_of(&scene);
        let v: Vec<f64> = s.parcels.velocity.iter().map(|v| v.x).collect();
        finite &= s.parcels.first_non_finite().is_none();
        let m = v.iter().sum::<f64>() / v.len() as f64;
        let se = (v.iter().map(|x| (x - m).powi(2)).sum::<f64>()
            / (v.len() as f64 - 1.0)
            / v.len() as f64)
            .sqrt();
        // Overshoot (any step above the gas velocity), and at the last step the distance
        // from it (the first step from rest is a Newton step of the nonlinear drag and may
        // land short; the next ones converge).
        let dev = if step == steps as u64 {
            (m - u_gas).abs()
        } else {
            (m - u_gas).max(0.0)
        };
        if worst == 0.0 || dev / se > worst / worst_tol {
            worst = dev;
            worst_tol = K_SIGMA * se;
        }
        all.push(m / u_gas);
    }
    let value = all.iter().sum::<f64>() / all.len() as f64;
    let ok = finite && worst <= worst_tol;
    let rung = Rung {
        label: format!("simulators={n} steps={steps} tau/dt=1e-3"),
        work,
        run_time_s: clock.elapsed().as_secs_f64(),
        value,
        error: if finite { worst / u_gas } else { f64::INFINITY },
        tolerance: worst_tol / u_gas,
    };
    Ok((rung, ok))
}
