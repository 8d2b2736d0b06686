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

/// `dual` in the axisymmetric mode: parcels stay in the mid-plane of the one-cell-thick mesh, where
/// the 3-D tet weights do not average to the slot shares; even the planar 2-D mesh reads a uniform
/// bed 37.5 % off in its slots. The case is refused with the key and the valid choice.
#[test]
fn dual_averaging_is_refused_in_the_axisymmetric_mode() {
    let (dual_planar, _) = deviation(&mesh(false), true);
    assert!(dual_planar > 0.3, "{dual_planar}");
    let axi = mesh(true);
    let d = rarefoam::foam::dict::Dict::parse_str(
        "solution { averagingMethod dual; }",
        std::path::Path::new("constant/kinematicCloudProperties"),
    )
    .unwrap();
    let e = Averaging::from_dict(d.sub_dict("solution").unwrap(), &axi)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("averagingMethod") && e.contains("basic") && e.contains(":1"),
        "{e}"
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
    let imp = Implicit::new(stress(), 1e-4, 1.0, false, false, &axi);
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
    let imp = Implicit::new(stress(), 1e-4, 1.0, false, true, &axi);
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
