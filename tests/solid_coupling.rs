//! One-way gas-to-parcel coupling through the whole run: parcels at rest in a drifting argon
//! DSMC gas get the free-molecular force and heat of the closed forms (physics.md 1.3).

#[path = "common/dsmc.rs"]
mod dsmc_common;
use dsmc_common::*;
use rarefoam::foam::cloud_io::{Cloud, CloudFieldData, CloudGeometry};
use rarefoam::solid::gallis::{drag_coefficient, heat_hat, Surface, K_B};
use std::fs;

#[test]
fn parcels_in_a_drifting_gas_get_the_closed_form_force_and_heat() {
    let dir = tempfile::tempdir().unwrap();
    let o = BoxCase {
        inflow: false,
        velocity: [300.0, 0.0, 0.0],
        n_eq: 2e11,
        end_steps: 1,
        write_steps: 1,
        ..Default::default()
    };
    box_case(dir.path(), &o);
    prepare(dir.path());
    // One parcel at the centre of every interior cell (away from the walls' reflected molecules).
    let n = write_positions(dir.path(), &o);
    let (d, rho, cp, tp) = (1e-5, 3000.0, 800.0, 150.0);
    write_cloud(dir.path(), "oneWay", 1.0);
    let log = rarefoam(dir.path(), &["run"]);
    let t = dir.path().join("2e-06");
    let cl = Cloud::read_geometry(&t, "kinematicCloud", Some(CloudGeometry::Positions), None)
        .unwrap_or_else(|e| panic!("{e}\n{log}"));
    assert_eq!(cl.len(), n);
    let CloudFieldData::Vector(u) = cl.field("U").unwrap() else {
        panic!()
    };
    let CloudFieldData::Scalar(temp) = cl.field("T").unwrap() else {
        panic!()
    };
    assert!(t.join("Knp.kinematicCloud").is_file());
    // Expected: F = 1/2 n m U^2 pi R^2 C_D(s), Q = pi R^2 n m vm^3 Q^(s, Tp/T).
    let (m, tg, nd, dt) = (66.3e-27, 300.0, o.density, o.dt);
    let vm = (2.0 * K_B * tg / m).sqrt();
    let s = 300.0 / vm;
    let area = std::f64::consts::PI * 0.25 * d * d;
    let mp = rho * std::f64::consts::PI * d * d * d / 6.0;
    let surf = Surface {
        specular: 0.0,
        accommodation: 1.0,
    };
    let f = 0.5 * nd * m * 300.0 * 300.0 * area * drag_coefficient(s, surf, tp / tg);
    let q = area * nd * m * vm.powi(3) * heat_hat(s, tp / tg);
    let dv_expected = f * dt / mp;
    let dt_expected = q * dt / (mp * cp);
    let stats = |x: Vec<f64>| {
        let k = x.len() as f64;
        let mean = x.iter().sum::<f64>() / k;
        let se = (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (k - 1.0) / k).sqrt();
        (mean, se)
    };
    let (dv, dv_se) = stats(u.iter().map(|v| v[0]).collect());
    let (dtp, dtp_se) = stats(temp.iter().map(|x| x - tp).collect());
    // 4 standard errors over the independent cells, plus the writePrecision (10 digits) of the
    // written values, plus 1 % for the gas's own change during its step (collisions keep the
    // drift; the density of the interior cells varies by the Poisson noise of the initial fill,
    // which the per-cell scatter already holds).
    eprintln!(
        "force: {:.5} +- {:.5} of the closed form; heat: {:.5} +- {:.5}",
        dv / dv_expected,
        dv_se / dv_expected,
        dtp / dt_expected,
        dtp_se / dt_expected
    );
    let tol_v = 4.0 * dv_se + 0.01 * dv_expected;
    assert!(
        (dv - dv_expected).abs() < tol_v,
        "dv {dv} +- {dv_se} vs {dv_expected}\n{log}"
    );
    let tol_t = 4.0 * dtp_se + 0.01 * dt_expected + 1e-9 * tp;
    assert!(
        (dtp - dt_expected).abs() < tol_t,
        "dT {dtp} +- {dtp_se} vs {dt_expected}"
    );
    assert!(
        dv_se < 0.05 * dv_expected,
        "the test resolves the force: {dv_se} vs {dv}"
    );
}

#[test]
fn two_way_indirect_gas_momentum_loss_equals_the_parcels_gain() {
    use rarefoam::foam::case::{Case, RunTime};
    use rarefoam::foam::mesh_io::Vec3;
    use rarefoam::scene::{Scene, Stage, StepContext};
    let dir = tempfile::tempdir().unwrap();
    let o = BoxCase {
        inflow: false,
        velocity: [300.0, 0.0, 0.0],
        n_eq: 2e11,
        end_steps: 1,
        write_steps: 1,
        ..Default::default()
    };
    box_case(dir.path(), &o);
    prepare(dir.path());
    write_positions(dir.path(), &o);
    // 1e6 grains per parcel: about 35 simulators deflected per parcel in one step, a hit
    // probability per simulator of about 2 % (a simulator hit twice gives less the second time, since
    // it already moves with the parcel: a bias of about half that probability, well inside the
    // tolerance; with the paper's 25 grains per parcel it is negligible).
    write_cloud(dir.path(), "twoWayIndirect", 1e6);
    let case = Case::open(dir.path()).unwrap();
    let rt = RunTime::start(&case).unwrap();
    let mut scene = Scene::build(&case, &rt).unwrap();
    assert!(scene.gas.is_some() && scene.cloud.is_some() && scene.coupling.is_some());
    let ctx = StepContext {
        seed: 5,
        step: 1,
        time: 0.0,
        dt: o.dt,
    };
    scene.step_until(Stage::Coupling, &ctx).unwrap();
    let (m, fnum) = (66.3e-27, o.n_eq);
    let snapshot = |s: &Scene| -> Vec<Vec3> { s.gas.as_ref().unwrap().p.velocity.clone() };
    let v0 = snapshot(&scene);
    scene.step_from(Stage::Coupling, &ctx).unwrap();
    let v1 = snapshot(&scene);
    let cloud = scene.coupling.as_ref().unwrap();
    assert!(
        cloud.stats.deflections > 2000,
        "{} deflections",
        cloud.stats.deflections
    );
    let mut dp = Vec3::zeros();
    let mut var = Vec3::zeros();
    for (a, b) in v0.iter().zip(&v1) {
        let d = (b - a) * (m * fnum);
        dp += d;
        var += d.component_mul(&d);
    }
    let gain = cloud.stats.gas_impulse;
    // Unbiased only on average (physics.md 2.1): 4 sigma of the sum of the deflections' momenta.
    for k in 0..3 {
        let tol = 4.0 * var[k].sqrt();
        assert!(
            (dp[k] + gain[k]).abs() < tol,
            "component {k}: gas {} vs parcels {} +- {tol}",
            dp[k],
            gain[k]
        );
    }
    assert!(
        gain.x > 10.0 * var.x.sqrt(),
        "the test resolves the exchange: {} vs {}",
        gain.x,
        var.x.sqrt()
    );
    eprintln!(
        "two-way: gas dp_x {:.5e}, parcels {:.5e}, sigma {:.2e}",
        dp.x,
        gain.x,
        var.x.sqrt()
    );
}

/// The particle Knudsen number field is written in every coupling mode: with twoWayDirect too
/// (its force comes from the deflections, not from the cell sums that computed Kn_p), equal to
/// the oneWay run's on the same gas (the field depends only on the gas and the parcels' sizes).
#[test]
fn knudsen_field_is_written_with_every_coupling() {
    let mut fields = Vec::new();
    for coupling in ["oneWay", "twoWayDirect"] {
        let dir = tempfile::tempdir().unwrap();
        let o = BoxCase {
            inflow: false,
            velocity: [300.0, 0.0, 0.0],
            n_eq: 2e12,
            end_steps: 1,
            write_steps: 1,
            ..Default::default()
        };
        box_case(dir.path(), &o);
        prepare(dir.path());
        let n = write_positions(dir.path(), &o);
        write_cloud(dir.path(), coupling, 1e3);
        rarefoam(dir.path(), &["run"]);
        let t = fs::read_dir(dir.path())
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().to_string())
            .find(|s| s.parse::<f64>().is_ok_and(|x| x > 0.0))
            .expect("a written time");
        let path = dir.path().join(&t).join("Knp.kinematicCloud");
        assert!(path.is_file(), "{coupling}: no Knp field in {t}");
        let vals = cell_values(&path, o.cells.iter().product());
        let positive = vals.iter().filter(|&&k| k > 0.0).count();
        // Every interior cell holds a parcel (and simulators at this density).
        assert!(
            positive >= n,
            "{coupling}: {positive} cells with Kn_p of {n} with parcels"
        );
        fields.push(vals);
    }
    assert_eq!(
        fields[0], fields[1],
        "Kn_p differs between oneWay and twoWayDirect"
    );
}
