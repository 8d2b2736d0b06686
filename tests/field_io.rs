//! Volume fields against files written by Debian's OpenFOAM v1912 (icoFoam on a 4x3 cavity,
//! `postProcess -func writeCellCentres/writeCellVolumes`): reading them and writing them back
//! gives the same bytes, in ascii, binary and gzip; and our own data round-trips.

use rarefoam::foam::case::{RunTime, WriteFormat, WriteOptions};
use rarefoam::foam::field_io::{
    FieldData, FieldKind, FieldValues, PatchEntry, PatchField, VolField,
};
use std::fs;
use std::io::Read;
use std::path::{Path, PathBuf};

fn fixture(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/fields")
        .join(rel)
}

fn opts(format: WriteFormat, precision: usize) -> WriteOptions {
    WriteOptions {
        format,
        precision,
        compress: false,
    }
}

fn gunzip(p: &Path) -> Vec<u8> {
    let mut out = Vec::new();
    flate2::read::GzDecoder::new(fs::File::open(p).unwrap())
        .read_to_end(&mut out)
        .unwrap();
    out
}

fn assert_same(ours: &[u8], theirs: &[u8], what: &str) {
    if ours != theirs {
        let a = String::from_utf8_lossy(ours);
        let b = String::from_utf8_lossy(theirs);
        let line = a
            .lines()
            .zip(b.lines())
            .position(|(x, y)| x != y)
            .unwrap_or(0);
        panic!(
            "{what}: bytes differ (ours {} bytes, OpenFOAM {}), first differing line {}:\n ours: {:?}\n  OF:  {:?}",
            ours.len(),
            theirs.len(),
            line + 1,
            a.lines().nth(line),
            b.lines().nth(line)
        );
    }
}

#[test]
fn ascii_files_rewrite_byte_identical() {
    // Not V: its 12 volumes differ only beyond the 6 digits written, so the ascii file reads
    // back as 12 equal values, which OpenFOAM too writes as `uniform` (V is checked from the
    // binary file below).
    for name in ["U", "p", "C"] {
        let path = fixture(&format!("ascii/{name}"));
        let f = VolField::read(&path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(f.name, name);
        let ours = f.to_bytes("0.01", &opts(WriteFormat::Ascii, 6));
        assert_same(&ours, &fs::read(&path).unwrap(), name);
    }
}

#[test]
fn binary_files_rewrite_byte_identical() {
    for name in ["U", "p", "C", "V"] {
        let path = fixture(&format!("binary/{name}"));
        let f = VolField::read(&path).unwrap_or_else(|e| panic!("{e}"));
        let ours = f.to_bytes("0.01", &opts(WriteFormat::Binary, 6));
        assert_same(&ours, &fs::read(&path).unwrap(), name);
        // The same data written as ascii is OpenFOAM's ascii file of the same run.
        let ascii = f.to_bytes("0.01", &opts(WriteFormat::Ascii, 6));
        assert_same(
            &ascii,
            &fs::read(fixture(&format!("ascii/{name}"))).unwrap(),
            name,
        );
    }
}

#[test]
fn gz_files_read_and_rewrite() {
    for name in ["U", "C"] {
        let path = fixture(&format!("gz/{name}.gz"));
        // Reading by the plain name finds the .gz, as OpenFOAM does.
        let f = VolField::read(&fixture(&format!("gz/{name}"))).unwrap_or_else(|e| panic!("{e}"));
        let d = tempfile::tempdir().unwrap();
        let o = WriteOptions {
            compress: true,
            ..opts(WriteFormat::Ascii, 6)
        };
        let written = f.write_to(&d.path().join(name), "0.01", &o).unwrap();
        assert!(written.to_string_lossy().ends_with(".gz"));
        assert_same(&gunzip(&written), &gunzip(&path), name);
    }
}

#[test]
fn parsed_structure() {
    let f = VolField::read(&fixture("ascii/U")).unwrap();
    assert_eq!(f.kind, FieldKind::Vector);
    assert_eq!(f.dimensions, [0., 1., -1., 0., 0., 0., 0.]);
    match &f.internal {
        FieldValues::Nonuniform(v) => assert_eq!(v.len(), 36),
        other => panic!("{other:?}"),
    }
    let mw = f.patch_for("movingWall", &[]).unwrap();
    assert_eq!(mw.patch_type(), Some("fixedValue"));
    assert_eq!(mw.value(), Some(&FieldData::uniform_vector([1., 0., 0.])));
    assert_eq!(
        f.patch_for("fixedWalls", &[]).unwrap().patch_type(),
        Some("noSlip")
    );
    let c = VolField::read(&fixture("ascii/C")).unwrap();
    let fw = c.patch_for("fixedWalls", &[]).unwrap().value().unwrap();
    assert_eq!(fw.n_elements(), Some(10));
    assert_eq!(fw.element(3), &[0.1, 0.0166667, 0.005]);
}

#[test]
fn our_fields_round_trip_all_formats() {
    let n = 37;
    let cells: Vec<f64> = (0..n * 6).map(|i| (i as f64).sin() * 1e3 / 7.0).collect();
    let mut f = VolField {
        name: "sigma".into(),
        kind: FieldKind::SymmTensor,
        dimensions: [1., -1., -2., 0., 0., 0., 0.],
        internal: FieldValues::Nonuniform(cells),
        boundary: vec![
            PatchField::new("frontAndBack", "empty"),
            PatchField::with_value(
                "walls",
                "calculated",
                FieldData {
                    kind: FieldKind::SymmTensor,
                    values: FieldValues::Nonuniform((0..18).map(|i| i as f64 * 0.1).collect()),
                },
            ),
        ],
    };
    let mut inlet = PatchField::new("inlet", "inletOutlet");
    inlet.set(
        "inletValue",
        PatchEntry::Field(FieldData {
            kind: FieldKind::SymmTensor,
            values: FieldValues::Uniform(vec![1., 0., 0., 1., 0., 1.]),
        }),
    );
    inlet.set("phi", PatchEntry::Text("phiGas".into()));
    inlet.set(
        "value",
        PatchEntry::Field(FieldData {
            kind: FieldKind::SymmTensor,
            values: FieldValues::Uniform(vec![2., 0., 0., 2., 0., 2.]),
        }),
    );
    f.boundary.push(inlet);
    let d = tempfile::tempdir().unwrap();
    for (format, compress) in [
        (WriteFormat::Ascii, false),
        (WriteFormat::Binary, false),
        (WriteFormat::Ascii, true),
    ] {
        let o = WriteOptions {
            format,
            precision: 17,
            compress,
        };
        let p = d.path().join(format!("sigma_{format:?}_{compress}"));
        f.write_to(&p, "0", &o).unwrap();
        let mut back = VolField::read(&p).unwrap_or_else(|e| panic!("{e}"));
        back.name = f.name.clone();
        assert_eq!(back, f, "{format:?} compress={compress}");
    }
}

#[test]
fn uniform_time_like_openfoam() {
    // icoFoam, deltaT 0.01, one step, writePrecision 6: 0.01/uniform/time.
    let text = fs::read_to_string(fixture("ascii/uniform_time")).unwrap();
    let c = rarefoam::foam::case::ControlDict {
        path: "controlDict".into(),
        application: None,
        start_from: rarefoam::foam::case::StartFrom::StartTime,
        start_time: 0.0,
        stop_at: rarefoam::foam::case::StopAt::EndTime,
        end_time: 0.01,
        delta_t: 0.01,
        write_control: rarefoam::foam::case::WriteControl::TimeStep,
        write_interval: 1.0,
        purge_write: 0,
        write_format: WriteFormat::Ascii,
        write_precision: 6,
        write_compression: false,
        time_format: rarefoam::foam::case::TimeFormat::General,
        time_precision: 6,
        run_time_modifiable: true,
        adjust_time_step: false,
        max_co: None,
        max_delta_t: None,
        seed: 1,
        warnings: vec![],
    };
    let mut rt = RunTime::new(&c, 0.0, 0);
    rt.advance();
    assert!(rt.is_write_time() && !rt.running());
    assert_eq!(rt.time_dict_text(6), text);
}

#[test]
fn errors_name_the_file_and_the_problem() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("T");
    let src = "FoamFile\n{\n    version 2.0;\n    format ascii;\n    class volScalarField;\n    object T;\n}\n\
               dimensions [0 0 0 1 0 0 0];\ninternalField uniform 0;\n\
               boundaryField\n{\n    walls\n    {\n        type zeroGradient;\n    }\n}\n";
    fs::write(&p, src).unwrap();
    let f = VolField::read(&p).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(f.internal, FieldValues::Uniform(vec![0.0]));

    fs::write(&p, src.replace("volScalarField", "volVectorFieldX")).unwrap();
    let e = VolField::read(&p).unwrap_err().to_string();
    assert!(
        e.contains("volVectorFieldX") && e.contains("volScalarField, volVectorField"),
        "{e}"
    );
    assert!(e.contains(&p.display().to_string()), "{e}");

    fs::write(&p, src.replace("uniform 0;", "uniform (1 2 3);")).unwrap();
    let e = VolField::read(&p).unwrap_err().to_string();
    assert!(e.contains("internalField") && e.contains("scalar"), "{e}");
    assert!(e.contains(":9:"), "line of internalField: {e}");

    fs::write(&p, src.replace("uniform 0;", "nonuniformx 0;")).unwrap();
    let e = VolField::read(&p).unwrap_err().to_string();
    assert!(e.contains("'uniform' or 'nonuniform'"), "{e}");

    fs::write(&p, src.replace("type zeroGradient;", "value uniform 1;")).unwrap();
    let e = VolField::read(&p).unwrap_err().to_string();
    assert!(e.contains("walls") && e.contains("type"), "{e}");

    fs::write(&p, src.replace("dimensions [0 0 0 1 0 0 0];\n", "")).unwrap();
    let e = VolField::read(&p).unwrap_err().to_string();
    assert!(e.contains("dimensions"), "{e}");
}
