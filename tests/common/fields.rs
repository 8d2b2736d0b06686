//! Shared helpers for the field, case, cloud and VTK tests: Debian's OpenFOAM tools, a small
//! block mesh case, and minimal readers of VTK legacy/XML ascii files.
#![allow(dead_code)]

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Whether Debian's OpenFOAM tool is installed. With the `CI` environment variable set, a
/// missing tool is a test failure (panic); locally the caller skips with a message.
pub fn openfoam_tool(tool: &str) -> bool {
    let ok = Path::new("/usr/bin").join(tool).exists()
        && Path::new("/usr/share/openfoam/etc/controlDict").exists();
    if !ok {
        if std::env::var_os("CI").is_some() {
            panic!("CI is set but Debian's OpenFOAM (/usr/bin/{tool}) is missing");
        }
        eprintln!("skipping: /usr/bin/{tool} (Debian's OpenFOAM) is not installed");
    }
    ok
}

/// Run a Debian OpenFOAM tool in `case`; returns stdout and stderr together; panics with the
/// log when it fails.
pub fn run_tool(case: &Path, tool: &str, args: &[&str]) -> String {
    let out = Command::new(format!("/usr/bin/{tool}"))
        .args(args)
        .current_dir(case)
        .env("WM_PROJECT_DIR", "/usr/share/openfoam")
        .env("PWD", case)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {tool}: {e}"));
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        out.status.success(),
        "{tool} {args:?} failed in {}:\n{text}",
        case.display()
    );
    text
}

pub const HEADER: &str = "FoamFile\n{\n    version     2.0;\n    format      ascii;\n    class       dictionary;\n    object      OBJECT;\n}\n";

fn dict(object: &str, body: &str) -> String {
    format!("{}{body}\n", HEADER.replace("OBJECT", object))
}

/// Block sizes of the test box: NX x NY x NZ cells of 0.1 m.
pub const NX: usize = 4;
pub const NY: usize = 3;
pub const NZ: usize = 2;
pub const DX: f64 = 0.1;

/// Write system/{controlDict,blockMeshDict,fvSchemes,fvSolution} of a 4x3x2 box (0.4 x 0.3 x
/// 0.2 m) with patches inlet (x=0), outlet (x=0.4) and walls.
pub fn write_box_case(case: &Path, control_extra: &str) {
    let sys = case.join("system");
    fs::create_dir_all(&sys).unwrap();
    fs::write(
        sys.join("controlDict"),
        dict(
            "controlDict",
            &format!(
                "application rarefoam;\nstartFrom startTime;\nstartTime 0;\nstopAt endTime;\n\
                 endTime 0.5;\ndeltaT 0.05;\nwriteControl timeStep;\nwriteInterval 10;\n\
                 purgeWrite 0;\nwriteFormat ascii;\nwritePrecision 6;\nwriteCompression off;\n\
                 timeFormat general;\ntimePrecision 6;\nrunTimeModifiable true;\n{control_extra}"
            ),
        ),
    )
    .unwrap();
    fs::write(
        sys.join("blockMeshDict"),
        dict(
            "blockMeshDict",
            "convertToMeters 1;\nvertices ( (0 0 0) (0.4 0 0) (0.4 0.3 0) (0 0.3 0) \
             (0 0 0.2) (0.4 0 0.2) (0.4 0.3 0.2) (0 0.3 0.2) );\n\
             blocks ( hex (0 1 2 3 4 5 6 7) (4 3 2) simpleGrading (1 1 1) );\nedges ();\n\
             boundary (\n inlet { type patch; faces ((0 4 7 3)); }\n \
             outlet { type patch; faces ((1 2 6 5)); }\n \
             walls { type wall; faces ((0 1 5 4) (3 7 6 2) (0 3 2 1) (4 5 6 7)); }\n);\n\
             mergePatchPairs ();",
        ),
    )
    .unwrap();
    fs::write(
        sys.join("fvSchemes"),
        dict(
            "fvSchemes",
            "ddtSchemes { default Euler; }\ngradSchemes { default Gauss linear; }\n\
             divSchemes { default none; }\nlaplacianSchemes { default Gauss linear corrected; }\n\
             interpolationSchemes { default linear; }\nsnGradSchemes { default corrected; }",
        ),
    )
    .unwrap();
    fs::write(sys.join("fvSolution"), dict("fvSolution", "")).unwrap();
}

/// Index and centre of cell (i, j, k) of the box as blockMesh numbers them (i fastest).
pub fn box_cell(i: usize, j: usize, k: usize) -> (usize, [f64; 3]) {
    (
        i + NX * (j + NY * k),
        [
            (i as f64 + 0.5) * DX,
            (j as f64 + 0.5) * DX,
            (k as f64 + 0.5) * DX,
        ],
    )
}

/// The arrays of a legacy ascii VTK file's CELL_DATA (or POINT_DATA) FIELD section:
/// (name, components, values).
pub fn vtk_legacy_arrays(text: &str, section: &str) -> Vec<(String, usize, Vec<f64>)> {
    let toks: Vec<&str> = text.split_whitespace().collect();
    let mut i = toks
        .iter()
        .position(|t| *t == section)
        .unwrap_or_else(|| panic!("no {section} in the VTK file"));
    i += 2; // section, count
    assert_eq!(toks[i], "FIELD", "expected FIELD after {section}");
    let n: usize = toks[i + 2].parse().unwrap();
    i += 3;
    let mut out = Vec::new();
    for _ in 0..n {
        let name = toks[i].to_string();
        let nc: usize = toks[i + 1].parse().unwrap();
        let nt: usize = toks[i + 2].parse().unwrap();
        i += 4;
        let vals: Vec<f64> = toks[i..i + nc * nt]
            .iter()
            .map(|t| t.parse().unwrap())
            .collect();
        i += nc * nt;
        out.push((name, nc, vals));
    }
    out
}

/// The DataArrays of an XML ascii VTK file: (Name, NumberOfComponents, values).
pub fn vtk_xml_arrays(text: &str) -> Vec<(String, usize, Vec<f64>)> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(s) = rest.find("<DataArray ") {
        let after = &rest[s..];
        let close = after.find('>').expect("DataArray tag end");
        let tag = &after[..close];
        let attr = |k: &str| -> Option<String> {
            let key = format!("{k}=");
            let p = tag.find(&key)? + key.len();
            let q = tag[p..].chars().next()?;
            let body = &tag[p + 1..];
            Some(body[..body.find(q)?].to_string())
        };
        assert_eq!(
            attr("format").as_deref(),
            Some("ascii"),
            "only ascii VTK is read here"
        );
        let name = attr("Name").unwrap_or_default();
        let nc = attr("NumberOfComponents").map_or(1, |s| s.parse().unwrap());
        let end = after.find("</DataArray>").expect("DataArray end");
        let vals = after[close + 1..end]
            .split_whitespace()
            .map(|t| t.parse().unwrap())
            .collect();
        out.push((name, nc, vals));
        rest = &after[end..];
    }
    out
}

/// Relative closeness for values that went through VTK's float32 and 6-digit ascii.
pub fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()).max(1e-30)
}

/// POINTS, CELLS and CELL_TYPES of a legacy ascii VTK unstructured grid.
pub fn vtk_legacy_grid(text: &str) -> (Vec<[f64; 3]>, Vec<Vec<u32>>, Vec<u8>) {
    let toks: Vec<&str> = text.split_whitespace().collect();
    let at = |k: &str| {
        toks.iter()
            .position(|t| *t == k)
            .unwrap_or_else(|| panic!("no {k} in the VTK file"))
    };
    let i = at("POINTS");
    let n: usize = toks[i + 1].parse().unwrap();
    let pts: Vec<[f64; 3]> = (0..n)
        .map(|p| {
            let b = i + 3 + 3 * p;
            [
                toks[b].parse().unwrap(),
                toks[b + 1].parse().unwrap(),
                toks[b + 2].parse().unwrap(),
            ]
        })
        .collect();
    let i = at("CELLS");
    let nc: usize = toks[i + 1].parse().unwrap();
    let mut j = i + 3;
    let mut cells = Vec::with_capacity(nc);
    for _ in 0..nc {
        let m: usize = toks[j].parse().unwrap();
        cells.push(
            toks[j + 1..j + 1 + m]
                .iter()
                .map(|t| t.parse().unwrap())
                .collect(),
        );
        j += m + 1;
    }
    let i = at("CELL_TYPES");
    let types = toks[i + 2..i + 2 + nc]
        .iter()
        .map(|t| t.parse().unwrap())
        .collect();
    (pts, cells, types)
}

/// dsmcFoam's freeSpacePeriodic tutorial (Debian's openfoam-examples).
pub const DSMC_TUTORIAL: &str =
    "/usr/share/doc/openfoam-examples/examples/discreteMethods/dsmcFoam/freeSpacePeriodic";

/// Copy a directory tree.
pub fn copy_dir(from: &Path, to: &Path) {
    fs::create_dir_all(to).unwrap();
    for e in fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let p = e.path();
        if p.is_dir() {
            copy_dir(&p, &to.join(e.file_name()));
        } else {
            fs::copy(&p, to.join(e.file_name())).unwrap();
        }
    }
}

/// The tutorial run for one step of 1e-6 s; returns (tempdir, case).
pub fn dsmc_one_step(format: &str) -> Option<(tempfile::TempDir, PathBuf)> {
    for t in ["blockMesh", "dsmcInitialise", "dsmcFoam"] {
        if !openfoam_tool(t) {
            return None;
        }
    }
    if !Path::new(DSMC_TUTORIAL).is_dir() {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI: {DSMC_TUTORIAL} missing"
        );
        eprintln!("skipping: {DSMC_TUTORIAL} not installed");
        return None;
    }
    let d = tempfile::tempdir().unwrap();
    let case = d.path().join("fsp");
    copy_dir(Path::new(DSMC_TUTORIAL), &case);
    let cd = case.join("system/controlDict");
    let text = fs::read_to_string(&cd).unwrap();
    let text: String = text
        .lines()
        .map(|l| {
            if l.starts_with("endTime ") {
                "endTime         1e-6;".to_string()
            } else if l.starts_with("writeInterval ") {
                "writeInterval   1e-6;".to_string()
            } else if l.starts_with("writeFormat ") {
                format!("writeFormat     {format};")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    fs::write(&cd, text).unwrap();
    run_tool(&case, "blockMesh", &[]);
    run_tool(&case, "dsmcInitialise", &[]);
    run_tool(&case, "dsmcFoam", &[]);
    assert!(case.join("1e-06/lagrangian/dsmc/positions").is_file());
    Some((d, case))
}
