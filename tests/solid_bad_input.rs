//! Bad input to the solid cloud: clear errors naming file, line and key.

#[path = "common/solid.rs"]
mod solid_common;
use solid_common::*;

fn err_of(body: &str, constant_properties: &str, extra: &[(&str, &str)]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let mesh = box_mesh([2, 2, 2], [0.0, 0.0, 0.0], [1.0, 1.0, 1.0], "wall");
    let text = cloud_text(constant_properties, body);
    let mut files = vec![("kinematicCloudProperties", text.as_str())];
    files.extend_from_slice(extra);
    write_constant(dir.path(), &files);
    match read_config(dir.path(), &mesh) {
        Err(e) => e.to_string(),
        Ok(c) => {
            let mut cl =
                rarefoam::solid::SolidCloud::new(c, mesh.clone()).map_err(|e| e.to_string());
            match &mut cl {
                Err(e) => e.clone(),
                Ok(cl) => match cl.advance(&ctx(1, 1e-3)) {
                    Err(e) => e.to_string(),
                    Ok(()) => panic!("no error"),
                },
            }
        }
    }
}

fn manual_d(d: &str) -> String {
    format!(
        "injectionModels {{ m {{ type manualInjection; parcelBasisType fixed; nParticle 1; SOI 0; \
         positionsFile \"pos\"; U0 (0 0 0); sizeDistribution {{ type fixedValue; \
         fixedValueDistribution {{ value {d}; }} }} }} }} {}",
        rebound_all(1.0, 0.0)
    )
}

const POS: (&str, &str) = ("pos", "1 ((0.5 0.5 0.5))");

fn located(e: &str, key: &str) {
    assert!(
        e.contains("constant/kinematicCloudProperties:"),
        "no file:line: {e}"
    );
    assert!(e.contains(&format!("keyword '{key}'")), "no key {key}: {e}");
}

#[test]
fn negative_diameter() {
    let e = err_of(&manual_d("-1e-4"), "rho0 3000;", &[POS]);
    located(&e, "value");
    assert!(e.contains("positive"), "{e}");
}

#[test]
fn negative_density() {
    let e = err_of(&manual_d("1e-4"), "rho0 -3000;", &[POS]);
    located(&e, "rho0");
}

#[test]
fn restitution_outside_the_unit_interval() {
    let body =
        "injectionModels { } patchInteractionModel localInteraction; localInteractionCoeffs \
                { patches ( \".*\" { type rebound; e 1.5; mu 0; } ); }";
    let e = err_of(body, "rho0 3000;", &[]);
    located(&e, "e");
    assert!(e.contains("[0, 1]") && e.contains("1.5"), "{e}");
    let body = format!(
        "{} stochasticCollisionModel stochasticHardSphere; stochasticHardSphereCoeffs {{ e -0.1; \
         initialRelativeSpeed 1; }}",
        manual_d("1e-4")
    );
    let e = err_of(&body, "rho0 3000; T0 200; Cp0 800;", &[POS]);
    located(&e, "e");
}

#[test]
fn a_region_with_no_cells() {
    let body = format!(
        "injectionModels {{ f {{ type regionFill; parcelBasisType fixed; nParticle 1; SOI 0; U0 (0 \
         0 0); numberDensity 1e6; region {{ type box; min (2 2 2); max (3 3 3); }} \
         sizeDistribution {{ type fixedValue; fixedValueDistribution {{ value 1e-4; }} }} }} }} {}",
        rebound_all(1.0, 0.0)
    );
    let e = err_of(&body, "rho0 3000;", &[]);
    located(&e, "type");
    assert!(e.contains("contains no cell"), "{e}");
    let body = body.replace(
        "type box; min (2 2 2); max (3 3 3);",
        "type cellZone; zone dust;",
    );
    let e = err_of(&body, "rho0 3000;", &[]);
    located(&e, "zone");
    assert!(e.contains("no cellZone 'dust'"), "{e}");
}

#[test]
fn positions_outside_the_mesh() {
    let e = err_of(
        &manual_d("1e-4"),
        "rho0 3000;",
        &[("pos", "3 ((0.5 0.5 0.5) (1.5 0.5 0.5) (0.2 -7 0.5))")],
    );
    assert!(e.contains("constant/pos"), "{e}");
    assert!(
        e.contains("2 of 3 points (the list at line 2") && e.contains("are outside the mesh"),
        "{e}"
    );
    assert!(
        e.contains("point 1 (1.5 0.5 0.5)") && e.contains("point 2 (0.2 -7 0.5)"),
        "{e}"
    );
    assert!(e.contains("ignoreOutOfBounds"), "{e}");
}

#[test]
fn continuum_carrier_gas_models_are_refused() {
    for (body, key) in [
        (
            "particleForces { ErgunWenYuDrag { alphac alpha.air; } }",
            "ErgunWenYuDrag",
        ),
        ("particleForces { sphereDrag; }", "sphereDrag"),
        (
            "particleForces { pressureGradient { U U.air; } }",
            "pressureGradient",
        ),
        ("particleForces { virtualMass { Cvm 0.5; } }", "virtualMass"),
        ("heatTransferModel RanzMarshall;", "heatTransferModel"),
        (
            "dispersionModel stochasticDispersionRAS;",
            "dispersionModel",
        ),
        ("surfaceFilmModel thermoSurfaceFilm;", "surfaceFilmModel"),
    ] {
        let e = err_of(
            &format!("{body} {}", rebound_all(1.0, 0.0)),
            "rho0 3000;",
            &[],
        );
        located(&e, key);
        assert!(e.contains("DSMC"), "{key}: {e}");
    }
    let e = err_of("particleForces { magic; }", "rho0 3000;", &[]);
    assert!(
        e.contains("valid forces: gravity, freeMolecularDrag"),
        "{e}"
    );
}

#[test]
fn wall_patches_must_all_be_given() {
    let body = "patchInteractionModel localInteraction; localInteractionCoeffs { patches ( xMin { \
                type rebound; e 1; mu 0; } nothere { type stick; } ); }";
    let e = err_of(body, "rho0 3000;", &[]);
    assert!(e.contains("no mesh patch is named 'nothere'"), "{e}");
    let body = "patchInteractionModel localInteraction; localInteractionCoeffs { patches ( xMin { \
                type rebound; e 1; mu 0; } ); }";
    let e = err_of(body, "rho0 3000;", &[]);
    located(&e, "patches");
    assert!(e.contains("xMax") && e.contains("zMax"), "{e}");
    let body = "patchInteractionModel rebound;";
    let e = err_of(body, "rho0 3000;", &[]);
    assert!(
        e.contains("localInteraction, standardWallInteraction"),
        "{e}"
    );
}

#[test]
fn thermal_models_need_t0_and_cp0_and_one_weight() {
    let body = format!(
        "{} stochasticCollisionModel stochasticHardSphere; stochasticHardSphereCoeffs {{ e 0.9; \
         initialRelativeSpeed 1; }}",
        manual_d("1e-4")
    );
    let e = err_of(&body, "rho0 3000; T0 200;", &[POS]);
    located(&e, "Cp0");
    let two = body.replace(
        "injectionModels {",
        "injectionModels { m2 { type manualInjection; parcelBasisType fixed; nParticle 3; SOI 0; \
         positionsFile \"pos\"; U0 (0 0 0); sizeDistribution { type fixedValue; \
         fixedValueDistribution { value 1e-4; } } }",
    );
    let e = err_of(&two, "rho0 3000; T0 200; Cp0 800;", &[POS]);
    located(&e, "stochasticCollisionModel");
    assert!(e.contains("one parcel weight"), "{e}");
}

#[test]
fn distribution_bounds_and_basis() {
    let body = format!(
        "injectionModels {{ m {{ type manualInjection; parcelBasisType fixed; nParticle 1; SOI 0; \
         positionsFile \"pos\"; U0 (0 0 0); sizeDistribution {{ type normal; normalDistribution \
         {{ expectation 1e-4; variance 1e-5; minValue 2e-4; maxValue 1e-4; }} }} }} }} {}",
        rebound_all(1.0, 0.0)
    );
    let e = err_of(&body, "rho0 3000;", &[POS]);
    located(&e, "maxValue");
    let e = err_of(
        &body.replace("parcelBasisType fixed", "parcelBasisType mass"),
        "rho0 3000;",
        &[POS],
    );
    located(&e, "parcelBasisType");
    assert!(e.contains("valid choices: fixed"), "{e}");
}

#[test]
fn mismatched_list_lengths_in_the_restart_state() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = box_mesh([2, 2, 2], [0.0, 0.0, 0.0], [1.0, 1.0, 1.0], "wall");
    write_constant(
        dir.path(),
        &[
            (
                "kinematicCloudProperties",
                &cloud_text("rho0 3000;", &manual_d("1e-4")),
            ),
            POS,
        ],
    );
    let t = dir.path().join("0.1/uniform");
    std::fs::create_dir_all(&t).unwrap();
    std::fs::write(
        t.join("solidState"),
        format!(
            "{HEADER}cloud kinematicCloud; nextId 2; parcels 2; injected (m); counters (2 0 0 0 0 \
             0);\nsigmaCrMax 8{{0}};\nposition 2((0.5 0.5 0.5) (0.4 0.4 0.4));\nU 2((0 0 0) (0 0 \
             0));\ntet 2((0 0 0) (0 0 0));\nd 1(1e-4);\nrho 2(3000 3000);\nT 2(0 0);\nCp 2(0 \
             0);\nnParticle 2(1 1);\nage 2(0 0);\nactive 2(1 1);\norigId 2(0 1);\ntypeId 2(0 0);\n"
        ),
    )
    .unwrap();
    let mut c = cloud(dir.path(), &mesh);
    let e = c
        .restart(&dir.path().join("0.1"), 0.1)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("solidState:") && e.contains("keyword 'd'"),
        "{e}"
    );
    assert!(e.contains("1 values for 2 parcels"), "{e}");
}

/// Loth's correction acts on the parcels only: with a two-way coupling it would be ignored
/// (twoWayDirect) or unbalance the exchange (twoWayIndirect), so it is refused there.
#[test]
fn loth_with_two_way_coupling_is_refused() {
    for coupling in ["twoWayDirect", "twoWayIndirect"] {
        let e = err_of(
            &format!(
                "particleForces {{ freeMolecularDrag {{ specularFraction 0; thermalAccommodation \
                 1; coupling {coupling}; transitionCorrection Loth; }} }}"
            ),
            "rho0 3000;",
            &[],
        );
        located(&e, "transitionCorrection");
        assert!(e.contains("needs coupling oneWay"), "{e}");
    }
}
