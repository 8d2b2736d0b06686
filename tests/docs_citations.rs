//! Every citation of docs/physics.md in the tree resolves inside the repository: a cited section
//! ("physics.md 6.1", "physics.md section 4.2", "section 10 of physics.md", a range "physics.md
//! 1.1-1.3", a list "physics.md 6.1, 7.2" or "physics.md 3.2 and 8 #8") must be a numbered
//! heading of docs/physics.md, and a cited row ("physics.md 8 row 3", "physics.md 8, rows 5 and
//! 6", "physics.md section 8, rows 1-3", "physics.md 8 #8") a row of a table in that section, the
//! row number being the table's first column. A citation may continue on the next line of a
//! comment. A failure names file:line and what is missing.
use regex::Regex;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// Where citations are looked for, relative to the repository root.
const SCANNED: &[&str] = &[
    "src",
    "tests",
    "benches",
    "tools",
    "docs",
    "tutorials",
    "fuzz",
    "README.md",
];

/// One cited place: a section and, optionally, a row of its table.
#[derive(Clone, Debug, PartialEq, Eq)]
struct Ref {
    section: String,
    row: Option<u32>,
}

fn sec(section: &str) -> Ref {
    Ref {
        section: section.to_string(),
        row: None,
    }
}

fn row(section: &str, row: u32) -> Ref {
    Ref {
        section: section.to_string(),
        row: Some(row),
    }
}

fn re(cell: &'static OnceLock<Regex>, pattern: &str) -> &'static Regex {
    cell.get_or_init(|| Regex::new(pattern).unwrap())
}

/// The numbered headings of a Markdown text, each with the first-column row numbers of the tables
/// in its body (up to the next heading of the same or a higher level).
fn sections(markdown: &str) -> BTreeMap<String, BTreeSet<u32>> {
    static HEADING: OnceLock<Regex> = OnceLock::new();
    static ROW: OnceLock<Regex> = OnceLock::new();
    let heading = re(&HEADING, r"^(#{1,6})\s+(\d+(?:\.\d+)*)\.?(?:\s|$)");
    let table_row = re(&ROW, r"^\|\s*(\d+)\s*\|");
    let mut open: Vec<(usize, String)> = Vec::new();
    let mut out: BTreeMap<String, BTreeSet<u32>> = BTreeMap::new();
    for line in markdown.lines() {
        if let Some(level) = line
            .strip_prefix('#')
            .map(|_| line.len() - line.trim_start_matches('#').len())
        {
            open.retain(|(l, _)| *l < level);
            if let Some(c) = heading.captures(line) {
                let number = c[2].to_string();
                out.entry(number.clone()).or_default();
                open.push((level, number));
            }
            continue;
        }
        if let Some(c) = table_row.captures(line) {
            let k: u32 = c[1].parse().unwrap();
            for (_, number) in &open {
                out.get_mut(number).unwrap().insert(k);
            }
        }
    }
    out
}

/// The sections from `a` to `b` ("1.1" to "1.3": 1.1, 1.2, 1.3; different majors: both ends).
fn section_range(a: &str, b: &str) -> Vec<String> {
    let split = |s: &str| -> (String, Option<u32>) {
        match s.split_once('.') {
            Some((major, minor)) => (major.to_string(), minor.parse().ok()),
            None => (String::new(), s.parse().ok()),
        }
    };
    match (split(a), split(b)) {
        ((ma, Some(x)), (mb, Some(y))) if ma == mb && x <= y => (x..=y)
            .map(|k| {
                if ma.is_empty() {
                    k.to_string()
                } else {
                    format!("{ma}.{k}")
                }
            })
            .collect(),
        _ => vec![a.to_string(), b.to_string()],
    }
}

/// The row numbers of "1-3", "5 and 6", "1, 2 and 4".
fn row_list(text: &str) -> Vec<u32> {
    let numbers: Vec<u32> = text
        .split(|c: char| !c.is_ascii_digit())
        .filter(|s| !s.is_empty())
        .map(|s| s.parse().unwrap())
        .collect();
    if text.contains('-') && numbers.len() == 2 && numbers[0] <= numbers[1] {
        (numbers[0]..=numbers[1]).collect()
    } else {
        numbers
    }
}

/// The references of the text that follows one "physics.md" (empty when it is not followed by a
/// section number: "physics.md's", "physics.md:", "physics.md quotes ...").
fn parse_after(tail: &str) -> Vec<Ref> {
    static START: OnceLock<Regex> = OnceLock::new();
    static SEC: OnceLock<Regex> = OnceLock::new();
    static ROWS: OnceLock<Regex> = OnceLock::new();
    static HASH: OnceLock<Regex> = OnceLock::new();
    static SEP: OnceLock<Regex> = OnceLock::new();
    let start = re(&START, r"^\s+(?:[Ss]ection\s+)?");
    let section = re(&SEC, r"^(\d+(?:\.\d+)?)(?:-(\d+(?:\.\d+)?))?");
    let rows = re(
        &ROWS,
        r"^,?\s+rows?\s+(\d+(?:\s*-\s*\d+|(?:\s*,\s*\d+|\s+and\s+\d+)*))",
    );
    let hash = re(&HASH, r"^\s*#(\d+)");
    let sep = re(&SEP, r"^(?:\s*,\s*(?:and\s+)?|\s+and\s+)(?:[Ss]ection\s+)?");
    let mut refs = Vec::new();
    let Some(m) = start.find(tail) else {
        return refs;
    };
    let mut rest = &tail[m.end()..];
    while let Some(c) = section.captures(rest) {
        let end = c.get(0).unwrap().end();
        if rest[end..].starts_with(|ch: char| ch.is_ascii_alphanumeric()) {
            break;
        }
        let names = match c.get(2) {
            Some(b) => section_range(&c[1], b.as_str()),
            None => vec![c[1].to_string()],
        };
        rest = &rest[end..];
        let cited_rows = if let Some(r) = rows.captures(rest).or_else(|| hash.captures(rest)) {
            rest = &rest[r.get(0).unwrap().end()..];
            row_list(&r[1])
        } else {
            Vec::new()
        };
        for name in &names {
            if cited_rows.is_empty() {
                refs.push(sec(name));
            }
            refs.extend(cited_rows.iter().map(|&k| row(name, k)));
        }
        match sep.find(rest) {
            Some(s) if rest[s.end()..].starts_with(|ch: char| ch.is_ascii_digit()) => {
                rest = &rest[s.end()..]
            }
            _ => break,
        }
    }
    refs
}

/// A following line as the continuation of a citation: without its comment marker.
fn continuation(line: &str) -> &str {
    let t = line.trim_start();
    for marker in ["//!", "///", "//", "# "] {
        if let Some(r) = t.strip_prefix(marker) {
            return r.trim_start();
        }
    }
    t
}

/// Every reference in a text, with its 1-based line number.
fn citations(text: &str) -> Vec<(usize, Ref)> {
    static REVERSE: OnceLock<Regex> = OnceLock::new();
    let reverse = re(
        &REVERSE,
        r"(?i)section\s+(\d+(?:\.\d+)?)\s+of\s+(?:\S*/)?physics\.md",
    );
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        for m in line.match_indices("physics.md") {
            let mut tail = line[m.0 + m.1.len()..].trim_end_matches('\\').to_string();
            for next in lines.iter().skip(i + 1).take(2) {
                tail.push(' ');
                tail.push_str(continuation(next).trim_end_matches('\\'));
            }
            out.extend(parse_after(&tail).into_iter().map(|r| (i + 1, r)));
        }
        for c in reverse.captures_iter(line) {
            out.push((i + 1, sec(&c[1])));
        }
    }
    out
}

/// The unresolved citations of one file's text, as "file:line: ..." messages.
fn check(file: &str, text: &str, known: &BTreeMap<String, BTreeSet<u32>>) -> Vec<String> {
    let mut errors = Vec::new();
    for (line, r) in citations(text) {
        let Some(rows) = known.get(&r.section) else {
            errors.push(format!(
                "{file}:{line}: cites physics.md {}, but docs/physics.md has no heading {}",
                r.section, r.section
            ));
            continue;
        };
        if let Some(k) = r.row {
            if !rows.contains(&k) {
                errors.push(format!(
                    "{file}:{line}: cites physics.md {} row {k}, but section {} has no table row {k} (rows: {:?})",
                    r.section, r.section, rows
                ));
            }
        }
    }
    errors
}

fn files_under(path: &Path, out: &mut Vec<PathBuf>) {
    if path.is_file() {
        out.push(path.to_path_buf());
        return;
    }
    let Ok(entries) = std::fs::read_dir(path) else {
        return;
    };
    let mut entries: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    entries.sort();
    for p in entries {
        let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if name.starts_with('.') || name == "target" {
            continue;
        }
        files_under(&p, out);
    }
}

fn physics_md() -> BTreeMap<String, BTreeSet<u32>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("docs/physics.md"))
        .expect("docs/physics.md must exist: the code cites it");
    sections(&text)
}

#[test]
fn every_physics_md_citation_resolves() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let known = physics_md();
    let mut files = Vec::new();
    for s in SCANNED {
        files_under(&root.join(s), &mut files);
    }
    let (mut errors, mut count) = (Vec::new(), 0);
    for f in &files {
        let Ok(text) = std::fs::read_to_string(f) else {
            continue; // not UTF-8: no citations
        };
        let name = f.strip_prefix(root).unwrap().display().to_string();
        count += citations(&text).len();
        errors.extend(check(&name, &text, &known));
    }
    // The tree cites physics.md about a hundred times: finding far fewer means the scan is broken.
    assert!(
        count > 80,
        "only {count} citations found in {} files",
        files.len()
    );
    assert!(
        errors.is_empty(),
        "{} unresolved citations:\n{}",
        errors.len(),
        errors.join("\n")
    );
}

#[test]
fn a_citation_of_a_missing_section_fails() {
    let known = physics_md();
    // Spelt in two pieces so that this file does not cite a missing section itself.
    let text = concat!(
        "// fine: physics.md 6.1\n",
        "// see physics",
        ".md 99.9 for the rest\n"
    );
    let errors = check("fake.rs", text, &known);
    assert_eq!(errors.len(), 1, "{errors:?}");
    assert!(
        errors[0].starts_with("fake.rs:2: ") && errors[0].contains("99.9"),
        "{}",
        errors[0]
    );
    let reverse = concat!("see section 42 of ", "physics.md\n");
    assert_eq!(check("fake.md", reverse, &known).len(), 1);
}

#[test]
fn a_citation_of_a_missing_row_fails() {
    let known = physics_md();
    let text = concat!("physics", ".md 8 row 99 and physics", ".md 6.1 #1\n");
    let errors = check("fake.md", text, &known);
    assert_eq!(errors.len(), 2, "{errors:?}");
    assert!(
        errors.iter().all(|e| e.starts_with("fake.md:1: ")),
        "{errors:?}"
    );
}

#[test]
fn citation_forms() {
    let one = |text: &str| -> Vec<Ref> { citations(text).into_iter().map(|(_, r)| r).collect() };
    assert_eq!(one("(physics.md 6.1)"), vec![sec("6.1")]);
    assert_eq!(one("physics.md section 4.2, vacuum"), vec![sec("4.2")]);
    assert_eq!(
        one("physics.md 1.1-1.3)"),
        vec![sec("1.1"), sec("1.2"), sec("1.3")]
    );
    assert_eq!(one("physics.md 6.1, 7.2)"), vec![sec("6.1"), sec("7.2")]);
    assert_eq!(
        one("physics.md 3.2 and 8 #8):"),
        vec![sec("3.2"), row("8", 8)]
    );
    assert_eq!(one("physics.md 8 #8's runs"), vec![row("8", 8)]);
    assert_eq!(one("physics.md 8 row 3 quotes 1395.5 K"), vec![row("8", 3)]);
    assert_eq!(
        one("physics.md 8, rows 5 and 6)."),
        vec![row("8", 5), row("8", 6)]
    );
    assert_eq!(
        one("physics.md section 8, rows 1-3), for"),
        vec![row("8", 1), row("8", 2), row("8", 3)]
    );
    assert_eq!(one("physics.md 1.3, s = 0.1-10"), vec![sec("1.3")]);
    assert_eq!(one("physics.md 6.2: 8.41e5"), vec![sec("6.2")]);
    assert_eq!(one("the table of physics.md 1.3."), vec![sec("1.3")]);
    assert_eq!(
        one("The paper (section 10 of physics.md): 13.36 %"),
        vec![sec("10")]
    );
    // Not citations of a section.
    assert!(one("physics.md's 1395.5 K; physics.md quotes 1.2; (physics.md:\n 8.41e5)").is_empty());
    // Continued on the next comment line.
    assert_eq!(
        one("/// rate (physics.md 8\n/// row 2) when"),
        vec![row("8", 2)]
    );
    assert_eq!(one("//! drag (physics.md\n//! 1.5) for"), vec![sec("1.5")]);
    assert_eq!(
        one("flipped (physics.md\n  7.2: the same path)"),
        vec![sec("7.2")]
    );
}

#[test]
fn headings_and_table_rows() {
    let md = "# Title\n## 1. One\n| # | a |\n|---|---|\n| 1 | x |\n### 1.1 Sub\n| 2 | y |\n\
              ## 2. Two\n| 3 | z |\n## Notation\n| 4 | w |\n";
    let s = sections(md);
    assert_eq!(s.keys().cloned().collect::<Vec<_>>(), vec!["1", "1.1", "2"]);
    assert_eq!(s["1"], BTreeSet::from([1, 2]));
    assert_eq!(s["1.1"], BTreeSet::from([2]));
    assert_eq!(s["2"], BTreeSet::from([3]));
}

/// The repository paths a document names (`src/...`, `tests/...`, `benches/...`, `tools/...`,
/// `tutorials/...` ending in a file extension), with their line numbers; a path preceded by
/// `repository's` names a file of another project.
fn named_paths(text: &str) -> Vec<(usize, String)> {
    static PATH: OnceLock<Regex> = OnceLock::new();
    let r = re(
        &PATH,
        r"(repository's )?`?((?:src|tests|benches|tools|tutorials)/[A-Za-z0-9_./-]*\.(?:rs|py|md|sh|toml))",
    );
    let mut out = Vec::new();
    for (i, l) in text.lines().enumerate() {
        for c in r.captures_iter(l) {
            if c.get(1).is_none() {
                out.push((i + 1, c[2].to_string()));
            }
        }
    }
    out
}

#[test]
fn the_docs_name_only_files_that_exist() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    files_under(&root.join("docs"), &mut files);
    files.push(root.join("README.md"));
    let mut missing = Vec::new();
    let mut count = 0;
    for f in &files {
        let Ok(text) = std::fs::read_to_string(f) else {
            continue;
        };
        for (line, p) in named_paths(&text) {
            count += 1;
            if !root.join(&p).exists() {
                missing.push(format!(
                    "{}:{line}: {p}",
                    f.strip_prefix(root).unwrap().display()
                ));
            }
        }
    }
    assert!(count > 50, "only {count} paths found: the scan is broken");
    assert!(
        missing.is_empty(),
        "the docs name files that do not exist:\n{}",
        missing.join("\n")
    );
}

#[test]
fn a_missing_path_is_found() {
    // The mutation of the check: a path that does not exist is reported, one of another
    // repository is not.
    let t = "see `src/no/such_file.rs` and the\nrepository's `src/particle/x.rs`";
    assert_eq!(named_paths(t), vec![(1, "src/no/such_file.rs".to_string())]);
}
