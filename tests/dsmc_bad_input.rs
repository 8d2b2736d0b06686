//! Bad DSMC input: each a clear error naming the file, the line and the key (and the valid
//! choices for a model name), a non-zero exit and no panic.
#[path = "common/dsmc.rs"]
mod dsmc_common;
use dsmc_common::*;
use std::fs;
use std::path::Path;

fn case(d: &Path) -> std::path::PathBuf {
    let c = d.join("c");
    box_case(&c, &BoxCase::default());
    rarefoam(&c, &["blockMesh"]);
    c
}

fn edit(path: &Path, from: &str, to: &str) {
    let t = fs::read_to_string(path).unwrap();
    assert!(t.contains(from), "{from} not in {}", path.display());
    fs::write(path, t.replacen(from, to, 1)).unwrap();
}

#[test]
fn unknown_collision_model_lists_the_valid_ones() {
    let d = tempfile::tempdir().unwrap();
    let c = case(d.path());
    let p = c.join("constant/dsmcProperties");
    edit(
        &p,
        &format!("BinaryCollisionModel {COLLISION}"),
        "BinaryCollisionModel HardSphere",
    );
    let e = rarefoam_fails(&c, &["dsmcInitialise"]);
    assert!(
        e.contains("dsmcProperties:") && e.contains("BinaryCollisionModel"),
        "{e}"
    );
    assert!(
        e.contains("HardSphere") && e.contains("VariableHardSphere"),
        "{e}"
    );
    assert!(e.contains("LarsenBorgnakkeVariableHardSphere"), "{e}");
}

#[test]
fn unknown_wall_and_inflow_models_list_the_valid_ones() {
    let d = tempfile::tempdir().unwrap();
    let c = case(d.path());
    let p = c.join("constant/dsmcProperties");
    edit(
        &p,
        "WallInteractionModel MaxwellianThermal",
        "WallInteractionModel Diffuse",
    );
    let e = rarefoam_fails(&c, &["dsmcInitialise"]);
    assert!(
        e.contains("dsmcProperties:10:") && e.contains("WallInteractionModel"),
        "{e}"
    );
    assert!(
        e.contains("MaxwellianThermal, SpecularReflection, MixedDiffuseSpecular"),
        "{e}"
    );
    edit(
        &p,
        "WallInteractionModel Diffuse",
        "WallInteractionModel MaxwellianThermal",
    );
    edit(
        &p,
        "InflowBoundaryModel FreeStream",
        "InflowBoundaryModel Nozzle",
    );
    let e = rarefoam_fails(&c, &["dsmcInitialise"]);
    assert!(
        e.contains("InflowBoundaryModel") && e.contains("none, FreeStream"),
        "{e}"
    );
}

#[test]
fn species_without_mass() {
    let d = tempfile::tempdir().unwrap();
    let c = case(d.path());
    edit(&c.join("constant/dsmcProperties"), "mass 66.3e-27;", "");
    let e = rarefoam_fails(&c, &["dsmcInitialise"]);
    assert!(e.contains("dsmcProperties:") && e.contains("'mass'"), "{e}");
}

#[test]
fn negative_temperature() {
    let d = tempfile::tempdir().unwrap();
    let c = case(d.path());
    edit(
        &c.join("system/dsmcInitialiseDict"),
        "temperature 300;",
        "temperature -300;",
    );
    let e = rarefoam_fails(&c, &["dsmcInitialise"]);
    assert!(
        e.contains("dsmcInitialiseDict:") && e.contains("temperature"),
        "{e}"
    );
    assert!(e.contains("positive"), "{e}");
    // A negative wall temperature in boundaryT.
    edit(
        &c.join("system/dsmcInitialiseDict"),
        "temperature -300;",
        "temperature 300;",
    );
    edit(
        &c.join("0/boundaryT"),
        "value uniform 500;",
        "value uniform -5;",
    );
    let e = rarefoam_fails(&c, &["dsmcInitialise"]);
    assert!(
        e.contains("boundaryT") && e.contains("walls") && e.contains("positive"),
        "{e}"
    );
}

#[test]
fn zero_number_density_on_an_inflow_patch() {
    let d = tempfile::tempdir().unwrap();
    let c = case(d.path());
    edit(
        &c.join("constant/dsmcProperties"),
        "numberDensities { Ar 100000000000000000000; }",
        "numberDensities { Ar 0; }",
    );
    let e = rarefoam_fails(&c, &["dsmcInitialise"]);
    assert!(e.contains("dsmcProperties:") && e.contains("'Ar'"), "{e}");
    assert!(e.contains("positive"), "{e}");
}

#[test]
fn type_id_without_properties() {
    let d = tempfile::tempdir().unwrap();
    let c = case(d.path());
    edit(
        &c.join("constant/dsmcProperties"),
        "typeIdList (Ar);",
        "typeIdList (Ar Xe);",
    );
    let e = rarefoam_fails(&c, &["dsmcInitialise"]);
    assert!(
        e.contains("dsmcProperties:") && e.contains("typeIdList") && e.contains("Xe"),
        "{e}"
    );
}

#[test]
fn a_case_too_big_for_the_memory_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let c = case(d.path());
    // 1e20 m^-3 in 1e-3 m^3 with 1 molecule per particle: 1e17 particles.
    edit(
        &c.join("constant/dsmcProperties"),
        "nEquivalentParticles 200000000000000;",
        "nEquivalentParticles 1;",
    );
    let e = rarefoam_fails(&c, &["dsmcInitialise"]);
    assert!(
        e.contains("memory") && e.contains("GiB") && e.contains("nEquivalentParticles"),
        "{e}"
    );
    assert!(!c.join("0/lagrangian").exists());
    // A start time that says it holds 1e16 particles: check and run refuse before reading it.
    edit(
        &c.join("constant/dsmcProperties"),
        "nEquivalentParticles 1;",
        "nEquivalentParticles 200000000000000;",
    );
    rarefoam(&c, &["dsmcInitialise"]);
    fs::remove_file(c.join("0/uniform/dsmcState")).unwrap();
    let cp = c.join("0/uniform/lagrangian/dsmc/cloudProperties");
    let t = fs::read_to_string(&cp).unwrap();
    let t = regex_like_replace(&t, "particleCount", "particleCount   10000000000000000;");
    fs::write(&cp, t).unwrap();
    for cmd in ["check", "run"] {
        let e = rarefoam_fails(&c, &[cmd]);
        assert!(e.contains("memory") && e.contains("GiB"), "{cmd}: {e}");
    }
}

/// Replace the line holding `key` with `line`.
fn regex_like_replace(text: &str, key: &str, line: &str) -> String {
    text.lines()
        .map(|l| {
            if l.trim_start().starts_with(key) {
                line.to_string()
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}
