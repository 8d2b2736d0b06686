//! Before a run starts, the cloud estimates what its injectors will make (src/solid/estimate.rs)
//! and refuses, naming them, a cloud that cannot fit in memory: a fill at the paper's dust
//! density with few grains per parcel must be a clear error, not memory exhaustion.
#[path = "common/dsmc.rs"]
mod dsmc_common;
use dsmc_common::{header, rarefoam, rarefoam_fails};
use std::fs;
use std::path::Path;

/// A 0.1 m cube of 4^3 wall-bounded cells, no gas, a regionFill of the box [0, 0.05]^3 (eight
/// whole cells) at `number_density` with `n_particle` grains per parcel.
fn write_case(dir: &Path, number_density: f64, n_particle: f64) {
    fs::create_dir_all(dir.join("system")).unwrap();
    fs::create_dir_all(dir.join("constant")).unwrap();
    fs::write(
        dir.join("system/blockMeshDict"),
        format!(
            "{}scale 1;\nvertices ( (0 0 0) (0.1 0 0) (0.1 0.1 0) (0 0.1 0) (0 0 0.1) (0.1 0 0.1) (0.1 0.1 0.1) (0 0.1 0.1) );\n\
             blocks ( hex (0 1 2 3 4 5 6 7) (4 4 4) simpleGrading (1 1 1) );\n\
             boundary ( walls {{ type wall; faces ( (0 4 7 3) (1 2 6 5) (0 1 5 4) (3 7 6 2) (0 3 2 1) (4 5 6 7) ); }} );\n",
            header("dictionary", "system", "blockMeshDict")
        ),
    )
    .unwrap();
    fs::write(
        dir.join("system/controlDict"),
        format!(
            "{}application rarefoam;\nstartFrom latestTime;\nstartTime 0;\nstopAt endTime;\nendTime 1e-3;\ndeltaT 1e-3;\n\
             writeControl timeStep;\nwriteInterval 1;\npurgeWrite 0;\nwriteFormat ascii;\nwritePrecision 10;\n\
             writeCompression off;\ntimeFormat general;\ntimePrecision 6;\nrunTimeModifiable false;\n",
            header("dictionary", "system", "controlDict")
        ),
    )
    .unwrap();
    fs::write(
        dir.join("constant/kinematicCloudProperties"),
        format!(
            "{}solution {{ active true; coupled false; transient yes; }}\n\
             constantProperties {{ rho0 3100; }}\n\
             subModels {{ particleForces {{ }}\n\
             injectionModels {{ dust {{ type regionFill; parcelBasisType fixed; nParticle {n_particle}; SOI 0; \
             U0 (0 0 0); numberDensity {number_density}; region {{ type box; min (0 0 0); max (0.05 0.05 0.05); }} \
             sizeDistribution {{ type fixedValue; fixedValueDistribution {{ value 2.8e-7; }} }} }} }}\n\
             dispersionModel none; patchInteractionModel standardWallInteraction; \
             standardWallInteractionCoeffs {{ type rebound; e 0.85; mu 0; }}\n\
             heatTransferModel none; surfaceFilmModel none; stochasticCollisionModel none; }}\n",
            header("dictionary", "constant", "kinematicCloudProperties")
        ),
    )
    .unwrap();
}

/// `about N parcels` of the check report.
fn estimate(report: &str) -> f64 {
    let tail = report.split("about ").nth(1).expect(report);
    tail.split_whitespace()
        .next()
        .unwrap()
        .parse()
        .expect(report)
}

#[test]
fn check_reports_what_a_fill_will_make_and_the_run_makes_it() {
    let d = tempfile::tempdir().unwrap();
    let c = d.path();
    // 1.25e-4 m3 at 8e9 grains/m3, 1 grain per parcel: 1e6 parcels.
    write_case(c, 8e9, 1.0);
    rarefoam(c, &["blockMesh"]);
    let report = rarefoam(c, &["check"]);
    let n = estimate(&report);
    assert!((n - 1e6).abs() < 1.0, "{report}");
    let log = rarefoam(c, &["run"]);
    let made: f64 = log
        .split("particles: solid ")
        .nth(1)
        .and_then(|t| t.split_whitespace().next())
        .expect(&log)
        .parse()
        .unwrap();
    // The box fill makes floor(n V / nParticle + U) parcels: the estimate to within one.
    assert!((made - n).abs() <= 1.0, "made {made}, estimated {n}");
}

#[test]
fn a_fill_that_cannot_fit_in_memory_is_refused_before_it_starts() {
    let d = tempfile::tempdir().unwrap();
    let c = d.path();
    // The paper's Case I dust density (2.175e16 m^-3) with 25 grains per parcel over 1.25e-4
    // m3: about 1.1e11 parcels, tens of TB.
    write_case(c, 2.175e16, 25.0);
    rarefoam(c, &["blockMesh"]);
    let t = std::time::Instant::now();
    for cmd in ["check", "run"] {
        let err = rarefoam_fails(c, &[cmd]);
        assert!(err.contains("kinematicCloudProperties"), "{err}");
        assert!(err.contains("'dust' about 1.088e11 parcels"), "{err}");
        assert!(err.contains("raise nParticle"), "{err}");
    }
    assert!(t.elapsed().as_secs() < 20, "the refusal must come at once");
    assert!(!c.join("1e-3").exists() && !c.join("0.001").exists());
}
