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
