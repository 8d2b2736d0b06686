//! docs/keywords.md is the keyword reference generated from the configuration types
//! (`rarefoam::config::keywords_markdown`): this test fails when the file is stale. Run it with
//! `RAREFOAM_WRITE_KEYWORDS=1` to rewrite the file.
//!
//! It also holds the configuration layer to its rules, by reading the source:
//! - the readers in src/config/ read values only through their `Key`s (no keyword string handed
//!   to a dictionary lookup outside src/config/key.rs), so every keyword is in the reference;
//! - every `Key` declared is listed in a section (documented).
//!
//! That the engines never see a dictionary is tests/config_layer.rs.

#[path = "common/source.rs"]
mod source;
use source::{root, rust_files};
use std::fs;

#[test]
fn keywords_md_is_the_generated_reference() {
    let want = rarefoam::config::keywords_markdown();
    let path = root().join("docs/keywords.md");
    if std::env::var_os("RAREFOAM_WRITE_KEYWORDS").is_some() {
        fs::write(&path, &want).unwrap();
    }
    let have = fs::read_to_string(&path).unwrap_or_default();
    assert!(
        have == want,
        "docs/keywords.md is stale: run `RAREFOAM_WRITE_KEYWORDS=1 cargo test --release --test \
         keywords_doc` (or `rarefoam keywords > docs/keywords.md`)"
    );
}

/// `(file, line)` of every dictionary lookup by a literal keyword in `text`.
fn literal_lookups(text: &str) -> Vec<usize> {
    const CALLS: [&str; 12] = [
        ".lookup(\"",
        ".lookup_opt(\"",
        ".lookup_positive(\"",
        ".lookup_non_negative(\"",
        ".lookup_closed(\"",
        ".lookup_open(\"",
        ".lookup_checked(\"",
        ".lookup_choice(\"",
        ".sub_dict(\"",
        ".opt_sub_dict(\"",
        ".contains(\"",
        ".value(\"",
    ];
    let mut lines = Vec::new();
    let mut in_tests = false;
    for (i, l) in text.lines().enumerate() {
        if l.trim_start().starts_with("#[cfg(test)]") {
            in_tests = true;
        }
        if !in_tests && CALLS.iter().any(|c| l.contains(c)) {
            lines.push(i + 1);
        }
    }
    lines
}

#[test]
fn the_config_readers_read_through_their_keys() {
    let mut files = Vec::new();
    rust_files(&root().join("src/config"), &mut files);
    let mut bad = Vec::new();
    for f in &files {
        if f.ends_with("key.rs") {
            continue;
        }
        let text = fs::read_to_string(f).unwrap();
        for l in literal_lookups(&text) {
            bad.push(format!("{}:{l}", f.display()));
        }
        // Every `pub const NAME: Key` is listed somewhere else in its file (a section).
        for l in text.lines() {
            let Some(rest) = l.trim_start().strip_prefix("pub const ") else {
                continue;
            };
            let Some((name, ty)) = rest.split_once(':') else {
                continue;
            };
            if ty.trim_start().starts_with("Key ") || ty.trim_start().starts_with("Key=") {
                let uses = text.matches(name).count();
                if uses < 2 {
                    bad.push(format!("{}: key {name} is in no section", f.display()));
                }
            }
        }
    }
    assert!(
        bad.is_empty(),
        "read these through a Key of the section: {bad:#?}"
    );
}

#[test]
fn the_literal_lookup_scan_finds_a_lookup() {
    // The check above can fail: a reader that looks a keyword up by its string is found.
    assert_eq!(literal_lookups("let x = d.lookup(\"pSolid\")?;\n"), vec![1]);
    assert!(literal_lookups("let x = P_SOLID.number(d)?;\n").is_empty());
}
