//! Exact conservation per collision, VSS scattering against its formula, the equilibrium
//! distribution of the rotational energy, NTC bookkeeping and the input errors.
use rand::Rng as _;
use rand_distr::{Distribution, StandardNormal};
use rarefoam::dsmc::collision::*;
use rarefoam::dsmc::species::BOLTZMANN;
use rarefoam::rng::seeded;
use rarefoam::verification::dsmc::collision_box::*;

const H2O_VSS: &str = "H2O { mass 29.9e-27; diameter 5.78e-10; internalDegreesOfFreedom 3; omega 1.0; alpha 1.0; \
     vibrationalTemperatures (2294 5262 5404); dissociationTemperature 60000; Zref (50 50 50); TrefZv (2294 5262 5404); }";

fn model(
    species: &[&str],
    name: &str,
    coeffs: &str,
) -> (rarefoam::dsmc::species::SpeciesTable, CollisionModel) {
    build(&properties_text(species, name, coeffs)).unwrap()
}

/// Energy (translational + rotational + vibrational) and momentum before and after every one of
/// 20000 collisions of random pairs (H2O-Ar mixture, every model): equal to 1e-12 relative
/// (rounding of a few operations is ~1e-16).
#[test]
fn energy_and_momentum_are_conserved_per_collision() {
    let lb = "Tref 273; relaxationCollisionNumber 1.5; vibrationalRelaxation constant; vibrationalRelaxationCollisionNumber 1.2;";
    let lb_bird = "Tref 273; relaxationCollisionNumber 3; vibrationalRelaxation Bird2010;";
    for (name, coeffs) in [
        ("VariableHardSphere", "Tref 273;"),
        ("VariableSoftSphere", "Tref 273;"),
        ("LarsenBorgnakkeVariableHardSphere", lb),
        ("LarsenBorgnakkeVariableSoftSphere", lb_bird),
    ] {
        let (table, m) = model(&[H2O_VSS, AR_SPARTA], name, coeffs);
        let stride = table.vib_stride;
        let mut rng = seeded(3);
        let mut changed_internal = 0;
        for k in 0..20000 {
            let (sp, sq) = (k % 2, (k / 2) % 2);
            let mass = |s: usize| table.species[s].mass;
            let mut v = [Vec3::zeros(); 2];
            for (vi, s) in v.iter_mut().zip([sp, sq]) {
                let sd = (BOLTZMANN * 3000.0 / mass(s)).sqrt();
                *vi = Vec3::from_fn(|_, _| StandardNormal.sample(&mut rng)) * sd
                    + Vec3::new(500.0, 0.0, 0.0);
            }
            let mut e = [
                table.species[sp].sample_rotational_energy(1000.0, &mut rng),
                table.species[sq].sample_rotational_energy(1000.0, &mut rng),
            ];
            let mut lv = vec![0u16; 2 * stride];
            table.species[sp].sample_vibrational_levels(4000.0, &mut rng, &mut lv[..stride]);
            table.species[sq].sample_vibrational_levels(4000.0, &mut rng, &mut lv[stride..]);
            let energy = |v: &[Vec3; 2], e: &[f64; 2], lv: &[u16]| {
                0.5 * mass(sp) * v[0].norm_squared()
                    + 0.5 * mass(sq) * v[1].norm_squared()
                    + e[0]
                    + e[1]
                    + table.species[sp].vibrational_energy(&lv[..stride])
                    + table.species[sq].vibrational_energy(&lv[stride..])
            };
            let mom = |v: &[Vec3; 2]| v[0] * mass(sp) + v[1] * mass(sq);
            let (e0, p0, int0) = (energy(&v, &e, &lv), mom(&v), (e, lv.clone()));
            {
                let [v0, v1] = &mut v;
                let [e0r, e1r] = &mut e;
                let (l0, l1) = lv.split_at_mut(stride);
                m.collide_pair(
                    &table,
                    Molecule {
                        species: sp,
                        velocity: v0,
                        erot: e0r,
                        vib: l0,
                    },
                    Molecule {
                        species: sq,
                        velocity: v1,
                        erot: e1r,
                        vib: l1,
                    },
                    &mut rng,
                );
            }
            let (e1, p1) = (energy(&v, &e, &lv), mom(&v));
            assert!(
                ((e1 - e0) / e0).abs() < 1e-12,
                "{name}: energy {e0} -> {e1}"
            );
            let scale = mass(sp) * v[0].norm() + mass(sq) * v[1].norm();
            assert!(
                (p1 - p0).norm() / scale < 1e-12,
                "{name}: momentum {p0} -> {p1}"
            );
            if int0.0 != e || int0.1 != lv {
                changed_internal += 1;
            }
        }
        let lb_model = name.starts_with("LarsenBorgnakke");
        eprintln!("{name}: internal state changed in {changed_internal} of 20000");
        assert_eq!(changed_internal > 5000, lb_model, "{name}");
    }
}

/// VSS deflection: y = (1 + cos chi)/2 has the CDF y^alpha (cos chi = 2 U^(1/alpha) - 1).
/// Kolmogorov-Smirnov distance of 200000 collisions below 1.95/sqrt(n) (0.1 % level), and the
/// momentum-transfer and viscosity cross-section ratios sigma_M/sigma_T = 1 - <cos chi> =
/// 2/(alpha+1), sigma_mu/sigma_T = <sin^2 chi> = 4 alpha/((alpha+1)(alpha+2)) (Bird 1994 eqs.
/// 3.65-3.66) within 4 standard errors. alpha = 1 (VHS) gives isotropic: 1 and 2/3.
#[test]
fn vss_scattering_angle_distribution() {
    for (name, alpha) in [("VariableSoftSphere", 1.4), ("VariableHardSphere", 1.0)] {
        let (table, m) = model(&[AR_SPARTA], name, "Tref 273.15;");
        let mut rng = seeded(9);
        let n = 200_000;
        let mut y = Vec::with_capacity(n);
        let (mut s_m, mut s_m2, mut s_v, mut s_v2) = (0.0, 0.0, 0.0, 0.0);
        for _ in 0..n {
            let g = Vec3::from_fn(|_, _| rng.gen::<f64>() - 0.5).normalize() * 400.0;
            let mut vp = Vec3::new(10.0, -20.0, 5.0) + g * 0.5;
            let mut vq = Vec3::new(10.0, -20.0, 5.0) - g * 0.5;
            let (mut a, mut b) = (0.0, 0.0);
            m.collide_pair(
                &table,
                Molecule {
                    species: 0,
                    velocity: &mut vp,
                    erot: &mut a,
                    vib: &mut [],
                },
                Molecule {
                    species: 0,
                    velocity: &mut vq,
                    erot: &mut b,
                    vib: &mut [],
                },
                &mut rng,
            );
            let g2 = vp - vq;
            assert!((g2.norm() / 400.0 - 1.0).abs() < 1e-12, "elastic");
            let c = g.dot(&g2) / (g.norm() * g2.norm());
            y.push(0.5 * (1.0 + c));
            s_m += 1.0 - c;
            s_m2 += (1.0 - c) * (1.0 - c);
            s_v += 1.0 - c * c;
            s_v2 += (1.0 - c * c) * (1.0 - c * c);
        }
        y.sort_by(|a, b| a.partial_cmp(b).unwrap());
        let nf = n as f64;
        let d = y
            .iter()
            .enumerate()
            .map(|(i, &x)| {
                let f = x.powf(alpha);
                (f - i as f64 / nf)
                    .abs()
                    .max(((i + 1) as f64 / nf - f).abs())
            })
            .fold(0.0, f64::max);
        let (mm, mv) = (s_m / nf, s_v / nf);
        let sem = |s: f64, s2: f64| ((s2 / nf - (s / nf).powi(2)) / nf).sqrt();
        let (em, ev) = (
            2.0 / (alpha + 1.0),
            4.0 * alpha / ((alpha + 1.0) * (alpha + 2.0)),
        );
        eprintln!("{name}: KS {d:.5} (limit {:.5}); sigma_M/sigma_T {mm:.5} vs {em:.5}; sigma_mu/sigma_T {mv:.5} vs {ev:.5}", 1.95 / nf.sqrt());
        assert!(d < 1.95 / nf.sqrt(), "{name}: KS distance {d}");
        assert!((mm - em).abs() < 4.0 * sem(s_m, s_m2));
        assert!((mv - ev).abs() < 4.0 * sem(s_v, s_v2));
    }
}

/// Regularised lower incomplete gamma P(a, x) for a = 1/2, 1 and 3/2 (the rotational energies of
/// zeta = 1, 2 and 3): erf(sqrt x), 1 - e^-x and erf(sqrt x) - 2 sqrt(x/pi) e^-x.
fn gamma_cdf(a: f64, x: f64) -> f64 {
    if a == 0.5 {
        erf(x.sqrt())
    } else if a == 1.0 {
        1.0 - (-x).exp()
    } else {
        erf(x.sqrt()) - 2.0 * (x / std::f64::consts::PI).sqrt() * (-x).exp()
    }
}

/// erf by its Taylor series (x <= 3) and the continued fraction beyond (relative error < 1e-13).
fn erf(x: f64) -> f64 {
    if x < 3.0 {
        let (mut term, mut sum, mut k) = (x, x, 0.0);
        while term.abs() > 1e-17 * sum.abs() {
            k += 1.0;
            term *= -x * x / k;
            sum += term / (2.0 * k + 1.0);
        }
        2.0 / std::f64::consts::PI.sqrt() * sum
    } else {
        // erfc continued fraction (Lentz), 60 terms is ample for x >= 3.
        let mut f = x;
        for k in (1..60).rev() {
            f = x + (k as f64 / 2.0) / f;
        }
        1.0 - (-x * x).exp() / (std::f64::consts::PI.sqrt() * f)
    }
}

/// After relaxing from T_tr 600 K, T_rot 100 K (Z = 1.2, 40 collisions per molecule), the
/// rotational energies of the box follow Gamma(zeta/2, k T_rot): chi-square over 20 bins of equal
/// probability (T_rot estimated from the data: 18 degrees of freedom; 0.1 % critical value 42.3).
/// zeta = 1 is the case dsmcFoam's acceptance-rejection `energyRatio` gets wrong (its ChiA <= 1
/// branch drops the r^(ChiA-1) factor).
#[test]
fn rotational_energy_equilibrium_is_gamma() {
    for zeta in [2.0, 3.0, 1.0] {
        let sp = format!("M {{ mass 29.9e-27; diameter 5.78e-10; internalDegreesOfFreedom {zeta}; omega 0.75; }}");
        let (table, m) = model(
            &[&sp],
            "LarsenBorgnakkeVariableHardSphere",
            "Tref 273; relaxationCollisionNumber 1.2;",
        );
        let pop = Population {
            fractions: &[1.0],
            cells: 1000,
            ppc: 20,
            n: 1e21,
        };
        let temps = Temperatures {
            tr: 600.0,
            rot: 100.0,
            vib: 0.0,
        };
        let mut b = Box0D::new(table, m, &pop, temps, 21);
        let nu = 1e21 * b.model.pair(0, 0).mean_sigma_tc_r(400.0, 273.0);
        let dt = 0.25 / nu;
        let mut coll = 0;
        let mut step = 0;
        while 2.0 * coll as f64 / (b.len() as f64) < 40.0 {
            step += 1;
            coll += b.step(dt, step);
        }
        let t = b.t_rot();
        let a = 0.5 * zeta;
        let bins = 20;
        let mut counts = vec![0.0; bins];
        for &e in &b.erot {
            let u = gamma_cdf(a, e / (BOLTZMANN * t));
            counts[((u * bins as f64) as usize).min(bins - 1)] += 1.0;
        }
        let expect = b.len() as f64 / bins as f64;
        let chi2: f64 = counts.iter().map(|c| (c - expect).powi(2) / expect).sum();
        eprintln!(
            "zeta {zeta}: T_tr {:.1} T_rot {t:.1}, chi2 {chi2:.1} (18 dof)",
            b.t_tr()
        );
        assert!(chi2 < 42.3, "zeta {zeta}: chi2 {chi2}");
    }
}

/// The NTC count of one step is floor(R + 1/2 N (N-1) F_N/V (sigma c_r)_max dt), the fraction
/// carried; a larger sigma c_r raises the stored maximum; `none` and cells of fewer than two
/// molecules do nothing; the same stream gives the same result.
#[test]
fn ntc_bookkeeping() {
    let (table, m) = model(&[AR_SPARTA], "VariableHardSphere", "Tref 273.15;");
    let n = 10;
    let pos: Vec<Vec3> = (0..n)
        .map(|i| Vec3::new(i as f64 - 4.5, 0.3 * i as f64 - 1.0, 0.1))
        .collect();
    let vel0: Vec<Vec3> = (0..n)
        .map(|i| Vec3::new(300.0 * i as f64, -100.0, 50.0 * (i % 3) as f64))
        .collect();
    let run = |state: &mut CellCollisionState, seed: u64, vel: &mut Vec<Vec3>| {
        let mut erot = vec![0.0; n];
        let sp = vec![0u16; n];
        m.collide_cell(
            &table,
            CellParticles {
                position: &pos,
                velocity: vel,
                erot: &mut erot,
                vib: &mut [],
                vib_stride: 0,
                species: &sp,
                cell_centre: Vec3::zeros(),
            },
            1e20,
            1e-6,
            state,
            &mut seeded(seed),
        )
    };
    // A tiny maximum: every candidate raises it, all are accepted (sigma c_r / max > 1).
    let mut st = CellCollisionState {
        sigma_tc_r_max: 1e-20,
        remainder: 0.7,
    };
    let sel: f64 = 0.7 + 0.5 * 10.0 * 9.0 * 1e20 * 1e-20 * 1e-6;
    let mut v = vel0.clone();
    assert_eq!(run(&mut st, 1, &mut v), 0);
    assert!((st.remainder - sel).abs() < 1e-15 && st.sigma_tc_r_max == 1e-20);
    let mut st = CellCollisionState {
        sigma_tc_r_max: 1e-14,
        remainder: 0.25,
    };
    let sel: f64 = 0.25 + 0.5 * 90.0 * 1e20 * 1e-14 * 1e-6;
    let acc = run(&mut st, 1, &mut v);
    assert!(
        (st.remainder - (sel - sel.floor())).abs() < 1e-9,
        "remainder {}",
        st.remainder
    );
    assert!(acc <= sel.floor() as u64);
    // Same seed, same state: same velocities.
    let (mut a, mut b) = (vel0.clone(), vel0.clone());
    let mut s1 = CellCollisionState {
        sigma_tc_r_max: 1e-16,
        remainder: 0.5,
    };
    let mut s2 = s1;
    assert_eq!(run(&mut s1, 5, &mut a), run(&mut s2, 5, &mut b));
    assert_eq!(a, b);
    assert_eq!(s1, s2);
    // With a maximum below the actual sigma c_r it is raised.
    // (1/2 N (N-1) F_N/V max dt = 0.0045 here, so the remainder 0.999 makes one candidate.)
    let mut st = CellCollisionState {
        sigma_tc_r_max: 1e-18,
        remainder: 0.999,
    };
    let mut v = vel0.clone();
    let _ = run(&mut st, 2, &mut v);
    let true_max = (0..n)
        .flat_map(|i| (0..n).map(move |j| (i, j)))
        .filter(|(i, j)| i != j)
        .map(|(i, j)| m.sigma_tc_r(0, 0, (vel0[i] - vel0[j]).norm_squared()))
        .fold(0.0, f64::max);
    // Collisions move the velocities, so later candidates can exceed the initial pairs' maximum;
    // no molecule can be faster than sqrt(2 E_kin / m), which bounds any pair's c_r.
    let e_kin: f64 = vel0.iter().map(|v| v.norm_squared()).sum::<f64>();
    let bound = m.sigma_tc_r(0, 0, 4.0 * e_kin);
    assert!(
        true_max > 1e-18 && st.sigma_tc_r_max > 1e-18 && st.sigma_tc_r_max <= bound,
        "{}",
        st.sigma_tc_r_max
    );
    // none: nothing happens.
    let (t2, none) = model(&[AR_SPARTA], "none", "");
    assert!(none.is_none());
    let mut st = CellCollisionState {
        sigma_tc_r_max: 1.0,
        remainder: 0.5,
    };
    let mut v = vel0.clone();
    let mut erot = vec![0.0; n];
    let sp = vec![0u16; n];
    let c = none.collide_cell(
        &t2,
        CellParticles {
            position: &pos,
            velocity: &mut v,
            erot: &mut erot,
            vib: &mut [],
            vib_stride: 0,
            species: &sp,
            cell_centre: Vec3::zeros(),
        },
        1e20,
        1.0,
        &mut st,
        &mut seeded(1),
    );
    assert_eq!((c, v == vel0, st.remainder), (0, true, 0.5));
}

fn err(species: &[&str], name: &str, coeffs: &str) -> String {
    match build(&properties_text(species, name, coeffs)) {
        Ok(_) => panic!("expected an error for {name} {coeffs}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_input_names_file_line_key_and_choices() {
    let e = err(&[AR_SPARTA], "HardSphere", "");
    assert!(
        e.contains("BinaryCollisionModel")
            && e.contains("VariableHardSphere, LarsenBorgnakkeVariableHardSphere")
            && e.contains("<verify dsmcProperties>:"),
        "{e}"
    );
    let e = err(&[AR_SPARTA], "VariableHardSphere", "Trf 273;");
    assert!(e.contains("'Tref'") && e.contains("misspelling"), "{e}");
    let e = err(&[H2O_BIRD], "VariableSoftSphere", "Tref 273;");
    assert!(e.contains("'alpha'") && e.contains("H2O"), "{e}");
    let e = err(
        &[H2O_BIRD],
        "LarsenBorgnakkeVariableHardSphere",
        "Tref 273;",
    );
    assert!(e.contains("relaxationCollisionNumber"), "{e}");
    let e = err(
        &[H2O_BIRD_VIB],
        "LarsenBorgnakkeVariableHardSphere",
        "Tref 273; relaxationCollisionNumber 5;",
    );
    assert!(e.contains("vibrationalRelaxation"), "{e}");
    let e = err(
        &[H2O_BIRD_VIB],
        "LarsenBorgnakkeVariableHardSphere",
        "Tref 273; relaxationCollisionNumber 5; vibrationalRelaxation Millikan;",
    );
    assert!(e.contains("constant, Bird2010"), "{e}");
    let e = err(
        &[H2O_BIRD_VIB],
        "LarsenBorgnakkeVariableHardSphere",
        "Tref 273; relaxationCollisionNumber 5; vibrationalRelaxation Bird2010;",
    );
    assert!(e.contains("dissociationTemperature"), "{e}");
    let e = err(
        &[H2O_BIRD],
        "LarsenBorgnakkeVariableHardSphere",
        "Tref -3; relaxationCollisionNumber 5;",
    );
    assert!(e.contains("Tref") && e.contains("positive"), "{e}");
    let e = err(
        &[H2O_BIRD],
        "LarsenBorgnakkeVariableHardSphere",
        "Tref 273; relaxationCollisionNumber 0.5;",
    );
    assert!(e.contains("at least 1"), "{e}");
}
