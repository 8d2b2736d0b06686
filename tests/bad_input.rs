//! The bad-input corpus: every directory `tests/bad_input/<NN-name>/` is a small broken case. Its
//! `expect` file says which command to run and what the error must say; the runner copies the case
//! to a temporary directory (a shared base from `tests/bad_input/_base/<name>/` first when the case
//! has a `base` file, then the case's own files over it), takes a snapshot of the whole tree
//! (every path and every byte), runs the `rarefoam` binary and checks:
//!
//! - the exit status is non-zero (and not a signal: a crash is not an error message);
//! - stderr contains each expected substring (file name, `:line:`, keyword, choices ...);
//! - neither stdout nor stderr mention a panic or a backtrace;
//! - the tree is exactly as it was: no new, removed or changed file, no temporary left over.
//!
//! `expect` lines (blank lines and `#` comments are skipped):
//!
//! ```text
//! cmd: blockMesh -case {case}        # {case} is the case's temporary directory
//! remove: constant/polyMesh/owner    # delete this path of the base before running (optional)
//! says: blockMeshDict:23:            # stderr must contain this (one or more lines)
//! ```
//!
//! A control test runs the same commands on each base case unbroken and requires success, so a
//! base that is itself broken cannot make every case "pass".

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_rarefoam");
const TIMEOUT: Duration = Duration::from_secs(60);

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests")
}

struct Expect {
    args: Vec<String>,
    remove: Vec<String>,
    says: Vec<String>,
}

fn parse_expect(path: &Path) -> Result<Expect, String> {
    let text = fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut cmd = None;
    let mut remove = Vec::new();
    let mut says = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let (key, val) = line
            .split_once(':')
            .ok_or_else(|| format!("{}:{}: expected `key: value`", path.display(), i + 1))?;
        let val = val.trim().to_string();
        match key.trim() {
            "cmd" => cmd = Some(val.split_whitespace().map(String::from).collect::<Vec<_>>()),
            "remove" => remove.push(val),
            "says" => says.push(val),
            other => {
                return Err(format!(
                    "{}:{}: unknown key '{other}' (cmd, remove, says)",
                    path.display(),
                    i + 1
                ))
            }
        }
    }
    let args = cmd.ok_or_else(|| format!("{}: no `cmd:` line", path.display()))?;
    if says.is_empty() {
        return Err(format!(
            "{}: no `says:` line: each case states the error it must produce",
            path.display()
        ));
    }
    Ok(Expect { args, remove, says })
}

fn copy_tree(from: &Path, to: &Path) {
    fs::create_dir_all(to).unwrap();
    for e in fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let p = e.path();
        let name = e.file_name();
        if from.join("expect") == p || from.join("base") == p {
            continue;
        }
        if p.is_dir() {
            copy_tree(&p, &to.join(&name));
        } else {
            fs::copy(&p, to.join(&name)).unwrap();
        }
    }
}

/// Every path under `dir` (directories as `None`, files with their bytes).
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Option<Vec<u8>>> {
    fn walk(base: &Path, dir: &Path, out: &mut BTreeMap<PathBuf, Option<Vec<u8>>>) {
        for e in fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            let rel = p.strip_prefix(base).unwrap().to_path_buf();
            let meta = fs::symlink_metadata(&p).unwrap();
            if meta.is_dir() {
                out.insert(rel, None);
                walk(base, &p, out);
            } else {
                out.insert(rel, Some(fs::read(&p).unwrap_or_default()));
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

fn diff(
    before: &BTreeMap<PathBuf, Option<Vec<u8>>>,
    after: &BTreeMap<PathBuf, Option<Vec<u8>>>,
) -> Vec<String> {
    let mut d = Vec::new();
    for (p, v) in after {
        match before.get(p) {
            None => d.push(format!("new {}", p.display())),
            Some(b) if b != v => d.push(format!("changed {}", p.display())),
            _ => {}
        }
    }
    for p in before.keys() {
        if !after.contains_key(p) {
            d.push(format!("removed {}", p.display()));
        }
    }
    d
}

struct Outcome {
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

fn run(args: &[String], case: &Path) -> Outcome {
    let args: Vec<String> = args
        .iter()
        .map(|a| a.replace("{case}", &case.to_string_lossy()))
        .collect();
    let mut child = Command::new(BIN)
        .args(&args)
        .current_dir(case)
        .env("RUST_BACKTRACE", "0")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start rarefoam");
    let start = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        if start.elapsed() > TIMEOUT {
            let _ = child.kill();
            break;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let out = child.wait_with_output().unwrap();
    Outcome {
        code: out.status.code(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// Prepare the case in a temporary directory: base first, then the case's own files.
fn prepare(case_dir: &Path, ex: &Expect, tmp: &Path) -> Result<PathBuf, String> {
    let case = tmp.join("case");
    let base_file = case_dir.join("base");
    if base_file.is_file() {
        let name = fs::read_to_string(&base_file).unwrap();
        let base = root().join("bad_input/_base").join(name.trim());
        if !base.is_dir() {
            return Err(format!("base '{}' not found", base.display()));
        }
        copy_tree(&base, &case);
    }
    copy_tree(case_dir, &case);
    for r in &ex.remove {
        let p = case.join(r);
        let gone = if p.is_dir() {
            fs::remove_dir_all(&p)
        } else {
            fs::remove_file(&p)
        };
        gone.map_err(|e| format!("remove {r}: {e}"))?;
    }
    Ok(case)
}

/// Run one case; `Err` holds every way it failed.
fn check_case(case_dir: &Path) -> Result<(), Vec<String>> {
    let ex = parse_expect(&case_dir.join("expect")).map_err(|e| vec![e])?;
    let tmp = tempfile::tempdir().unwrap();
    let case = prepare(case_dir, &ex, tmp.path()).map_err(|e| vec![e])?;
    let before = snapshot(&case);
    let out = run(&ex.args, &case);
    let after = snapshot(&case);
    let mut fails = Vec::new();
    match out.code {
        None => fails.push("killed by a signal or the timeout (a crash, not an error)".into()),
        Some(0) => fails.push("exit status 0: the bad input was accepted".into()),
        Some(_) => {}
    }
    for s in &ex.says {
        if !out.stderr.contains(s.as_str()) {
            fails.push(format!("stderr lacks '{s}'"));
        }
    }
    for text in [&out.stdout, &out.stderr] {
        if text.contains("panicked") || text.contains("RUST_BACKTRACE") {
            fails.push("a panic".into());
        }
    }
    let changes = diff(&before, &after);
    if !changes.is_empty() {
        fails.push(format!("the case changed: {}", changes.join(", ")));
    }
    if fails.is_empty() {
        Ok(())
    } else {
        fails.push(format!(
            "stderr was: {}",
            out.stderr.trim_end().replace('\n', "\n    ")
        ));
        Err(fails)
    }
}

fn cases(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = match fs::read_dir(dir) {
        Ok(rd) => rd
            .map(|e| e.unwrap().path())
            .filter(|p| p.is_dir() && !p.file_name().unwrap().to_string_lossy().starts_with('_'))
            .collect(),
        Err(_) => Vec::new(),
    };
    v.sort();
    v
}

fn run_corpus(dir: &Path, label: &str) -> (usize, Vec<String>) {
    let all = cases(dir);
    let mut failed = Vec::new();
    for c in &all {
        let name = c.file_name().unwrap().to_string_lossy().into_owned();
        if let Err(f) = check_case(c) {
            failed.push(format!("{name}:\n  {}", f.join("\n  ")));
        }
    }
    println!(
        "{label}: {} cases, {} passed",
        all.len(),
        all.len() - failed.len()
    );
    (all.len(), failed)
}

#[test]
fn bad_input_corpus() {
    let (n, failed) = run_corpus(&root().join("bad_input"), "bad_input");
    assert!(n >= 40, "the corpus must hold at least 40 cases, found {n}");
    assert!(
        failed.is_empty(),
        "{} of {n} bad-input cases failed:\n{}",
        failed.len(),
        failed.join("\n")
    );
}

/// The commands of the corpus succeed on the unbroken base cases, so each case fails because of
/// what it breaks.
#[test]
fn bad_input_bases_are_valid() {
    let bases = root().join("bad_input/_base");
    let mut cmds: BTreeMap<String, Vec<Vec<String>>> = BTreeMap::new();
    for c in cases(&root().join("bad_input")) {
        let b = c.join("base");
        if !b.is_file() {
            continue;
        }
        let base = fs::read_to_string(&b).unwrap().trim().to_string();
        let ex = parse_expect(&c.join("expect")).unwrap();
        // Only the commands whose files are all in the base: foamDictionary of a file the case
        // adds has nothing to run on in the base.
        let uses_case_file = ex.args.iter().any(|a| {
            a.starts_with("{case}/") && !bases.join(&base).join(&a["{case}/".len()..]).exists()
        });
        if !uses_case_file {
            // foamDictionary: the whole file (a case may ask for an entry the base lacks).
            let mut args = ex.args;
            if args[0] == "foamDictionary" {
                args.truncate(2);
            }
            let v = cmds.entry(base).or_default();
            if !v.contains(&args) {
                v.push(args);
            }
        }
    }
    assert!(!cmds.is_empty());
    for (base, list) in cmds {
        for args in list {
            let tmp = tempfile::tempdir().unwrap();
            let case = tmp.path().join("case");
            copy_tree(&bases.join(&base), &case);
            let out = run(&args, &case);
            assert_eq!(
                out.code,
                Some(0),
                "base {base}: {args:?} fails on the unbroken case: {}",
                out.stderr
            );
        }
    }
}
