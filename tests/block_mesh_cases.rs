//! Hand-picked blockMesh cases compared with Debian's blockMesh (cavity, graded multi-block).

#[path = "common/blockmesh.rs"]
mod blockmesh;
use blockmesh::*;
use rarefoam::foam::block_mesh::{generate_with, GenerateOptions};
use rarefoam::foam::dict::Dict;
use std::path::Path;

fn check_tutorial(rel: &str) {
    if !debian_available() {
        return;
    }
    let src = Path::new(EXAMPLES).join(rel);
    let tmp = tempfile::tempdir().unwrap();
    let case = tmp.path().join("case");
    let dict_rel = prepare_case(&src, &case).unwrap();
    run_debian(&case, &dict_rel).unwrap();
    let deb = read_ascii_mesh(&case.join("constant/polyMesh")).unwrap();
    let d = Dict::read(&case.join(&dict_rel)).unwrap();
    let ours = generate_with(&d, &GenerateOptions { precision: 17 }).unwrap();
    if let Err(e) = compare(&ours, &deb, 1e-9) {
        panic!("{rel}: {e}");
    }
}

#[test]
fn cavity() {
    check_tutorial("incompressible/icoFoam/cavity/cavity/system/blockMeshDict");
}

#[test]
fn pitz_daily_graded_multiblock() {
    check_tutorial("incompressible/simpleFoam/pitzDaily/system/blockMeshDict");
}

#[test]
fn cavity_clipped_multiblock() {
    check_tutorial("incompressible/icoFoam/cavity/cavityClipped/system/blockMeshDict");
}
