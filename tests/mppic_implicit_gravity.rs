//! `applyGravity true` of the implicit packing model: the correction carries the cloud's gravity,
//! read from constant/g as OpenFOAM's `cloud.g()` is, whether or not the particle forces list
//! gravity (MPPICFoam's `column` tutorial leaves it out of them). It used to reach the model only
//! through the `gravity` particle force, so a case written like `column` ran without gravity (a
//! warning on stderr, the bed hanging in place). With both, gravity would act twice: refused, as
//! is applyGravity without constant/g.
#[path = "common/mppic.rs"]
mod common;
use common::*;

const IMPLICIT: &str = "packingModel implicit;\n    implicitCoeffs\n    {\n        alphaMin \
                        0.0001; rhoMin 1.0; applyLimiting false; applyGravity true;\n        \
                        particleStressModel { type HarrisCrighton; alphaPacked 0.6; pSolid 10.0; \
                        beta 2.0; eps 1.0e-7; }\n    }";

fn implicit_column(c: &std::path::Path, with_gravity_force: bool) {
    column_case(c, 3, 0.3, 0.02, 0.02, |t| {
        let t = t.replace("packingModel explicit;", IMPLICIT);
        assert!(
            t.contains("packingModel implicit;"),
            "the edit did not apply"
        );
        if with_gravity_force {
            t
        } else {
            let t = t.replace("        gravity;\n", "");
            assert!(!t.contains("gravity;"), "the gravity force is still there");
            t
        }
    });
    run_bin(c, &["blockMesh"]);
}

fn run_err(c: &std::path::Path) -> String {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_rarefoam"))
        .args(["run", "--threads", "1", "-case"])
        .arg(c)
        .output()
        .unwrap();
    assert!(!out.status.success(), "the run did not fail");
    assert!(
        !c.join("0.02").exists(),
        "a refused run wrote a time directory"
    );
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// 20 steps from rest with gravity only through the correction: every parcel above the bottom
/// layers falls freely, `v = -g n dt` after n steps (the correction adds `dt g` per step, alpha
/// stays far below close packing up there): the mean vertical velocity of the top half of the
/// column (3 200 parcels) is -g t within 1 %. Without the gravity flux it would be 0. The rest of
/// the correction, the stress diffusion of the fill's counting noise, has zero mean: the means of
/// 3 cm slabs scatter by 0.6 % (one measured run: -0.1926 to -0.1980 against -0.196), so the
/// half's mean has a spread near 0.3 %; 1 % is three of it. `applyLimiting false`: OpenFOAM's
/// limiter keeps the diffusion flux only where it opposes the mean parcel velocity, which turns
/// that noise into a net upward push in free fall (measured: -0.1889, 3.6 % slow).
#[test]
fn implicit_packing_gets_the_gravity_flux_from_constant_g() {
    let d = tempfile::tempdir().unwrap();
    let c = d.path().join("col");
    implicit_column(&c, false);
    let log = run_bin(&c, &["run", "--threads", "1"]);
    assert!(
        !log.contains("applyGravity is on but"),
        "the implicit model ran without gravity:\n{log}"
    );
    assert!(
        log.contains("the packing correction carries gravity (0 0 -9.8) m/s2"),
        "the log does not say where gravity acts:\n{log}"
    );
    let a = internal_field(&c.join("0.02/alpha.kinematicCloud"));
    assert!(a.iter().all(|x| x.is_finite() && *x <= 1.0), "alpha {a:?}");
    let (mesh, _) = engine(&c);
    let cl = rarefoam::foam::cloud_io::Cloud::read(
        &c.join("0.02"),
        "kinematicCloud",
        Some((&mesh.mesh, &mesh.geom.cell_centres)),
    )
    .unwrap();
    let Some(rarefoam::foam::cloud_io::CloudFieldData::Vector(u)) = cl.field("U").cloned() else {
        panic!("no U in the cloud")
    };
    let p = cl.positions;
    assert_eq!(u.len(), p.len());
    assert!(u.len() > 100, "{} parcels", u.len());
    let top: Vec<f64> = u
        .iter()
        .zip(&p)
        .filter(|(_, p)| p.z > 0.15)
        .map(|(u, _)| u[2])
        .collect();
    let mean = top.iter().sum::<f64>() / top.len() as f64;
    let want = -9.8 * 0.02;
    println!(
        "top half: {} parcels, mean w {mean:.5} m/s (free fall {want})",
        top.len()
    );
    assert!((mean / want - 1.0).abs() < 0.01, "mean w {mean} vs {want}");
}

#[test]
fn gravity_twice_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let c = d.path().join("col");
    implicit_column(&c, true);
    let e = run_err(&c);
    assert!(
        e.contains("kinematicCloudProperties") && e.contains("applyGravity") && e.contains("twice"),
        "{e}"
    );
}

#[test]
fn apply_gravity_without_constant_g_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let c = d.path().join("col");
    implicit_column(&c, false);
    std::fs::remove_file(c.join("constant/g")).unwrap();
    let e = run_err(&c);
    assert!(
        e.contains("constant/g") && e.contains("applyGravity"),
        "{e}"
    );
}
