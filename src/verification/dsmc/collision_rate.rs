//! `rarefoam verify collisionRate`: the equilibrium NTC collision rate of the VHS and VSS models
//! (physics.md 6.1, section 8 row 1) in the 0-D box, against the kinetic-theory count of the
//! box's pairs; and the Monte Carlo check of the pair-mean `<sigma_T c_r>` the tests use.

use super::collision_box::{build, properties_text, Box0D, Population, Temperatures};
use super::collision_box::{AR_SPARTA, H2O_BIRD, HE_BIRD};
use crate::dsmc::collision::Vec3;
use crate::dsmc::species::BOLTZMANN;
use crate::rng::{stream, Purpose};
use crate::scene::RunResult;
use crate::verification::report::{CaseReport, Rung};
use rand_distr::{Distribution, StandardNormal};
use std::time::Instant;

/// Result of one collision-rate run.
#[derive(Clone, Copy, Debug)]
pub struct RateRun {
    /// Accepted collisions over the counted steps.
    pub collisions: u64,
    /// Expected (kinetic theory) over the same steps.
    pub expected: f64,
    /// Molecule-steps of work.
    pub work: f64,
    pub wall_s: f64,
}

impl RateRun {
    /// measured / expected.
    pub fn ratio(&self) -> f64 {
        self.collisions as f64 / self.expected
    }
    /// One-sigma relative statistical error: Poisson, 1/sqrt(N) (an upper bound: the acceptance
    /// draws are binomial, whose variance is lower).
    pub fn sigma(&self) -> f64 {
        1.0 / (self.collisions.max(1) as f64).sqrt()
    }
}

/// Equilibrium collision rate of `pop` at `t` (K). The cell maxima start at 1.5 times the
/// largest `sigma_T c_r` of the cell's pairs; 50 steps (2.5 collisions per molecule) let them
/// settle, then `steps` are counted. (Starting from dsmcFoam's `pi d^2 c_mp` instead, the maxima are
/// exceeded while they are learnt, and the truncated acceptance loses 0.1-0.3 % of the collisions
/// over the first few collisions per molecule.) The time step gives about 2 % collisions per molecule per step.
pub fn collision_rate_run(
    text: &str,
    pop: &Population,
    t: f64,
    steps: u64,
    seed: u64,
) -> RunResult<RateRun> {
    let (table, model) = build(text)?;
    let mut b = Box0D::new(table, model, pop, Temperatures::equal(t), seed);
    b.shuffle = false;
    // dt from the single-pair collision frequency of the whole box.
    let per_step_at_unit = b.expected_collisions_per_step(t, 1.0);
    let dt = 0.05 * b.len() as f64 / per_step_at_unit;
    b.prime_sigma_max(1.5);
    let warmup = 50;
    let start = Instant::now();
    for s in 0..warmup {
        b.step(dt, s);
    }
    let mut collisions = 0;
    for s in warmup..warmup + steps {
        collisions += b.step(dt, s);
    }
    Ok(RateRun {
        collisions,
        expected: b.expected_collisions_per_step(t, dt) * steps as f64,
        work: (b.len() as u64 * (steps + warmup)) as f64,
        wall_s: start.elapsed().as_secs_f64(),
    })
}

/// The collision frequency `nu = n <sigma c_r>` of a single gas, s^-1 (physics.md 6.1).
pub fn nu_single(text: &str, n: f64, t: f64) -> RunResult<f64> {
    let (_, model) = build(text)?;
    Ok(n * model.pair(0, 0).mean_sigma_tc_r(t, model.t_ref))
}

/// Monte Carlo `<sigma_T c_r>` over `samples` Maxwellian pairs at `t`, divided by the closed form;
/// returns (ratio, one-sigma of the ratio).
pub fn mc_mean_sigma_cr(
    text: &str,
    p: usize,
    q: usize,
    t: f64,
    samples: usize,
    seed: u64,
) -> RunResult<(f64, f64)> {
    let (table, model) = build(text)?;
    let mut rng = stream(seed, 0, Purpose::Other, 0);
    let sd = |s: usize| (BOLTZMANN * t / table.species[s].mass).sqrt();
    let (sp, sq) = (sd(p), sd(q));
    let (mut s1, mut s2) = (0.0, 0.0);
    for _ in 0..samples {
        let mut g = Vec3::zeros();
        for k in 0..3 {
            let a: f64 = StandardNormal.sample(&mut rng);
            let b: f64 = StandardNormal.sample(&mut rng);
            g[k] = a * sp - b * sq;
        }
        let x = model.sigma_tc_r(p, q, g.norm_squared());
        s1 += x;
        s2 += x * x;
    }
    let nf = samples as f64;
    let mean = s1 / nf;
    let var = (s2 / nf - mean * mean).max(0.0);
    let exact = model.pair(p, q).mean_sigma_tc_r(t, model.t_ref);
    Ok((mean / exact, (var / nf).sqrt() / exact))
}

/// `rarefoam verify collisionRate`: VHS (H2O Bird set, argon), VSS (argon, SPARTA set) and a
/// He-Ar VSS mixture, each on a ladder of growing molecule numbers. Error: |measured/expected - 1|;
/// tolerance 4 sigma of the Poisson count (plus nothing else: the expected count is exact).
pub fn collision_rate(quick: bool) -> RunResult<Vec<CaseReport>> {
    let ladder: &[usize] = if quick {
        &[200, 800, 3200]
    } else {
        &[500, 2000, 8000, 32000]
    };
    let steps = 50;
    let t = 300.0;
    let n = 1e21;
    let vhs_h2o = properties_text(&[H2O_BIRD], "VariableHardSphere", "Tref 273;");
    let vhs_ar = properties_text(&[AR_SPARTA], "VariableHardSphere", "Tref 273.15;");
    let vss_ar = properties_text(&[AR_SPARTA], "VariableSoftSphere", "Tref 273.15;");
    let vss_mix = properties_text(&[AR_SPARTA, HE_BIRD], "VariableSoftSphere", "Tref 273.15;");
    let cases: [(&str, &str, &String, &[f64]); 4] = [
        (
            "collision-rate-vhs-h2o",
            "VHS H2O (Bird), omega 1",
            &vhs_h2o,
            &[1.0],
        ),
        (
            "collision-rate-vhs",
            "VHS argon, omega 0.81",
            &vhs_ar,
            &[1.0],
        ),
        (
            "collision-rate-vss",
            "VSS argon, omega 0.81, alpha 1.4",
            &vss_ar,
            &[1.0],
        ),
        (
            "collision-rate-mixture",
            "VSS Ar-He 50/50 (pair-mean d, omega; reduced mass)",
            &vss_mix,
            &[0.5, 0.5],
        ),
    ];
    let mut out = Vec::new();
    for (name, what, text, frac) in cases {
        let mut rungs = Vec::new();
        let mut pass = true;
        for (i, &cells) in ladder.iter().enumerate() {
            let pop = Population {
                fractions: frac,
                cells,
                ppc: 20,
                n,
            };
            let r = collision_rate_run(text, &pop, t, steps, 11 + i as u64)?;
            let err = (r.ratio() - 1.0).abs();
            let tol = 4.0 * r.sigma();
            pass &= err <= tol;
            rungs.push(Rung::new(
                format!("molecules={} steps={}", cells * 20, steps),
                r.work,
                r.wall_s,
                r.ratio(),
                err,
                tol,
            ));
        }
        let mut notes = vec![
            format!("{what}; 300 K, n = 1e21 m^-3, 20 molecules per cell"),
            "value: accepted collisions / kinetic-theory count sum N_pq (F_N/V) <sigma c_r>_pq dt"
                .to_string(),
        ];
        if name == "collision-rate-vhs-h2o" {
            notes.push(format!(
                "nu(300 K) = {:.4e} s^-1 (physics.md 6.2: 8.41e5)",
                nu_single(text, n, t)?
            ));
        }
        out.push(CaseReport {
            case: name.to_string(),
            quantity: "collision count ratio".to_string(),
            expected: 1.0,
            unit: "1".to_string(),
            rungs,
            pass,
            notes,
        });
    }
    Ok(out)
}
