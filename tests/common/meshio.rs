//! Shared helpers for the mesh I/O and checkMesh tests: Debian's OpenFOAM tools, tutorial cases.
#![allow(dead_code)]

use std::fs;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::Command;

pub const TUTORIALS: &str = "/usr/share/doc/openfoam-examples/examples";

/// Whether Debian's OpenFOAM is installed. With the `CI` environment variable set, a missing
/// OpenFOAM is a test failure (panic); locally the caller skips with a message.
pub fn openfoam_available(tool: &str) -> bool {
    let ok = Path::new("/usr/bin").join(tool).exists() && Path::new(TUTORIALS).is_dir();
    if !ok {
        if std::env::var_os("CI").is_some() {
            panic!("CI is set but Debian's OpenFOAM (/usr/bin/{tool} and {TUTORIALS}) is missing");
        }
        eprintln!("skipping: /usr/bin/{tool} or the OpenFOAM tutorials are not installed");
    }
    ok
}

/// Run a Debian OpenFOAM tool in `case`; panics with its log when it fails.
pub fn run_tool(case: &Path, tool: &str, args: &[&str]) -> String {
    let out = Command::new(format!("/usr/bin/{tool}"))
        .args(args)
        .current_dir(case)
        .env("WM_PROJECT_DIR", "/usr/share/openfoam")
        .output()
        .unwrap_or_else(|e| panic!("cannot run {tool}: {e}"));
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{tool} {args:?} failed in {}:\n{text}\n{}",
        case.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    text
}

/// Copy a directory tree, un-gzipping `*.gz` files (tutorial files are partly gzipped).
pub fn copy_case(from: &Path, to: &Path) {
    fs::create_dir_all(to).unwrap();
    for e in fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let p = e.path();
        let name = e.file_name().to_string_lossy().into_owned();
        if p.is_dir() {
            copy_case(&p, &to.join(&name));
        } else if let Some(stem) = name.strip_suffix(".gz") {
            let mut s = Vec::new();
            flate2::read::GzDecoder::new(fs::File::open(&p).unwrap())
                .read_to_end(&mut s)
                .unwrap();
            fs::write(to.join(stem), s).unwrap();
        } else {
            fs::copy(&p, to.join(&name)).unwrap();
        }
    }
}

/// Copy tutorial `rel` (relative to the examples directory) into `dir/name` and run Debian's
/// blockMesh there; returns the case path.
pub fn tutorial_with_mesh(dir: &Path, rel: &str, name: &str) -> PathBuf {
    let case = dir.join(name);
    copy_case(&Path::new(TUTORIALS).join(rel), &case);
    run_tool(&case, "blockMesh", &[]);
    case
}

/// Replace (or add) `key value;` in the case's system/controlDict.
pub fn set_control(case: &Path, key: &str, value: &str) {
    let p = case.join("system/controlDict");
    let text = fs::read_to_string(&p).unwrap();
    let mut found = false;
    let mut out = String::new();
    for line in text.lines() {
        if line.split_whitespace().next() == Some(key) {
            out.push_str(&format!("{key} {value};\n"));
            found = true;
        } else {
            out.push_str(line);
            out.push('\n');
        }
    }
    if !found {
        out.push_str(&format!("{key} {value};\n"));
    }
    fs::write(p, out).unwrap();
}

/// A minimal case with the given blockMeshDict body and controlDict settings.
pub fn block_case(dir: &Path, name: &str, block_mesh_dict: &str, control: &str) -> PathBuf {
    let case = dir.join(name);
    fs::create_dir_all(case.join("system")).unwrap();
    fs::create_dir_all(case.join("constant")).unwrap();
    let head = "FoamFile { version 2.0; format ascii; class dictionary; object ";
    fs::write(
        case.join("system/controlDict"),
        format!(
            "{head}controlDict; }}\napplication none;\nstartFrom startTime;\nstartTime 0;\n\
             stopAt endTime;\nendTime 1;\ndeltaT 1;\nwriteControl timeStep;\nwriteInterval 1;\n\
             {control}\n"
        ),
    )
    .unwrap();
    fs::write(
        case.join("system/blockMeshDict"),
        format!("{head}blockMeshDict; }}\n{block_mesh_dict}\n"),
    )
    .unwrap();
    case
}

/// `writePrecision` of a case's controlDict (6 when absent), read with a plain line scan (the
/// tests must not depend on the parser under test for their reference values).
pub fn case_write_precision(case: &Path) -> usize {
    let text = fs::read_to_string(case.join("system/controlDict")).unwrap_or_default();
    for line in text.lines() {
        let mut w = line.split_whitespace();
        if w.next() == Some("writePrecision") {
            if let Some(v) = w.next() {
                if let Ok(p) = v.trim_end_matches(';').parse() {
                    return p;
                }
            }
        }
    }
    6
}

/// The figures of a checkMesh report (Debian's or ours), parsed from its text.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct CheckMeshText {
    /// `points:`, `internal points:`, `faces:` ... `cell zones:`, `hexahedra:` ... `polyhedra:`,
    /// `regions`.
    pub counts: Vec<(String, i64)>,
    /// name, faces, points, surface topology
    pub patches: Vec<(String, i64, i64, String)>,
    /// Named numbers: `faces per cell`, `bb min x` ..., `max cell openness`, `max aspect ratio`,
    /// `min face area`, `max face area`, `min volume`, `max volume`, `total volume`,
    /// `max non-orthogonality`, `average non-orthogonality`, `max skewness`, `wedge NAME angle`.
    pub numbers: Vec<(String, f64)>,
    /// `(x y z)` of the geometric and solution directions.
    pub directions: Vec<String>,
    /// The polyhedra breakdown lines.
    pub polyhedra: Vec<(i64, i64)>,
    pub mesh_ok: bool,
}

impl CheckMeshText {
    pub fn number(&self, key: &str) -> Option<f64> {
        self.numbers.iter().find(|(k, _)| k == key).map(|(_, v)| *v)
    }
}

fn parse_vec(s: &str) -> Vec<f64> {
    s.trim_matches(|c| c == '(' || c == ')')
        .split_whitespace()
        .map(|x| x.parse().unwrap_or(f64::NAN))
        .collect()
}

/// Parse the text of a checkMesh report from "Mesh stats" on.
pub fn parse_check_mesh(text: &str) -> CheckMeshText {
    let mut r = CheckMeshText::default();
    let start = text
        .find("Mesh stats")
        .expect("no 'Mesh stats' in checkMesh output");
    let text = &text[start..];
    let mut in_patches = false;
    let mut in_poly = false;
    for line in text.lines() {
        let t = line.trim();
        if t.is_empty() {
            in_patches = false;
            in_poly = false;
            continue;
        }
        if in_patches {
            let w: Vec<&str> = t.split_whitespace().collect();
            if w.len() >= 4 {
                r.patches.push((
                    w[0].to_string(),
                    w[1].parse().unwrap(),
                    w[2].parse().unwrap(),
                    w[3..].join(" "),
                ));
            }
            continue;
        }
        if in_poly {
            let w: Vec<&str> = t.split_whitespace().collect();
            if w.len() == 2 {
                if let (Ok(a), Ok(b)) = (w[0].parse(), w[1].parse()) {
                    r.polyhedra.push((a, b));
                    continue;
                }
            }
            in_poly = false;
        }
        if t.starts_with("Patch ") && t.contains("Surface topology") {
            in_patches = true;
            continue;
        }
        if t.starts_with("faces   number of cells") {
            in_poly = true;
            continue;
        }
        // The failure forms of the checks.
        if let Some(rest) = t.strip_prefix("***High aspect ratio cells found, Max aspect ratio: ") {
            let (a, b) = rest.split_once(", number of cells ").unwrap();
            r.numbers.push(("max aspect ratio".into(), first_number(a)));
            r.counts
                .push(("high aspect ratio cells".into(), first_number(b) as i64));
            continue;
        }
        if let Some(rest) = t.strip_prefix("***Open cells found, max cell openness: ") {
            let (a, b) = rest.split_once(", number of open cells ").unwrap();
            r.numbers
                .push(("max cell openness".into(), first_number(a)));
            r.counts.push(("open cells".into(), first_number(b) as i64));
            continue;
        }
        if let Some(rest) =
            t.strip_prefix("***Zero or negative cell volume detected.  Minimum negative volume: ")
        {
            let (a, b) = rest
                .split_once(", Number of negative volume cells: ")
                .unwrap();
            r.numbers.push(("min volume".into(), first_number(a)));
            r.counts
                .push(("negative volume cells".into(), first_number(b) as i64));
            continue;
        }
        if let Some(rest) =
            t.strip_prefix("***Zero or negative face area detected.  Minimum area: ")
        {
            r.numbers.push(("min face area".into(), first_number(rest)));
            continue;
        }
        if let Some(rest) =
            t.strip_prefix("*Number of severely non-orthogonal (> 70 degrees) faces: ")
        {
            r.counts.push((
                "severely non-orthogonal faces".into(),
                first_number(rest) as i64,
            ));
            continue;
        }
        if let Some(rest) = t.strip_prefix("***Number of non-orthogonality errors: ") {
            r.counts
                .push(("non-orthogonality errors".into(), first_number(rest) as i64));
            continue;
        }
        if let Some(rest) = t.strip_prefix("***Error in face pyramids: ") {
            r.counts
                .push(("wrong face pyramids".into(), first_number(rest) as i64));
            continue;
        }
        if let Some(rest) = t.strip_prefix("***Max skewness = ") {
            let (a, b) = rest.split_once(", ").unwrap();
            r.numbers.push(("max skewness".into(), first_number(a)));
            r.counts
                .push(("highly skew faces".into(), first_number(b) as i64));
            continue;
        }
        if let Some(rest) = t.strip_prefix(
            "***Number of edges not aligned with or perpendicular to non-empty directions: ",
        ) {
            r.counts
                .push(("misaligned edges".into(), first_number(rest) as i64));
            continue;
        }
        if let Some(rest) = t.strip_prefix("Failed ") {
            r.counts
                .push(("failed checks".into(), first_number(rest) as i64));
            continue;
        }
        if let Some((k, v)) = t.split_once(':') {
            if let Ok(n) = v.trim().parse::<i64>() {
                r.counts.push((k.trim().to_string(), n));
                continue;
            }
            if k.trim() == "faces per cell" {
                r.numbers
                    .push(("faces per cell".into(), v.trim().parse().unwrap()));
                continue;
            }
        }
        if let Some(rest) = t.strip_prefix("Overall domain bounding box ") {
            let (a, b) = rest.split_once(") (").unwrap();
            let (lo, hi) = (parse_vec(a), parse_vec(b));
            for (i, c) in ["x", "y", "z"].iter().enumerate() {
                r.numbers.push((format!("bb min {c}"), lo[i]));
                r.numbers.push((format!("bb max {c}"), hi[i]));
            }
        } else if t.starts_with("Mesh has ") {
            let i = t.rfind('(').unwrap();
            r.directions.push(format!("{} {}", &t[..10], &t[i..]));
        } else if let Some(rest) = t.strip_prefix("Max cell openness = ") {
            r.numbers
                .push(("max cell openness".into(), first_number(rest)));
        } else if let Some(rest) = t.strip_prefix("Max aspect ratio = ") {
            r.numbers
                .push(("max aspect ratio".into(), first_number(rest)));
        } else if let Some(rest) = t.strip_prefix("Minimum face area = ") {
            let (a, b) = rest.split_once(". Maximum face area = ").unwrap();
            r.numbers.push(("min face area".into(), first_number(a)));
            r.numbers.push(("max face area".into(), first_number(b)));
        } else if let Some(rest) = t.strip_prefix("Min volume = ") {
            let (a, rest) = rest.split_once(". Max volume = ").unwrap();
            let (b, c) = rest.split_once(".  Total volume = ").unwrap();
            r.numbers.push(("min volume".into(), first_number(a)));
            r.numbers.push(("max volume".into(), first_number(b)));
            r.numbers.push(("total volume".into(), first_number(c)));
        } else if let Some(rest) = t.strip_prefix("Mesh non-orthogonality Max: ") {
            let (a, b) = rest.split_once(" average: ").unwrap();
            r.numbers
                .push(("max non-orthogonality".into(), first_number(a)));
            r.numbers
                .push(("average non-orthogonality".into(), first_number(b)));
        } else if let Some(rest) = t.strip_prefix("Max skewness = ") {
            r.numbers.push(("max skewness".into(), first_number(rest)));
        } else if let Some(rest) = t.strip_prefix("Number of regions: ") {
            r.counts.push(("regions".into(), first_number(rest) as i64));
        } else if let Some(rest) = t.strip_prefix("Wedge ") {
            let (name, rest) = rest.split_once(" with angle ").unwrap();
            r.numbers
                .push((format!("wedge {name} angle"), first_number(rest)));
        } else if let Some(rest) = t.strip_prefix("Boundary openness ") {
            let v = parse_vec(rest.split(" OK").next().unwrap_or(rest));
            for (i, c) in ["x", "y", "z"].iter().enumerate() {
                r.numbers.push((format!("boundary openness {c}"), v[i]));
            }
        } else if t == "Mesh OK." {
            r.mesh_ok = true;
        }
    }
    r
}

fn first_number(s: &str) -> f64 {
    let w: String = s
        .trim()
        .chars()
        .take_while(|c| c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'e' | 'E'))
        .collect();
    let w = w.trim_end_matches('.');
    w.parse()
        .unwrap_or_else(|_| panic!("no number at the start of '{s}'"))
}

/// Half a unit in the last of `precision` significant digits of the printed value `printed`
/// (the most a correctly rounded `%g` output can differ from the value it prints).
pub fn half_unit(printed: f64, precision: usize) -> f64 {
    if printed == 0.0 {
        return 0.0;
    }
    let e = printed.abs().log10().floor() as i32;
    0.5 * 10f64.powi(e - precision as i32 + 1)
}

/// A topoSetDict making a faceZone (with flips), a cellZone and a pointZone in the cavity.
pub const CAVITY_TOPO_SET: &str = r"FoamFile { version 2.0; format ascii; class dictionary; object topoSetDict; }
actions
(
    { name f0; type faceSet; action new; source boxToFace; box (0.02 0.02 -1) (0.06 0.07 1); }
    { name fz; type faceZoneSet; action new; source setToFaceZone; faceSet f0; }
    { name c0; type cellSet; action new; source boxToCell; box (0 0 -1) (0.05 0.05 1); }
    { name cz; type cellZoneSet; action new; source setToCellZone; set c0; }
    { name p0; type pointSet; action new; source boxToPoint; box (0 0 -1) (0.03 0.03 1); }
    { name pz; type pointZoneSet; action new; source setToPointZone; set p0; }
);
";

/// The cavity tutorial meshed by Debian's blockMesh, with zones made by Debian's topoSet.
pub fn cavity_with_zones(dir: &Path, name: &str) -> PathBuf {
    let case = tutorial_with_mesh(dir, "incompressible/icoFoam/cavity/cavity", name);
    fs::write(case.join("system/topoSetDict"), CAVITY_TOPO_SET).unwrap();
    run_tool(&case, "topoSet", &[]);
    case
}
