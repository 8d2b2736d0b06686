//! `rarefoam verify rotationalRelaxation`: the Larsen-Borgnakke rotational relaxation rate
//! (physics.md 8 row 2) in the 0-D box, against the closed forms of the independent and the
//! serial (dsmcFoam, Bird's INELRS) procedures.

use super::collision_box::{build, properties_text, Box0D, Population, Temperatures};
use crate::scene::RunResult;
use crate::verification::report::{mean_se, CaseReport, Rung};
use std::time::Instant;

/// Result of a rotational-relaxation run.
#[derive(Clone, Debug)]
pub struct RelaxRun {
    /// Fitted d ln(T_tr - T_rot) / d n_c.
    pub slope: f64,
    /// (n_c, T_tr, T_rot) per step.
    pub history: Vec<(f64, f64, f64)>,
    pub work: f64,
    pub wall_s: f64,
}

/// The Larsen-Borgnakke relaxation rate `d ln(T_tr - T_rot)/dn_c` for constant Z (physics.md 8
/// row 2) when both molecules relax independently: `-(1 + zeta/3)(5/2 - omega) /
/// ((zeta/2 + 5/2 - omega) Z)`.
pub fn lb_rate_independent(zeta: f64, omega: f64, z: f64) -> f64 {
    let (a, b) = (2.5 - omega, 0.5 * zeta);
    -(1.0 + zeta / 3.0) * a / ((a + b) * z)
}

/// The same rate for the serial procedure of dsmcFoam and Bird's INELRS, where the second molecule
/// of a pair relaxes against the translational energy the first one left (derived in
/// docs/collisions.md; exact for Maxwell molecules, omega = 1, whose collision-weighted mean E_t is
/// (3/2) k T_tr for any velocity distribution): the independent rate times
/// `1 - zeta / (4 (zeta/2 + 5/2 - omega) Z)`.
pub fn lb_rate_serial(zeta: f64, omega: f64, z: f64) -> f64 {
    let (a, b) = (2.5 - omega, 0.5 * zeta);
    lb_rate_independent(zeta, omega, z) * (1.0 - b / (2.0 * (a + b) * z))
}

/// Rotational relaxation of a gas with `zeta`, `omega`, `Z_rot` from T_tr0 = 600 K, T_rot0 = 200 K
/// in `n_molecules` molecules (cells of 20), until the difference has fallen by e^2; fit of
/// ln(T_tr - T_rot) against collisions per molecule by least squares.
pub fn rotational_relaxation_run(
    zeta: f64,
    omega: f64,
    z: f64,
    n_molecules: usize,
    seed: u64,
) -> RunResult<RelaxRun> {
    let sp = format!(
        "M {{ mass 29.9e-27; diameter 5.78e-10; internalDegreesOfFreedom {zeta}; omega {omega}; }}"
    );
    let text = properties_text(
        &[&sp],
        "LarsenBorgnakkeVariableHardSphere",
        &format!("Tref 273; relaxationCollisionNumber {z};"),
    );
    let (table, model) = build(&text)?;
    let ppc = 20;
    let cells = n_molecules.div_ceil(ppc);
    let n = 1e21;
    let (t0, r0) = (600.0, 200.0);
    let pop = Population {
        fractions: &[1.0],
        cells,
        ppc,
        n,
    };
    let temps = Temperatures {
        tr: t0,
        rot: r0,
        vib: 0.0,
    };
    let mut b = Box0D::new(table, model, &pop, temps, seed);
    let t_mean = (3.0 * t0 + zeta * r0) / (3.0 + zeta);
    let nu = n * b.model.pair(0, 0).mean_sigma_tc_r(t_mean, b.model.t_ref);
    let dt = 0.05 / nu;
    let start = Instant::now();
    let d0 = b.t_tr() - b.t_rot();
    let mut history = vec![(0.0, b.t_tr(), b.t_rot())];
    let mut coll = 0u64;
    let mut step = 0;
    loop {
        step += 1;
        coll += b.step(dt, step);
        let (tt, tr) = (b.t_tr(), b.t_rot());
        let nc = 2.0 * coll as f64 / b.len() as f64;
        history.push((nc, tt, tr));
        if tt - tr < d0 * (-2.0f64).exp() || step > 100_000 {
            break;
        }
    }
    // Least-squares slope of ln(D) on n_c.
    let pts: Vec<(f64, f64)> = history
        .iter()
        .filter(|h| h.1 > h.2)
        .map(|h| (h.0, (h.1 - h.2).ln()))
        .collect();
    let k = pts.len() as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / k;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / k;
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    Ok(RelaxRun {
        slope: sxy / sxx,
        history,
        work: (b.len() * step as usize) as f64,
        wall_s: start.elapsed().as_secs_f64(),
    })
}

/// `rarefoam verify rotationalRelaxation`: zeta = 3, omega = 1, Z_rot = 5; value the fitted
/// d ln(T_tr - T_rot)/dn_c (mean of replicas), expected the serial-LB rate (-0.190), tolerance
/// 4 standard errors of the replica mean.
pub fn rotational_relaxation(quick: bool) -> RunResult<Vec<CaseReport>> {
    let ladder: &[usize] = if quick {
        &[4000, 16000, 64000]
    } else {
        &[4000, 16000, 64000, 256000]
    };
    let replicas = 6;
    let expected = lb_rate_serial(3.0, 1.0, 5.0);
    let mut rungs = Vec::new();
    let mut pass = true;
    for &nm in ladder {
        let mut slopes = Vec::new();
        let (mut work, mut wall) = (0.0, 0.0);
        for r in 0..replicas {
            let run = rotational_relaxation_run(3.0, 1.0, 5.0, nm, 100 + r)?;
            slopes.push(run.slope);
            work += run.work;
            wall += run.wall_s;
        }
        let (m, sem) = mean_se(&slopes);
        let tol = 4.0 * sem / expected.abs();
        let err = (m / expected - 1.0).abs();
        pass &= err <= tol;
        rungs.push(Rung::new(
            format!("molecules={nm} replicas={replicas}"),
            work,
            wall,
            m,
            err,
            tol,
        ));
    }
    Ok(vec![CaseReport {
        case: "rotational-relaxation".to_string(),
        quantity: "d ln(T_tr - T_rot) / d n_c".to_string(),
        expected,
        unit: "1".to_string(),
        rungs,
        pass,
        notes: vec![
            format!(
                "zeta 3, omega 1, Z_rot 5, from T_tr 600 K, T_rot 200 K; independent-relaxation rate {:.4} (physics.md 8 row 2), serial LB (dsmcFoam, Bird INELRS) {:.4}",
                lb_rate_independent(3.0, 1.0, 5.0),
                expected
            ),
            "error relative to the serial rate; tolerance 4 standard errors of the replica mean".to_string(),
        ],
    }])
}
