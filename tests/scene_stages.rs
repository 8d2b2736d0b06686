//! The scene builds only the engines a case switches on, and its step runs only their stages:
//! a gas alone runs no solid stage, a cloud alone builds no gas and runs no gas stage, the
//! coupling runs only with both phases, and a cloud that asks for the gas coupling without a gas
//! is refused when the scene is built (naming the file, line and key), not at the first step.
#[path = "common/dsmc.rs"]
mod dsmc_common;
use dsmc_common::*;
use rarefoam::foam::case::{Case, RunTime};
use rarefoam::scene::{Scene, Stage, STEP};
use std::fs;
use std::path::Path;

fn scene(dir: &Path) -> Result<Scene, String> {
    let case = Case::open(dir).map_err(|e| e.to_string())?;
    let rt = RunTime::start(&case).map_err(|e| e.to_string())?;
    Scene::build(&case, &rt).map_err(|e| e.to_string())
}

const GAS: [Stage; 5] = [
    Stage::Inflow,
    Stage::GasMove,
    Stage::Sort,
    Stage::GasCollide,
    Stage::GasSample,
];

fn gas_case(dir: &Path) -> BoxCase {
    let o = BoxCase {
        inflow: false,
        end_steps: 2,
        write_steps: 1,
        ..Default::default()
    };
    box_case(dir, &o);
    prepare(dir);
    o
}

#[test]
fn a_gas_alone_runs_the_gas_stages_only() {
    let d = tempfile::tempdir().unwrap();
    gas_case(d.path());
    let s = scene(d.path()).unwrap();
    assert!(s.gas.is_some() && s.cloud.is_none() && s.coupling.is_none());
    assert_eq!(s.stages(), GAS.to_vec());
}

#[test]
fn a_coupled_case_runs_every_stage_of_its_models_in_the_step_order() {
    let d = tempfile::tempdir().unwrap();
    let o = gas_case(d.path());
    write_positions(d.path(), &o);
    write_cloud(d.path(), "twoWayIndirect", 1e3);
    let s = scene(d.path()).unwrap();
    assert!(s.coupling.is_some());
    let mut want = GAS.to_vec();
    want.extend([
        Stage::Inject,
        Stage::Coupling,
        Stage::SolidMove,
        Stage::Check,
    ]);
    assert_eq!(
        s.stages(),
        want,
        "no MPPIC and no solid collisions in this cloud"
    );
    // The order of the step is the order of STEP.
    let pos: Vec<usize> = want
        .iter()
        .map(|st| STEP.iter().position(|x| x == st).unwrap())
        .collect();
    assert!(pos.windows(2).all(|w| w[0] < w[1]));
}

#[test]
fn a_cloud_alone_builds_no_gas_and_a_gas_coupling_without_gas_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let o = gas_case(d.path());
    write_positions(d.path(), &o);
    write_cloud(d.path(), "oneWay", 1e3);
    fs::remove_file(d.path().join("constant/dsmcProperties")).unwrap();
    let e = scene(d.path()).err().expect("refused at build");
    assert!(
        e.contains("kinematicCloudProperties:")
            && e.contains("freeMolecularDrag")
            && e.contains("needs the DSMC gas phase"),
        "{e}"
    );
    // Without the gas coupling the cloud runs alone: no gas, no gas stage.
    let text = fs::read_to_string(d.path().join("constant/kinematicCloudProperties")).unwrap();
    let start = text.find("particleForces").unwrap();
    let end = start + text[start..].find("} }").unwrap() + 3;
    let text = format!("{}particleForces {{ }}{}", &text[..start], &text[end..]).replace(
        "heatTransferModel freeMolecular;",
        "heatTransferModel none;",
    );
    fs::write(d.path().join("constant/kinematicCloudProperties"), text).unwrap();
    let s = scene(d.path()).unwrap();
    assert!(s.gas.is_none() && s.coupling.is_none() && s.cloud.is_some());
    assert_eq!(
        s.stages(),
        vec![Stage::Inject, Stage::SolidMove, Stage::Check]
    );
}
