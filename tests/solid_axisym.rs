//! The solid phase in the 2-D axisymmetric mode (issue 6; docs/solid.md "Axisymmetric mode"): x
//! the axis, y the radius, one cell thick in z with empty front and back, radial weights
//! `1 + f r_c / r_max`. A parcel in cell c stands for nParticle w_c grains; volumes of revolution
//! everywhere; clone/delete on a weight change.
#[path = "common/solid.rs"]
mod common;
#[path = "common/mppic.rs"]
mod mppic_common;
use common::*;
use mppic_common::run_bin as bin;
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

/// (b) Free fall under an axial gravity: every original parcel (clones are copies) follows the 3-D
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
/// constant/g) names the file, line and key; an axial one and implicit packing are accepted.
#[test]
fn radial_gravity_is_refused_axial_gravity_and_implicit_packing_run() {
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
    // Implicit packing runs in the axisymmetric mode (its operator on the ring cells:
    // tests/mppic_axisym.rs); dual averaging is refused (tests/mppic_axisym.rs).
    let c = read_config(d.path(), &mesh).unwrap();
    assert!(SolidCloud::new(c, mesh.clone()).is_ok());
}

/// The gas's and the parcels' momentum (x) and energy changes over the solid's coupling in one
/// axisymmetric box run: (gas loss, parcels' gain, sigma of the gas change) for each.
struct AxiBalance {
    loss_p: f64,
    gain_p: f64,
    sigma_p: f64,
    loss_e: f64,
    gain_e: f64,
    sigma_e: f64,
    deflections: u64,
}

/// An argon cylinder (x in [0, 0.3], r in [0, 0.05], 5 x 8 cells, weighting factor 5, specular
/// walls, 1e20 m^-3, 300 K, drifting at 300 m/s along the axis, no gas collisions; long enough
/// that the drift reversed at the end walls reaches only the end cells' parcels) with a parcel
/// of 1e6 grains (10 um, 3000 kg/m3, 150 K) at rest at every cell centre, `coupling`
/// twoWayIndirect or twoWayDirect. Per step, the gas simulators' changes across the solid's step
/// (each simulator of cell c weighs Fn w_c molecules) against the parcels' recorded gain
/// (the coupling's `stats.gas_impulse`, `gas_energy`, each parcel nParticle w_c grains).
fn axi_balance(coupling: &str, steps: u64, seed: u64) -> AxiBalance {
    use rarefoam::verification::dsmc::axisym_case::{prepare, write_case, AxiCase};
    let d = tempfile::tempdir().unwrap();
    let o = AxiCase {
        cells: [5, 8],
        length: 0.3,
        radius: 0.05,
        n_eq: 1.2e12,
        velocity: [300.0, 0.0, 0.0],
        dt: 2e-6,
        max_factor: Some(5.0),
        collision: "none".into(),
        seed,
        ..Default::default()
    };
    write_case(d.path(), &o).unwrap();
    prepare(d.path()).unwrap();
    let mut pts = Vec::new();
    for j in 0..8 {
        for i in 0..5 {
            pts.push([
                (i as f64 + 0.5) * 0.06,
                (j as f64 + 0.5) * 0.05 / 8.0,
                0.5 * o.thickness,
            ]);
        }
    }
    std::fs::write(
        d.path().join("constant/parcelPositions"),
        format!("{HEADER}{}", positions(&pts)),
    )
    .unwrap();
    std::fs::write(
        d.path().join("constant/kinematicCloudProperties"),
        format!(
            "{HEADER}{}",
            rarefoam::verification::solid::periodic_box::coupled_cloud(
                coupling, 1e6, 1e-5, 3000.0, ""
            )
        ),
    )
    .unwrap();
    let case = rarefoam::foam::case::Case::open(d.path()).unwrap();
    let rt = rarefoam::foam::case::RunTime::start(&case).unwrap();
    let mut scene = rarefoam::scene::Scene::build(&case, &rt).unwrap();
    assert!(scene.gas.is_some() && scene.cloud.is_some());
    let mut b = AxiBalance {
        loss_p: 0.0,
        gain_p: 0.0,
        sigma_p: 0.0,
        loss_e: 0.0,
        gain_e: 0.0,
        sigma_e: 0.0,
        deflections: 0,
    };
    let (mut v0, mut r0) = (Vec::new(), Vec::new());
    for step in 1..=steps {
        let cx = rarefoam::scene::StepContext {
            seed,
            step,
            time: (step - 1) as f64 * o.dt,
            dt: o.dt,
        };
        scene
            .step_until(rarefoam::scene::Stage::Coupling, &cx)
            .unwrap();
        let (ip, ie) = {
            let k = scene.coupling.as_ref().unwrap();
            (k.stats.gas_impulse.x, k.stats.gas_energy)
        };
        {
            let g = scene.gas.as_ref().unwrap();
            v0.clear();
            v0.extend_from_slice(&g.p.velocity);
            r0.clear();
            r0.extend_from_slice(&g.p.erot);
        }
        scene
            .step_from(rarefoam::scene::Stage::Coupling, &cx)
            .unwrap();
        let g = scene.gas.as_ref().unwrap();
        let sp = &g.species().species;
        for j in 0..g.p.len() {
            let w = g.props.n_equivalent * g.mesh.radial_weight(g.p.tet[j].cell as usize);
            let m = sp[g.p.species[j] as usize].mass;
            let a = w * m * (g.p.velocity[j].x - v0[j].x);
            let e = w
                * (0.5 * m * (g.p.velocity[j].norm_squared() - v0[j].norm_squared()) + g.p.erot[j]
                    - r0[j]);
            b.loss_p -= a;
            b.loss_e -= e;
            b.sigma_p += a * a;
            b.sigma_e += e * e;
        }
        let k = scene.coupling.as_ref().unwrap();
        b.gain_p += k.stats.gas_impulse.x - ip;
        b.gain_e += k.stats.gas_energy - ie;
        b.deflections = k.stats.deflections;
    }
    b.sigma_p = b.sigma_p.sqrt();
    b.sigma_e = b.sigma_e.sqrt();
    b
}

/// (d) Two-way coupling in the axisymmetric mode closes the balance: the gas's momentum and
/// energy loss equals the parcels' gain. twoWayIndirect conserves on average: the tolerance is
/// 4.5 sigma of the summed per-simulator changes (each deflection an independent draw; as
/// src/verification/solid/two_way_balance.rs in 3-D). twoWayDirect conserves exactly per
/// deflection: 1e-9 relative (round-off of the sums). Both need the gas simulator's weight
/// Fn w_c and the parcel's nParticle w_c in the same cell: with either left unweighted the
/// ratio would be off by the cell weights (1.3 to 4.7 here).
#[test]
fn two_way_coupling_balances_momentum_and_energy() {
    let b = axi_balance("twoWayIndirect", 80, 11);
    let (rp, re) = (b.loss_p / b.gain_p, b.loss_e / b.gain_e);
    let (tp, te) = (4.5 * b.sigma_p / b.gain_p, 4.5 * b.sigma_e / b.gain_e.abs());
    println!(
        "twoWayIndirect: {} deflections; momentum loss/gain {rp:.4} (tol {tp:.4}), energy {re:.4} \
         (tol {te:.4})",
        b.deflections
    );
    assert!(b.deflections > 1000, "{} deflections", b.deflections);
    assert!((rp - 1.0).abs() < tp, "momentum {rp} +- {tp}");
    assert!((re - 1.0).abs() < te, "energy {re} +- {te}");
    let b = axi_balance("twoWayDirect", 30, 12);
    let (rp, re) = (b.loss_p / b.gain_p, b.loss_e / b.gain_e);
    println!("twoWayDirect: momentum loss/gain {rp:.12}, energy {re:.12}");
    assert!(
        (rp - 1.0).abs() < 1e-9 && (re - 1.0).abs() < 1e-9,
        "{rp} {re}"
    );
}

fn tutorial_copy(dir: &std::path::Path, end: &str, write: &str) {
    tutorial_copy_with(dir, end, write, |t| t);
}

/// The tutorial into `dir` with `edit` applied to its kinematicCloudProperties text.
fn tutorial_copy_with(
    dir: &std::path::Path,
    end: &str,
    write: &str,
    edit: impl Fn(String) -> String,
) {
    let src =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tutorials/lunarPSI/axisymmetricBed");
    for sub in ["system", "constant"] {
        copy_dir(&src.join(sub), &dir.join(sub));
    }
    let cloud = dir.join("constant/kinematicCloudProperties");
    let text = std::fs::read_to_string(&cloud).unwrap();
    std::fs::write(&cloud, edit(text)).unwrap();
    let cd = std::fs::read_to_string(dir.join("system/controlDict"))
        .unwrap()
        .replace("endTime         0.6;", &format!("endTime         {end};"))
        .replace("writeInterval   100;", &format!("writeInterval   {write};"));
    std::fs::write(dir.join("system/controlDict"), cd).unwrap();
}

fn copy_dir(a: &std::path::Path, b: &std::path::Path) {
    std::fs::create_dir_all(b).unwrap();
    for e in std::fs::read_dir(a).unwrap() {
        let e = e.unwrap();
        let p = e.path();
        if p.is_dir() {
            copy_dir(&p, &b.join(e.file_name()));
        } else {
            std::fs::copy(&p, b.join(e.file_name())).unwrap();
        }
    }
}

/// (e) The axisymmetric bed (tutorials/lunarPSI/axisymmetricBed: radial weighting, clone/delete,
/// basic averaging, explicit packing, stochastic isotropy) restarts bit for bit: 40 steps in one
/// run against 20 + restart + 20, and the same for 1 and 2 threads.
#[test]
fn restart_and_threads_are_bit_exact_in_the_axisymmetric_mode() {
    let d = tempfile::tempdir().unwrap();
    let a = d.path().join("a");
    tutorial_copy(&a, "0.04", "20");
    bin(&a, &["blockMesh"]);
    let log = bin(&a, &["run", "-threads", "2"]);
    assert!(log.contains("2-D axisymmetric"), "{log}");
    let r = d.path().join("r");
    for sub in ["system", "constant", "0.02"] {
        copy_dir(&a.join(sub), &r.join(sub));
    }
    let cd = std::fs::read_to_string(r.join("system/controlDict"))
        .unwrap()
        .replace("startFrom       startTime;", "startFrom       latestTime;");
    std::fs::write(r.join("system/controlDict"), cd).unwrap();
    bin(&r, &["run", "-threads", "2"]);
    let one = d.path().join("one");
    for sub in ["system", "constant"] {
        copy_dir(&a.join(sub), &one.join(sub));
    }
    bin(&one, &["run", "-threads", "1"]);
    let state = std::fs::read_to_string(a.join("0.04/uniform/solidState")).unwrap();
    let next: u64 = state
        .lines()
        .find_map(|l| {
            l.strip_prefix("nextId ")
                .map(|x| x.trim_end_matches(';').parse().unwrap())
        })
        .unwrap();
    let parcels: u64 = state
        .lines()
        .find_map(|l| {
            l.strip_prefix("parcels ")
                .map(|x| x.trim_end_matches(';').parse().unwrap())
        })
        .unwrap();
    // Clones took new origIds: the run did clone (and the count moved).
    assert!(
        next > parcels,
        "no clone made: nextId {next}, {parcels} parcels"
    );
    for f in [
        "uniform/solidState",
        "alpha.kinematicCloud",
        "lagrangian/kinematicCloud/positions",
        "lagrangian/kinematicCloud/U",
    ] {
        let x = std::fs::read(a.join("0.04").join(f)).unwrap();
        assert!(
            x == std::fs::read(r.join("0.04").join(f)).unwrap(),
            "0.04/{f} differs after the restart"
        );
        assert!(
            x == std::fs::read(one.join("0.04").join(f)).unwrap(),
            "0.04/{f} differs for 1 thread"
        );
    }
}

/// Volume-weighted axial layer profile (40 layers x 9 rings, blockMesh's x-fastest numbering)
/// and the same over the inner (rings 0-3) and outer (rings 5-8) halves.
fn bed_layers(alpha: &[f64], v: &[f64]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let avg = |i: usize, rings: std::ops::Range<usize>| {
        let (mut s, mut w) = (0.0, 0.0);
        for j in rings {
            s += alpha[j * 40 + i] * v[j * 40 + i];
            w += v[j * 40 + i];
        }
        s / w
    };
    (
        (0..40).map(|i| avg(i, 0..9)).collect(),
        (0..40).map(|i| avg(i, 0..4)).collect(),
        (0..40).map(|i| avg(i, 5..9)).collect(),
    )
}

/// Highest point where the layer profile crosses `level`, interpolated (layers of 7.5 mm).
fn front(l: &[f64], level: f64) -> f64 {
    let dz = 0.3 / 40.0;
    let k = (0..l.len()).rev().find(|&k| l[k] > level).unwrap_or(0);
    let (lo, hi) = (l[k], l.get(k + 1).copied().unwrap_or(0.0));
    (k as f64 + 0.5) * dz + dz * (lo - level) / (lo - hi).max(1e-12)
}

/// (c) Axisymmetric sedimentation (tutorials/lunarPSI/axisymmetricBed: the sedimentation case's
/// grains, packing and isotropy as a cylinder of radius 0.07 m and height 0.3 m, alpha0 0.3,
/// weighting factor 10, dual averaging in the meridional plane). What it must show:
/// * the falling top follows the kinematic solution 0.3 - g t^2/2 within one cell layer at
///   t = 0.1 s (above the top front nothing but free fall acts);
/// * the settled bed's top lies at H alpha0 / alpha_cp = 0.150 m within one cell layer at 0.6 s,
///   as in the 3-D case (the issue's fact), with no solid more than a layer above it (layer
///   alpha below 1 % of alpha0);
/// * the bed is uniform in r: over the bed's layers (x < 0.1 m at 0.6 s) the inner half's
///   volume fraction minus the outer half's has a mean within 4.07 of its standard error over
///   the 13 layers (t, 12 dof, two-sided 1e-3): the classic weighting failures pile grains on
///   the axis or at the wall by far more;
/// * the real grains are conserved within 4.5 sigma of the clone/delete martingale: each event
///   changes the count by a zero-mean amount of variance at most (nParticle w_max)^2 / 4;
/// * the cell volume fraction never exceeds 1.
///
/// With `basic` averaging instead, the cell-centred Gauss gradient of the packing stress
/// (OpenFOAM's `fvc::grad`, central differences) does not see a cell's own value: the bed
/// settles into alternating dense and loose layers with its top at 0.170 m (docs/solid.md).
#[test]
fn an_axisymmetric_bed_falls_and_packs_uniformly_in_r() {
    let d = tempfile::tempdir().unwrap();
    let c = d.path().join("bed");
    tutorial_copy(&c, "0.6", "100");
    settle_axisymmetric_bed(&c, 1e-3);
}

/// The axisymmetric bed's cloud with `packingModel implicit` as MPPICFoam's `column` tutorial
/// sets it (physics.md 4.1): `applyLimiting` and `applyGravity` on, so the correction carries
/// gravity (from constant/g) and gravity leaves the particle forces; Harris-Crighton P_s 10 Pa,
/// beta 2, alpha_cp 0.6 with the tutorial's eps `eps`; stochastic isotropy kept.
fn implicit_bed(t: String, eps: &str) -> String {
    let t = t
        .replace("        gravity;                // constant/g\n", "")
        .replace(
            "packingModel explicit;",
            &format!(
                "packingModel implicit;\n    implicitCoeffs\n    {{\n        alphaMin 0.0001; \
                 rhoMin 1.0; applyLimiting true; applyGravity true;\n        particleStressModel \
                 {{ type HarrisCrighton; alphaPacked 0.6; pSolid 10.0; beta 2.0; eps {eps}; }}\n    \
                 }}"
            ),
        );
    assert!(
        !t.contains("gravity;") && t.contains("packingModel implicit;"),
        "the edit did not apply"
    );
    t
}

/// (g) The same bed with `packingModel implicit` (OpenFOAM's `Implicit`: the volume-fraction
/// equation solved on the ring cells), with the settings of MPPICFoam's `column` tutorial: eps
/// 1e-2 and its time step 2e-4 s. It must show the facts of (c): the falling top at 0.1 s (gravity
/// reaches the parcels only through the correction), the settled top at 0.150 m within a layer at
/// 0.6 s with nothing above, uniform in r, grains conserved, alpha <= 1. At the sedimentation
/// case's 1e-3 s the same bed settles 1.5 layers high (0.162 m at 0.6 s, layers 0.52-0.58): in
/// vacuum nothing but the stochastic isotropy damps the grains that hit the bed, and the implicit
/// correction lets them rebound (docs/mppic.md).
#[test]
fn an_axisymmetric_bed_settles_with_implicit_packing() {
    let d = tempfile::tempdir().unwrap();
    let c = d.path().join("bed");
    tutorial_copy_with(&c, "0.6", "100", |t| implicit_bed(t, "1.0e-2"));
    settle_axisymmetric_bed(&c, 2e-4);
}

/// The stiff case of the implicit model: the sedimentation case's eps 1e-7 at deltaT 1e-3. Past
/// close packing the stress derivative is 1e15 Pa beside 1e2 in the loose cells and BiCGStab
/// cannot solve the equation in double precision. The run must stay sane (no NaN, no parcel
/// lost) and say what to change; such steps get the gravity flux only. Before, the stress flux
/// of the unsolved alpha (1e15 times unbalanced differences) threw a parcel into 10 000 tet
/// crossings in one move and the run stopped with a tracking error.
#[test]
fn the_stiff_implicit_bed_warns_and_keeps_its_parcels() {
    let d = tempfile::tempdir().unwrap();
    let c = d.path().join("bed");
    tutorial_copy_with(&c, "0.2", "200", |t| implicit_bed(t, "1.0e-7"));
    bin(&c, &["blockMesh"]);
    let log = bin(&c, &["run", "-threads", "1"]);
    assert!(
        log.contains("did not converge") && log.contains("raise eps"),
        "no warning:\n{log}"
    );
    let (mesh, _) = mppic_common::engine(&c);
    let cl = rarefoam::foam::cloud_io::Cloud::read(
        &c.join("0.2"),
        "kinematicCloud",
        Some((&mesh.mesh, &mesh.geom.cell_centres)),
    )
    .unwrap();
    assert!(cl.len() > 9000, "{} parcels left", cl.len());
    assert!(
        cl.positions.iter().all(|p| p.iter().all(|x| x.is_finite())),
        "non-finite position"
    );
    let a = mppic_common::internal_field(&c.join("0.2/alpha.kinematicCloud"));
    assert!(a.iter().all(|x| x.is_finite()), "non-finite alpha");
}

/// Runs the bed case `c` (a copy of tutorials/lunarPSI/axisymmetricBed) to 0.6 s in steps of
/// `dt` and checks the facts of test (c).
fn settle_axisymmetric_bed(c: &std::path::Path, dt: f64) {
    let c = c.to_path_buf();
    bin(&c, &["blockMesh"]);
    let case = rarefoam::foam::case::Case::open(&c).unwrap();
    let mesh = Arc::new(rarefoam::scene::read_mesh(&case).unwrap());
    let config =
        rarefoam::config::cloud::CloudConfig::read(&case.constant_dir(), "kinematicCloud", &mesh)
            .unwrap();
    let mut cloud = SolidCloud::new(config, mesh.clone()).unwrap();
    let v = mesh.axi.as_ref().unwrap().cell_volumes.clone();
    let grains = |c: &SolidCloud| -> f64 {
        (0..c.parcels.len())
            .map(|i| c.parcels.n_particle[i] * mesh.radial_weight(c.parcels.tet[i].cell as usize))
            .sum()
    };
    let (n, every) = ((0.6 / dt).round() as u64, (0.01 / dt).round() as u64);
    let mut g0 = 0.0;
    let mut max_alpha = 0.0f64;
    for s in 1..=n {
        let mut cx = ctx(s, dt);
        cx.seed = 1;
        cloud.advance(&cx).unwrap();
        if s == 1 {
            g0 = grains(&cloud);
        }
        if s % every == 0 {
            let (a, _, _, _) = rarefoam::solid::io::cell_fields(&cloud);
            max_alpha = a.iter().fold(max_alpha, |m, &x| m.max(x));
            if s == 10 * every {
                let (l, _, _) = bed_layers(&a, &v);
                let top = front(&l, 0.15);
                let exact = 0.3 - 0.5 * 9.8 * 0.1 * 0.1;
                let bed = front(&l, 0.45);
                println!(
                    "t = 0.1 s: top {top:.4} m (kinematic {exact:.4}), bed {bed:.4} m (kinematic \
                     {:.4})",
                    0.5 * 9.8 * 0.01
                );
                assert!((top - exact).abs() < 0.3 / 40.0, "top {top} vs {exact}");
            }
        }
    }
    let (a, _, _, _) = rarefoam::solid::io::cell_fields(&cloud);
    let (l, inner, outer) = bed_layers(&a, &v);
    println!("t = 0.6 s: layers {:.2?}", l);
    let (top, dz) = (front(&l, 0.3), 0.3 / 40.0);
    println!("t = 0.6 s: bed top {top:.4} m (H alpha0/alpha_cp = 0.150)");
    assert!((top - 0.15).abs() < dz, "bed top {top} vs 0.150 +- {dz}");
    for (k, &x) in l.iter().enumerate() {
        if k as f64 * dz > 0.15 + dz {
            assert!(x < 0.01 * 0.3, "solid above the bed: layer {k} alpha {x}");
        }
    }
    let diff: Vec<f64> = (0..13).map(|i| inner[i] - outer[i]).collect();
    let (m, se) = mean_se(&diff);
    println!(
        "inner - outer over the bed: {m:+.4} +- {se:.4} (t {:+.2})",
        m / se
    );
    assert!((m / se).abs() < 4.07, "not uniform in r: {m} +- {se}");
    let g1 = grains(&cloud);
    let w_max = (0..mesh.n_cells())
        .map(|c| mesh.radial_weight(c))
        .fold(0.0, f64::max);
    let events = (cloud.stats.cloned + cloud.stats.deleted) as f64;
    let sigma = 1500.0 * w_max * (events / 4.0).sqrt();
    println!(
        "grains {g0:.4e} -> {g1:.4e} ({} clones, {} deletions; sigma {sigma:.3e}); max alpha \
         {max_alpha:.3}",
        cloud.stats.cloned, cloud.stats.deleted
    );
    assert!((g1 - g0).abs() < 4.5 * sigma, "grains {g0} -> {g1}");
    assert!(max_alpha <= 1.0, "max alpha {max_alpha}");
}

/// Stochastic (NTC) collisions in the axisymmetric mode: a uniform bed of elastic (e = 1) grains
/// (0.3 mm, 4e7 per m3 of revolution, Maxwellian 1 m/s per component, weighting factor 10) collides
/// at the kinetic-theory rate of its real grains, `nu = n pi d^2 <c_r>`, `<c_r> = 4 s / sqrt(pi)`
/// for s = 1 m/s: collisions per step `N_parcels n pi d^2 <c_r> dt / 2` with n the bed's real
/// grain density (total real grains over the volume of revolution, each step). That is the
/// pair count with `nParticle w_c` grains per parcel over `V_c`: with the weights or the volumes
/// of revolution left out, the rate would be off by the cells' weights (1.5 to 10.5) or by
/// `2 pi r / thickness`. Tolerance: 4.5 Poisson sigma of the expected count (the collisions of
/// different pairs and steps are independent draws), plus the elastic model keeps the
/// Maxwellian (checked: the mean square speed |u|^2, a chi-square of 3 dof per parcel, variance
/// 6 s^4, within 4.5 sigma = 4.5 sqrt(6 / N) of 3 s^2).
#[test]
fn stochastic_collisions_happen_at_the_real_grains_rate() {
    let d = tempfile::tempdir().unwrap();
    let mesh = axi_mesh([10, 10], 0.1, 0.1, Some(10.0));
    let dp = 3e-4;
    let body = format!(
        "injectionModels {{ fill {{ type regionFill; parcelBasisType fixed; nParticle 1; SOI 0; \
         U0 (0 0 0); numberDensity {N_DENSITY}; region {{ type box; min (0 0 -1); max (0.1 0.1 \
         1); }} sizeDistribution {{ type fixedValue; fixedValueDistribution {{ value {dp}; }} }} \
         }} }} {} stochasticCollisionModel stochasticHardSphere; stochasticHardSphereCoeffs {{ e \
         1; initialRelativeSpeed 8; }}",
        rebound_all(1.0, 0.0)
    );
    write_constant(
        d.path(),
        &[(
            "kinematicCloudProperties",
            &cloud_text("rho0 3100; T0 300; Cp0 800;", &body),
        )],
    );
    let mut c = cloud(d.path(), &mesh);
    c.inject_due(&ctx(1, 1e-3)).unwrap();
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(3);
    for u in c.parcels.velocity.iter_mut() {
        *u = Vec3::new(
            rng.sample(StandardNormal),
            rng.sample(StandardNormal),
            rng.sample(StandardNormal),
        );
    }
    let v_rev: f64 = mesh.axi.as_ref().unwrap().cell_volumes.iter().sum();
    let sigma_cr = std::f64::consts::PI * dp * dp * 4.0 / std::f64::consts::PI.sqrt();
    let dt = 1e-3;
    let mut expected = 0.0;
    for s in 1..=150u64 {
        let (_, grains) = layers(&c, 10, 10);
        let n = grains / v_rev;
        expected += 0.5 * c.parcels.len() as f64 * n * sigma_cr * dt;
        c.advance(&ctx(s, dt)).unwrap();
    }
    let got = c.stats.collide.collisions as f64;
    let msq = c
        .parcels
        .velocity
        .iter()
        .map(|u| u.norm_squared())
        .sum::<f64>()
        / c.parcels.len() as f64;
    println!(
        "collisions {got} against {expected:.0} (ratio {:.4} +- {:.4}); <u^2> {msq:.4} (3)",
        got / expected,
        expected.sqrt() / expected
    );
    assert!(got > 5000.0);
    assert!(
        (got - expected).abs() < 4.5 * expected.sqrt(),
        "collisions {got} against {expected}"
    );
    let tol = 4.5 * (6.0 / c.parcels.len() as f64).sqrt();
    assert!((msq - 3.0).abs() < tol, "<u^2> {msq} (tolerance {tol})");
}
