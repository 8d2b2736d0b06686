//! `rarefoam verify vibrationalEquilibrium`: H2O with three quantised vibrational modes
//! (physics.md 8 row 3) relaxes in the 0-D box to the equilibrium temperature its energy gives.

use super::collision_box::{build, properties_text, Box0D, Population, Temperatures, H2O_BIRD_VIB};
use crate::dsmc::species::BOLTZMANN;
use crate::scene::RunResult;
use crate::verification::report::{CaseReport, Rung};
use std::time::Instant;

/// The equilibrium temperature of a gas of 3 translational, `zeta` rotational degrees of freedom
/// and harmonic modes `theta` whose energy per molecule is `e_per_k` (J/k = K):
/// `3/2 T + zeta/2 T + sum theta/(exp(theta/T) - 1) = e_per_k` (bisection).
pub fn equilibrium_temperature(zeta: f64, theta: &[f64], e_per_k: f64) -> f64 {
    let f = |t: f64| {
        (1.5 + 0.5 * zeta) * t + theta.iter().map(|&th| th / (th / t).exp_m1()).sum::<f64>()
            - e_per_k
    };
    let (mut lo, mut hi) = (1e-3, e_per_k / (1.5 + 0.5 * zeta) + 1.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Result of the vibrational-equilibrium run.
#[derive(Clone, Debug)]
pub struct EquilibriumRun {
    pub t_eq: f64,
    /// Time averages over the sampling steps.
    pub t_tr: f64,
    pub t_rot: f64,
    /// Mean levels per mode, and the vibrational temperatures they give.
    pub mean_levels: Vec<f64>,
    pub t_vib: Vec<f64>,
    /// Fraction of molecules in levels 0..4 of each mode (time averaged).
    pub populations: Vec<[f64; 5]>,
    /// Independent molecule samples behind the averages (molecules x decorrelated samples).
    pub samples: f64,
    pub energy_drift: f64,
    pub work: f64,
    pub wall_s: f64,
}

/// H2O with three quantised modes from T_tr 3000 K, T_rot = T_vib = 300 K (physics.md 8 row 3):
/// LB with Z_rot = 5 and constant Z_v = 5 (so that the box reaches equilibrium in a few tens of
/// collisions per molecule); 60 collisions per molecule to equilibrate, then sampled once every
/// 5 collisions per molecule over 100 more.
pub fn vibrational_equilibrium_run(n_molecules: usize, seed: u64) -> RunResult<EquilibriumRun> {
    let text = properties_text(
        &[H2O_BIRD_VIB],
        "LarsenBorgnakkeVariableHardSphere",
        "Tref 273; relaxationCollisionNumber 5; vibrationalRelaxation constant; \
         vibrationalRelaxationCollisionNumber 5;",
    );
    let (table, model) = build(&text)?;
    let ppc = 20;
    let cells = n_molecules.div_ceil(ppc);
    let n = 1e21;
    let pop = Population {
        fractions: &[1.0],
        cells,
        ppc,
        n,
    };
    let temps = Temperatures {
        tr: 3000.0,
        rot: 300.0,
        vib: 300.0,
    };
    let mut b = Box0D::new(table, model, &pop, temps, seed);
    let sp = b.table.species[0].clone();
    let n_mol = b.len() as f64;
    let e0 = b.total_energy();
    // Energy per molecule in the centre-of-mass frame (the box's momentum is not exactly zero).
    let p = b.momentum();
    let m_tot = sp.mass * n_mol;
    let e_cm = e0 - 0.5 * p.norm_squared() / m_tot;
    let t_eq = equilibrium_temperature(sp.rot_dof, &sp.vib_theta, e_cm / n_mol / BOLTZMANN);
    let nu = n * b.model.pair(0, 0).mean_sigma_tc_r(t_eq, b.model.t_ref);
    // A quarter of a collision per molecule per step: the box has no motion, so the step length
    // only sets how often the molecules are shuffled between cells.
    let dt = 0.25 / nu;
    let start = Instant::now();
    let mut coll = 0u64;
    let mut step = 0u64;
    let nc = |c: u64| 2.0 * c as f64 / n_mol;
    while nc(coll) < 60.0 {
        step += 1;
        coll += b.step(dt, step);
    }
    let modes = sp.vib_modes();
    let mut acc_tt = 0.0;
    let mut acc_tr = 0.0;
    let mut acc_lv = vec![0.0; modes];
    let mut acc_pop = vec![[0.0; 5]; modes];
    let mut n_samples = 0;
    let mut next = nc(coll);
    while n_samples < 10 {
        step += 1;
        coll += b.step(dt, step);
        if nc(coll) >= next {
            next += 10.0;
            n_samples += 1;
            acc_tt += b.t_tr();
            acc_tr += b.t_rot();
            let stride = b.table.vib_stride;
            for m in 0..modes {
                acc_lv[m] += b.mean_level(0, m);
                for i in 0..b.len() {
                    let l = b.vib[i * stride + m] as usize;
                    if l < 5 {
                        acc_pop[m][l] += 1.0 / n_mol;
                    }
                }
            }
        }
    }
    let k = n_samples as f64;
    let mean_levels: Vec<f64> = acc_lv.iter().map(|x| x / k).collect();
    let t_vib = (0..modes)
        .map(|m| sp.vibrational_temperature(m, mean_levels[m]))
        .collect();
    Ok(EquilibriumRun {
        t_eq,
        t_tr: acc_tt / k,
        t_rot: acc_tr / k,
        t_vib,
        mean_levels,
        populations: acc_pop
            .iter()
            .map(|p| {
                let mut q = *p;
                q.iter_mut().for_each(|x| *x /= k);
                q
            })
            .collect(),
        samples: n_mol * k,
        energy_drift: (b.total_energy() - e0) / e0,
        work: n_mol * step as f64,
        wall_s: start.elapsed().as_secs_f64(),
    })
}

/// `rarefoam verify vibrationalEquilibrium`: H2O with three quantised modes (physics.md 8 row 3);
/// value T_tr, error |T_tr/T_eq - 1|; the tolerance is 4 sigma of the time average, with sigma of
/// one sample `T_eq sqrt(2/(3N))` (canonical; an upper bound in the closed box) and the 10 samples
/// (10 collisions per molecule apart) taken as independent.
pub fn vibrational_equilibrium(quick: bool) -> RunResult<Vec<CaseReport>> {
    let ladder: &[usize] = if quick {
        &[2000, 8000, 32000]
    } else {
        &[2000, 8000, 32000, 128000]
    };
    let mut rungs = Vec::new();
    let mut pass = true;
    let mut t_eq = 0.0;
    let mut notes = Vec::new();
    for (i, &nm) in ladder.iter().enumerate() {
        let r = vibrational_equilibrium_run(nm, 200 + i as u64)?;
        t_eq = r.t_eq;
        let sigma = (2.0 / (3.0 * r.samples)).sqrt();
        let err = (r.t_tr / r.t_eq - 1.0).abs();
        let tol = 4.0 * sigma;
        pass &= err <= tol;
        notes.push(format!(
            "N={nm}: T_tr {:.1} K, T_rot {:.1} K, mean levels {:?} (expected {:?}), T_vib {:?}",
            r.t_tr,
            r.t_rot,
            r.mean_levels
                .iter()
                .map(|x| (x * 1e4).round() / 1e4)
                .collect::<Vec<_>>(),
            [2294.0f64, 5262.0, 5404.0]
                .iter()
                .map(|th| {
                    let x = (-th / r.t_eq).exp();
                    ((x / (1.0 - x)) * 1e4).round() / 1e4
                })
                .collect::<Vec<_>>(),
            r.t_vib.iter().map(|x| x.round()).collect::<Vec<_>>()
        ));
        rungs.push(Rung::new(
            format!("molecules={nm}"),
            r.work,
            r.wall_s,
            r.t_tr,
            err,
            tol,
        ));
    }
    notes.insert(
        0,
        format!(
            "T_eq = {t_eq:.2} K solved from the box's energy (the energy balance with theta = 2294, 5262, 5404 K, physics.md 8 row 3: 1390.18 K from the start state)"
        ),
    );
    Ok(vec![CaseReport {
        case: "vibrational-equilibrium-h2o".to_string(),
        quantity: "T_tr at equilibrium".to_string(),
        expected: t_eq,
        unit: "K".to_string(),
        rungs,
        pass,
        notes,
    }])
}
