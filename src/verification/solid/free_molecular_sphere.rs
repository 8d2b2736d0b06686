//! `rarefoam verify fm-drag-sphere` and `fm-heat-sphere`: the free-molecular force and heat of
//! physics.md 1.3 (Gallis cell sums, the production `cell_sum`) on a fixed sphere at rest in every
//! cell of the drifting periodic argon box ([`super::periodic_box`]), for the speed ratios of the
//! table and four surfaces, against the closed forms at the gas's own U and T.

use super::periodic_box::{batch_mean, gas_of, periodic_scene, PeriodicBox};
use super::periodic_box::{AR_MASS, K_SIGMA, N_GAS, T_GAS};
use crate::dsmc::gas::Gas;
use crate::foam::mesh_io::Vec3;
use crate::scene::{RunResult, StepContext};
use crate::solid::gallis::{
    cell_sum, drag_coefficient, heat_hat, speed_moments, Exchange, GasCell, Surface, K_B,
};
use crate::verification::case_files::TempCase;
use crate::verification::report::{CaseReport, Rung};
use std::time::Instant;

/// The table of physics.md 1.3.
pub const S_TABLE: [f64; 6] = [0.1, 0.5, 1.0, 2.0, 5.0, 10.0];

/// The surfaces and sphere temperatures tried: (label, surface, T_p/T nominal).
pub fn fm_surfaces() -> Vec<(&'static str, Surface, f64)> {
    let diffuse = Surface {
        specular: 0.0,
        accommodation: 1.0,
    };
    vec![
        ("diffuse Tp=T", diffuse, 1.0),
        ("diffuse Tp=T/2", diffuse, 0.5),
        (
            "specular",
            Surface {
                specular: 1.0,
                accommodation: 1.0,
            },
            1.0,
        ),
        (
            "eps=0.2 alpha=0.89 Tp=T/2",
            Surface {
                specular: 0.2,
                accommodation: 0.89,
            },
            0.5,
        ),
    ]
}

/// One run of a fixed sphere (at rest, one in every cell) in the drifting gas: per surface the
/// measured and closed-form force along the drift and the measured and closed-form heat, in
/// units of `pi R^2 n m v_m^3` (heat) and `1/2 n m U^2 pi R^2` (force, i.e. C_D).
#[derive(Clone, Debug)]
pub struct FmResult {
    pub s: f64,
    /// Per surface: (C_D measured, its standard error, C_D closed form, d C_D / d ln T).
    pub drag: Vec<(f64, f64, f64, f64)>,
    /// Per surface: (Q measured, standard error, closed form, incident energy flux, dQ/d ln T),
    /// all over `pi R^2 n m v_m^3 (1-eps) alpha` (zero for the specular surface).
    pub heat: Vec<(f64, f64, f64, f64, f64)>,
    pub simulators: f64,
    pub work: f64,
    pub wall_s: f64,
}

/// Steps before the averaging starts (4 mean collision times): dsmcInitialise's sample of the
/// Maxwellian has per-component variances that differ by O(sqrt(2/N)); the collisions relax
/// that anisotropy, to which the closed forms at the measured (isotropic) T are sensitive at
/// large s.
pub const WARM_UP: usize = 4;

/// Run the fixed-sphere case at speed ratio `s` with `simulators` DSMC simulators for `steps`.
pub fn fm_sphere_run(s: f64, simulators: f64, steps: usize, seed: u64) -> RunResult<FmResult> {
    let vm = (2.0 * K_B * T_GAS / AR_MASS).sqrt();
    let lambda =
        1.0 / (std::f64::consts::SQRT_2 * std::f64::consts::PI * 4.17e-10_f64.powi(2) * N_GAS);
    let cbar = (8.0 * K_B * T_GAS / (std::f64::consts::PI * AR_MASS)).sqrt();
    // dt = the mean collision time, so that a block of steps/16 >= 4 steps spans several
    // correlation times of the cell sums (the molecules' velocities and the gas's stress
    // relax in about one collision time): the block means are then nearly independent.
    let dt = lambda / cbar;
    let tmp = TempCase::new("fm");
    let o = PeriodicBox {
        cells: 5,
        size: 0.05,
        simulators,
        velocity: Vec3::new(s * vm, 0.0, 0.0),
        dt,
        steps,
        cloud: None,
        seed,
    };
    let clock = Instant::now();
    let (_case, mut scene) = periodic_scene(&tmp.0, &o)?;
    let surfaces = fm_surfaces();
    let mut series = Series {
        force: vec![Vec::with_capacity(steps); surfaces.len()],
        heat: vec![Vec::with_capacity(steps); surfaces.len()],
    };
    let mut work = 0.0;
    let mut state = GasState::default();
    for step in 1..=(WARM_UP + steps) as u64 {
        let ctx = StepContext {
            seed,
            step,
            time: (step - 1) as f64 * dt,
            dt,
        };
        scene.step(&ctx)?;
        let gas = gas_of(&scene);
        work += gas.p.len() as f64;
        if step <= WARM_UP as u64 {
            continue;
        }
        state = GasState::of(gas);
        for (k, (_, surf, tr)) in surfaces.iter().enumerate() {
            let (force, heat) = sphere_sums(gas, *surf, tr * T_GAS);
            series.force[k].push(force);
            series.heat[k].push(heat);
        }
    }
    let (drag, heat) = closed_forms(&series, &state, &surfaces);
    Ok(FmResult {
        s,
        drag,
        heat,
        simulators,
        work,
        wall_s: clock.elapsed().as_secs_f64(),
    })
}

/// Diameter of the fixed spheres, m.
const D_SPHERE: f64 = 1e-5;

/// The state of the gas (conserved in the closed periodic box by the collisions and the move).
#[derive(Clone, Copy, Debug, Default)]
struct GasState {
    /// Mean velocity along x, m/s.
    u: f64,
    /// Translational temperature, K.
    t: f64,
    /// Number density, m^-3.
    n: f64,
}

impl GasState {
    fn of(gas: &Gas) -> GasState {
        let np = gas.p.len() as f64;
        let mean = gas.p.velocity.iter().fold(Vec3::zeros(), |a, v| a + v) / np;
        let c2 = gas
            .p
            .velocity
            .iter()
            .map(|v| (v - mean).norm_squared())
            .sum::<f64>()
            / np;
        let vol: f64 = gas.mesh.geom.cell_volumes.iter().sum();
        GasState {
            u: mean.x,
            t: AR_MASS * c2 / (3.0 * K_B),
            n: np * gas.props.n_equivalent / vol,
        }
    }
}

/// Per-step series of the cell-mean force (x) and net heat, per surface.
struct Series {
    force: Vec<Vec<f64>>,
    heat: Vec<Vec<f64>>,
}

/// The force (x) and net heat on a sphere at `tp` with surface `surf` at rest in each cell,
/// averaged over the cells.
fn sphere_sums(gas: &Gas, surf: Surface, tp: f64) -> (f64, f64) {
    let n_cells = gas.mesh.n_cells();
    let sp = &gas.species().species;
    let mass: Vec<f64> = sp.iter().map(|s| s.mass).collect();
    let zeta: Vec<f64> = sp.iter().map(|s| s.rot_dof).collect();
    let mut sum = Exchange::default();
    for c in 0..n_cells {
        let r = gas.cell_start[c] as usize..gas.cell_start[c + 1] as usize;
        let cell = GasCell {
            velocity: &gas.p.velocity[r.clone()],
            species: &gas.p.species[r.clone()],
            e_rot: &gas.p.erot[r.clone()],
            species_mass: &mass,
            species_zeta: &zeta,
            weight: gas.props.n_equivalent,
            volume: gas.mesh.geom.cell_volumes[c],
        };
        let x = cell_sum(&cell, &Vec3::zeros(), D_SPHERE, tp, surf);
        sum.force += x.force;
        sum.heat_a += x.heat_a - x.heat_b * tp;
    }
    (sum.force.x / n_cells as f64, sum.heat_a / n_cells as f64)
}

/// A surface's drag: see [`FmResult::drag`].
type DragRow = (f64, f64, f64, f64);
/// A surface's heat: see [`FmResult::heat`].
type HeatRow = (f64, f64, f64, f64, f64);

/// Per surface, the measured drag and heat with their batch-means errors and the closed forms at
/// the gas state `g` (see [`FmResult`]).
fn closed_forms(
    series: &Series,
    g: &GasState,
    surfaces: &[(&'static str, Surface, f64)],
) -> (Vec<DragRow>, Vec<HeatRow>) {
    let (u_gas, t_gas, n_gas) = (g.u, g.t, g.n);
    let area = std::f64::consts::PI * 0.25 * D_SPHERE * D_SPHERE;
    let vm_m = (2.0 * K_B * t_gas / AR_MASS).sqrt();
    let s_m = u_gas / vm_m;
    let fscale = 0.5 * n_gas * AR_MASS * u_gas * u_gas * area;
    let mut drag = Vec::new();
    let mut heat = Vec::new();
    for (k, (_, surf, tr)) in surfaces.iter().enumerate() {
        let tp = tr * T_GAS;
        // The closed forms as functions of the gas temperature (U, n, Tp fixed), for the
        // sensitivity to the finite gas's departure from a Maxwellian at its measured T.
        let cd = |t: f64| drag_coefficient(u_gas / (2.0 * K_B * t / AR_MASS).sqrt(), *surf, tp / t);
        let qh = |t: f64| {
            let v = (2.0 * K_B * t / AR_MASS).sqrt();
            heat_hat(u_gas / v, tp / t) * (v / vm_m).powi(3)
        };
        let h = 1e-4;
        let dlt =
            |f: &dyn Fn(f64) -> f64| (f(t_gas * (1.0 + h)) - f(t_gas * (1.0 - h))) / (2.0 * h);
        let (f, fe) = batch_mean(&series.force[k]);
        drag.push((f / fscale, fe / fscale, cd(t_gas), dlt(&cd)));
        let f_heat = (1.0 - surf.specular) * surf.accommodation;
        let qscale = area * n_gas * AR_MASS * vm_m.powi(3) * f_heat;
        let (q, qe) = batch_mean(&series.heat[k]);
        if f_heat > 0.0 {
            heat.push((
                q / qscale,
                qe / qscale,
                qh(t_gas),
                0.5 * speed_moments(s_m).1,
                dlt(&qh),
            ));
        } else {
            heat.push((q, qe, 0.0, 0.0, 0.0));
        }
    }
    (drag, heat)
}

fn fm_ladder(quick: bool) -> &'static [(f64, usize)] {
    if quick {
        &[(2000.0, 64), (8000.0, 64)]
    } else {
        &[(4000.0, 64), (16000.0, 128), (64000.0, 256), (64000.0, 512)]
    }
}

fn fm_case(quick: bool, heat: bool) -> RunResult<Vec<CaseReport>> {
    let ladder = fm_ladder(quick);
    let surfaces = fm_surfaces();
    // runs[rung][s]
    let mut runs = Vec::new();
    for (k, &(n, steps)) in ladder.iter().enumerate() {
        let mut row = Vec::new();
        for (j, &s) in S_TABLE.iter().enumerate() {
            row.push(fm_sphere_run(s, n, steps, 100 + 10 * k as u64 + j as u64)?);
        }
        runs.push(row);
    }
    let mut out = Vec::new();
    for (si, (label, surf, _)) in surfaces.iter().enumerate() {
        if heat && surf.specular == 1.0 {
            continue;
        }
        for (j, &s) in S_TABLE.iter().enumerate() {
            let mut rungs = Vec::new();
            for (k, &(n, steps)) in ladder.iter().enumerate() {
                let r = &runs[k][j];
                let (value, error, tolerance) = if heat {
                    // Relative to the incident energy flux <|c|^3>/2: the net heat is the
                    // difference of two fluxes of that size and vanishes near Tp = T at small s,
                    // where a relative error of the net heat would not measure anything.
                    let (q, qe, qc, qin, dq) = r.heat[si];
                    let v = (q - qc) / qin;
                    let _ = dq;
                    (v, v.abs(), K_SIGMA * qe / qin)
                } else {
                    let (f, fe, fc, _) = r.drag[si];
                    (f / fc, (f / fc - 1.0).abs(), K_SIGMA * fe / fc)
                };
                rungs.push(Rung {
                    label: format!("simulators={n} steps={steps}"),
                    work: r.work,
                    run_time_s: r.wall_s,
                    value,
                    error,
                    tolerance,
                });
            }
            let pass = rungs.iter().all(|r| r.error <= r.tolerance)
                && (quick || rungs.last().is_some_and(|r| r.error < 0.01));
            out.push(CaseReport {
                case: if heat { "fm-heat-sphere" } else { "fm-drag-sphere" }.into(),
                quantity: if heat {
                    format!(
                        "(Q - Q_closed)/(incident energy flux), s = {s}, {label} (Q_closed/(pi R^2 \
                         n m v_m^3 (1-eps) alpha) = {:.4} at the nominal state)",
                        heat_hat(s, surfaces[si].2)
                    )
                } else {
                    format!(
                        "C_D/C_D,closed, s = {s}, {label} (C_D,closed = {:.4} at the nominal state)",
                        drag_coefficient(s, *surf, surfaces[si].2)
                    )
                },
                expected: if heat { 0.0 } else { 1.0 },
                unit: "1".into(),
                rungs,
                pass,
                notes: vec![
                    "a sphere at rest in every cell of a closed periodic argon box (VHS \
                     collisions, n = 1e20 m^-3, T = 300 K, drift s v_m along x), Gallis cell sums \
                     (the production cell_sum) time-averaged; closed form of physics.md 1.3 at \
                     the gas's own U and T (conserved by the closed box)"
                        .into(),
                    if heat {
                        "error = |Q - Q_closed| / (the incident energy flux <|c|^3>/2 in the same \
                         units); tolerance 4.5 batch-means standard errors (16 blocks) after 4 \
                         warm-up steps"
                            .into()
                    } else {
                        "error = |C_D/C_D,closed - 1|; tolerance 4.5 batch-means standard \
                         errors (16 blocks) after 4 warm-up steps; the full ladder also requires < 1 % at its top"
                            .into()
                    },
                ],
            });
        }
    }
    Ok(out)
}

/// `fm-drag-sphere`.
pub fn fm_drag_sphere(quick: bool) -> RunResult<Vec<CaseReport>> {
    fm_case(quick, false)
}

/// `fm-heat-sphere`.
pub fn fm_heat_sphere(quick: bool) -> RunResult<Vec<CaseReport>> {
    fm_case(quick, true)
}
