//! Binary and gzipped files as Debian's OpenFOAM v1912 writes them: the cavity tutorial meshed by
//! Debian's blockMesh with `writeFormat ascii` and `binary` (and the binary files gzipped), and
//! the cell centres written by `postProcess -func writeCellCentres` (a volVectorField with
//! `nonuniform List<vector>` in binary). Our parses of the binary files must equal the ascii ones
//! (numbers to the 6 digits ascii has), and hold the expected compact types.
//!
//! Plus synthetic binary files for the other archs (label=64, scalar=32), built here byte by byte.

#[path = "common/parser.rs"]
mod parser_common;

use parser_common::{canon_dict, cmp_dicts, num_eq};
use rarefoam::foam::{Dict, ValueKind};
use std::path::Path;
use std::process::Command;

const CAVITY: &str =
    "/usr/share/doc/openfoam-examples/examples/incompressible/icoFoam/cavity/cavity";

fn have_debian() -> bool {
    if Path::new("/usr/bin/blockMesh").exists() && Path::new(CAVITY).is_dir() {
        return true;
    }
    if std::env::var_os("CI").is_some() {
        panic!("CI is set but Debian's OpenFOAM (/usr/bin/blockMesh) or its cavity tutorial is missing");
    }
    println!("SKIPPED: /usr/bin/blockMesh not found (install Debian's openfoam to run this test)");
    false
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            copy_dir(&p, &to.join(e.file_name()));
        } else {
            std::fs::copy(&p, to.join(e.file_name())).unwrap();
        }
    }
}

fn run(case: &Path, args: &[&str]) {
    let out = Command::new(args[0])
        .args(&args[1..])
        .current_dir(case)
        .env("PWD", case)
        .env("WM_PROJECT_DIR", "/usr/share/openfoam")
        .output()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", args[0]));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success() && !text.contains("FOAM FATAL"),
        "{args:?} failed:\n{text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A cavity case meshed by Debian's blockMesh (and its cell centres written), in `format`.
fn cavity(dir: &Path, format: &str) -> std::path::PathBuf {
    let case = dir.join(format);
    copy_dir(Path::new(CAVITY), &case);
    let cd = case.join("system/controlDict");
    let text = std::fs::read_to_string(&cd).unwrap();
    let text = text
        .lines()
        .map(|l| {
            if l.starts_with("writeFormat") {
                format!("writeFormat     {format};")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(&cd, text).unwrap();
    run(&case, &["blockMesh"]);
    run(&case, &["postProcess", "-func", "writeCellCentres"]);
    case
}

#[test]
fn debian_binary_and_gz_mesh_and_field_equal_ascii() {
    if !have_debian() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let ascii = cavity(tmp.path(), "ascii");
    let binary = cavity(tmp.path(), "binary");
    // Debian's blockMesh/postProcess ignore writeCompression: gzip the binary files here.
    let bgz = tmp.path().join("binary_gz");
    copy_dir(&binary, &bgz);
    for rel in [
        "constant/polyMesh/points",
        "constant/polyMesh/faces",
        "constant/polyMesh/owner",
        "constant/polyMesh/neighbour",
        "constant/polyMesh/boundary",
        "0/C",
    ] {
        let p = bgz.join(rel);
        let raw = std::fs::read(&p).unwrap();
        let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
        std::io::Write::write_all(&mut enc, &raw).unwrap();
        std::fs::write(
            p.with_file_name(format!("{}.gz", p.file_name().unwrap().to_str().unwrap())),
            enc.finish().unwrap(),
        )
        .unwrap();
        std::fs::remove_file(&p).unwrap();
    }
    for f in ["points", "faces", "owner", "neighbour", "boundary"] {
        let rel = format!("constant/polyMesh/{f}");
        let a = Dict::read(&ascii.join(&rel)).unwrap_or_else(|e| panic!("{e}"));
        let b = Dict::read(&binary.join(&rel)).unwrap_or_else(|e| panic!("{e}"));
        // `faces` without .gz: the reader falls back to faces.gz.
        let g = Dict::read(&bgz.join(&rel)).unwrap_or_else(|e| panic!("{e}"));
        let header = b.sub_dict("FoamFile").unwrap();
        assert_eq!(header.value("format").unwrap().as_word().unwrap(), "binary");
        let (va, vb, vg) = (
            a.value("").unwrap(),
            b.value("").unwrap(),
            g.value("").unwrap(),
        );
        assert!(vg.loc.path().to_string_lossy().ends_with(".gz"));
        assert_eq!(
            std::mem::discriminant(&vb.kind),
            std::mem::discriminant(&vg.kind)
        );
        match f {
            "points" => {
                let (pa, pb) = (va.as_vector_list().unwrap(), vb.as_vector_list().unwrap());
                assert!(matches!(vb.kind, ValueKind::Vectors(_)));
                assert_eq!(pa.len(), 882);
                assert_eq!(pa.len(), pb.len());
                for (x, y) in pa.iter().zip(&pb) {
                    for k in 0..3 {
                        assert!(num_eq(x[k], y[k]), "{x:?} vs {y:?}");
                    }
                }
            }
            "faces" => {
                // Binary faces are a faceCompactList: offsets then labels.
                assert_eq!(
                    header.value("class").unwrap().as_word().unwrap(),
                    "faceCompactList"
                );
                let (la, lb) = (va.as_label_lists().unwrap(), vb.as_label_lists().unwrap());
                assert!(matches!(vb.kind, ValueKind::LabelLists(_)));
                assert_eq!(la.len(), 1640);
                assert_eq!(la, lb);
            }
            "owner" | "neighbour" => {
                assert!(matches!(vb.kind, ValueKind::Labels(_)));
                assert_eq!(va.as_label_list().unwrap(), vb.as_label_list().unwrap());
            }
            _ => {}
        }
        let mut ca = canon_dict(&a);
        let mut cb = canon_dict(&b);
        let cg = canon_dict(&g);
        // The headers differ (format, arch); compare the data.
        ca.retain(|e| e.0 != "FoamFile");
        cb.retain(|e| e.0 != "FoamFile");
        cmp_dicts(&ca, &cb, &rel).unwrap();
        cmp_dicts(&canon_dict(&b), &cg, &rel).unwrap();
    }
    // The cell centres: nonuniform List<vector> in binary, in the internal field and patches.
    let a = Dict::read(&ascii.join("0/C")).unwrap();
    let b = Dict::read(&binary.join("0/C")).unwrap();
    let g = Dict::read(&bgz.join("0/C.gz")).unwrap();
    let vb = b.values("internalField").unwrap();
    assert_eq!(vb[1].as_word().unwrap(), "List<vector>");
    assert!(matches!(&vb[2].kind, ValueKind::Vectors(v) if v.len() == 400));
    let mut ca = canon_dict(&a);
    let mut cb = canon_dict(&b);
    ca.retain(|e| e.0 != "FoamFile");
    cb.retain(|e| e.0 != "FoamFile");
    cmp_dicts(&ca, &cb, "0/C").unwrap();
    cmp_dicts(&canon_dict(&b), &canon_dict(&g), "0/C").unwrap();
    let wall = b
        .sub_dict("boundaryField")
        .unwrap()
        .sub_dict("movingWall")
        .unwrap();
    assert!(
        matches!(&wall.values("value").unwrap()[2].kind, ValueKind::Vectors(v) if v.len() == 20)
    );
    // A scalar component field.
    let cx = Dict::read(&binary.join("0/Cx")).unwrap();
    assert!(
        matches!(&cx.values("internalField").unwrap()[2].kind, ValueKind::Scalars(v) if v.len() == 400)
    );
}

fn binary_header(class: &str, arch: &str) -> Vec<u8> {
    format!(
        "FoamFile\n{{\n    version     2.0;\n    format      binary;\n    arch        \"{arch}\";\n    \
         class       {class};\n    object      x;\n}}\n\n"
    )
    .into_bytes()
}

fn parse_bytes(bytes: &[u8]) -> Result<Dict, String> {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("x");
    std::fs::write(&p, bytes).unwrap();
    Dict::read(&p).map_err(|e| e.to_string())
}

#[test]
fn binary_label64_scalar32_and_empty_lists() {
    // labelList with label=64.
    let mut b = binary_header("labelList", "LSB;label=64;scalar=64");
    b.extend(b"3\n(");
    for v in [7i64, -1, 1 << 40] {
        b.extend(v.to_le_bytes());
    }
    b.extend(b")\n");
    let d = parse_bytes(&b).unwrap();
    assert!(matches!(&d.value("").unwrap().kind, ValueKind::Labels(l) if l == &[7, -1, 1 << 40]));

    // vectorField with scalar=32.
    let mut b = binary_header("vectorField", "LSB;label=32;scalar=32");
    b.extend(b"2\n(");
    for v in [1.5f32, 2.0, -3.25, 0.0, 1e-3, 4.0] {
        b.extend(v.to_le_bytes());
    }
    b.extend(b")\n");
    let d = parse_bytes(&b).unwrap();
    match &d.value("").unwrap().kind {
        ValueKind::Vectors(v) => {
            assert_eq!(v[0], [1.5, 2.0, -3.25]);
            assert!((v[1][1] - 1e-3).abs() < 1e-9);
        }
        k => panic!("{k:?}"),
    }

    // A field with an empty binary list `0()` and a scalar list whose bytes contain ')' and '\n'.
    let mut b = binary_header("volScalarField", "LSB;label=32;scalar=64");
    b.extend(b"internalField nonuniform List<scalar> 2\n(");
    let tricky = f64::from_le_bytes([b')', b'\n', b'(', b';', b'}', 0, 0x10, 0x40]);
    b.extend(tricky.to_le_bytes());
    b.extend(2.5f64.to_le_bytes());
    b.extend(b");\nboundaryField { w { type calculated; value nonuniform List<scalar> 0(); } }\n");
    let d = parse_bytes(&b).unwrap();
    assert!(
        matches!(&d.values("internalField").unwrap()[2].kind, ValueKind::Scalars(v) if v[0] == tricky && v[1] == 2.5)
    );
    let w = d.sub_dict("boundaryField").unwrap().sub_dict("w").unwrap();
    assert!(matches!(&w.values("value").unwrap()[2].kind, ValueKind::Scalars(v) if v.is_empty()));

    // Truncated binary data: a located error.
    let mut b = binary_header("labelList", "LSB;label=32;scalar=64");
    b.extend(b"10\n(");
    b.extend([0u8; 12]);
    let e = parse_bytes(&b).unwrap_err();
    assert!(
        e.contains("x:11:") && e.contains("binary list of 10 elements"),
        "{e}"
    );

    // An unsupported arch is named.
    let b = binary_header("labelList", "LSB;label=16;scalar=64");
    let e = parse_bytes(&b).unwrap_err();
    assert!(e.contains("label size '16'") && e.contains("32, 64"), "{e}");
}
