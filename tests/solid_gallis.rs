//! Free-molecular force and heat (Gallis et al. 2001, physics.md 1.1-1.3), Loth et al. 2021 drag
//! (1.5) and the stiff integrators.

use rand_distr::{Distribution, Gamma, StandardNormal};
use rarefoam::coupling::two_way_indirect::{deflect_cell, Sphere};
use rarefoam::coupling::{CellGasMut, Sampling};
use rarefoam::foam::mesh_io::Vec3;
use rarefoam::rng::seeded;
use rarefoam::solid::gallis::*;

const TABLE: [(f64, f64, f64, f64, f64); 6] = [
    // s, C_spec, C_D (eps 0, alpha 1, Tp = T), Q^ (Tp = T), Q^ (Tp = T/2); physics.md 1.3
    (0.1, 30.150, 41.967, 0.0075, 0.574),
    (0.5, 6.314, 8.677, 0.197, 0.807),
    (1.0, 3.572, 4.754, 0.893, 1.629),
    (2.0, 2.469, 3.060, 4.938, 6.063),
    (5.0, 2.079, 2.316, 64.98, 67.53),
    (10.0, 2.020, 2.138, 505.0, 510.0),
];

/// Half a unit in the last digit printed in the table, relative to the value.
fn half_ulp(x: f64, decimals: i32) -> f64 {
    0.5 * 10f64.powi(-decimals) + 1e-9 * x.abs()
}

fn decimals(x: f64) -> i32 {
    let s = format!("{x}");
    s.split('.').nth(1).map_or(0, |f| f.len() as i32)
}

#[test]
fn closed_forms_reproduce_the_reference_table() {
    let diffuse = Surface {
        specular: 0.0,
        accommodation: 1.0,
    };
    let specular = Surface {
        specular: 1.0,
        accommodation: 1.0,
    };
    for (s, cs, cd, q1, q2) in TABLE {
        // The table prints 3 decimals (2-4 for Q^); its own values may round either way.
        let check = |got: f64, want: f64| {
            let tol = half_ulp(want, decimals(want).max(3)) * 2.0;
            assert!(
                (got - want).abs() <= tol.max(1e-4 * want.abs()),
                "s {s}: {got} vs {want}"
            );
        };
        check(c_spec(s), cs);
        check(drag_coefficient(s, specular, 1.0), cs);
        check(drag_coefficient(s, diffuse, 1.0), cd);
        check(heat_hat(s, 1.0), q1);
        check(heat_hat(s, 0.5), q2);
    }
    // Limits: s -> infinity C_D -> 2 (1 + 4/9 (1-eps)(1-alpha)).
    let partial = Surface {
        specular: 0.2,
        accommodation: 0.0,
    };
    assert!((drag_coefficient(1e4, partial, 1.0) - 2.0 * (1.0 + 4.0 / 9.0 * 0.8)).abs() < 1e-3);
}

#[test]
fn epstein_limit() {
    // s -> 0: F = (4 pi/3) R^2 n m cbar U [1 + 4/9 (1-eps)(1-alpha) + pi/8 (1-eps) alpha sqrt(Tp/T)].
    let (m, t, r, n): (f64, f64, f64, f64) = (6.63e-26, 300.0, 1e-6, 1e20);
    let vm = (2.0 * K_B * t / m).sqrt();
    let cbar = (8.0 * K_B * t / (std::f64::consts::PI * m)).sqrt();
    let s = 1e-3;
    let u = s * vm;
    let surf = Surface {
        specular: 0.3,
        accommodation: 0.6,
    };
    let tr: f64 = 0.7;
    let f = 0.5 * n * m * u * u * std::f64::consts::PI * r * r * drag_coefficient(s, surf, tr);
    let ep = 4.0 * std::f64::consts::PI / 3.0
        * r
        * r
        * n
        * m
        * cbar
        * u
        * (1.0 + 4.0 / 9.0 * 0.7 * 0.4 + std::f64::consts::PI / 8.0 * 0.7 * 0.6 * tr.sqrt());
    assert!((f / ep - 1.0).abs() < 1e-5, "{}", f / ep);
}

/// Drifting Maxwellian molecules: mean and standard error of the force along the drift and of the
/// heat, from the per-molecule Green's functions.
fn sampled(s: f64, surf: Surface, tr: f64, zeta: f64, samples: usize) -> ((f64, f64), (f64, f64)) {
    let (m, t, r): (f64, f64, f64) = (6.63e-26, 300.0, 1e-6);
    let vm = (2.0 * K_B * t / m).sqrt();
    let sd = (K_B * t / m).sqrt();
    let drift = Vec3::new(s * vm, 0.0, 0.0);
    let mut rng = seeded(41 + (s * 100.0) as u64);
    let gamma = Gamma::new((0.5 * zeta).max(1e-9), K_B * t).unwrap();
    let (mut f1, mut f2, mut q1, mut q2) = (0.0, 0.0, 0.0, 0.0);
    for _ in 0..samples {
        let c = drift
            + Vec3::new(
                StandardNormal.sample(&mut rng),
                StandardNormal.sample(&mut rng),
                StandardNormal.sample(&mut rng),
            ) * sd;
        let e_rot = if zeta > 0.0 {
            gamma.sample(&mut rng)
        } else {
            0.0
        };
        let f = force_per_molecule(&c, m, r, tr * t, surf).x;
        let q = heat_per_molecule(&c, m, r, tr * t, e_rot, zeta, surf);
        f1 += f;
        f2 += f * f;
        q1 += q;
        q2 += q * q;
    }
    let nn = samples as f64;
    let stat = |a: f64, b: f64| {
        let mean = a / nn;
        (mean, ((b / nn - mean * mean) / nn).sqrt())
    };
    let (fm, fs) = stat(f1, f2);
    let (qm, qs) = stat(q1, q2);
    // In the table's units: C_D = F / (1/2 m U^2 pi R^2) per unit n; Q^ = Q / (pi R^2 m vm^3).
    let fscale = 0.5 * m * (s * vm).powi(2) * std::f64::consts::PI * r * r;
    let qscale = std::f64::consts::PI * r * r * m * vm.powi(3);
    ((fm / fscale, fs / fscale), (qm / qscale, qs / qscale))
}

#[test]
fn green_functions_summed_over_sampled_molecules_match_the_closed_forms() {
    // Tolerance: 4 standard errors of the sample mean (from the sample variance).
    let cases = [
        (
            0.5,
            Surface {
                specular: 0.0,
                accommodation: 1.0,
            },
            1.0,
        ),
        (
            1.0,
            Surface {
                specular: 0.0,
                accommodation: 1.0,
            },
            0.5,
        ),
        (
            2.0,
            Surface {
                specular: 1.0,
                accommodation: 1.0,
            },
            1.0,
        ),
        (
            5.0,
            Surface {
                specular: 0.3,
                accommodation: 0.7,
            },
            0.5,
        ),
    ];
    for (s, surf, tr) in cases {
        let ((cd, cd_se), (q, q_se)) = sampled(s, surf, tr, 0.0, 200_000);
        let want = drag_coefficient(s, surf, tr);
        assert!(
            (cd - want).abs() < 4.0 * cd_se,
            "s {s}: C_D {cd} +- {cd_se} vs {want}"
        );
        let qw = (1.0 - surf.specular) * surf.accommodation * heat_hat(s, tr);
        assert!(
            (q - qw).abs() < 4.0 * q_se + 1e-12,
            "s {s}: Q^ {q} +- {q_se} vs {qw}"
        );
    }
}

#[test]
fn polyatomic_heat_vanishes_in_equilibrium() {
    // Gas at rest at Tp with rotational energy at the same temperature (zeta = 3, water): the
    // incident flux carries (2 + zeta/2) k T per molecule, the re-emitted one the same.
    let surf = Surface {
        specular: 0.1,
        accommodation: 0.89,
    };
    let (_, (q, q_se)) = sampled(1e-9, surf, 1.0, 3.0, 200_000);
    assert!(q.abs() < 4.0 * q_se, "{q} +- {q_se}");
    // And the gas heats a cold grain.
    let (_, (q, q_se)) = sampled(1e-9, surf, 0.5, 3.0, 50_000);
    assert!(q > 10.0 * q_se);
}

#[test]
fn loth_versus_free_molecular_reproduces_the_paper() {
    // The paper (section 10 of physics.md): 13.36 % at Kn_p = 1 and 5.97 % at Kn_p = 3, Ma 0.5;
    // reproduced with gamma = 1.3 (water vapour) and (C_FM - C_Loth)/C_Loth.
    let a = fm_vs_loth(1.0, 0.5, 1.3) * 100.0;
    let b = fm_vs_loth(3.0, 0.5, 1.3) * 100.0;
    assert!((a - 13.36).abs() < 0.005, "{a}");
    assert!((b - 5.97).abs() < 0.005, "{b}");
    // At large Kn_p Loth's rarefaction branch tends to the Epstein limit with Millikan's
    // constant (3.314 Kn instead of the free-molecular sphere's): a few per cent apart.
    assert!(
        fm_vs_loth(1000.0, 0.5, 1.3).abs() < 0.05,
        "{}",
        fm_vs_loth(1000.0, 0.5, 1.3)
    );
}

#[test]
fn stiff_drag_relaxes_without_overshoot() {
    // A parcel whose momentum relaxation time is 1000x shorter than the step, in a sampled gas
    // drifting at 100 m/s.
    let (m, t): (f64, f64) = (6.63e-26, 300.0);
    let sd = (K_B * t / m).sqrt();
    let mut rng = seeded(5);
    let ug = Vec3::new(100.0, 0.0, 0.0);
    let n_sim = 2000;
    let vel: Vec<Vec3> = (0..n_sim)
        .map(|_| {
            ug + Vec3::new(
                StandardNormal.sample(&mut rng),
                StandardNormal.sample(&mut rng),
                StandardNormal.sample(&mut rng),
            ) * sd
        })
        .collect();
    let species = vec![0u16; n_sim];
    let zeros = vec![0.0; n_sim];
    let gas = GasCell {
        velocity: &vel,
        species: &species,
        e_rot: &zeros,
        species_mass: &[m],
        species_zeta: &[0.0],
        weight: 1e12,
        volume: 1e-6,
    };
    let surf = Surface {
        specular: 0.0,
        accommodation: 1.0,
    };
    let (d, rho) = (1e-6, 3100.0);
    let mp = rho * std::f64::consts::PI * d * d * d / 6.0;
    let x0 = cell_sum(&gas, &Vec3::zeros(), d, t, surf);
    let tau = mp / x0.beta_m;
    let dt = 1000.0 * tau;
    // The explicit kick would overshoot by orders of magnitude.
    assert!((x0.force * dt / mp).x > 100.0 * 100.0);
    let mut v = Vec3::zeros();
    let mut last = v.x;
    for _ in 0..30 {
        let x = cell_sum(&gas, &v, d, t, surf);
        v = advance_velocity(&v, &x.force, x.beta_m, mp, dt);
        assert!(v.iter().all(|c| c.is_finite()));
        assert!(v.x >= last - 1e-9, "monotone: {} after {last}", v.x);
        last = v.x;
    }
    // At the end the force vanishes: the parcel moves with the gas (its sampled mean).
    let x = cell_sum(&gas, &v, d, t, surf);
    assert!(x.force.norm() < 1e-9 * x0.force.norm(), "{:?}", x.force);
    let mean = vel.iter().fold(Vec3::zeros(), |a, b| a + b) / n_sim as f64;
    assert!((v - mean).norm() < 0.05 * sd, "{v:?} vs {mean:?}");
}

#[test]
fn temperature_integrator_is_exact_for_any_step() {
    // m cp dT/dt = a - b T: T(t) = a/b + (T0 - a/b) exp(-b t/(m cp)).
    let (a, b, mp, cp, t0) = (3.0, 0.01, 1e-12, 2180.0, 200.0);
    let tau = mp * cp / b;
    let mut t = t0;
    for k in 1..=20 {
        t = advance_temperature(t, a, b, mp, cp, 100.0 * tau);
        let exact = a / b + (t0 - a / b) * (-(k as f64) * 100.0).exp();
        assert!((t - exact).abs() < 1e-9 * exact && t <= a / b * (1.0 + 1e-12));
    }
    let x = advance_temperature(t0, a, b, mp, cp, 0.3 * tau);
    let exact = a / b + (t0 - a / b) * (-0.3f64).exp();
    assert!((x - exact).abs() < 1e-12 * exact);
}

#[test]
fn indirect_deflection_carries_the_green_functions_momentum_and_heat() {
    // Per collision (rate pi R^2 |c| per unit number density) the mean momentum and energy the
    // molecule loses equal F'(c) and Q'(c) divided by pi R^2 |c|: the two-way scheme and the
    // one-way force agree (4 standard errors over 4e5 deflections).
    let (m, tp, zeta) = (2.99e-26, 250.0, 3.0);
    let surf = Surface {
        specular: 0.2,
        accommodation: 0.89,
    };
    let c = Vec3::new(700.0, -300.0, 150.0);
    let e_in = 3.0e-21;
    let mut rng = seeded(17);
    let n = 400_000;
    let (mut p1, mut p2) = (Vec3::zeros(), Vec3::zeros());
    let (mut q1, mut q2) = (0.0, 0.0);
    for _ in 0..n {
        let mut er = e_in;
        let c2 = deflect_indirect(&c, m, tp, zeta, &mut er, surf, &mut rng);
        let dp = (c - c2) * m;
        p1 += dp;
        p2 += dp.component_mul(&dp);
        let dq = 0.5 * m * (c.norm_squared() - c2.norm_squared()) + e_in - er;
        q1 += dq;
        q2 += dq * dq;
    }
    let nf = n as f64;
    let rate = std::f64::consts::PI * 1e-12 * c.norm(); // R = 1e-6
    let f = force_per_molecule(&c, m, 1e-6, tp, surf) / rate;
    let q = heat_per_molecule(&c, m, 1e-6, tp, e_in, zeta, surf) / rate;
    for k in 0..3 {
        let mean = p1[k] / nf;
        let se = ((p2[k] / nf - mean * mean) / nf).sqrt();
        assert!(
            (mean - f[k]).abs() < 4.0 * se,
            "component {k}: {mean} +- {se} vs {}",
            f[k]
        );
    }
    let mean = q1 / nf;
    let se = ((q2 / nf - mean * mean) / nf).sqrt();
    assert!((mean - q).abs() < 4.0 * se, "heat {mean} +- {se} vs {q}");
}

#[test]
fn deflection_count_matches_the_collision_rate() {
    // Expected deflections per step: w_s sum_j sigma |c_j| dt / V.
    let (m, t): (f64, f64) = (6.63e-26, 300.0);
    let sd = (K_B * t / m).sqrt();
    let mut rng = seeded(23);
    let ng = 5000;
    let mut vel: Vec<Vec3> = (0..ng)
        .map(|_| {
            Vec3::new(
                StandardNormal.sample(&mut rng),
                StandardNormal.sample(&mut rng),
                StandardNormal.sample(&mut rng),
            ) * sd
        })
        .collect();
    let mut erot = vec![0.0; ng];
    let species = vec![0u16; ng];
    let (d, w_s, vol, dt) = (1e-5, 1e3, 1e-6, 1e-6);
    let sigma = std::f64::consts::PI * 0.25 * d * d;
    let expected_per_step: f64 = vel
        .iter()
        .map(|v| w_s * sigma * v.norm() * dt / vol)
        .sum::<f64>();
    let mut smax = sigma * 5.0 * sd;
    let surf = Surface {
        specular: 0.0,
        accommodation: 1.0,
    };
    let steps = 200;
    let mut hits = 0;
    for _ in 0..steps {
        let sphere = Sphere {
            velocity: Vec3::zeros(),
            d,
            temperature: t,
            grains: w_s,
        };
        let gas = CellGasMut {
            velocity: &mut vel,
            e_rot: &mut erot,
            species: &species,
            species_mass: &[m],
            species_zeta: &[0.0],
            volume: vol,
        };
        let sampling = Sampling {
            dt,
            sigma_cr_max: &mut smax,
            surface: surf,
            rng: &mut rng,
        };
        hits += deflect_cell(&sphere, gas, sampling);
    }
    let expected = expected_per_step * steps as f64;
    assert!(
        (hits as f64 - expected).abs() < 4.0 * expected.sqrt(),
        "{hits} vs {expected}"
    );
}
