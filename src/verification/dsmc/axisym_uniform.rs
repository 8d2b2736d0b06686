//! `rarefoam verify axisymUniform`: a stationary gas in the closed specular cylinder of
//! [`super::axisym_case`] must stay uniform per unit volume of revolution, whatever the weights
//! (the classic failure of radial weighting is a density dip or pile-up near the axis). Per radial
//! bin, the time-averaged real number density over the whole domain's; the error is the largest
//! |bin / domain - 1| and its sigma the standard error from independent replicas (seeds): clones
//! are correlated with their originals, so a Poisson error would be wrong.

use super::axisym_case::{n_eq_for, prepare, radial_bins, temperature, write_case};
use super::axisym_case::{AxiCase, Opened, AR_MASS};
use crate::scene::RunResult;
use crate::verification::case_files::temp_case_dir;
use crate::verification::report::{all_within, mean_se, CaseReport, Rung};
use std::fs;
use std::path::Path;
use std::time::Instant;

/// What [`uniform`] measured in one replica.
#[derive(Clone, Debug)]
pub struct UniformResult {
    /// Per radial bin: time-averaged real number density over the domain's.
    pub shape: Vec<f64>,
    /// Time-averaged domain number density over the initial one.
    pub density: f64,
    /// Time-averaged temperature, K.
    pub temperature: f64,
    pub particle_steps: f64,
    pub particles: usize,
}

/// One replica of the stationary gas in the closed specular cylinder.
#[derive(Clone, Copy, Debug)]
pub struct UniformRun {
    /// Simulators at the start.
    pub simulators: f64,
    pub steps: usize,
    /// The first `skip` steps are not averaged.
    pub skip: usize,
    /// `maxRadialWeightingFactor`.
    pub factor: f64,
    /// Equal radial bins.
    pub bins: usize,
    pub seed: u64,
    /// `false`: the weights are kept but no simulator is cloned or deleted on a weight change
    /// (the classic mistake, for the negative control of the test).
    pub clone_delete: bool,
}

/// Run the replica `u` in `dir` (created and removed).
pub fn uniform(dir: &Path, u: &UniformRun) -> RunResult<UniformResult> {
    let UniformRun {
        simulators: n,
        steps,
        skip,
        factor,
        bins,
        seed,
        clone_delete,
    } = *u;
    let mut o = AxiCase {
        max_factor: Some(factor),
        seed,
        ..Default::default()
    };
    o.n_eq = n_eq_for(&o, n);
    let _ = fs::remove_dir_all(dir);
    write_case(dir, &o)?;
    let r = (|| {
        prepare(dir)?;
        let mut g = Opened::open(dir)?;
        if !clone_delete {
            g.gas.axi.weighted = false;
        }
        let particles = g.gas.len();
        let mut real = vec![0.0; bins];
        let mut vol = vec![0.0; bins];
        let (mut tsum, mut ps, mut count) = (0.0, 0.0, 0.0);
        for s in 0..steps {
            ps += g.gas.len() as f64;
            g.step()?;
            if s < skip {
                continue;
            }
            let (re, v) = radial_bins(&g.gas, bins, o.radius);
            for (a, x) in real.iter_mut().zip(&re) {
                *a += x;
            }
            vol.copy_from_slice(&v);
            tsum += temperature(&g.gas, AR_MASS);
            count += 1.0;
        }
        let total: f64 = real.iter().sum::<f64>() / vol.iter().sum::<f64>();
        Ok(UniformResult {
            shape: (0..bins).map(|b| real[b] / vol[b] / total).collect(),
            density: total / count / o.density,
            temperature: tsum / count,
            particle_steps: ps,
            particles,
        })
    })();
    let _ = fs::remove_dir_all(dir);
    r
}

/// `rarefoam verify axisymUniform`.
pub fn axisym_uniform(quick: bool) -> RunResult<Vec<CaseReport>> {
    let ladder: &[f64] = if quick {
        &[2e3, 4e3, 8e3]
    } else {
        &[4e3, 1.6e4, 6.4e4]
    };
    let (steps, skip, bins) = (120, 20, 8);
    let replicas = 6;
    let mut rungs = Vec::new();
    let mut notes = Vec::new();
    for (i, &n) in ladder.iter().enumerate() {
        let t0 = Instant::now();
        let mut shapes = vec![Vec::new(); bins];
        let mut work = 0.0;
        let mut particles = 0;
        for k in 0..replicas {
            let run = UniformRun {
                simulators: n,
                steps,
                skip,
                factor: 10.0,
                bins,
                seed: 1 + k as u64,
                clone_delete: true,
            };
            let r = uniform(&temp_case_dir("axiuni", (i * 100 + k) as u64), &run)?;
            work += r.particle_steps;
            particles = r.particles;
            for (s, x) in shapes.iter_mut().zip(&r.shape) {
                s.push(*x);
            }
        }
        // The bin with the largest deviation, and its replica standard error.
        let (mut err, mut se_at, mut tmax) = (0.0f64, 0.0, 0.0f64);
        for s in &shapes {
            let (m, se) = mean_se(s);
            if (m - 1.0).abs() > err {
                err = (m - 1.0).abs();
                se_at = se;
            }
            tmax = tmax.max((m - 1.0).abs() / se.max(1e-300));
        }
        notes.push(format!(
            "{particles} simulators x {replicas} replicas: max |bin/domain - 1| {err:.2e} \
             (standard error {se_at:.2e}), max |t| {tmax:.2}"
        ));
        rungs.push(Rung {
            label: format!("particles={particles} replicas={replicas} steps={steps}"),
            work,
            run_time_s: t0.elapsed().as_secs_f64(),
            value: 1.0 + err,
            error: err,
            // Student t with 5 degrees of freedom (6 replicas), two-sided 1e-3 over the 8
            // bins (Bonferroni: 1.25e-4 each): 10.67.
            tolerance: 10.67 * se_at,
        });
    }
    let pass = all_within(&rungs);
    Ok(vec![CaseReport {
        case: "axisymUniform".into(),
        quantity: "largest |radial-bin number density / domain number density - 1| of a \
                   stationary gas, radial weighting factor 10"
            .into(),
        expected: 1.0,
        unit: "1".into(),
        rungs,
        pass,
        notes,
    }])
}
