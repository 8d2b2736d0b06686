//! Cross-check of the parser and `rarefoam foamDictionary` against Debian's OpenFOAM v1912
//! `/usr/bin/foamDictionary`, over the dictionaries of the tutorials in
//! /usr/share/doc/openfoam-examples/examples/*/*/*/{system,constant} (and the initial fields 0*/ of
//! the discreteMethods and lagrangian tutorials).
//!
//! For each dictionary file: Debian's `foamDictionary -expand FILE` (in a copy of the case, with the
//! `.gz` files gunzipped) is parsed with our parser and compared, as trees (keywords, order, values,
//! numbers to 6 significant digits), with our parse of the original file (read through `.gz`). Then
//! `-keywords` is compared textually, and `-entry K -value` for up to two entries per file (a
//! top-level one and a nested one). Files Debian's tool fails on, or that use directives we refuse
//! (#calc, #codeStream, #eval), are skipped and listed with the reason.
//!
//! In CI (`CI` set) a missing /usr/bin/foamDictionary fails the test; elsewhere it is skipped.

#[path = "common/parser.rs"]
mod parser_common;

use parser_common::{canon_dict, cmp_dicts};
use rarefoam::apps::foam_dictionary::{render, Options};
use rarefoam::foam::{Dict, EntryKind};
use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

const EXAMPLES: &str = "/usr/share/doc/openfoam-examples/examples";
const FOAM_DICTIONARY: &str = "/usr/bin/foamDictionary";
/// Directories that hold data, not dictionaries.
const DATA_DIRS: &[&str] = &[
    "polyMesh",
    "triSurface",
    "geometry",
    "extendedFeatureEdgeMesh",
    "boundaryData",
    "surfaces",
];
const MAX_BYTES: u64 = 1 << 20;

fn have_debian() -> bool {
    if Path::new(FOAM_DICTIONARY).exists() && Path::new(EXAMPLES).is_dir() {
        return true;
    }
    if std::env::var_os("CI").is_some() {
        panic!(
            "CI is set but Debian's OpenFOAM ({FOAM_DICTIONARY}) or its tutorials ({EXAMPLES}) \
             are missing: install openfoam and openfoam-examples"
        );
    }
    println!("SKIPPED: {FOAM_DICTIONARY} not found (install Debian's openfoam to run this test)");
    false
}

fn read_maybe_gz(p: &Path) -> Option<Vec<u8>> {
    let raw = std::fs::read(p).ok()?;
    if p.extension().is_some_and(|e| e == "gz") {
        let mut out = Vec::new();
        flate2::read::MultiGzDecoder::new(&raw[..])
            .read_to_end(&mut out)
            .ok()?;
        Some(out)
    } else {
        Some(raw)
    }
}

fn is_dictionary(bytes: &[u8]) -> bool {
    let head = &bytes[..bytes.len().min(4096)];
    head.windows(8).any(|w| w == b"FoamFile")
}

/// All regular files under `dir`, except data directories.
fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return;
    };
    let mut items: Vec<_> = rd.flatten().map(|e| e.path()).collect();
    items.sort();
    for p in items {
        let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if p.is_dir() {
            if !DATA_DIRS.contains(&name) {
                walk(&p, out);
            }
        } else if p.is_file() && p.metadata().map(|m| m.len() <= MAX_BYTES).unwrap_or(false) {
            out.push(p);
        }
    }
}

/// A copy of the case's dictionaries (system, constant, 0*) with `.gz` files gunzipped.
fn copy_case(case: &Path, to: &Path) {
    let mut files = Vec::new();
    for sub in std::fs::read_dir(case).into_iter().flatten().flatten() {
        let name = sub.file_name().to_string_lossy().into_owned();
        if sub.path().is_dir() && (name == "system" || name == "constant" || name.starts_with('0'))
        {
            walk(&sub.path(), &mut files);
        }
    }
    for f in files {
        let rel = f.strip_prefix(case).expect("under the case");
        let mut dest = to.join(rel);
        if dest.extension().is_some_and(|e| e == "gz") {
            dest.set_extension("");
        }
        if let Some(bytes) = read_maybe_gz(&f) {
            std::fs::create_dir_all(dest.parent().expect("parent")).expect("mkdir");
            std::fs::write(&dest, bytes).expect("write copy");
        }
    }
}

struct Job {
    /// The original file (possibly .gz).
    orig: PathBuf,
    /// The case copy and the file's path relative to it (without .gz).
    copy: PathBuf,
    rel: PathBuf,
}

enum Outcome {
    Pass {
        entries: usize,
        exact: usize,
        same_text: bool,
    },
    Skip(String),
    Fail(String),
}

fn debian(copy: &Path, args: &[&str]) -> Result<String, String> {
    let out = Command::new(FOAM_DICTIONARY)
        .args(args)
        .current_dir(copy)
        .env("PWD", copy)
        .env("WM_PROJECT_DIR", "/usr/share/openfoam")
        .output()
        .map_err(|e| format!("cannot run {FOAM_DICTIONARY}: {e}"))?;
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr);
    if !out.status.success() || stdout.contains("FOAM FATAL") || stderr.contains("FOAM FATAL") {
        let all = format!("{stdout}\n{stderr}");
        let why = all
            .lines()
            .skip_while(|l| !l.contains("FOAM FATAL"))
            .nth(1)
            .unwrap_or("non-zero exit")
            .trim()
            .to_string();
        return Err(why);
    }
    Ok(stdout)
}

fn plain_word(k: &str) -> bool {
    !k.is_empty() && k.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
}

fn check(job: &Job) -> Outcome {
    let rel = job.rel.to_str().expect("utf-8 path");
    let ours = match Dict::read(&job.orig) {
        Ok(d) => Some(d),
        Err(e) => {
            let m = e.to_string();
            for d in ["#calc", "#codeStream", "#eval"] {
                if m.contains(d) {
                    return Outcome::Skip(format!("uses {d} (refused by our parser)"));
                }
            }
            // Debian may fail on it too: then it is a skip.
            match debian(&job.copy, &["-expand", rel]) {
                Err(why) => return Outcome::Skip(format!("Debian's foamDictionary fails: {why}")),
                Ok(_) => {
                    return Outcome::Fail(format!("our parser fails, Debian's does not:\n{m}"))
                }
            }
        }
    };
    let ours = ours.expect("parsed");
    let text = match debian(&job.copy, &["-expand", rel]) {
        Ok(t) => t,
        Err(why) => return Outcome::Skip(format!("Debian's foamDictionary fails: {why}")),
    };
    let theirs = match Dict::parse_str(&text, Path::new(&format!("<debian>/{rel}"))) {
        Ok(d) => d,
        Err(e) => return Outcome::Fail(format!("cannot parse Debian's -expand output:\n{e}")),
    };
    if let Err(m) = cmp_dicts(&canon_dict(&ours), &canon_dict(&theirs), "") {
        return Outcome::Fail(format!("expanded trees differ: {m}"));
    }
    // The whole printed text (the banner's file name is the path given on the command line).
    let our_text = render(&ours, &job.rel, &Options::default()).unwrap_or_default();
    let same_text = our_text == text;
    if !same_text && std::env::var_os("SHOW_TEXT_DIFF").is_some() {
        let d = our_text
            .lines()
            .zip(text.lines())
            .enumerate()
            .find(|(_, (a, b))| a != b);
        println!("TEXT {}: {d:?}", job.orig.display());
    }
    // -keywords, textually.
    let kw = Options {
        keywords: true,
        ..Default::default()
    };
    let our_kw = render(&ours, &job.rel, &kw).unwrap_or_else(|e| e.to_string());
    match debian(&job.copy, &["-keywords", rel]) {
        Ok(t) if t == our_kw => {}
        Ok(t) => return Outcome::Fail(format!("-keywords differ:\nours:\n{our_kw}debian:\n{t}")),
        Err(why) => return Outcome::Fail(format!("Debian's -keywords fails: {why}")),
    }
    // -entry K -value for a top-level and a nested primitive entry.
    let mut samples = Vec::new();
    if let Some(e) = ours.entries.iter().find(|e| {
        e.key != "FoamFile" && plain_word(&e.key) && matches!(e.kind, EntryKind::Value(_))
    }) {
        samples.push(e.key.clone());
    }
    'outer: for e in &ours.entries {
        if let (EntryKind::Dict(sub), true) = (&e.kind, e.key != "FoamFile" && plain_word(&e.key)) {
            for s in &sub.entries {
                if plain_word(&s.key) && matches!(s.kind, EntryKind::Value(_)) {
                    samples.push(format!("{}/{}", e.key, s.key));
                    break 'outer;
                }
            }
        }
    }
    let mut exact = 0;
    for key in &samples {
        let opts = Options {
            entry: Some(key.clone()),
            value: true,
            keywords: false,
        };
        let mine = match render(&ours, &job.rel, &opts) {
            Ok(s) => s,
            Err(e) => return Outcome::Fail(format!("-entry {key} -value: {e}")),
        };
        match debian(&job.copy, &["-entry", key, "-value", rel]) {
            Ok(t) if t == mine => exact += 1,
            Ok(t) => {
                // Not the same text: the same values? (Debian keeps a list's count prefix and
                // each number's int/float kind as written; we store `N (...)` as one list.)
                let a = Dict::parse_str(&format!("x {mine};"), Path::new("ours"));
                let b = Dict::parse_str(&format!("x {t};"), Path::new("debian"));
                let same = match (a, b) {
                    (Ok(a), Ok(b)) => cmp_dicts(&canon_dict(&a), &canon_dict(&b), "").is_ok(),
                    _ => false,
                };
                if !same {
                    return Outcome::Fail(format!(
                        "-entry {key} -value differs:\nours:   {mine:?}\ndebian: {t:?}"
                    ));
                }
            }
            Err(why) => return Outcome::Fail(format!("Debian's -entry {key} fails: {why}")),
        }
    }
    Outcome::Pass {
        entries: samples.len(),
        exact,
        same_text,
    }
}

#[test]
fn tutorial_dictionaries_match_debian_foam_dictionary() {
    if !have_debian() {
        return;
    }
    let t0 = std::time::Instant::now();
    let tmp = tempfile::tempdir().expect("temp dir");
    // Cases: examples/*/*/*/ with a system or constant directory.
    let mut cases = Vec::new();
    for a in std::fs::read_dir(EXAMPLES).expect("examples").flatten() {
        for b in std::fs::read_dir(a.path()).into_iter().flatten().flatten() {
            for c in std::fs::read_dir(b.path()).into_iter().flatten().flatten() {
                let p = c.path();
                if p.join("system").is_dir() || p.join("constant").is_dir() {
                    cases.push(p);
                }
            }
        }
    }
    cases.sort();
    let mut jobs = Vec::new();
    for (i, case) in cases.iter().enumerate() {
        let mut files = Vec::new();
        walk(&case.join("system"), &mut files);
        walk(&case.join("constant"), &mut files);
        // The initial fields too, for the families this project reads (DSMC, Lagrangian/MPPIC).
        let rel = case.strip_prefix(EXAMPLES).unwrap_or(case);
        if rel.starts_with("discreteMethods") || rel.starts_with("lagrangian") {
            for t in std::fs::read_dir(case).into_iter().flatten().flatten() {
                if t.file_name().to_string_lossy().starts_with('0') && t.path().is_dir() {
                    walk(&t.path(), &mut files);
                }
            }
        }
        let dicts: Vec<PathBuf> = files
            .into_iter()
            .filter(|f| read_maybe_gz(f).is_some_and(|b| is_dictionary(&b)))
            .collect();
        if dicts.is_empty() {
            continue;
        }
        let copy = tmp.path().join(format!("case{i}"));
        copy_case(case, &copy);
        for f in dicts {
            let mut rel = f.strip_prefix(case).expect("under case").to_path_buf();
            if rel.extension().is_some_and(|e| e == "gz") {
                rel.set_extension("");
            }
            jobs.push(Job {
                orig: f,
                copy: copy.clone(),
                rel,
            });
        }
    }
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<(usize, Outcome)>> = Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                if i >= jobs.len() {
                    break;
                }
                let o = check(&jobs[i]);
                results.lock().expect("lock").push((i, o));
            });
        }
    });
    let mut results = results.into_inner().expect("results");
    results.sort_by_key(|r| r.0);
    let (mut pass, mut entries, mut exact_values, mut same_texts) = (0, 0, 0, 0);
    let mut skips: BTreeMap<String, Vec<String>> = BTreeMap::new();
    let mut fails = Vec::new();
    for (i, o) in &results {
        let name = jobs[*i]
            .orig
            .strip_prefix(EXAMPLES)
            .unwrap_or(&jobs[*i].orig)
            .display()
            .to_string();
        match o {
            Outcome::Pass {
                entries: n,
                exact: x,
                same_text: t,
            } => {
                pass += 1;
                same_texts += usize::from(*t);
                entries += n;
                exact_values += x;
            }
            Outcome::Skip(why) => skips.entry(why.clone()).or_default().push(name),
            Outcome::Fail(m) => fails.push(format!("{name}: {m}")),
        }
    }
    let nskip: usize = skips.values().map(Vec::len).sum();
    println!("skipped {nskip} files:");
    for (why, files) in &skips {
        println!("  {} x {why}", files.len());
        for f in files.iter().take(3) {
            println!("      {f}");
        }
    }
    for f in &fails {
        println!("FAIL {f}\n");
    }
    println!(
        "{} dictionary files in {} cases: {pass} pass ({same_texts} with the whole output \
         identical to Debian's; {entries} -entry -value checks, \
         {exact_values} textually identical, the others equal as values), {nskip} skipped, {} \
         fail; {:.1} s",
        jobs.len(),
        cases.len(),
        fails.len(),
        t0.elapsed().as_secs_f64()
    );
    assert!(
        fails.is_empty(),
        "{} files differ from Debian's foamDictionary",
        fails.len()
    );
    assert!(pass >= 300, "only {pass} files compared");
}

/// OpenFOAM's own parser tests (examples/IO/dictionary): the `fatal-*` files must be rejected by
/// both parsers, the `good-*` ones accepted and equal (the `#if` conditions that need `#eval` or
/// `#calc` excepted: those must be refused with a clear error); `missed-ending3` (a
/// stray `{}` OpenFOAM lets through) is an error for us.
#[test]
fn openfoam_io_dictionary_parser_tests() {
    if !have_debian() {
        return;
    }
    let dir = Path::new(EXAMPLES).join("IO/dictionary");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .expect("IO/dictionary")
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".dict"))
        .collect();
    names.sort();
    assert!(names.len() >= 15, "{names:?}");
    let mut checked = 0;
    for n in &names {
        let ours = Dict::read(&dir.join(n));
        let theirs = debian(&dir, &["-expand", n]);
        if n.starts_with("fatal") {
            let e = ours.expect_err(n).to_string();
            assert!(e.starts_with(&format!("{}/{n}:", dir.display())), "{e}");
            assert!(theirs.is_err(), "{n}: Debian accepts it");
        } else if n.starts_with("missed") {
            assert!(theirs.is_ok());
            let e = ours.expect_err(n).to_string();
            assert!(e.contains("unexpected '{'"), "{e}");
        } else if n.contains("-if") && ours.is_err() {
            // Conditions that need #eval/#calc.
            let e = ours.expect_err(n).to_string();
            assert!(e.contains("not supported"), "{e}");
        } else {
            let ours = ours.unwrap_or_else(|e| panic!("{n}: {e}"));
            let t = theirs.unwrap_or_else(|e| panic!("{n}: Debian fails: {e}"));
            let theirs = Dict::parse_str(&t, Path::new("debian")).unwrap();
            cmp_dicts(&canon_dict(&ours), &canon_dict(&theirs), n).unwrap();
        }
        checked += 1;
    }
    println!("{checked} IO/dictionary parser test files checked");
}
