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
    let [nx, ny, nz] = o.cells;
    let h = [o.size / nx as f64, o.size / ny as f64, o.size / nz as f64];
    let mut pts = String::new();
    let mut n = 0;
    for k in 1..nz - 1 {
        for j in 1..ny - 1 {
            for i in 1..nx - 1 {
                pts.push_str(&format!(
                    "({} {} {})\n",
                    (i as f64 + 0.5) * h[0],
                    (j as f64 + 0.5) * h[1],
                    (k as f64 + 0.5) * h[2]
                ));
                n += 1;
            }
        }
    }
    let c = dir.path().join("constant");
    fs::write(
        c.join("parcelPositions"),
        format!(
            "{}{n}\n(\n{pts})\n",
            header("vectorField", "constant", "parcelPositions")
        ),
    )
    .unwrap();
    let (d, rho, cp, tp) = (1e-5, 3000.0, 800.0, 150.0);
    fs::write(
        c.join("kinematicCloudProperties"),
        format!(
            "{}solution {{ active true; coupled true; transient yes; }}\n\
             constantProperties {{ rho0 {rho}; T0 {tp}; Cp0 {cp}; }}\n\
             subModels {{ particleForces {{ freeMolecularDrag {{ specularFraction 0; \
             thermalAccommodation 1; coupling oneWay; }} }}\n\
             injectionModels {{ m {{ type manualInjection; parcelBasisType fixed; nParticle 1; \
             SOI 0; positionsFile \"parcelPositions\"; U0 (0 0 0); sizeDistribution {{ type \
             fixedValue; fixedValueDistribution {{ value {d}; }} }} }} }}\n\
             patchInteractionModel standardWallInteraction; standardWallInteractionCoeffs {{ \
             type rebound; e 1; mu 0; }}\nheatTransferModel freeMolecular; }}\n",
            header("dictionary", "constant", "kinematicCloudProperties")
        ),
    )
    .unwrap();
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
