//! `applyGravity true` of the implicit packing model reaches the model: the solid engine hands it
//! the cloud's gravity (src/solid/cloud.rs `SolidCloud::new`), so the run does not fall back to
//! leaving the gravity flux out (it used to, with only a warning on stderr).
#[path = "common/mppic.rs"]
mod common;
use common::*;

#[test]
fn implicit_packing_gets_the_gravity_flux() {
    let d = tempfile::tempdir().unwrap();
    let c = d.path().join("col");
    column_case(&c, 3, 0.3, 0.02, 0.02, |t| {
        t.replace(
            "packingModel explicit;",
            "packingModel implicit;\n    implicitCoeffs\n    {\n        alphaMin 0.0001; rhoMin 1.0; \
             applyLimiting true; applyGravity true;\n        particleStressModel { type \
             HarrisCrighton; alphaPacked 0.6; pSolid 10.0; beta 2.0; eps 1.0e-7; }\n    }",
        )
    });
    run_bin(&c, &["blockMesh"]);
    let log = run_bin(&c, &["run", "--threads", "1"]);
    let cloud = std::fs::read_to_string(c.join("constant/kinematicCloudProperties")).unwrap();
    assert!(
        cloud.contains("packingModel implicit;"),
        "the edit did not apply"
    );
    assert!(
        !log.contains("applyGravity is on but"),
        "the implicit model ran without gravity:\n{log}"
    );
    let a = internal_field(&c.join("0.02/alpha.kinematicCloud"));
    assert!(a.iter().all(|x| x.is_finite() && *x <= 1.0), "alpha {a:?}");
}
