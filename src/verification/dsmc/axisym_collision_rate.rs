//! `rarefoam verify axisymCollisionRate`: the NTC pair count must use the cell's real-molecule
//! weight `Fn w_c / V_c` (V_c the volume of revolution) in the axisymmetric case of
//! [`super::axisym_case`]. In equilibrium the expected number of accepted collisions of a cell in a
//! step, given its N_c simulators, is `1/2 N_c (N_c - 1) (Fn w_c / V_c) <sigma_T c_r> dt` with
//! `<sigma_T c_r> = 4 d_ref^2 sqrt(pi k T_ref / m) (T / T_ref)^(1 - omega)` (physics.md 6.1:
//! nu = n <sigma_T c_r>). Measured: the accepted collisions of the run over the sum of that
//! expectation over the cells and steps (T the gas temperature of the step), after 20 warm-up
//! steps in which `dsmcSigmaTcRMax` grows to the cells' largest sigma_T c_r. Its statistical error
//! is that of a count, 1/sqrt(collisions) (the acceptances are Bernoulli given the candidates: the
//! true error is a little below); tolerance 4 sigma. Omitting the weight would give a ratio near
//! 1/5 with factor 10.

use super::axisym_case::{n_eq_for, prepare, sigma_cr_mean, temperature, write_case};
use super::axisym_case::{AxiCase, Opened, AR_MASS};
use crate::scene::RunResult;
use crate::verification::case_files::temp_case_dir;
use crate::verification::report::{all_within, CaseReport, Rung};
use std::fs;
use std::path::Path;
use std::time::Instant;

/// What [`collision_rate`] measured.
#[derive(Clone, Debug)]
pub struct RateResult {
    /// Accepted collisions over the run.
    pub collisions: f64,
    /// Their expectation given the cell populations (see the module documentation).
    pub expected: f64,
    /// Collisions per simulator and second over the kinetic-theory rate at the initial density
    /// (not conditioned on the cell populations: includes their fluctuations).
    pub nu_ratio: f64,
    pub particle_steps: f64,
    pub particles: usize,
    pub wall_s: f64,
}

/// The collision-rate measurement in a closed specular cylinder of `n` simulators, `warmup`
/// steps not counted then `steps` counted, weighting factor `factor`, seed `seed`, in `dir`
/// (created and removed). The warm-up lets `dsmcSigmaTcRMax` grow from dsmcInitialise's
/// estimate to the largest `sigma_T c_r` of the cell's pairs: until then a candidate above it is
/// accepted with probability 1 instead of its ratio, and the rate is low (by 2-3 % over the first
/// 40 steps in this case).
pub fn collision_rate(
    dir: &Path,
    n: f64,
    warmup: usize,
    steps: usize,
    factor: f64,
    seed: u64,
) -> RunResult<RateResult> {
    let mut o = AxiCase {
        max_factor: Some(factor),
        seed,
        ..Default::default()
    };
    o.n_eq = n_eq_for(&o, n);
    let _ = fs::remove_dir_all(dir);
    write_case(dir, &o)?;
    let t0 = Instant::now();
    let r = (|| {
        prepare(dir)?;
        let mut g = Opened::open(dir)?;
        let particles = g.gas.len();
        let (mut k, mut e, mut ps, mut nsum) = (0.0, 0.0, 0.0, 0.0);
        for s in 0..warmup + steps {
            ps += g.gas.len() as f64;
            g.step()?;
            if s < warmup {
                continue;
            }
            let gas = &g.gas;
            let t = temperature(gas, AR_MASS);
            let sc = sigma_cr_mean(t);
            let mut pairs = 0.0;
            for c in 0..gas.mesh.n_cells() {
                let nc = (gas.cell_start[c + 1] - gas.cell_start[c]) as f64;
                pairs += 0.5 * nc * (nc - 1.0) * gas.axi.real_per_volume[c];
            }
            e += pairs * sc * g.dt;
            k += gas.last_collisions as f64;
            nsum += gas.len() as f64 * sigma_cr_mean(t) * o.density * g.dt;
        }
        Ok(RateResult {
            collisions: k,
            expected: e,
            nu_ratio: 2.0 * k / nsum,
            particle_steps: ps,
            particles,
            wall_s: t0.elapsed().as_secs_f64(),
        })
    })();
    let _ = fs::remove_dir_all(dir);
    r
}

/// `rarefoam verify axisymCollisionRate`.
pub fn axisym_collision_rate(quick: bool) -> RunResult<Vec<CaseReport>> {
    let ladder: &[f64] = if quick {
        &[2e3, 4e3, 8e3]
    } else {
        &[5e3, 2e4, 8e4]
    };
    let steps = if quick { 40 } else { 100 };
    let mut rungs = Vec::new();
    let mut notes = Vec::new();
    for (i, &n) in ladder.iter().enumerate() {
        let r = collision_rate(
            &temp_case_dir("axirate", i as u64),
            n,
            20,
            steps,
            10.0,
            1 + i as u64,
        )?;
        let ratio = r.collisions / r.expected;
        let sigma = 1.0 / r.collisions.sqrt();
        notes.push(format!(
            "{} simulators: {:.0} collisions, measured/expected {ratio:.5} (sigma {sigma:.2e}); \
             collisions per simulator over the kinetic-theory rate at the initial density {:.5}",
            r.particles, r.collisions, r.nu_ratio
        ));
        rungs.push(Rung {
            label: format!("particles={} steps=20+{steps}", r.particles),
            work: r.particle_steps,
            run_time_s: r.wall_s,
            value: ratio,
            error: (ratio - 1.0).abs(),
            tolerance: 4.0 * sigma,
        });
    }
    notes
        .push("tolerance 4/sqrt(collisions): the counting error of the accepted collisions".into());
    let pass = all_within(&rungs);
    Ok(vec![CaseReport {
        case: "axisymCollisionRate".into(),
        quantity: "accepted NTC collisions / kinetic-theory expectation, axisymmetric with \
                   radial weighting factor 10"
            .into(),
        expected: 1.0,
        unit: "1".into(),
        rungs,
        pass,
        notes,
    }])
}
