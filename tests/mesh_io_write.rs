//! The polyMesh writer against Debian's blockMesh output, byte for byte, on a mesh built in code.

#[path = "common/meshio.rs"]
mod meshio;
use meshio::*;
use rarefoam::foam::mesh_io::{Faces, Format, Patch, PolyMesh, Vec3, WriteOptions};
use std::fs;
use std::path::Path;

const ONE_CELL: &str = r"convertToMeters 1;
vertices ( (0 0 0) (1.23456789 0 0) (1.23456789 0.1 0) (0 0.1 0)
           (0 0 0.3333333333333333) (1.23456789 0 0.3333333333333333)
           (1.23456789 0.1 0.3333333333333333) (0 0.1 0.3333333333333333) );
blocks ( hex (0 1 2 3 4 5 6 7) (1 1 1) simpleGrading (1 1 1) );
edges ();
boundary
(
    walls { type wall; inGroups (grpA grpB); physicalType foo;
            faces ( (0 4 7 3) (1 2 6 5) (0 1 5 4) (3 7 6 2) ); }
    fb { type patch; faces ( (0 3 2 1) (4 5 6 7) ); }
);";

/// The mesh Debian's blockMesh makes of ONE_CELL, written out by hand.
fn one_cell_mesh() -> PolyMesh {
    let (x, y, z) = (1.23456789, 0.1, 0.3333333333333333);
    let points = vec![
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(x, 0.0, 0.0),
        Vec3::new(0.0, y, 0.0),
        Vec3::new(x, y, 0.0),
        Vec3::new(0.0, 0.0, z),
        Vec3::new(x, 0.0, z),
        Vec3::new(0.0, y, z),
        Vec3::new(x, y, z),
    ];
    let mut faces = Faces::new();
    for f in [
        [0, 4, 6, 2],
        [1, 3, 7, 5],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 2, 3, 1],
        [4, 5, 7, 6],
    ] {
        faces.push(&f);
    }
    PolyMesh {
        points,
        faces,
        owner: vec![0; 6],
        neighbour: vec![],
        patches: vec![
            Patch {
                name: "walls".into(),
                patch_type: "wall".into(),
                n_faces: 4,
                start_face: 0,
                in_groups: vec!["grpA".into(), "grpB".into(), "wall".into()],
                physical_type: Some("foo".into()),
                neighbour_patch: None,
                extra: vec![],
            },
            Patch {
                name: "fb".into(),
                patch_type: "patch".into(),
                n_faces: 2,
                start_face: 4,
                in_groups: vec![],
                physical_type: None,
                neighbour_patch: None,
                extra: vec![],
            },
        ],
        ..Default::default()
    }
}

fn assert_same_files(ours: &Path, debian: &Path) {
    let mut names: Vec<String> = fs::read_dir(debian)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let mut our_names: Vec<String> = fs::read_dir(ours)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    our_names.sort();
    assert_eq!(our_names, names, "file names in {}", ours.display());
    for n in names {
        let a = fs::read(ours.join(&n)).unwrap();
        let b = fs::read(debian.join(&n)).unwrap();
        if a != b {
            let at = a
                .iter()
                .zip(&b)
                .position(|(x, y)| x != y)
                .unwrap_or(a.len().min(b.len()));
            panic!(
                "{n} differs from Debian's at byte {at} (ours {} bytes, Debian's {}):\nours:   {:?}\nDebian: {:?}",
                a.len(),
                b.len(),
                String::from_utf8_lossy(&a[at.saturating_sub(60)..(at + 60).min(a.len())]),
                String::from_utf8_lossy(&b[at.saturating_sub(60)..(at + 60).min(b.len())]),
            );
        }
    }
}

#[test]
fn one_cell_mesh_is_written_as_debian_blockmesh_writes_it() {
    if !openfoam_available("blockMesh") {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let mesh = one_cell_mesh();
    for (name, control, opts) in [
        (
            "ascii6",
            "writeFormat ascii; writePrecision 6; writeCompression off;",
            WriteOptions::ascii(),
        ),
        (
            "ascii15",
            "writeFormat ascii; writePrecision 15; writeCompression off;",
            WriteOptions {
                precision: 15,
                ..WriteOptions::ascii()
            },
        ),
        (
            "binary",
            "writeFormat binary; writePrecision 6; writeCompression off;",
            WriteOptions::binary(),
        ),
        (
            "gz",
            "writeFormat ascii; writePrecision 6; writeCompression on;",
            WriteOptions {
                compress: true,
                ..WriteOptions::ascii()
            },
        ),
    ] {
        let case = block_case(tmp.path(), name, ONE_CELL, control);
        run_tool(&case, "blockMesh", &[]);
        let ours = tmp.path().join(format!("{name}-ours/polyMesh"));
        mesh.write(&ours, &opts).unwrap();
        let debian = case.join("constant/polyMesh");
        if opts.compress {
            // gzip streams differ by compressor; compare the names and the decompressed contents.
            let unzip = |dir: &Path, out: &Path| {
                fs::create_dir_all(out).unwrap();
                for e in fs::read_dir(dir).unwrap() {
                    let p = e.unwrap().path();
                    let n = p.file_name().unwrap().to_string_lossy().into_owned();
                    let bytes = if n.ends_with(".gz") {
                        let mut s = Vec::new();
                        std::io::Read::read_to_end(
                            &mut flate2::read::GzDecoder::new(fs::File::open(&p).unwrap()),
                            &mut s,
                        )
                        .unwrap();
                        s
                    } else {
                        fs::read(&p).unwrap()
                    };
                    fs::write(out.join(n), bytes).unwrap();
                }
            };
            unzip(&ours, &tmp.path().join("gz-ours-plain"));
            unzip(&debian, &tmp.path().join("gz-debian-plain"));
            assert_same_files(
                &tmp.path().join("gz-ours-plain"),
                &tmp.path().join("gz-debian-plain"),
            );
        } else {
            assert_same_files(&ours, &debian);
        }
        assert_eq!(opts.format == Format::Binary, name == "binary");
    }
}

#[test]
fn write_replaces_an_old_mesh_and_leaves_no_temporary_directory() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("constant/polyMesh");
    fs::create_dir_all(&dir).unwrap();
    fs::write(dir.join("cellZones"), "stale").unwrap();
    one_cell_mesh().write(&dir, &WriteOptions::ascii()).unwrap();
    assert!(
        !dir.join("cellZones").exists(),
        "the old directory was replaced"
    );
    assert!(dir.join("points").is_file());
    let left: Vec<_> = fs::read_dir(tmp.path().join("constant"))
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left, vec![std::ffi::OsString::from("polyMesh")]);
}

#[test]
fn an_inconsistent_mesh_is_not_written_and_the_old_one_stays() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("polyMesh");
    one_cell_mesh().write(&dir, &WriteOptions::ascii()).unwrap();
    let before = fs::read(dir.join("owner")).unwrap();
    let mut bad = one_cell_mesh();
    bad.owner.pop();
    let err = bad
        .write(&dir, &WriteOptions::ascii())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("owner has 5 entries but faces has 6"),
        "message: {err}"
    );
    assert_eq!(fs::read(dir.join("owner")).unwrap(), before);
    let mut bad = one_cell_mesh();
    bad.patches[1].n_faces = 1;
    let err = bad
        .write(&dir, &WriteOptions::ascii())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("last patch 'fb' should end at face 6"),
        "message: {err}"
    );
}
