//! Reading inconsistent or broken polyMesh directories: clear errors that name the file and say
//! what is wrong; never a panic.

use rarefoam::foam::mesh_io::{PolyMesh, Vec3, WriteOptions};
use rarefoam::mesh::generate::hex_box;
use std::fs;
use std::path::{Path, PathBuf};

fn good_mesh() -> PolyMesh {
    hex_box([3, 2, 2], Vec3::zeros(), Vec3::new(3.0, 2.0, 2.0))
}

/// Write the good mesh, then overwrite file `name` with the ascii text of `bad`'s version of it.
fn case_with(bad: &PolyMesh, name: &str) -> (tempfile::TempDir, PathBuf) {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("constant/polyMesh");
    good_mesh().write(&dir, &WriteOptions::ascii()).unwrap();
    let text = bad.ascii_file(name, &WriteOptions::ascii()).unwrap();
    fs::write(dir.join(name), text).unwrap();
    (tmp, dir)
}

fn read_err(dir: &Path) -> String {
    match PolyMesh::read(dir) {
        Ok(_) => panic!("reading {} should fail", dir.display()),
        Err(e) => e.to_string(),
    }
}

fn assert_mentions(msg: &str, file: &str, what: &[&str]) {
    assert!(
        msg.contains(&format!("polyMesh/{file}")),
        "the message should name the file {file}: {msg}"
    );
    for w in what {
        assert!(msg.contains(w), "the message should say '{w}': {msg}");
    }
}

#[test]
fn the_good_mesh_reads_back_equal() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("polyMesh");
    good_mesh().write(&dir, &WriteOptions::ascii()).unwrap();
    assert_eq!(PolyMesh::read(&dir).unwrap(), good_mesh());
}

#[test]
fn owner_shorter_than_faces() {
    let mut bad = good_mesh();
    bad.owner.pop();
    let (_t, dir) = case_with(&bad, "owner");
    let n = good_mesh().n_faces();
    assert_mentions(
        &read_err(&dir),
        "owner",
        &[
            &format!("owner has {} entries but faces has {n} faces", n - 1),
            "shorter",
        ],
    );
}

#[test]
fn owner_longer_than_faces() {
    let mut bad = good_mesh();
    bad.owner.push(0);
    let (_t, dir) = case_with(&bad, "owner");
    assert_mentions(&read_err(&dir), "owner", &["longer"]);
}

#[test]
fn neighbour_longer_than_owner() {
    let mut bad = good_mesh();
    let n = bad.n_faces();
    bad.neighbour = vec![1; n + 3];
    let (_t, dir) = case_with(&bad, "neighbour");
    assert_mentions(
        &read_err(&dir),
        "neighbour",
        &[&format!(
            "neighbour has {} entries, more than the {n} faces",
            n + 3
        )],
    );
}

#[test]
fn a_face_uses_a_point_that_does_not_exist() {
    let mut bad = good_mesh();
    let np = bad.n_points() as u32;
    let at = bad.faces.offsets[5] as usize + 2;
    bad.faces.labels[at] = np + 7;
    let (_t, dir) = case_with(&bad, "faces");
    assert_mentions(
        &read_err(&dir),
        "faces",
        &[&format!("face 5 uses point {}", np + 7), "out of range"],
    );
}

#[test]
fn a_face_with_two_vertices() {
    let mut bad = good_mesh();
    // Move the third vertex of face 0 out: face 0 keeps two vertices.
    let mut faces = rarefoam::foam::mesh_io::Faces::new();
    for (i, f) in bad.faces.iter().enumerate() {
        if i == 0 {
            faces.push(&f[..2]);
        } else {
            faces.push(f);
        }
    }
    bad.faces = faces;
    let (_t, dir) = case_with(&bad, "faces");
    assert_mentions(&read_err(&dir), "faces", &["face 0 has 2 vertices"]);
}

#[test]
fn patches_with_a_gap() {
    let mut bad = good_mesh();
    bad.patches[2].start_face += 1;
    let (_t, dir) = case_with(&bad, "boundary");
    assert_mentions(
        &read_err(&dir),
        "boundary",
        &[
            "patch 'yMin' starts at face",
            "previous patch 'xMax' ends",
            "contiguously",
        ],
    );
}

#[test]
fn patches_that_do_not_reach_the_last_face() {
    let mut bad = good_mesh();
    bad.patches.last_mut().unwrap().n_faces -= 2;
    let (_t, dir) = case_with(&bad, "boundary");
    assert_mentions(
        &read_err(&dir),
        "boundary",
        &["the last patch 'zMax' should end at face"],
    );
}

#[test]
fn first_patch_does_not_start_after_the_internal_faces() {
    let mut bad = good_mesh();
    bad.patches[0].start_face -= 1;
    bad.patches[0].n_faces += 1;
    let (_t, dir) = case_with(&bad, "boundary");
    assert_mentions(
        &read_err(&dir),
        "boundary",
        &["patch 'xMin' starts at face", "internal faces"],
    );
}

#[test]
fn a_negative_owner_label() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("constant/polyMesh");
    good_mesh().write(&dir, &WriteOptions::ascii()).unwrap();
    let text = fs::read_to_string(dir.join("owner")).unwrap();
    // The first label of the multi-line list is on the line after "(".
    let i = text.find("\n(\n").unwrap() + 3;
    let j = i + text[i..].find('\n').unwrap();
    let text = format!("{}-4{}", &text[..i], &text[j..]);
    fs::write(dir.join("owner"), text).unwrap();
    assert_mentions(&read_err(&dir), "owner", &["-4"]);
}

#[test]
fn a_missing_file_is_named() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("constant/polyMesh");
    good_mesh().write(&dir, &WriteOptions::ascii()).unwrap();
    fs::remove_file(dir.join("neighbour")).unwrap();
    assert_mentions(&read_err(&dir), "neighbour", &["missing"]);
    let err = read_err(&tmp.path().join("nothing/polyMesh"));
    assert!(err.contains("no polyMesh directory"), "{err}");
}

#[test]
fn garbage_in_points_is_reported_with_the_file() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("constant/polyMesh");
    good_mesh().write(&dir, &WriteOptions::ascii()).unwrap();
    let text = fs::read_to_string(dir.join("points")).unwrap();
    let text = text.replacen("(0 0 0)", "(0 zero 0)", 1);
    fs::write(dir.join("points"), text).unwrap();
    assert_mentions(&read_err(&dir), "points", &[]);
}

#[test]
fn a_zone_label_out_of_range() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("constant/polyMesh");
    let mut m = good_mesh();
    m.cell_zones.push(rarefoam::foam::mesh_io::Zone {
        name: "heater".into(),
        labels: vec![0, 1, 2],
        flip_map: None,
    });
    m.write(&dir, &WriteOptions::ascii()).unwrap();
    let mut bad = m.clone();
    bad.cell_zones[0].labels[1] = 99;
    fs::write(
        dir.join("cellZones"),
        bad.ascii_file("cellZones", &WriteOptions::ascii()).unwrap(),
    )
    .unwrap();
    assert_mentions(
        &read_err(&dir),
        "cellZones",
        &["zone 'heater' holds label 99"],
    );
}

#[test]
fn boundary_written_by_newer_openfoam_versions_reads() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("constant/polyMesh");
    let mut m = good_mesh();
    m.patches[0].in_groups = vec!["wall".into(), "heated".into()];
    m.write(&dir, &WriteOptions::ascii()).unwrap();
    let text = fs::read_to_string(dir.join("boundary")).unwrap();
    let text = text.replace("2(wall heated)", "List<word> 2(wall heated)");
    assert!(text.contains("List<word>"));
    fs::write(dir.join("boundary"), text).unwrap();
    let back = PolyMesh::read(&dir).unwrap();
    assert_eq!(back.patches, m.patches);
}

#[test]
fn a_patch_without_nfaces_is_an_error_at_its_line() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("constant/polyMesh");
    good_mesh().write(&dir, &WriteOptions::ascii()).unwrap();
    let text = fs::read_to_string(dir.join("boundary")).unwrap();
    let text = text.replacen("        nFaces          6;\n", "", 1);
    fs::write(dir.join("boundary"), text).unwrap();
    let err = read_err(&dir);
    assert_mentions(&err, "boundary", &["nFaces", "missing"]);
}

#[test]
fn a_huge_cell_label_is_an_error_not_an_allocation() {
    let mut bad = good_mesh();
    let last = bad.owner.len() - 1;
    bad.owner[last] = 4_000_000_000;
    let (_t, dir) = case_with(&bad, "owner");
    assert_mentions(
        &read_err(&dir),
        "owner",
        &["the owner of face", "is cell 4000000000"],
    );
}

#[test]
fn a_gap_in_the_cell_numbering() {
    let mut bad = good_mesh();
    // Renumber cell 5 as a new cell past the end: no face names cell 5 any more.
    let n = bad.n_cells() as u32;
    for c in bad.owner.iter_mut().chain(bad.neighbour.iter_mut()) {
        if *c == 5 {
            *c = n;
        }
    }
    let (_t, dir) = {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("constant/polyMesh");
        good_mesh().write(&dir, &WriteOptions::ascii()).unwrap();
        for name in ["owner", "neighbour"] {
            fs::write(
                dir.join(name),
                bad.ascii_file(name, &WriteOptions::ascii()).unwrap(),
            )
            .unwrap();
        }
        (tmp, dir)
    };
    assert_mentions(&read_err(&dir), "owner", &["cell 5 has no faces"]);
}
