//! Bad blockMeshDicts: a clear error naming file, line and keyword; no panic; nothing written.

use rarefoam::apps::block_mesh::command;
use std::path::Path;

const GOOD_VERTICES: &str =
    "vertices ( (0 0 0) (1 0 0) (1 1 0) (0 1 0) (0 0 1) (1 0 1) (1 1 1) (0 1 1) );";

/// Run `rarefoam blockMesh` on a case with this dictionary body; return the error text.
fn error_of(body: &str) -> String {
    let tmp = tempfile::tempdir().unwrap();
    let case = tmp.path();
    std::fs::create_dir_all(case.join("system")).unwrap();
    let text = format!(
        "FoamFile {{ version 2.0; format ascii; class dictionary; object blockMeshDict; }}\n{body}\n"
    );
    std::fs::write(case.join("system/blockMeshDict"), text).unwrap();
    let r = std::panic::catch_unwind(|| command(case, None));
    let e = match r {
        Ok(Ok(())) => panic!("expected an error for:\n{body}"),
        Ok(Err(e)) => e.to_string(),
        Err(_) => panic!("panicked for:\n{body}"),
    };
    assert!(
        !case.join("constant/polyMesh").exists(),
        "a mesh was written despite the error: {e}"
    );
    assert!(
        e.contains("blockMeshDict:"),
        "error does not name the file: {e}"
    );
    e
}

fn assert_has(e: &str, parts: &[&str]) {
    for p in parts {
        assert!(e.contains(p), "error lacks '{p}':\n{e}");
    }
}

#[test]
fn vertex_label_out_of_range() {
    let e = error_of(&format!(
        "{GOOD_VERTICES}\nblocks ( hex (0 1 2 3 4 5 6 8) (2 2 2) simpleGrading (1 1 1) );\nboundary ();"
    ));
    assert_has(
        &e,
        &[
            "blockMeshDict:3:",
            "keyword 'blocks'",
            "vertex label 8 out of range",
            "0..7",
        ],
    );
}

#[test]
fn inside_out_block() {
    let e = error_of(&format!(
        "{GOOD_VERTICES}\nblocks ( hex (0 3 2 1 4 7 6 5) (2 2 2) simpleGrading (1 1 1) );\nboundary ();"
    ));
    assert_has(&e, &["blockMeshDict:3:", "'blocks'", "inside-out"]);
}

#[test]
fn zero_volume_block() {
    let e = error_of(
        "vertices ( (0 0 0) (1 0 0) (1 1 0) (0 1 0) );
blocks ( hex (0 1 2 3 0 1 2 3) (2 2 2) simpleGrading (1 1 1) );
boundary ();",
    );
    assert_has(&e, &["blockMeshDict:3:", "'blocks'", "zero volume"]);
}

#[test]
fn unknown_and_unsupported_edge_types() {
    let blocks = "blocks ( hex (0 1 2 3 4 5 6 7) (2 2 2) simpleGrading (1 1 1) );\nboundary ();";
    let e = error_of(&format!(
        "{GOOD_VERTICES}\nedges ( curly 0 1 (0.5 -0.1 0) );\n{blocks}"
    ));
    assert_has(
        &e,
        &[
            "blockMeshDict:3:",
            "'edges'",
            "unknown edge type 'curly'",
            "arc",
            "polyLine",
        ],
    );
    let e = error_of(&format!(
        "{GOOD_VERTICES}\nedges ( spline 0 1 ((0.5 -0.1 0)) );\n{blocks}"
    ));
    assert_has(
        &e,
        &[
            "blockMeshDict:3:",
            "'spline' is not supported",
            "arc, polyLine, line",
        ],
    );
    let e = error_of(&format!(
        "{GOOD_VERTICES}\nedges ( arc 0 1 (2 0 0) );\n{blocks}"
    ));
    assert_has(&e, &["blockMeshDict:3:", "collinear"]);
}

#[test]
fn patch_face_not_on_block_boundary() {
    let e = error_of(&format!(
        "{GOOD_VERTICES}\nblocks ( hex (0 1 2 3 4 5 6 7) (2 2 2) simpleGrading (1 1 1) );
boundary ( wall1 {{ type wall; faces ( (0 1 2 3) (0 2 6 4) ); }} );"
    ));
    assert_has(
        &e,
        &[
            "blockMeshDict:4:",
            "keyword 'faces'",
            "wall1",
            "(0 2 6 4)",
            "not a face of any block",
        ],
    );
}

#[test]
fn internal_face_as_patch_face() {
    let e = error_of(
        "vertices ( (0 0 0) (1 0 0) (2 0 0) (0 1 0) (1 1 0) (2 1 0)
           (0 0 1) (1 0 1) (2 0 1) (0 1 1) (1 1 1) (2 1 1) );
blocks ( hex (0 1 4 3 6 7 10 9) (2 2 1) simpleGrading (1 1 1)
         hex (1 2 5 4 7 8 11 10) (2 2 1) simpleGrading (1 1 1) );
boundary ( mid { type patch; faces ((1 4 10 7)); } );",
    );
    assert_has(&e, &["blockMeshDict:6:", "'faces'", "mid", "internal face"]);
}

#[test]
fn inconsistent_cell_counts_between_blocks() {
    let e = error_of(
        "vertices ( (0 0 0) (1 0 0) (2 0 0) (0 1 0) (1 1 0) (2 1 0)
           (0 0 1) (1 0 1) (2 0 1) (0 1 1) (1 1 1) (2 1 1) );
blocks ( hex (0 1 4 3 6 7 10 9) (2 2 1) simpleGrading (1 1 1)
         hex (1 2 5 4 7 8 11 10) (2 3 1) simpleGrading (1 1 1) );
boundary ();",
    );
    assert_has(&e, &["blockMeshDict:5:", "block pair 0 and 1"]);
}

#[test]
fn unsupported_features_are_refused_by_name() {
    let blocks = "blocks ( hex (0 1 2 3 4 5 6 7) (2 2 2) simpleGrading (1 1 1) );\nboundary ();";
    let e = error_of(&format!(
        "{GOOD_VERTICES}\n{blocks}\nmergePatchPairs ( (a b) );"
    ));
    assert_has(
        &e,
        &["blockMeshDict:5:", "'mergePatchPairs'", "not supported"],
    );
    let e = error_of(&format!(
        "vertices ( project (0 0 0) (geom) (1 0 0) (1 1 0) (0 1 0) (0 0 1) (1 0 1) (1 1 1) (0 1 1) );\n{blocks}"
    ));
    assert_has(&e, &["blockMeshDict:2:", "'vertices'", "project"]);
    let e = error_of(&format!(
        "{GOOD_VERTICES}\nblocks ( hex (0 1 2 3 4 5 6 7) (2 2 2) fancyGrading (1 1 1) );\nboundary ();"
    ));
    assert_has(
        &e,
        &[
            "blockMeshDict:3:",
            "unknown grading 'fancyGrading'",
            "simpleGrading, edgeGrading",
        ],
    );
    let e = error_of(&format!(
        "{GOOD_VERTICES}\nblocks ( hex (0 1 2 3 4 5 6 7) (2 0 2) simpleGrading (1 1 1) );\nboundary ();"
    ));
    assert_has(&e, &["blockMeshDict:3:", "at least 1"]);
    let e = error_of(&format!(
        "{GOOD_VERTICES}\nblocks ( hex (0 1 2 3 4 5 6 7) (2 2 2) simpleGrading (1 1) );\nboundary ();"
    ));
    assert_has(
        &e,
        &[
            "blockMeshDict:3:",
            "1, 3 (simpleGrading) or 12 (edgeGrading)",
        ],
    );
}

#[test]
fn missing_dictionary_is_a_file_error() {
    let tmp = tempfile::tempdir().unwrap();
    let e = command(tmp.path(), None).unwrap_err().to_string();
    assert!(e.contains("blockMeshDict"), "{e}");
    let _ = Path::new("");
}

#[test]
fn checks_debian_makes_on_patches() {
    let two = "vertices ( (0 0 0) (1 0 0) (2 0 0) (0 1 0) (1 1 0) (2 1 0)
           (0 0 1) (1 0 1) (2 0 1) (0 1 1) (1 1 1) (2 1 1) );
blocks ( hex (0 1 4 3 6 7 10 9) (2 2 1) simpleGrading (2 1 1)
         hex (1 2 5 4 7 8 11 10) (2 2 1) simpleGrading (1 1 1) );";
    // a symmetryPlane over two perpendicular faces
    let e = error_of(&format!(
        "{two}\nboundary ( sym {{ type symmetryPlane; faces ((0 6 9 3) (0 1 7 6)); }} );"
    ));
    assert_has(
        &e,
        &["blockMeshDict:6:", "symmetry plane 'sym' is not planar"],
    );
    // cyclic halves listed in different orders: areas differ face by face
    let e = error_of(&format!(
        "{two}\nboundary ( a {{ type cyclic; neighbourPatch b; faces ((0 1 7 6) (1 2 8 7)); }}
 b {{ type cyclic; neighbourPatch a; faces ((4 10 11 5) (3 9 10 4)); }} );"
    ));
    assert_has(
        &e,
        &[
            "blockMeshDict:6:",
            "cyclic patch 'a'",
            "does not match the area",
        ],
    );
    let e = error_of(&format!(
        "{two}\nboundary ( a {{ type cyclic; neighbourPatch b; faces ((0 1 7 6) (1 2 8 7)); }}
 b {{ type cyclic; neighbourPatch a; faces ((3 9 10 4)); }} );"
    ));
    assert_has(
        &e,
        &["cyclic patch 'a' has 4 faces whereas its neighbour 'b' has 2"],
    );
}
