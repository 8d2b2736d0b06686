//! Hand-picked blockMesh cases compared with Debian's blockMesh (cavity, graded multi-block).

#[path = "common/blockmesh.rs"]
mod blockmesh;
use blockmesh::*;
use rarefoam::apps::block_mesh::{generate_with, GenerateOptions};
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

/// Mesh `dict_text` with Debian's blockMesh and ours in a temporary case and compare.
fn check_text(name: &str, dict_text: &str) {
    if !debian_available() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let case = tmp.path();
    std::fs::create_dir_all(case.join("system")).unwrap();
    std::fs::write(case.join("system/controlDict"), CONTROL_DICT).unwrap();
    let text = format!(
        "FoamFile {{ version 2.0; format ascii; class dictionary; object blockMeshDict; }}\n{dict_text}"
    );
    std::fs::write(case.join("system/blockMeshDict"), &text).unwrap();
    if let Err(e) = run_debian(case, Path::new("system/blockMeshDict")) {
        panic!("{name}: Debian's blockMesh failed: {e}");
    }
    let deb = read_ascii_mesh(&case.join("constant/polyMesh")).unwrap();
    let d = Dict::read(&case.join("system/blockMeshDict")).unwrap();
    let ours = generate_with(&d, &GenerateOptions { precision: 17 })
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    if let Err(e) = compare(&ours, &deb, 1e-9) {
        panic!("{name}: {e}");
    }
}

const BOX2: &str = "
vertices ( (0 0 0) (1 0 0) (2 0 0) (0 1 0) (1 1 0) (2 1 0)
           (0 0 1) (1 0 1) (2 0 1) (0 1 1) (1 1 1) (2 1 1) );
";

#[test]
fn poly_line_and_reversed_arc_edges() {
    check_text(
        "polyLine",
        &format!(
            "{BOX2}
blocks ( hex (0 1 4 3 6 7 10 9) (5 4 3) simpleGrading (2 0.5 1)
         hex (1 2 5 4 7 8 11 10) (6 4 3) simpleGrading (1 0.5 1) );
edges ( polyLine 1 4 ((1.1 0.3 0) (1.05 0.7 0))
        polyLine 7 10 ((1.1 0.3 1) (1.05 0.7 1))
        arc 11 10 (1.5 1.2 1)
        arc 6 9 (-0.2 0.5 1) );
boundary ( walls {{ type wall; faces ((0 3 9 6) (2 8 11 5)); }} );
"
        ),
    );
}

#[test]
fn named_vertices_multi_grading_edge_grading_zones() {
    check_text(
        "named",
        "
scale 0.01;
vertices ( name a (0 0 0) name b (1 0 0) (1 1 0) (0 1 0)
           (0 0 1) (1 0 1) (1 1 1) (0 1 1)
           (2 0 0) (2 1 0) (2 0 1) (2 1 1) );
blocks (
  hex (a b 2 3 4 5 6 7) left (12 10 2)
      simpleGrading (((0.2 0.3 4) (0.6 0.4 1) (0.2 0.3 0.25)) 3 1)
  hex (b 8 9 2 5 10 11 6) right (7 10 2)
      edgeGrading (1 2 3 4 3 ((1 1 2) (1 1 0.5)) ((1 1 2) (1 1 0.5)) 3 1 ((1 1 2) (1 1 0.5)) ((1 1 2) (1 1 0.5)) 1)
);
boundary ( inlet { type patch; faces ((a 4 7 3)); }
           outlet { type patch; inGroups (outlets); faces ((8 9 11 10)); } );
defaultPatch { name sides; type wall; }
",
    );
}

#[test]
fn wedge_axis_collapsed_into_prisms_old_patches() {
    check_text(
        "wedge",
        "
convertToMeters 0.1;
vertices ( (0 0 0) (1 0 0) (1 0.99619 -0.08716) (0 0.99619 -0.08716)
           (1 0.99619 0.08716) (0 0.99619 0.08716) );
blocks ( hex (0 1 2 3 0 1 4 5) (10 6 1) simpleGrading (1 0.5 1) );
patches ( wedge front ((0 1 2 3)) wedge back ((0 5 4 1)) patch top ((3 2 4 5))
          patch inlet ((0 3 5 0)) patch outlet ((1 1 4 2)) );
",
    );
}

#[test]
fn cyclic_pairs() {
    check_text(
        "cyclic",
        &format!(
            "{BOX2}
blocks ( hex (0 1 4 3 6 7 10 9) (3 4 2) simpleGrading (2 2 1)
         hex (1 2 5 4 7 8 11 10) (5 4 2) simpleGrading (1 2 1) );
boundary (
  left {{ type cyclic; neighbourPatch right; faces ((0 6 9 3)); }}
  right {{ type cyclic; neighbourPatch left; faces ((2 5 11 8)); }}
  bottom {{ type cyclic; neighbourPatch top; faces ((0 1 7 6) (1 2 8 7)); }}
  top {{ type cyclic; neighbourPatch bottom; matchTolerance 0.001; faces ((3 9 10 4) (4 10 11 5)); }}
);
"
        ),
    );
}

/// `rarefoam blockMesh` (through the polyMesh writer) writes the same bytes as Debian's
/// blockMesh, with the case's own write settings.
fn check_files(rel: &str, control: &str) {
    if !debian_available() {
        return;
    }
    let src = Path::new(EXAMPLES).join(rel);
    let tmp = tempfile::tempdir().unwrap();
    let a = tmp.path().join("debian");
    let b = tmp.path().join("ours");
    let dict_rel = prepare_case(&src, &a).unwrap();
    prepare_case(&src, &b).unwrap();
    let cd = CONTROL_DICT.replace("writeFormat ascii; writePrecision 17;", control);
    std::fs::write(a.join("system/controlDict"), &cd).unwrap();
    std::fs::write(b.join("system/controlDict"), &cd).unwrap();
    run_debian(&a, &dict_rel).unwrap();
    rarefoam::apps::block_mesh::command(&b, Some(&dict_rel)).unwrap();
    let mut names: Vec<String> = std::fs::read_dir(a.join("constant/polyMesh"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let mut ours: Vec<String> = std::fs::read_dir(b.join("constant/polyMesh"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    ours.sort();
    assert_eq!(names, ours, "{rel}: different files written");
    for n in &names {
        let x = std::fs::read(a.join("constant/polyMesh").join(n)).unwrap();
        let y = std::fs::read(b.join("constant/polyMesh").join(n)).unwrap();
        if x != y {
            let i = x
                .iter()
                .zip(&y)
                .position(|(p, q)| p != q)
                .unwrap_or(x.len().min(y.len()));
            let s = i.saturating_sub(80);
            panic!(
                "{rel}: {n} differs at byte {i}:\nDebian: {}\nours:   {}",
                String::from_utf8_lossy(&x[s..(i + 80).min(x.len())]),
                String::from_utf8_lossy(&y[s..(i + 80).min(y.len())])
            );
        }
    }
}

#[test]
fn command_files_identical_cavity_default_precision() {
    check_files(
        "incompressible/icoFoam/cavity/cavity/system/blockMeshDict",
        "writeFormat ascii; writePrecision 6;",
    );
}

#[test]
fn command_files_identical_binary_pitz_daily() {
    check_files(
        "incompressible/simpleFoam/pitzDaily/system/blockMeshDict",
        "writeFormat binary; writePrecision 6;",
    );
}

#[test]
fn command_files_identical_cyclic_box_turb() {
    check_files(
        "DNS/dnsFoam/boxTurb16/system/blockMeshDict",
        "writeFormat ascii; writePrecision 8;",
    );
}

#[test]
fn one_collapsed_block_edge_gives_wedge_cells() {
    // block edge 1-5 collapsed: the cells along it become 7-point wedges
    check_text(
        "wedge7",
        "
vertices ( (0 0 0) (1 0 0) (1 1 0) (0 1 0) (0 0 1) (0 1 1) (1 1 1) );
blocks ( hex (0 1 2 3 4 1 6 5) (3 2 2) simpleGrading (1 1 1) );
boundary ( );
defaultPatch { name walls; type wall; }
",
    );
}

#[test]
fn collapsed_to_pyramid_and_tet_cells() {
    // the top face of the block collapsed to a point (pyramid-like block) and a corner block
    check_text(
        "pyramid",
        "
vertices ( (0 0 0) (1 0 0) (1 1 0) (0 1 0) (0.5 0.5 1) );
blocks ( hex (0 1 2 3 4 4 4 4) (2 2 2) simpleGrading (1 1 1) );
boundary ( );
",
    );
}
