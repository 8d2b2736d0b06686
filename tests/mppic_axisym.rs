//! MPPIC averages in the 2-D axisymmetric mode (issue 6): a parcel in cell c stands for nParticle x
//! radial_weight(c) grains, and the averages divide by volumes of revolution. A uniform bed (the
//! same grains per volume of revolution everywhere) must give a uniform volume fraction.
//!
//! The bed: every cell of a 4 x 8 meridional mesh (x axis, y radius, radial weighting 1 + 3 r /
//! r_max) holds an m x m midpoint grid of parcels, each standing for nParticle w_c grains with
//! nParticle = alpha V_rev(c) / (V_grain w_c m^2): exactly alpha V_rev(c) of grain volume per cell.
//! `basic` averaging must return alpha to round-off (the deposit and the measure are exact sums).
//! Ignoring either factor makes alpha vary by a factor of 4 to 16 across the radius.
use rarefoam::foam::mesh_io::Vec3;
use rarefoam::mesh::axisym::RadialWeighting;
use rarefoam::mesh::generate::hex_box;
use rarefoam::mesh::locate::Tet;
use rarefoam::mesh::track::TrackMesh;
use rarefoam::solid::mppic::averaging::{basic::Basic, dual::Dual, Averaging};
use rarefoam::solid::mppic::{parcel_volume, Mppic, ParcelsView};

const ALPHA: f64 = 0.3;
const D: f64 = 3e-4;
const M: usize = 8;

fn mesh(axi: bool) -> TrackMesh {
    let mut m = hex_box(
        [4, 8, 1],
        Vec3::new(0.0, 0.0, -0.005),
        Vec3::new(0.04, 0.08, 0.005),
    );
    for p in m.patches.iter_mut() {
        p.patch_type = if p.name.starts_with('z') {
            "empty"
        } else {
            "wall"
        }
        .into();
    }
    let mut tm = TrackMesh::new(m).unwrap();
    if axi {
        tm.set_axisymmetric().unwrap();
        tm.set_radial_weighting(RadialWeighting {
            max_factor: 3.0,
            r_max: 0.08,
        })
        .unwrap();
    }
    tm
}

struct Bed {
    x: Vec<Vec3>,
    tet: Vec<Tet>,
    u: Vec<Vec3>,
    d: Vec<f64>,
    rho: Vec<f64>,
    n: Vec<f64>,
}

fn view(b: &Bed) -> ParcelsView<'_> {
    ParcelsView {
        position: &b.x,
        tet: &b.tet,
        velocity: &b.u,
        d: &b.d,
        rho: &b.rho,
        n_particle: &b.n,
    }
}

fn bed(tm: &TrackMesh) -> Bed {
    let mut b = Bed {
        x: vec![],
        tet: vec![],
        u: vec![],
        d: vec![],
        rho: vec![],
        n: vec![],
    };
    let (dx, dy) = (0.01, 0.01);
    for c in 0..tm.n_cells() {
        let cc = tm.geom.cell_centres[c];
        let v = tm
            .axi
            .as_ref()
            .map_or(tm.geom.cell_volumes[c], |a| a.cell_volumes[c]);
        let n = ALPHA * v / (parcel_volume(D) * tm.radial_weight(c) * (M * M) as f64);
        for i in 0..M {
            for j in 0..M {
                let x = Vec3::new(
                    cc.x - 0.5 * dx + (i as f64 + 0.5) * dx / M as f64,
                    cc.y - 0.5 * dy + (j as f64 + 0.5) * dy / M as f64,
                    0.0,
                );
                b.tet.push(tm.locate(&x).unwrap());
                b.x.push(x);
                b.u.push(Vec3::zeros());
                b.d.push(D);
                b.rho.push(2500.0);
                b.n.push(n);
            }
        }
    }
    b
}

/// Largest relative deviation of the slot volume fractions from ALPHA, and the cell fractions'.
fn deviation(tm: &TrackMesh, dual: bool) -> (f64, f64) {
    deviation_of(&bed(tm), tm, dual)
}

/// The same for bed `b` (built on any mesh of the same cells) averaged on `tm`.
fn deviation_of(b: &Bed, tm: &TrackMesh, dual: bool) -> (f64, f64) {
    let avg = if dual {
        Averaging::Dual(Dual::new(tm))
    } else {
        Averaging::Basic(Basic::new(tm))
    };
    let mut m = Mppic::new(avg, None, None, None);
    let view = ParcelsView {
        position: &b.x,
        tet: &b.tet,
        velocity: &b.u,
        d: &b.d,
        rho: &b.rho,
        n_particle: &b.n,
    };
    m.update_averages(tm, &view);
    let slots = m
        .avg
        .au
        .iter()
        .zip(m.averaging.measure())
        .filter(|(_, w)| **w > 0.0)
        .map(|(a, _)| (a[0] / ALPHA - 1.0).abs())
        .fold(0.0, f64::max);
    let cells = m
        .alpha()
        .iter()
        .map(|a| (a / ALPHA - 1.0).abs())
        .fold(0.0, f64::max);
    (slots, cells)
}

#[test]
fn a_uniform_axisymmetric_bed_has_a_uniform_volume_fraction() {
    let axi = mesh(true);
    let (basic, cells) = deviation(&axi, false);
    assert!(
        basic < 1e-12 && cells < 1e-12,
        "basic: {basic:e}, {cells:e}"
    );
    // The control: the same parcels read without the weights and the volumes of revolution (the
    // planar mesh) are far from uniform, so the check above sees both factors.
    let (planar, _) = deviation_of(&bed(&axi), &mesh(false), false);
    assert!(planar > 1.0, "planar deviation {planar}");
}

/// `dual` in the axisymmetric mode (src/solid/mppic/averaging/dual.rs `meridional_measures`):
/// a parcel's weights are taken in the meridional plane through its cell centre, whatever its z,
/// and a slot's measure is the integral of its weight over `2 pi r dA`. A bed uniform per volume
/// of revolution: in each cell N parcels at random (x, r) with density proportional to r, z
/// uniform in the slab, each for alpha V_rev(c) / N of grain volume. Every slot's expected
/// deposit is then exactly alpha times its measure. Per slot, z = (deposit - alpha M) / sqrt(S)
/// with S the deposit's variance estimated from the parcels (per cell, N times the sample
/// variance of g b; the cells' parcels are independent): |z| < 4.5 for all 77 slots (two-sided 1e-3 / 77 is 4.1 for a normal deviate). The
/// measures sum to the volume of revolution (Pappus) to round-off. The control: the 3-D dual of
/// the planar mesh reads the same kind of bed (mid-plane parcels) 37.5 % off, because its
/// quarter-volume measures assume parcels spread through the slab.
#[test]
fn dual_averaging_of_a_uniform_axisymmetric_bed_is_uniform() {
    use rand::{Rng, SeedableRng};
    let (dual_planar, _) = deviation(&mesh(false), true);
    assert!(dual_planar > 0.3, "{dual_planar}");
    let tm = mesh(true);
    let avg = Averaging::Dual(Dual::new(&tm));
    let v_rev = &tm.axi.as_ref().unwrap().cell_volumes;
    let total: f64 = avg.measure().iter().sum();
    let v: f64 = v_rev.iter().sum();
    assert!((total / v - 1.0).abs() < 1e-12, "measures {total} vs {v}");
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(7);
    let n = 4000;
    let mut dep = vec![[0.0f64; 2]; avg.n_slots()];
    for (c, v_c) in v_rev.iter().enumerate() {
        let cc = tm.geom.cell_centres[c];
        let (r0, r1) = (cc.y - 0.005, cc.y + 0.005);
        let g = ALPHA * v_c / n as f64;
        let mut local = std::collections::HashMap::<usize, (f64, f64)>::new();
        let mut k = 0;
        while k < n {
            let r = r0 + (r1 - r0) * rng.gen::<f64>();
            if rng.gen::<f64>() * r1 > r {
                continue;
            }
            let x = Vec3::new(
                cc.x + 0.01 * (rng.gen::<f64>() - 0.5),
                r,
                0.01 * (rng.gen::<f64>() - 0.5),
            );
            let tet = tm.locate(&x).unwrap();
            assert_eq!(tet.cell as usize, c);
            let st = avg.stencil(&tm, &x, &tet);
            avg.scatter(&tm, &st, [g, 0.0], &mut dep);
            // This cell's parcels' sums of g b and (g b)^2 per slot (every face here has 4
            // points: the stencil's `pts`, `w[1..]`).
            assert!(!st.long_face());
            let mut add = |slot: usize, gb: f64| {
                let e = local.entry(slot).or_insert((0.0, 0.0));
                e.0 += gb;
                e.1 += gb * gb;
            };
            add(c, g * st.w[0]);
            for j in 0..4 {
                add(tm.n_cells() + st.pts[j] as usize, g * st.w[1 + j]);
            }
            k += 1;
        }
        // The variance of the cell's contribution: N times the sample variance of g b.
        for (slot, (s1, s2)) in local {
            dep[slot][1] += s2 - s1 * s1 / n as f64;
        }
    }
    let mut worst = (0.0f64, 0.0f64);
    for (d, m) in dep.iter().zip(avg.measure()) {
        if *m > 0.0 {
            let z = (d[0] - ALPHA * m) / d[1].sqrt();
            let rel = d[0] / (ALPHA * m) - 1.0;
            if z.abs() > worst.0.abs() {
                worst = (z, rel);
            }
        }
    }
    println!(
        "dual, axisymmetric: worst slot z {:+.2} (relative {:+.4})",
        worst.0, worst.1
    );
    assert!(
        worst.0.abs() < 4.5,
        "slot off by z = {} ({})",
        worst.0,
        worst.1
    );
}

/// The `basic` Gauss gradient in the axisymmetric mode is the gradient in the meridional plane:
/// for a field linear in x and r it returns the slopes (exactly, up to round-off, in interior
/// cells of the uniform mesh: linear face interpolation is exact there). The averages are per
/// volume of revolution, but the gradient's face sum is planar and must divide by the planar
/// volume; dividing by the volume of revolution (as before) scaled it by thickness / (2 pi r),
/// 0.03 to 0.4 here, and made the explicit packing that much too weak.
#[test]
fn the_basic_gradient_is_the_meridional_gradient() {
    let axi = mesh(true);
    let b = Basic::new(&axi);
    let data: Vec<[f64; 1]> = axi
        .geom
        .cell_centres
        .iter()
        .map(|c| [2.0 * c.x - 3.0 * c.y + 1.0])
        .collect();
    let mut g = Vec::new();
    b.gauss_grad(&axi, &data, 0, &mut g);
    let mut checked = 0;
    for (c, gc) in g.iter().enumerate() {
        let (i, j) = (c % 4, c / 4);
        if i == 0 || i == 3 || j == 0 || j == 7 {
            continue; // zero-gradient boundaries
        }
        assert!(
            (gc.x - 2.0).abs() < 1e-9 && (gc.y + 3.0).abs() < 1e-9 && gc.z.abs() < 1e-9,
            "cell {c}: {gc:?}"
        );
        checked += 1;
    }
    assert_eq!(checked, 12);
}

/// `packingModel implicit` in the axisymmetric mode solves its volume-fraction equation on the
/// ring cells: with walls all round and no gravity flux, the equation moves grain volume between
/// cells through the faces' areas of revolution, so the solved alpha keeps the grain volume
/// `sum V_rev alpha` (to the solver's 1e-10), for a bed whose alpha rises with r (0.30 to 0.55:
/// a strong packing-stress diffusion at deltaT 1e-2 s). The control: the planar measure
/// `sum V alpha` is not kept (it changes by far more than the solver tolerance), so the test sees
/// which volumes the operator uses. And with a uniform bed and gravity along the axis the
/// correction is the gravity velocity `dt g (1 - rho_c/rho)` in every cell, as in 3-D.
#[test]
fn implicit_packing_conserves_the_grains_on_the_ring_cells() {
    use rarefoam::solid::mppic::packing::implicit::Implicit;
    use rarefoam::solid::mppic::packing::Packing;
    use rarefoam::solid::mppic::particle_stress::{
        harris_crighton::HarrisCrighton, ParticleStress,
    };
    let axi = mesh(true);
    let mut b = bed(&axi);
    // alpha_c = 0.30 + 0.25 r_c / 0.08: scale each cell's parcels.
    for (n, t) in b.n.iter_mut().zip(&b.tet) {
        let r = axi.geom.cell_centres[t.cell as usize].y;
        *n *= (0.30 + 0.25 * r / 0.08) / ALPHA;
    }
    let stress = || {
        ParticleStress::HarrisCrighton(HarrisCrighton {
            p_solid: 10.0,
            beta: 2.0,
            alpha_packed: 0.6,
            eps: 1e-7,
        })
    };
    let imp = Implicit::new(
        &rarefoam::config::cloud::mppic::ImplicitCoeffs {
            stress: stress(),
            alpha_min: 1e-4,
            rho_min: 1.0,
            apply_limiting: false,
            apply_gravity: false,
        },
        &axi,
    );
    let mut m = Mppic::new(
        Averaging::Basic(Basic::new(&axi)),
        Some(Packing::Implicit(Box::new(imp))),
        None,
        None,
    );
    m.update_averages(&axi, &view(&b));
    let a0 = m.alpha().to_vec();
    let mut out = vec![Vec3::zeros(); b.x.len()];
    m.packing_correction(&axi, &view(&b), 1e-2, &mut out);
    let Some(Packing::Implicit(imp)) = &m.packing else {
        unreachable!()
    };
    let v_rev = &axi.axi.as_ref().unwrap().cell_volumes;
    let v = &axi.geom.cell_volumes;
    let sum = |a: &[f64], w: &[f64]| a.iter().zip(w).map(|(a, w)| a * w).sum::<f64>();
    let moved: f64 = imp
        .alpha
        .iter()
        .zip(&a0)
        .map(|(a, b)| (a - b).abs())
        .sum::<f64>();
    let rev = (sum(&imp.alpha, v_rev) / sum(&a0, v_rev) - 1.0).abs();
    let planar = (sum(&imp.alpha, v) / sum(&a0, v) - 1.0).abs();
    println!(
        "sum |d alpha| {moved:.3e}; grain volume change: revolution {rev:.2e}, planar {planar:.2e}"
    );
    assert!(moved > 1e-3, "the equation moved nothing");
    assert!(rev < 1e-8, "grain volume of revolution not kept: {rev:e}");
    assert!(
        planar > 1e3 * rev.max(1e-12),
        "the planar measure is kept too: {planar:e}"
    );

    // Uniform bed, gravity along the axis.
    let b = bed(&axi);
    let imp = Implicit::new(
        &rarefoam::config::cloud::mppic::ImplicitCoeffs {
            stress: stress(),
            alpha_min: 1e-4,
            rho_min: 1.0,
            apply_limiting: false,
            apply_gravity: true,
        },
        &axi,
    );
    let mut m = Mppic::new(
        Averaging::Basic(Basic::new(&axi)),
        Some(Packing::Implicit(Box::new(imp))),
        None,
        None,
    );
    let g = Vec3::new(-9.8, 0.0, 0.0);
    m.set_gravity(g, 1.2);
    m.update_averages(&axi, &view(&b));
    let mut out = vec![Vec3::zeros(); b.x.len()];
    assert!(m.packing_correction(&axi, &view(&b), 1e-3, &mut out));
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
        let f = b.tet[i].face as usize;
        if b.tet[i].is_resolved() && f < axi.mesh.n_internal_faces() {
            assert!((o - want).norm() < 1e-9 * want.norm(), "parcel {i}: {o:?}");
        }
    }
}
