//! Every volume field in the initial-condition directories (`0/`, `0.orig/`) of Debian's v1912
//! tutorials reads, except two that are broken as shipped, which get located errors.

use rarefoam::foam::field_io::VolField;
use std::io::Read;
use std::path::{Path, PathBuf};

const TUTORIALS: &str = "/usr/share/doc/openfoam-examples/examples";

fn walk(d: &Path, out: &mut Vec<PathBuf>) {
    if let Ok(rd) = std::fs::read_dir(d) {
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(&p, out)
            } else {
                out.push(p)
            }
        }
    }
}

fn is_vol_field(p: &Path) -> bool {
    let Ok(b) = std::fs::read(p) else {
        return false;
    };
    let text = if p.extension().is_some_and(|e| e == "gz") {
        let mut s = Vec::new();
        if flate2::read::GzDecoder::new(&b[..])
            .read_to_end(&mut s)
            .is_err()
        {
            return false;
        }
        s
    } else {
        b
    };
    let head = String::from_utf8_lossy(&text[..text.len().min(2000)]).to_string();
    head.lines()
        .any(|l| l.trim_start().starts_with("class") && l.contains("vol") && l.contains("Field"))
}

#[test]
fn tutorial_initial_fields_read() {
    if !Path::new(TUTORIALS).is_dir() {
        assert!(std::env::var_os("CI").is_none(), "CI: {TUTORIALS} missing");
        eprintln!("skipping: {TUTORIALS} not installed");
        return;
    }
    // `#includeEtc` needs Debian's etc directory.
    std::env::set_var("WM_PROJECT_DIR", "/usr/share/openfoam");
    let mut files = Vec::new();
    walk(Path::new(TUTORIALS), &mut files);
    files.sort();
    // Shipped broken: a missing ';' after `inletValue $internalField`, and an #include of a
    // directory the tutorial's Allrun creates first.
    let broken = [
        "overRhoSimpleFoam/hotCylinder/cylinderAndBackground/0.orig/epsilon",
        "verificationAndValidation/turbulentInflow/0.orig/U",
    ];
    let (mut ok, mut failed) = (0, Vec::new());
    for p in files {
        let parent = p
            .parent()
            .and_then(|d| d.file_name())
            .map(|n| n.to_string_lossy().to_string());
        if !matches!(parent.as_deref(), Some("0" | "0.orig")) || !is_vol_field(&p) {
            continue;
        }
        match VolField::read(&p) {
            Ok(_) => ok += 1,
            Err(e) => failed.push((p.to_string_lossy().to_string(), e.to_string())),
        }
    }
    eprintln!("{ok} fields read, {} failed", failed.len());
    assert!(ok > 2000, "only {ok} tutorial fields found");
    for (p, e) in &failed {
        assert!(broken.iter().any(|b| p.ends_with(b)), "{p}: {e}");
        // The error points at the file and line.
        assert!(e.contains(":") && e.contains(" | "), "{e}");
    }
    assert_eq!(failed.len(), broken.len(), "{failed:?}");
}
