//! The solid engine and the coupling see the cloud's configuration only as typed values
//! (`rarefoam::config::cloud`): no file of src/solid or src/coupling names the dictionary type,
//! except the readers of the state files the solid engine writes itself (its restart).

use std::fs;
use std::path::{Path, PathBuf};

/// The restart readers: `uniform/solidState`, `uniform/mppicState` and the lagrangian cloud of a
/// start time (files rarefoam writes; not configuration).
const RESTART_READERS: &[&str] = &["src/solid/io.rs"];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The lines (from 1) of `text` that name the dictionary type: `foam::dict`, `Dict::`, `&Dict`,
/// `: Dict` or `Dict` in a `use crate::foam::{...}` group; comments and `#[cfg(test)]` code
/// excluded.
fn dict_lines(text: &str) -> Vec<usize> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let t = line.trim_start();
        if t.starts_with("#[cfg(test)]") {
            break;
        }
        let code = t.split("//").next().unwrap_or("");
        let words = code.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'));
        let in_foam_group = code.contains("foam::{") && words.clone().any(|w| w == "Dict");
        let named = ["foam::dict", "Dict::", "&Dict", ": Dict", "foam::Dict"]
            .iter()
            .any(|p| code.contains(p));
        if named || in_foam_group {
            out.push(i + 1);
        }
    }
    out
}

#[test]
fn the_solid_engine_and_the_coupling_read_no_dictionary() {
    let mut files = Vec::new();
    for dir in ["src/solid", "src/coupling"] {
        rust_files(&root().join(dir), &mut files);
    }
    assert!(files.len() > 10, "the scan found the engine's files");
    let mut bad = Vec::new();
    for f in &files {
        let rel = f
            .strip_prefix(root())
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        if RESTART_READERS.contains(&rel.as_str()) {
            continue;
        }
        for l in dict_lines(&fs::read_to_string(f).unwrap()) {
            bad.push(format!("{rel}:{l}"));
        }
    }
    assert!(
        bad.is_empty(),
        "these read a dictionary: parse the keywords in src/config/cloud/ and pass the typed \
         values (only the restart readers {RESTART_READERS:?} may): {bad:#?}"
    );
}

#[test]
fn the_restart_readers_are_still_there() {
    // A reader listed here that no longer reads a dictionary should leave the list.
    for f in RESTART_READERS {
        let text = fs::read_to_string(root().join(f)).unwrap();
        assert!(!dict_lines(&text).is_empty(), "{f} reads no dictionary");
    }
}

#[test]
fn the_scan_finds_a_dictionary() {
    // The check above can fail: each way of naming the type is found, comments are not.
    for src in [
        "use crate::foam::dict::Dict;\n",
        "use crate::foam::{Dict, FoamError};\n",
        "fn f(d: &Dict) {}\n",
        "let d = Dict::read(&p)?;\n",
        "let d: Dict = x;\n",
    ] {
        assert_eq!(dict_lines(src), vec![1], "{src}");
    }
    assert!(
        dict_lines("// reads a Dict::read\nuse crate::foam::{Result, FoamError};\n").is_empty()
    );
    assert!(dict_lines("#[cfg(test)]\nuse crate::foam::dict::Dict;\n").is_empty());
}
