//! The configuration layer's rule for the engines (gas, cloud, coupling, mesh, scene): every
//! case dictionary is parsed once in src/config/ into typed values, so an engine never sees a
//! `foam::dict::Dict`. This test reads the source of the engine folders in [`SCANNED`] and fails
//! for a file that names the dictionary type, except the readers of the engine's own restart
//! state listed in [`ALLOWED`] (files rarefoam itself writes).
//!
//! To hold another engine to the rule, add its folder to `SCANNED` (and its restart readers, by
//! path, to `ALLOWED`).

#[path = "common/source.rs"]
mod source;
use source::{root, rust_files};
use std::fs;
use std::path::Path;

/// The engine folders scanned, from the crate root.
const SCANNED: &[&str] = &[
    "src/dsmc",
    "src/solid",
    "src/coupling",
    "src/mesh",
    "src/particles",
    "src/scene",
    "src/function_objects",
];

/// Files of the scanned folders that may read a dictionary, each with the reason.
const ALLOWED: &[(&str, &str)] = &[
    (
        "src/dsmc/io.rs",
        "the gas's restart state: the cloudProperties rarefoam writes (particle count)",
    ),
    (
        "src/solid/io.rs",
        "the cloud's restart state: the uniform/ files rarefoam writes",
    ),
];

/// Whether a line of code names the dictionary module or type: the word `Dict`, or the module
/// path `dict::` (`foam::dict::..`, `foam::{dict::..}`).
fn names_dict(code: &str) -> bool {
    let is_ident = |c: char| c.is_alphanumeric() || c == '_';
    let mut rest = code;
    while let Some(start) = rest.find(|c: char| is_ident(c)) {
        let tail = &rest[start..];
        let end = tail.find(|c: char| !is_ident(c)).unwrap_or(tail.len());
        let (word, after) = tail.split_at(end);
        if word == "Dict" || (word == "dict" && after.starts_with("::")) {
            return true;
        }
        rest = after;
    }
    false
}

/// The 1-based lines of `text` that name the dictionary (the text after `//` is skipped).
fn dict_lines(text: &str) -> Vec<usize> {
    text.lines()
        .enumerate()
        .filter(|(_, l)| names_dict(l.split("//").next().unwrap_or("")))
        .map(|(i, _)| i + 1)
        .collect()
}

/// `path:line` of every use of the dictionary type in the scanned folders outside `ALLOWED`.
fn violations(root: &Path) -> Vec<String> {
    let mut bad = Vec::new();
    for dir in SCANNED {
        let mut files = Vec::new();
        rust_files(&root.join(dir), &mut files);
        files.sort();
        for f in files {
            let rel = f
                .strip_prefix(root)
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/");
            if ALLOWED.iter().any(|(p, _)| *p == rel) {
                continue;
            }
            let text = fs::read_to_string(&f).unwrap();
            bad.extend(dict_lines(&text).into_iter().map(|l| format!("{rel}:{l}")));
        }
    }
    bad
}

#[test]
fn the_engines_never_see_a_dictionary() {
    let bad = violations(&root());
    assert!(
        bad.is_empty(),
        "an engine reads a dictionary: parse it in src/config/ into typed values and hand the \
         engine those (or, for a restart file rarefoam writes, list the reader in ALLOWED): \
         {bad:#?}"
    );
}

#[test]
fn the_allowed_readers_exist() {
    // A stale entry would silently allow a new file of the same name.
    for (p, _) in ALLOWED {
        assert!(
            root().join(p).is_file(),
            "ALLOWED lists {p}, which does not exist"
        );
    }
}

#[test]
fn the_scan_finds_a_dictionary() {
    assert_eq!(
        dict_lines("use crate::foam::dict::Dict;\nfn f(d: &Dict) {}\n"),
        vec![1, 2]
    );
    assert_eq!(dict_lines("let d = Dict::read(&p)?;\n"), vec![1]);
    assert_eq!(
        dict_lines("use crate::foam::{dict::EntryKind, x};\n"),
        vec![1]
    );
    // Other names that contain the word, and comments, are not uses.
    assert!(dict_lines(
        "// a foam::dict::Dict in a comment\nlet i = InitialiseDict::read(c)?;\nlet dict = 1;\n"
    )
    .is_empty());
}
