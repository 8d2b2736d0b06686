//! The solid phase in the 2-D axisymmetric mode (issue 6; docs/solid.md "Axisymmetric mode"): x
//! the axis, y the radius, one cell thick in z with empty front and back, radial weights
//! `1 + f r_c / r_max`. A parcel in cell c stands for nParticle w_c grains; volumes of revolution
//! everywhere; clone/delete on a weight change.
#[path = "common/solid.rs"]
mod common;
use common::*;
use rand::{Rng, SeedableRng};
use rand_distr::StandardNormal;
use rarefoam::foam::mesh_io::Vec3;
use rarefoam::mesh::axisym::RadialWeighting;
use rarefoam::mesh::generate::hex_box;
use rarefoam::mesh::track::TrackMesh;
use rarefoam::solid::SolidCloud;
use std::sync::Arc;

/// The meridional rectangle x in [0, lx], r in [0, r] (nx x nr cells, z in +-0.005), the axis a
/// symmetryPlane (never reached), the other sides walls; radial weighting with `factor` (None:
/// the axisymmetric mode without weighting).
fn axi_mesh(n: [usize; 2], lx: f64, r: f64, factor: Option<f64>) -> Arc<TrackMesh> {
    let mut m = hex_box(
        [n[0], n[1], 1],
        Vec3::new(0.0, 0.0, -0.005),
        Vec3::new(lx, r, 0.005),
    );
    for p in m.patches.iter_mut() {
        p.patch_type = match p.name.as_str() {
            "zMin" | "zMax" => "empty",
            "yMin" => "symmetryPlane",
            _ => "wall",
        }
        .into();
    }
    let mut tm = TrackMesh::new(m).unwrap();
    tm.set_axisymmetric().unwrap();
    if let Some(f) = factor {
        tm.set_radial_weighting(RadialWeighting {
            max_factor: f,
            r_max: r,
        })
        .unwrap();
    }
    Arc::new(tm)
}

const D: f64 = 1e-4;
const N_DENSITY: f64 = 4e7;

/// A box fill of the whole meridional rectangle at `N_DENSITY` grains per m3 (of revolution),
/// one grain per parcel (before the weight), specular walls, no gravity, no collisions.
fn uniform_cloud(dir: &std::path::Path, mesh: &Arc<TrackMesh>, seed: u64) -> SolidCloud {
    let body = format!(
        "injectionModels {{ fill {{ type regionFill; parcelBasisType fixed; nParticle 1; SOI 0; \
         U0 (0 0 0); numberDensity {N_DENSITY}; region {{ type box; min (0 0 -1); max (0.1 0.1 \
         1); }} sizeDistribution {{ type fixedValue; fixedValueDistribution {{ value {D}; }} }} \
         }} }} {}",
        rebound_all(1.0, 0.0)
    );
    write_constant(
        dir,
        &[("kinematicCloudProperties", &cloud_text("rho0 3100;", &body))],
    );
    let mut c = cloud(dir, mesh);
    let mut cx = ctx(1, 1e-3);
    cx.seed = seed;
    c.inject_due(&cx).unwrap();
    // Random velocities: Maxwellian, 1 m/s per component (a cell width in 10 steps).
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
    for u in c.parcels.velocity.iter_mut() {
        *u = Vec3::new(
            rng.sample(StandardNormal),
            rng.sample(StandardNormal),
            rng.sample(StandardNormal),
        );
    }
    c
}

/// Per radial layer: the volume fraction (the written `alpha` field, volume-weighted over the
/// layer's cells) over the expected `N_DENSITY pi d^3 / 6`; and the total real grains.
fn layers(c: &SolidCloud, nx: usize, nr: usize) -> (Vec<f64>, f64) {
    let (alpha, _, _, _) = rarefoam::solid::io::cell_fields(c);
    let v = &c.mesh.axi.as_ref().unwrap().cell_volumes;
    let a0 = N_DENSITY * std::f64::consts::PI * D.powi(3) / 6.0;
    let mut out = vec![0.0; nr];
    for (j, o) in out.iter_mut().enumerate() {
        let (mut s, mut vs) = (0.0, 0.0);
        for i in 0..nx {
            // hex_box numbers cells x fastest.
            let cell = j * nx + i;
            s += alpha[cell] * v[cell];
            vs += v[cell];
        }
        *o = s / vs / a0;
    }
    let grains = (0..c.parcels.len())
        .map(|i| c.parcels.n_particle[i] * c.mesh.radial_weight(c.parcels.tet[i].cell as usize))
        .sum();
    (out, grains)
}

fn mean_se(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let v = x.iter().map(|a| (a - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, (v / n).sqrt())
}

/// One replica: the time-averaged layer profile over steps 101-300 (every 10th), and the total
/// real grains at the end over those at the start.
fn replica(seed: u64, clone_delete: bool) -> (Vec<f64>, f64) {
    let d = tempfile::tempdir().unwrap();
    let mesh = axi_mesh([10, 10], 0.1, 0.1, Some(10.0));
    let mut c = uniform_cloud(d.path(), &mesh, seed);
    c.clone_delete = clone_delete;
    let (_, g0) = layers(&c, 10, 10);
    let mut acc = [0.0; 10];
    let mut k = 0.0;
    for s in 1..=300u64 {
        let mut cx = ctx(s, 1e-3);
        cx.seed = seed;
        c.advance(&cx).unwrap();
        if s > 100 && s % 10 == 0 {
            let (l, _) = layers(&c, 10, 10);
            for (a, x) in acc.iter_mut().zip(l) {
                *a += x;
            }
            k += 1.0;
        }
    }
    let (_, g1) = layers(&c, 10, 10);
    (acc.iter().map(|a| a / k).collect(), g1 / g0)
}

/// (a) A uniform bed of non-colliding parcels with random velocities (1 m/s per component) in a
/// specular cylinder r <= 0.1 m, 0.1 m long, radial weighting factor 10 (weights 1.5 to 10.5),
/// stays uniform in alpha per volume of revolution over 300 steps (3 radius transits).
///
/// Statistics: 10 replicas (seeds) of about 19 400 parcels. Per radial layer (10 layers) the
/// time-averaged alpha over the expected one, its mean over the replicas and the replicas'
/// standard error (clones move with their originals, so the counts are over-dispersed and a
/// Poisson error would be wrong): |t| below Student's 6.59 (9 degrees of freedom, two-sided 1e-3
/// over the 10 layers, Bonferroni). The total real grains are conserved only on average
/// (clone/delete is a martingale): their end / start ratio, |t| below 4.78 (9 dof, two-sided
/// 1e-3). The initial fill itself: its grain count against the expected `n V_rev` within 4.5
/// Poisson sigma (each parcel stands for w_c grains: variance sum w_c^2 over the parcels).
/// The negative control: the same runs without clone/delete (the classic radial-weighting
/// failure: parcels that drift outwards keep their small weight) are far outside the bound.
#[test]
fn a_uniform_bed_stays_uniform_with_radial_weighting() {
    // The fill.
    let d = tempfile::tempdir().unwrap();
    let mesh = axi_mesh([10, 10], 0.1, 0.1, Some(10.0));
    let c = uniform_cloud(d.path(), &mesh, 1);
    let (_, g0) = layers(&c, 10, 10);
    let v_rev: f64 = mesh.axi.as_ref().unwrap().cell_volumes.iter().sum();
    let expected = N_DENSITY * v_rev;
    let var: f64 = c
        .parcels
        .tet
        .iter()
        .map(|t| mesh.radial_weight(t.cell as usize).powi(2))
        .sum();
    println!(
        "fill: {} parcels, {g0:.0} grains, expected {expected:.0} +- {:.0}",
        c.parcels.len(),
        var.sqrt()
    );
    assert!(
        (g0 - expected).abs() < 4.5 * var.sqrt(),
        "fill: {g0} grains against {expected}"
    );

    let replicas = 10;
    let mut per_layer = vec![Vec::new(); 10];
    let mut ratios = Vec::new();
    for k in 0..replicas {
        let (l, g) = replica(100 + k, true);
        for (p, x) in per_layer.iter_mut().zip(l) {
            p.push(x);
        }
        ratios.push(g);
    }
    let mut tmax = 0.0f64;
    let mut ses = Vec::new();
    for (j, s) in per_layer.iter().enumerate() {
        let (m, se) = mean_se(s);
        let t = (m - 1.0) / se;
        println!("layer {j}: alpha/alpha0 {m:.5} +- {se:.5} (t {t:+.2})");
        tmax = tmax.max(t.abs());
        ses.push(se);
    }
    assert!(tmax < 6.59, "radial profile not uniform: max |t| {tmax:.2}");
    let (mg, sg) = mean_se(&ratios);
    println!("grains end/start {mg:.5} +- {sg:.5}");
    assert!(
        ((mg - 1.0) / sg).abs() < 4.78,
        "grains drifted: {mg} +- {sg}"
    );

    // Negative control.
    let (bad, _) = replica(200, false);
    let tbad = bad
        .iter()
        .zip(&ses)
        .map(|(x, se)| ((x - 1.0) / se).abs())
        .fold(0.0, f64::max);
    println!("without clone/delete: max |t| {tbad:.1}");
    assert!(
        tbad > 3.0 * 6.59,
        "the test cannot see a missing clone/delete"
    );
}

/// (b) Free fall under an axial gravity: every parcel (original or clone) follows the 3-D
/// kinematic solution of its straight line, `x = x0 + u_x t + g t^2/2`, `r = |(r0 + v_y t, v_z t)|`,
/// with its velocity rotated into the meridional plane: `v_r = ((r0 + v_y t) v_y + v_z^2 t)/r`,
/// `v_phi = r0 v_z / r`. Round-off only: each step's remap and each face crossing is a few ulps
/// (1e-16 relative) and 60 steps give well under 1e-12 m; 1e-11 m and 1e-11 m/s allow for the
/// sums' rounding at positions of 0.1 m and speeds of 1-10 m/s.
#[test]
fn free_fall_along_the_axis_is_the_kinematic_solution() {
    let d = tempfile::tempdir().unwrap();
    let mesh = axi_mesh([30, 10], 3.0, 1.0, Some(10.0));
    let g = -9.81;
    let body = format!(
        "particleForces {{ gravity {{ value ({g} 0 0); }} }} injectionModels {{ fill {{ type \
         regionFill; parcelBasisType fixed; nParticle 1; SOI 0; U0 (0 0 0); numberDensity 2e4; \
         region {{ type box; min (1.5 0.05 -1); max (1.9 0.3 1); }} sizeDistribution {{ type \
         fixedValue; fixedValueDistribution {{ value {D}; }} }} }} }} {}",
        rebound_all(1.0, 0.0)
    );
    write_constant(
        d.path(),
        &[("kinematicCloudProperties", &cloud_text("rho0 3100;", &body))],
    );
    let mut c = cloud(d.path(), &mesh);
    let dt = 5e-3;
    c.inject_due(&ctx(1, dt)).unwrap();
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(7);
    for u in c.parcels.velocity.iter_mut() {
        *u = Vec3::new(
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
        );
    }
    let n0 = c.parcels.len();
    assert!(n0 > 300, "{n0} parcels");
    let start: Vec<(Vec3, Vec3)> = (0..n0)
        .map(|i| (c.parcels.position[i], c.parcels.velocity[i]))
        .collect();
    // Each parcel's ancestor and the sign of its v_z (clones flip it).
    let steps = 60u64;
    run(&mut c, 1, steps, dt);
    assert!(
        c.stats.cloned + c.stats.deleted > 0,
        "no weight change seen"
    );
    assert_eq!(c.stats.bounces, 0, "a parcel reached a wall");
    let t = steps as f64 * dt;
    let (mut worst_x, mut worst_u) = (0.0f64, 0.0f64);
    let mut checked = 0;
    for i in 0..c.parcels.len() {
        let id = c.parcels.orig_id[i] as usize;
        if id >= n0 {
            continue;
        }
        let (x0, u0) = start[id];
        let y1 = x0.y + u0.y * t;
        let z1 = u0.z * t;
        let r = (y1 * y1 + z1 * z1).sqrt();
        let x = x0.x + u0.x * t + 0.5 * g * t * t;
        let ux = u0.x + g * t;
        let vr = (y1 * u0.y + u0.z * z1) / r;
        let vphi = x0.y * u0.z / r;
        let p = c.parcels.position[i];
        let u = c.parcels.velocity[i];
        worst_x = worst_x.max((p.x - x).abs()).max((p.y - r).abs());
        worst_u = worst_u
            .max((u.x - ux).abs())
            .max((u.y - vr).abs())
            .max((u.z - vphi).abs());
        checked += 1;
    }
    println!("{checked} parcels checked: worst position {worst_x:e} m, velocity {worst_u:e} m/s");
    assert!(checked > n0 / 4);
    assert!(
        worst_x < 1e-11 && worst_u < 1e-11,
        "{worst_x:e} {worst_u:e}"
    );
}

fn config_err(dir: &std::path::Path, mesh: &Arc<TrackMesh>) -> String {
    read_config(dir, mesh).unwrap_err().to_string()
}

/// (f) Bad input in the axisymmetric mode: a gravity with a radial component (inline and from
/// constant/g) names the file, line and key; implicit packing is refused with the reason and
/// the valid choices.
#[test]
fn radial_gravity_and_implicit_packing_are_refused() {
    let d = tempfile::tempdir().unwrap();
    let mesh = axi_mesh([4, 4], 0.1, 0.1, Some(2.0));
    let fill = format!(
        "injectionModels {{ fill {{ type regionFill; parcelBasisType fixed; nParticle 1; SOI 0; \
         U0 (0 0 0); numberDensity 1e6; region {{ type box; min (0 0 -1); max (0.1 0.1 1); }} \
         sizeDistribution {{ type fixedValue; fixedValueDistribution {{ value {D}; }} }} }} }} \
         {}",
        rebound_all(1.0, 0.0)
    );
    let inline = format!("particleForces {{ gravity {{ value (0 -9.81 0); }} }} {fill}");
    write_constant(
        d.path(),
        &[(
            "kinematicCloudProperties",
            &cloud_text("rho0 3100;", &inline),
        )],
    );
    let e = config_err(d.path(), &mesh);
    println!("{e}");
    assert!(
        e.contains("kinematicCloudProperties:4") && e.contains("value") && e.contains("axis"),
        "{e}"
    );
    let from_g = format!("particleForces {{ gravity; }} {fill}");
    write_constant(
        d.path(),
        &[
            (
                "kinematicCloudProperties",
                &cloud_text("rho0 3100;", &from_g),
            ),
            ("g", "dimensions [0 1 -2 0 0 0 0];\nvalue (-9.81 0 0.5);\n"),
        ],
    );
    let e = config_err(d.path(), &mesh);
    println!("{e}");
    assert!(e.contains("constant/g:3") && e.contains("value"), "{e}");
    // Along the axis: accepted.
    write_constant(
        d.path(),
        &[("g", "dimensions [0 1 -2 0 0 0 0];\nvalue (-9.81 0 0);\n")],
    );
    read_config(d.path(), &mesh).expect("axial gravity");

    let implicit = format!(
        "{fill} packingModel implicit; implicitCoeffs {{ alphaMin 0.0001; rhoMin 1.0; \
         applyLimiting false; applyGravity false; particleStressModel {{ type HarrisCrighton; \
         alphaPacked 0.6; pSolid 10.0; beta 2.0; eps 1.0e-7; }} }} dampingModel none; \
         isotropyModel none;"
    );
    write_constant(
        d.path(),
        &[(
            "kinematicCloudProperties",
            &cloud_text("rho0 3100;", &implicit).replace(
                "cellValueSourceCorrection off;",
                "cellValueSourceCorrection off; averagingMethod basic;",
            ),
        )],
    );
    let c = read_config(d.path(), &mesh).unwrap();
    let e = match SolidCloud::new(c, mesh.clone()) {
        Ok(_) => panic!("implicit packing accepted in the axisymmetric mode"),
        Err(e) => e.to_string(),
    };
    println!("{e}");
    assert!(
        e.contains("packingModel") && e.contains("explicit") && e.contains(":3"),
        "{e}"
    );
}
