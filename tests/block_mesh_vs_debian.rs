//! Every blockMeshDict of Debian's openfoam-examples, meshed by Debian's blockMesh (v1912) and by
//! ours: points (to 1e-9 of the bounding-box size), faces (same point order), owner, neighbour,
//! boundary and cellZones must be identical. m4 templates (`blockMeshDict.m4`) are expanded with
//! m4 first, as the tutorials' Allrun scripts do, when m4 is installed. The dictionaries we do not mesh are listed in
//! tests/fixtures/block_mesh_skipped.txt with the reason; a listed dictionary that rarefoam
//! meshes after all, or an unlisted one that differs or fails, fails the test.

#[path = "common/blockmesh.rs"]
mod blockmesh;
use blockmesh::*;
use rarefoam::apps::block_mesh::{generate_with, GenerateOptions};
use rarefoam::foam::dict::Dict;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

const TOL: f64 = 1e-9;
const THREADS: usize = 2;

fn find_dicts(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = match std::fs::read_dir(dir) {
        Ok(r) => r.filter_map(|e| e.ok()).collect(),
        Err(_) => return,
    };
    entries.sort_by_key(|e| e.file_name());
    for e in entries {
        let p = e.path();
        let ft = match e.file_type() {
            Ok(t) => t,
            Err(_) => continue,
        };
        if ft.is_dir() {
            find_dicts(&p, out);
        } else if e.file_name().to_string_lossy().contains("blockMeshDict") {
            out.push(p);
        }
    }
}

fn skipped() -> BTreeMap<String, String> {
    let text = include_str!("fixtures/block_mesh_skipped.txt");
    let mut m = BTreeMap::new();
    for l in text.lines() {
        let l = l.trim();
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        let (path, reason) = l.split_once('\t').unwrap_or((l, "unspecified"));
        m.insert(path.trim().to_string(), reason.trim().to_string());
    }
    m
}

enum Outcome {
    Identical,
    Skipped(String),
    Failed(String),
}

fn ours(case: &Path, rel: &Path) -> Result<rarefoam::foam::mesh_io::PolyMesh, String> {
    let d = Dict::read(&case.join(rel)).map_err(|e| e.to_string())?;
    generate_with(&d, &GenerateOptions { precision: 17 }).map_err(|e| e.to_string())
}

/// helmholtzResonance's Allrun links one of two block/boundary sets into place
/// (`blockMeshDict.caseBlocks`, `blockMeshDict.caseBoundary`) and meshes each.
fn helmholtz_variant(case: &Path, variant: &str) -> Result<(), String> {
    let sys = case.join("system");
    for part in ["Blocks", "Boundary"] {
        let src = sys.join(format!("blockMeshDict.{variant}{part}"));
        let dst = sys.join(format!("blockMeshDict.case{part}"));
        std::fs::copy(&src, &dst).map_err(|e| format!("{}: {e}", src.display()))?;
    }
    Ok(())
}

/// Run Debian's blockMesh and ours on a prepared case and compare.
fn compare_with_debian(case: &Path, rel: &Path) -> Outcome {
    if let Err(e) = run_debian(case, rel) {
        return Outcome::Failed(format!("Debian's blockMesh failed: {e}"));
    }
    let deb = match read_ascii_mesh(&case.join("constant/polyMesh")) {
        Ok(m) => m,
        Err(e) => return Outcome::Failed(format!("cannot read Debian's mesh: {e}")),
    };
    match std::panic::catch_unwind(|| ours(case, rel)) {
        Ok(Ok(m)) => match compare(&m, &deb, TOL) {
            Ok(()) => Outcome::Identical,
            Err(e) => Outcome::Failed(format!("differs: {e}")),
        },
        Ok(Err(e)) => Outcome::Failed(format!("rarefoam failed: {e}")),
        Err(_) => Outcome::Failed("rarefoam panicked".into()),
    }
}

fn one(dict: &Path, rel_name: &str, skip: Option<&String>, work: &Path) -> Outcome {
    let case = work.join(rel_name.replace('/', "_"));
    let rel = match prepare_case(dict, &case) {
        Ok(r) => r,
        Err(e) => return Outcome::Failed(format!("cannot prepare the case: {e}")),
    };
    // m4 templates: preprocess them as the tutorials' Allrun scripts do (`m4 file.m4 >
    // system/blockMeshDict`), when m4 is installed
    let rel = if rel.extension().is_some_and(|e| e == "m4") {
        if !Path::new("/usr/bin/m4").exists() {
            return Outcome::Skipped("needs m4 preprocessing (m4 not installed)".into());
        }
        let out = std::process::Command::new("/usr/bin/m4")
            .arg(&rel)
            .current_dir(&case)
            .output();
        match out {
            Ok(o) if o.status.success() => {
                let target = PathBuf::from("system/blockMeshDict");
                if let Err(e) = std::fs::write(case.join(&target), &o.stdout) {
                    return Outcome::Failed(format!("cannot write the m4 output: {e}"));
                }
                target
            }
            Ok(o) => {
                return Outcome::Failed(format!(
                    "m4 failed: {}",
                    String::from_utf8_lossy(&o.stderr)
                ))
            }
            Err(e) => return Outcome::Failed(format!("cannot run m4: {e}")),
        }
    } else {
        rel
    };
    let helmholtz = rel_name.ends_with("helmholtzResonance/system/blockMeshDict.gz");
    if helmholtz {
        if let Err(e) = helmholtz_variant(&case, "resolved") {
            return Outcome::Failed(e);
        }
    }
    let large = std::env::var_os("BLOCKMESH_LARGE").is_some();
    let skip = skip.filter(|r| !(large && r.starts_with("too large for CI")));
    let out = match skip {
        Some(reason) if reason.starts_with("too large for CI") => Outcome::Skipped(reason.clone()),
        Some(reason) => {
            // we do not mesh it: check that we still refuse it (cleanly, no panic)
            match std::panic::catch_unwind(|| ours(&case, &rel)) {
                Ok(Err(_)) => Outcome::Skipped(reason.clone()),
                Ok(Ok(_)) => Outcome::Failed(format!(
                    "listed as skipped ({reason}) but rarefoam meshes it now: remove it from tests/fixtures/block_mesh_skipped.txt"
                )),
                Err(_) => Outcome::Failed("rarefoam panicked".into()),
            }
        }
        None => {
            // helmholtzResonance: its Allrun links one of two block/boundary sets into place
            // (`blockMeshDict.caseBlocks`, `blockMeshDict.caseBoundary`) and meshes each
            if helmholtz {
                let mut out = Outcome::Identical;
                for variant in ["resolved", "modelled"] {
                    if let Err(e) = helmholtz_variant(&case, variant) {
                        return Outcome::Failed(e);
                    }
                    let _ = std::fs::remove_dir_all(case.join("constant/polyMesh"));
                    if let Outcome::Failed(e) = compare_with_debian(&case, &rel) {
                        out = Outcome::Failed(format!("{variant}: {e}"));
                        break;
                    }
                }
                out
            } else {
                compare_with_debian(&case, &rel)
            }
        }
    };
    let _ = std::fs::remove_dir_all(&case);
    out
}

#[test]
fn all_tutorial_block_mesh_dicts_identical_to_debian() {
    if !debian_available() {
        return;
    }
    let t0 = Instant::now();
    let mut dicts = Vec::new();
    find_dicts(Path::new(EXAMPLES), &mut dicts);
    let skip = skipped();
    let filter = std::env::var("BLOCKMESH_FILTER").ok();
    let names: Vec<String> = dicts
        .iter()
        .map(|d| {
            d.strip_prefix(EXAMPLES)
                .unwrap()
                .to_string_lossy()
                .trim_start_matches('/')
                .to_string()
        })
        .collect();
    for s in skip.keys() {
        assert!(
            names.contains(s),
            "skip list names {s}, which is not in openfoam-examples"
        );
    }
    let work = tempfile::tempdir().unwrap();
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<(usize, Outcome)>> = Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..THREADS {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::SeqCst);
                if i >= dicts.len() {
                    break;
                }
                if let Some(f) = &filter {
                    if !names[i].contains(f.as_str()) {
                        continue;
                    }
                }
                let o = one(&dicts[i], &names[i], skip.get(&names[i]), work.path());
                results.lock().unwrap().push((i, o));
            });
        }
    });
    let mut results = results.into_inner().unwrap();
    results.sort_by_key(|r| r.0);
    let mut identical = 0;
    let mut by_reason: BTreeMap<String, usize> = BTreeMap::new();
    let mut failures = Vec::new();
    for (i, o) in &results {
        match o {
            Outcome::Identical => identical += 1,
            Outcome::Skipped(r) => {
                let key = r.split(" (").next().unwrap_or(r).to_string();
                *by_reason.entry(key).or_default() += 1;
            }
            Outcome::Failed(e) => failures.push(format!("{}: {e}", names[*i])),
        }
    }
    let n_skipped: usize = by_reason.values().sum();
    println!(
        "blockMesh vs Debian: {} dictionaries, {} compared, {} identical, {} skipped, {} failed ({:.1} s)",
        results.len(),
        results.len() - n_skipped,
        identical,
        n_skipped,
        failures.len(),
        t0.elapsed().as_secs_f64()
    );
    for (r, n) in &by_reason {
        println!("  skipped {n:3}: {r}");
    }
    for f in &failures {
        println!("FAIL {f}");
    }
    assert!(
        failures.is_empty(),
        "{} dictionaries failed (see above)",
        failures.len()
    );
}
