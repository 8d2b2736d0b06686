//! MPPIC sub-models against their formulas, on synthetic parcel arrays.

#![allow(clippy::needless_range_loop)]

use rand::Rng;
use rarefoam::foam::dict::Dict;
use rarefoam::foam::mesh_io::Vec3;
use rarefoam::rng::{stream, Purpose};
use rarefoam::solid::mppic::averaging::{Averaging, SMALL};
use rarefoam::solid::mppic::column::{uniform_positions, wall_box, Column, Grains};
use rarefoam::solid::mppic::damping::relaxation::{increment, Relaxation};
use rarefoam::solid::mppic::damping::Damping;
use rarefoam::solid::mppic::isotropy::stochastic::Stochastic;
use rarefoam::solid::mppic::isotropy::Isotropy;
use rarefoam::solid::mppic::packing::explicit::{min_mod, Limiter};
use rarefoam::solid::mppic::particle_stress::harris_crighton::HarrisCrighton;
use rarefoam::solid::mppic::particle_stress::ParticleStress;
use rarefoam::solid::mppic::time_scale::{
    equilibrium::Equilibrium, isotropic::Isotropic, non_equilibrium::NonEquilibrium, TimeScale,
    TimeScaleCoeffs as Coeffs,
};
use rarefoam::solid::mppic::{parcel_volume, Mppic};
use std::f64::consts::{PI, SQRT_2};
use std::path::Path;

fn cloud(mesh: &rarefoam::mesh::track::TrackMesh, n: usize, seed: u64) -> Column {
    let lo = Vec3::new(0.0, 0.0, 0.0);
    let hi = Vec3::new(0.04, 0.04, 0.04);
    let pos = uniform_positions(n, lo, hi, seed);
    let mut c = Column::new(
        mesh,
        &pos,
        Grains {
            d: 3e-4,
            rho: 2500.0,
            n_particle: 749.0,
        },
        Vec3::zeros(),
        1.0,
        1e-3,
        None,
    )
    .unwrap();
    let mut r = stream(seed, 0, Purpose::Other, 1);
    for (i, u) in c.velocity.iter_mut().enumerate() {
        *u = Vec3::new(
            r.gen::<f64>() - 0.5,
            r.gen::<f64>() - 0.5,
            r.gen::<f64>() - 0.5,
        );
        c.d[i] = 2e-4 + 2e-4 * r.gen::<f64>();
        c.n_particle[i] = 100.0 + 900.0 * r.gen::<f64>();
    }
    c
}

fn boxmesh(n: usize) -> rarefoam::mesh::track::TrackMesh {
    wall_box(
        [n, n, n],
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(0.04, 0.04, 0.04),
    )
}

fn mppic_with(avg: Averaging, iso: bool) -> Mppic {
    let ts = TimeScale::Isotropic(Isotropic(Coeffs {
        alpha_packed: 0.6,
        e: 0.9,
    }));
    Mppic::new(
        avg,
        None,
        Some(Damping::Relaxation(Relaxation::new(ts.clone()))),
        if iso {
            Some(Isotropy::Stochastic(Stochastic::new(ts)))
        } else {
            None
        },
    )
}

#[test]
fn averaging_conserves_mass_exactly() {
    let mesh = boxmesh(4);
    let c = cloud(&mesh, 5000, 3);
    let total_v: f64 = (0..c.len())
        .map(|i| c.n_particle[i] * parcel_volume(c.d[i]))
        .sum();
    let total_m: f64 = (0..c.len())
        .map(|i| c.n_particle[i] * parcel_volume(c.d[i]) * c.rho[i])
        .sum();
    for avg in [
        Averaging::Basic(rarefoam::solid::mppic::averaging::basic::Basic::new(&mesh)),
        Averaging::Dual(rarefoam::solid::mppic::averaging::dual::Dual::new(&mesh)),
    ] {
        let name = avg.name();
        // The measures tile the domain.
        let vol: f64 = avg.measure().iter().sum();
        assert!((vol - 0.04f64.powi(3)).abs() < 1e-12 * vol, "{name}: {vol}");
        let mut m = mppic_with(avg, false);
        m.update_averages(&mesh, &c.view());
        let meas = m.averaging.measure();
        let iv: f64 = m.avg.au.iter().zip(meas).map(|(a, w)| a[0] * w).sum();
        let im: f64 = m.avg.mass.iter().zip(meas).map(|(a, w)| a * w).sum();
        // Round-off only: a few ulps per deposit summed over 5000 parcels.
        assert!(
            (iv - total_v).abs() < 1e-12 * total_v,
            "{name}: {iv} vs {total_v}"
        );
        assert!(
            (im - total_m).abs() < 1e-12 * total_m,
            "{name}: {im} vs {total_m}"
        );
        let cell: f64 = m
            .alpha()
            .iter()
            .zip(&mesh.geom.cell_volumes)
            .map(|(a, v)| a * v)
            .sum();
        assert!((cell - total_v).abs() < 1e-12 * total_v);
    }
}

#[test]
fn dual_averaging_of_a_uniform_field() {
    let mesh = boxmesh(4);
    let mut c = cloud(&mesh, 20000, 5);
    let u0 = Vec3::new(0.3, -0.2, 1.1);
    for u in c.velocity.iter_mut() {
        *u = u0;
    }
    for d in c.d.iter_mut() {
        *d = 3e-4;
    }
    for n in c.n_particle.iter_mut() {
        *n = 749.0;
    }
    let mut m = mppic_with(
        Averaging::Dual(rarefoam::solid::mppic::averaging::dual::Dual::new(&mesh)),
        false,
    );
    m.update_averages(&mesh, &c.view());
    // A uniform parcel velocity averages to itself exactly wherever there is mass.
    for (k, a) in m.avg.au.iter().enumerate() {
        if m.avg.mass[k] > 0.0 {
            let u = Vec3::new(a[1], a[2], a[3]);
            assert!((u - u0).norm() < 1e-12, "slot {k}: {u:?}");
            assert!(m.avg.u_sqr[k][0].abs() < 1e-20);
        }
    }
    // Uniformly scattered parcels give a uniform volume fraction: every slot within 5 sigma of the
    // mean, sigma from the Poisson count of parcels weighted into the slot (sum of w^2).
    let alpha0 = c.len() as f64 * 749.0 * parcel_volume(3e-4) / 0.04f64.powi(3);
    let ns = m.averaging.n_slots();
    let mut w2 = vec![0.0; ns];
    for i in 0..c.len() {
        let mut one = vec![[0.0f64; 1]; ns];
        m.averaging
            .scatter(&mesh, &m.avg.stencil[i], [1.0], &mut one);
        for (k, x) in one.iter().enumerate() {
            w2[k] += x[0] * x[0];
        }
    }
    let pv = 749.0 * parcel_volume(3e-4);
    for (k, a) in m.avg.au.iter().enumerate() {
        let sigma = w2[k].sqrt() * pv * m.averaging.inv_measure()[k];
        // The measures of points on the boundary count the tets inside only: same expectation.
        assert!(
            (a[0] - alpha0).abs() < 5.0 * sigma + 1e-12,
            "slot {k}: alpha {} vs {alpha0} (sigma {sigma})",
            a[0]
        );
    }
    // Interpolation reproduces a linear field exactly: deposit nothing, set the slots to a linear
    // function of position and read it back at the parcels, with its gradient.
    let nc = mesh.n_cells();
    let lin = |x: &Vec3| 2.0 + 3.0 * x.x - 1.5 * x.y + 0.5 * x.z;
    let mut field = vec![[0.0f64; 1]; ns];
    for (k, f) in field.iter_mut().enumerate() {
        let x = if k < nc {
            mesh.geom.cell_centres[k]
        } else {
            mesh.mesh.points[k - nc]
        };
        f[0] = lin(&x);
    }
    for i in (0..c.len()).step_by(97) {
        let s = &m.avg.stencil[i];
        let v = m.averaging.gather(&mesh, s, &field)[0];
        assert!((v - lin(&c.position[i])).abs() < 1e-12, "{v}");
        let g = m.averaging.grad(&mesh, s, &field, 0, &[]);
        assert!((g - Vec3::new(3.0, -1.5, 0.5)).norm() < 1e-9, "{g:?}");
    }
}

#[test]
fn harris_crighton_against_the_formula() {
    let m = HarrisCrighton {
        p_solid: 10.0,
        beta: 2.0,
        alpha_packed: 0.6,
        eps: 1e-7,
    };
    for &a in &[0.01, 0.1, 0.3, 0.5, 0.59, 0.5999] {
        let tau = 10.0 * a * a / (0.6 - a);
        assert!((m.tau(a) - tau).abs() <= 1e-14 * tau, "{a}");
        let d = 10.0 * a * a / (0.6 - a) * (2.0 / a + 1.0 / (0.6 - a));
        assert!((m.dtau_dalpha(a) - d).abs() <= 1e-13 * d);
        // Against a central difference (truncation ~ h^2 tau''', rounding ~ eps tau / h).
        let h = 1e-6 * (0.6 - a);
        let fd = (m.tau(a + h) - m.tau(a - h)) / (2.0 * h);
        assert!((fd - d).abs() < 1e-5 * d, "{a}: {fd} vs {d}");
    }
    // Above packing the denominator is eps (1 - alpha).
    let a = 0.7;
    assert!((m.tau(a) - 10.0 * 0.49 / (1e-7 * 0.3)).abs() < 1e-6 * m.tau(a));
    // Through the enum, as the packing models call it.
    let ps = ParticleStress::HarrisCrighton(m.clone());
    assert_eq!(ps.tau(0.3, 2500.0, 0.0), m.tau(0.3));
}

#[test]
fn limiters_and_min_mod() {
    // Componentwise: the smaller magnitude, whatever the signs.
    let a = Vec3::new(1.0, -3.0, 0.5);
    let b = Vec3::new(-2.0, 1.0, -0.1);
    assert_eq!(min_mod(a, b), Vec3::new(1.0, 1.0, -0.1));
    let u_p = Vec3::new(0.0, 0.0, -2.0);
    let u_mean = Vec3::new(-0.5, 0.1, -1.0);
    let du = Vec3::new(0.3, 50.0, 50.0);
    let e = 0.9;
    let rel = u_p - u_mean;
    let r = Limiter::Relative { e }.limit(u_p, du, u_mean);
    let b = -(1.0 + e) * rel;
    assert_eq!(r, min_mod(du, b));
    assert_eq!(r.z, b.z); // the large correction is cut to (1 + e) |u_rel| ...
    assert_eq!(r.x, 0.3); // ... a small one passes
    let ab = Limiter::Absolute { e }.limit(u_p, du, u_mean);
    let b = -(1.0 + e) * rel * (u_p.norm() / rel.norm());
    assert_eq!(ab, min_mod(du, b));
    assert_eq!(Limiter::None.limit(u_p, du, u_mean), du);
    // A parcel moving with the mean gets nothing from the relative limiter.
    assert_eq!(
        Limiter::Relative { e }.limit(u_mean, du, u_mean),
        Vec3::zeros()
    );
}

#[test]
fn time_scales_against_the_formulas() {
    let c = Coeffs {
        alpha_packed: 0.6,
        e: 0.85,
    };
    let (a, f, r, us) = (0.4, 300.0, 1e-4, 0.04);
    let ne = NonEquilibrium(c).one_by_tau(a, f);
    let want = 8.0 * SQRT_2 / (3.0 * PI) * (1.0 - 0.85 * 0.85) / 4.0 * f * 0.6 / 0.2;
    assert!((ne - want).abs() < 1e-12 * want);
    let is = Isotropic(c).one_by_tau(a, f);
    let want = 8.0 * SQRT_2 / (5.0 * PI) * (3.0 - 0.85) * 1.85 / 4.0 * f * 0.6 / 0.2;
    assert!((is - want).abs() < 1e-12 * want);
    let eq = Equilibrium(c).one_by_tau(a, r, us);
    let want = 16.0 / (3.0 * PI).sqrt() * (1.0 - 0.85 * 0.85) / 4.0 * a * us.sqrt() / r * 0.6 / 0.2;
    assert!((eq - want).abs() < 1e-12 * want);
    // Elastic: no damping, but isotropy still acts.
    let c1 = Coeffs {
        alpha_packed: 0.6,
        e: 1.0,
    };
    assert_eq!(NonEquilibrium(c1).one_by_tau(a, f), 0.0);
    assert!(Isotropic(c1).one_by_tau(a, f) > 0.0);
}

#[test]
fn relaxation_damping_formula() {
    let u_mean = Vec3::new(1.0, 0.0, -1.0);
    let u_p = Vec3::new(0.0, 2.0, 0.0);
    for &x in &[0.0, 0.1, 1.0, 10.0, 1e9] {
        let d = increment(u_mean, u_p, x);
        let want = (u_mean - u_p) * (x / (x + 2.0));
        assert!((d - want).norm() < 1e-15);
    }
    // End to end with basic averaging: one cell, two parcels; nonEquilibrium time scale from the
    // averages by hand.
    let mesh = wall_box([1, 1, 1], Vec3::zeros(), Vec3::new(0.01, 0.01, 0.01));
    let pos = [
        Vec3::new(0.003, 0.004, 0.005),
        Vec3::new(0.006, 0.005, 0.004),
    ];
    let mut c = Column::new(
        &mesh,
        &pos,
        Grains {
            d: 3e-4,
            rho: 2500.0,
            n_particle: 1e4,
        },
        Vec3::zeros(),
        1.0,
        1e-3,
        None,
    )
    .unwrap();
    c.velocity[0] = Vec3::new(0.0, 0.0, 1.0);
    c.velocity[1] = Vec3::new(0.0, 0.0, -3.0);
    let ts = TimeScale::NonEquilibrium(NonEquilibrium(Coeffs {
        alpha_packed: 0.6,
        e: 0.9,
    }));
    let mut m = Mppic::new(
        Averaging::Basic(rarefoam::solid::mppic::averaging::basic::Basic::new(&mesh)),
        None,
        Some(Damping::Relaxation(Relaxation::new(ts.clone()))),
        None,
    );
    m.update_averages(&mesh, &c.view());
    let mut out = vec![Vec3::zeros(); 2];
    assert!(m.damping_correction(&mesh, &c.view(), 1e-3, &mut out));
    let v_cell = 1e-6;
    let pv = 1e4 * parcel_volume(3e-4);
    let alpha = 2.0 * pv / v_cell;
    let u_mean = Vec3::new(0.0, 0.0, -1.0);
    let r = alpha / (2.0 * 1e4 * parcel_volume(3e-4).powf(2.0 / 3.0) / v_cell);
    let fp = |u: Vec3| 0.75 * alpha / r.powi(3) * (1.5e-4 + r).powi(2) * (u - u_mean).norm();
    let (f0, f1) = (fp(c.velocity[0]), fp(c.velocity[1]));
    let f = (f0 * f0 + f1 * f1) / (f0 + f1);
    let x = 1e-3 * ts.one_by_tau(alpha, r, 4.0, f);
    for i in 0..2 {
        let want = (u_mean - c.velocity[i]) * (x / (x + 2.0));
        assert!(
            (out[i] - want).norm() < 1e-12 * want.norm(),
            "{:?} vs {want:?}",
            out[i]
        );
    }
    assert!((m.avg.u_sqr[0][0] - 4.0).abs() < 1e-12);
}

#[test]
fn isotropy_restores_mean_and_granular_energy_exactly() {
    // Basic averaging: the conservation fix is exact cell by cell.
    let mesh = boxmesh(3);
    let c = cloud(&mesh, 3000, 11);
    let mut m = mppic_with(
        Averaging::Basic(rarefoam::solid::mppic::averaging::basic::Basic::new(&mesh)),
        true,
    );
    m.update_averages(&mesh, &c.view());
    let mut out = vec![Vec3::zeros(); c.len()];
    // A long step: nearly every parcel resampled.
    assert!(m.isotropy(&mesh, &c.view(), &mut out, 10.0, 7, 1));
    let nc = mesh.n_cells();
    let moments = |v: &[Vec3]| {
        let mut s = vec![(0.0, Vec3::zeros(), 0.0); nc];
        for i in 0..c.len() {
            let w = c.n_particle[i] * parcel_volume(c.d[i]) * c.rho[i];
            let k = c.tet[i].cell as usize;
            s[k].0 += w;
            s[k].1 += v[i] * w;
        }
        for x in s.iter_mut() {
            x.1 /= x.0.max(SMALL);
        }
        for i in 0..c.len() {
            let w = c.n_particle[i] * parcel_volume(c.d[i]) * c.rho[i];
            let k = c.tet[i].cell as usize;
            s[k].2 += w * (v[i] - s[k].1).norm_squared();
        }
        s
    };
    let before = moments(&c.velocity);
    let after = moments(&out);
    let mut changed = 0;
    for i in 0..c.len() {
        if (out[i] - c.velocity[i]).norm() > 1e-9 {
            changed += 1;
        }
    }
    assert!(changed > c.len() / 2, "only {changed} parcels changed");
    for k in 0..nc {
        assert!((before[k].1 - after[k].1).norm() < 1e-12, "cell {k} mean");
        assert!(
            (before[k].2 - after[k].2).abs() < 1e-10 * before[k].2,
            "cell {k} energy {} vs {}",
            before[k].2,
            after[k].2
        );
    }
}

#[test]
fn isotropy_is_the_same_for_any_thread_count() {
    let mesh = boxmesh(3);
    let c = cloud(&mesh, 3000, 13);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut m = mppic_with(
                Averaging::Dual(rarefoam::solid::mppic::averaging::dual::Dual::new(&mesh)),
                true,
            );
            m.update_averages(&mesh, &c.view());
            let mut out = vec![Vec3::zeros(); c.len()];
            m.isotropy(&mesh, &c.view(), &mut out, 1e-3, 3, 5);
            out
        })
    };
    assert_eq!(run(1), run(3));
}

fn parse(text: &str) -> Dict {
    Dict::parse_str(text, Path::new("constant/kinematicCloudProperties")).unwrap()
}

const GOOD: &str = r#"
solution { averagingMethod dual; }
subModels
{
    packingModel explicit;
    explicitCoeffs
    {
        particleStressModel { type HarrisCrighton; alphaPacked 0.6; pSolid 10; beta 2; eps 1e-7; }
        correctionLimitingMethod { type absolute; e 0.9; }
    }
    dampingModel none;
    isotropyModel stochastic;
    stochasticCoeffs { timeScaleModel { type isotropic; alphaPacked 0.6; e 0.9; } }
}
"#;

fn err(text: &str) -> String {
    let mesh = boxmesh(2);
    match mppic_of(&parse(text), &mesh) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn reads_mppicfoam_keywords() {
    let mesh = boxmesh(2);
    let m = mppic_of(&parse(GOOD), &mesh).unwrap().unwrap();
    assert_eq!(m.averaging.name(), "dual");
    assert!(m.packing.is_some() && m.isotropy.is_some() && m.damping.is_none());
    let none = GOOD
        .replace("packingModel explicit", "packingModel none")
        .replace("isotropyModel stochastic", "isotropyModel none");
    assert!(mppic_of(&parse(&none), &mesh).unwrap().is_none());
    // The MPPICFoam column tutorial's file is read as it is.
    let col = "/usr/share/doc/openfoam-examples/examples/lagrangian/MPPICFoam/column/constant/kinematicCloudProperties";
    if Path::new(col).exists() {
        let d = Dict::read(Path::new(col)).unwrap();
        let m = mppic_of(&d, &mesh).unwrap().unwrap();
        assert!(m.report()[1].contains("implicit"), "{:?}", m.report());
    } else if std::env::var("CI").is_ok() {
        panic!("{col} is missing (Debian's openfoam-examples)");
    }
}

#[test]
fn bad_input_names_file_line_key_and_choices() {
    let e = err(&GOOD.replace("alphaPacked 0.6; pSolid", "alphaPacked 1.2; pSolid"));
    assert!(
        e.contains("kinematicCloudProperties:8:")
            && e.contains("alphaPacked")
            && e.contains("(0, 1)"),
        "{e}"
    );
    let e = err(&GOOD.replace("alphaPacked 0.6; pSolid", "alphaPacked 0; pSolid"));
    assert!(e.contains("alphaPacked"), "{e}");
    let e = err(&GOOD.replace("beta 2;", "beta -1;"));
    assert!(
        e.contains(":8:") && e.contains("beta") && e.contains("> 0"),
        "{e}"
    );
    let e = err(&GOOD.replace("beta 2;", "beta 0;"));
    assert!(e.contains("beta"), "{e}");
    let e = err(&GOOD.replace("averagingMethod dual", "averagingMethod moment"));
    assert!(
        e.contains(":2:") && e.contains("averagingMethod") && e.contains("basic, dual"),
        "{e}"
    );
    let e = err(&GOOD.replace("explicitCoeffs", "explicitCoefs"));
    assert!(
        e.contains(":5:") && e.contains("explicitCoeffs") && e.contains("packingModel"),
        "{e}"
    );
    let e = err(&GOOD.replace("stochasticCoeffs", "stochasticCoefficients"));
    assert!(e.contains(":12:") && e.contains("stochasticCoeffs"), "{e}");
    let e = err(&GOOD.replace("packingModel explicit", "packingModel snider"));
    assert!(e.contains("none, explicit, implicit"), "{e}");
    let e = err(&GOOD.replace("type absolute", "type clip"));
    assert!(
        e.contains("noCorrectionLimiting, absolute, relative"),
        "{e}"
    );
    let e = err(&GOOD.replace("type HarrisCrighton", "type Harris"));
    assert!(e.contains("HarrisCrighton, Lun, exponential"), "{e}");
    let e = err(&GOOD.replace("type isotropic", "type iso"));
    assert!(e.contains("nonEquilibrium, isotropic, equilibrium"), "{e}");
    let e = err(&GOOD.replace(
        "e 0.9; }\n    }\n    dampingModel",
        "e 1.5; }\n    }\n    dampingModel",
    ));
    assert!(e.contains("[0, 1]"), "{e}");
    let e = err(&GOOD.replace("eps 1e-7;", ""));
    assert!(e.contains("eps"), "{e}");
}

#[test]
fn implicit_packing_of_a_uniform_bed_is_the_gravity_velocity() {
    // A uniform volume fraction has no stress gradient: the solved alpha stays uniform and the
    // correction is the gravity flux alone, U_c = dt g (1 - rho_c/rho) in every cell, and the parcel
    // correction equals it wherever the face flux is that of U_c (interior faces).
    use rarefoam::solid::mppic::packing::implicit::Implicit;
    use rarefoam::solid::mppic::packing::Packing;
    let mesh = boxmesh(4);
    // A regular lattice: 8 parcels per cell at the same places in every cell (uniform theta).
    let h = 0.01;
    let mut pos = Vec::new();
    for k in 0..4 {
        for j in 0..4 {
            for i in 0..4 {
                for s in 0..8 {
                    let o = |b: usize| if (s >> b) & 1 == 1 { 0.7 } else { 0.3 };
                    pos.push(Vec3::new(
                        (i as f64 + o(0)) * h,
                        (j as f64 + o(1)) * h,
                        (k as f64 + o(2)) * h,
                    ));
                }
            }
        }
    }
    let c = Column::new(
        &mesh,
        &pos,
        Grains {
            d: 3e-4,
            rho: 2500.0,
            n_particle: 1.0e3,
        },
        Vec3::zeros(),
        1.0,
        1e-3,
        None,
    )
    .unwrap();
    let stress = ParticleStress::HarrisCrighton(HarrisCrighton {
        p_solid: 10.0,
        beta: 2.0,
        alpha_packed: 0.6,
        eps: 1e-2,
    });
    let imp = Implicit::new(
        &rarefoam::config::cloud::mppic::ImplicitCoeffs {
            stress,
            alpha_min: 1e-4,
            rho_min: 1.0,
            apply_limiting: false,
            apply_gravity: true,
        },
        &mesh,
    );
    let mut m = Mppic::new(
        Averaging::Basic(rarefoam::solid::mppic::averaging::basic::Basic::new(&mesh)),
        Some(Packing::Implicit(Box::new(imp))),
        None,
        None,
    );
    let g = Vec3::new(0.0, 0.0, -9.8);
    m.set_gravity(g, 1.2);
    m.update_averages(&mesh, &c.view());
    let theta = m.alpha()[0];
    assert!(m.alpha().iter().all(|a| (a - theta).abs() < 1e-12));
    let mut out = vec![Vec3::zeros(); c.len()];
    assert!(m.packing_correction(&mesh, &c.view(), 1e-3, &mut out));
    let want = g * (1e-3 * (1.0 - 1.2 / 2500.0));
    let Some(Packing::Implicit(imp)) = &m.packing else {
        unreachable!()
    };
    for (cell, u) in imp.u_c.iter().enumerate() {
        assert!(
            (u - want).norm() < 1e-9 * want.norm(),
            "cell {cell}: {u:?} vs {want:?}"
        );
    }
    for (i, o) in out.iter().enumerate() {
        let f = c.tet[i].face as usize;
        if f < mesh.mesh.n_internal_faces() {
            assert!((o - want).norm() < 1e-9 * want.norm(), "parcel {i}: {o:?}");
        }
    }
}

#[test]
fn cell_only_tracking_states_give_the_same_stencil() {
    // The tracker's fast paths keep only the cell (Tet::UNRESOLVED); the dual stencil resolves the
    // tet itself and must find the one the point-location index finds.
    use rarefoam::mesh::locate::Tet;
    use rarefoam::solid::mppic::averaging::dual::Dual;
    let mesh = boxmesh(3);
    let c = cloud(&mesh, 2000, 21);
    let d = Dual::new(&mesh);
    for i in 0..c.len() {
        let t = mesh.locate(&c.position[i]).unwrap();
        let a = d.stencil(&mesh, &c.position[i], &t);
        let b = d.stencil(&mesh, &c.position[i], &Tet::in_cell(t.cell));
        assert_eq!((a.cell, a.tet, a.pts), (b.cell, b.tet, b.pts), "parcel {i}");
        assert_eq!(d.face_edge(&a), d.face_edge(&b), "parcel {i}");
        for k in 0..5 {
            assert!((a.w[k] - b.w[k]).abs() < 1e-12);
        }
    }
}

#[test]
fn an_update_of_unchanged_parcels_is_skipped_and_a_changed_one_is_not() {
    let mesh = boxmesh(3);
    let mut c = cloud(&mesh, 1000, 31);
    let mut m = mppic_with(
        Averaging::Dual(rarefoam::solid::mppic::averaging::dual::Dual::new(&mesh)),
        true,
    );
    m.update_averages(&mesh, &c.view());
    let first = m.avg.au.clone();
    m.update_averages(&mesh, &c.view());
    assert_eq!(m.avg.skipped, 1);
    c.velocity[7].x += 1.0;
    m.update_averages(&mesh, &c.view());
    assert_eq!(m.avg.skipped, 1);
    assert_ne!(m.avg.au, first);
}

/// The MPPIC models of a parsed kinematicCloudProperties (read by the configuration layer, then
/// built on the mesh).
fn mppic_of(
    d: &rarefoam::foam::dict::Dict,
    mesh: &rarefoam::mesh::track::TrackMesh,
) -> rarefoam::foam::error::Result<Option<Mppic>> {
    Ok(rarefoam::config::cloud::MppicConfig::read(d)?.map(|c| Mppic::from_config(&c, mesh)))
}
