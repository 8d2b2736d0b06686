//! The four dsmcFoam tutorials of Debian's openfoam-examples run unchanged (only endTime and
//! writeInterval shortened): rarefoam blockMesh, dsmcInitialise, run; the fields and the cloud
//! are written, and what the physics fixes exactly holds (freeSpacePeriodic: no particle is
//! created or lost; every case: the mean fields are finite and positive where they must be).
#[path = "common/dsmc.rs"]
mod dsmc_common;
use dsmc_common::*;
use std::fs;
use std::path::{Path, PathBuf};

const TUTORIALS: &str = "/usr/share/doc/openfoam-examples/examples/discreteMethods/dsmcFoam";

fn tutorial(name: &str, steps: usize) -> Option<(tempfile::TempDir, PathBuf)> {
    let src = Path::new(TUTORIALS).join(name);
    if !src.is_dir() {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI: {} missing",
            src.display()
        );
        eprintln!("skipping: {} not installed", src.display());
        return None;
    }
    let d = tempfile::tempdir().unwrap();
    let c = d.path().join(name);
    copy_dir(&src, &c);
    // Debian ships some files gzipped; our readers take .gz, but the controlDict is edited.
    let cd = c.join("system/controlDict");
    if !cd.exists() {
        let gz = c.join("system/controlDict.gz");
        let out = std::process::Command::new("gunzip")
            .arg(&gz)
            .status()
            .unwrap();
        assert!(out.success());
    }
    let text = fs::read_to_string(&cd).unwrap();
    let dt: f64 = text
        .lines()
        .find(|l| l.starts_with("deltaT"))
        .and_then(|l| l.split_whitespace().nth(1))
        .map(|v| v.trim_end_matches(';').parse().unwrap())
        .unwrap();
    set_control(&c, "endTime", &format!("{:e}", steps as f64 * dt));
    set_control(&c, "writeInterval", &format!("{:e}", steps as f64 * dt));
    Some((d, c))
}

fn latest(c: &Path) -> PathBuf {
    let mut best = (0.0, PathBuf::new());
    for e in fs::read_dir(c).unwrap() {
        let e = e.unwrap();
        if let Ok(v) = e.file_name().to_string_lossy().parse::<f64>() {
            if v > best.0 {
                best = (v, e.path());
            }
        }
    }
    best.1
}

fn internal(path: &Path) -> Vec<f64> {
    let t = fs::read_to_string(path).unwrap();
    let i = t.find("internalField").unwrap();
    let rest = &t[i..];
    if let Some(u) = rest.strip_prefix("internalField   uniform ") {
        return vec![u.split(';').next().unwrap().trim().parse().unwrap()];
    }
    let open = rest.find("\n(\n").unwrap();
    let close = rest.find("\n)\n").unwrap();
    rest[open + 3..close]
        .lines()
        .map(|l| l.trim().parse().unwrap())
        .collect()
}

fn run_tutorial(name: &str, steps: usize) -> Option<(tempfile::TempDir, PathBuf, String)> {
    let (d, c) = tutorial(name, steps)?;
    rarefoam(&c, &["blockMesh"]);
    let init = rarefoam(&c, &["dsmcInitialise"]);
    assert!(init.contains("particles"), "{init}");
    let log = rarefoam(&c, &["run", "--threads", "2"]);
    let t = latest(&c);
    for f in [
        "rhoN",
        "rhoNMean",
        "dsmcRhoNMean",
        "UMean",
        "translationalT",
        "overallT",
        "p",
        "dsmcSigmaTcRMax",
        "qMean",
        "fDMean",
        "lagrangian/dsmc/positions",
        "lagrangian/dsmc/U",
        "lagrangian/dsmc/Ei",
        "lagrangian/dsmc/typeId",
        "uniform/dsmcState",
        "uniform/time",
    ] {
        assert!(
            t.join(f).is_file(),
            "{name}: {} missing",
            t.join(f).display()
        );
    }
    for v in internal(&t.join("rhoNMean")) {
        assert!(v.is_finite() && v >= 0.0);
    }
    for v in internal(&t.join("translationalT")) {
        assert!(v.is_finite() && v >= 0.0);
    }
    Some((d, c, log))
}

fn counts(log: &str) -> Vec<usize> {
    log.lines()
        .filter_map(|l| l.split("particles: gas ").nth(1))
        .map(|r| r.split_whitespace().next().unwrap().parse().unwrap())
        .collect()
}

/// OpenFOAM's frame of each progress report: `Time = <t>` alone on its line, then `ExecutionTime =
/// <cpu> s  ClockTime = <wall> s` (PyFoam's and foamLog's patterns); returns (t, cpu) per report.
fn openfoam_frames(log: &str) -> Vec<(f64, f64)> {
    let mut frames = Vec::new();
    let mut time = None;
    for l in log.lines() {
        if let Some(t) = l.strip_prefix("Time = ") {
            assert!(
                time.is_none(),
                "two Time lines without ExecutionTime: {log}"
            );
            time = Some(t.parse::<f64>().unwrap_or_else(|_| panic!("`{l}`")));
        } else if let Some(r) = l.strip_prefix("ExecutionTime = ") {
            let (cpu, clock) = r.split_once(" s  ClockTime = ").expect(l);
            assert!(clock.ends_with(" s") && clock[..clock.len() - 2].parse::<u64>().is_ok());
            frames.push((time.take().expect(l), cpu.parse().expect(l)));
        }
    }
    assert!(time.is_none(), "a Time line without ExecutionTime: {log}");
    frames
}

#[test]
fn free_space_periodic() {
    let Some((_d, c, log)) = run_tutorial("freeSpacePeriodic", 5) else {
        return;
    };
    // Periodic box with specular walls: the particles are conserved exactly.
    let init = fs::read_to_string(c.join("0/uniform/lagrangian/dsmc/cloudProperties")).unwrap();
    let n0: usize = init
        .lines()
        .find(|l| l.contains("particleCount"))
        .and_then(|l| l.split_whitespace().nth(1))
        .map(|v| v.trim_end_matches(';').parse().unwrap())
        .unwrap();
    let n = counts(&log);
    assert!(!n.is_empty());
    assert!(n.iter().all(|&k| k == n0), "{n:?} vs {n0}");
    // One OpenFOAM frame per report, the last at the end time, CPU time not decreasing.
    let frames = openfoam_frames(&log);
    assert_eq!(frames.len(), n.len(), "{log}");
    let end: f64 = latest(&c)
        .file_name()
        .unwrap()
        .to_str()
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        (frames.last().unwrap().0 - end).abs() <= 1e-12 * end,
        "{log}"
    );
    assert!(frames.windows(2).all(|w| w[0].1 <= w[1].1), "{log}");
    // Collisions happen (LarsenBorgnakkeVariableHardSphere): the internal temperature is
    // written and finite.
    let t = latest(&c);
    for v in internal(&t.join("internalT")) {
        assert!(v.is_finite());
    }
}

#[test]
fn free_space_stream() {
    run_tutorial("freeSpaceStream", 5);
}

#[test]
fn supersonic_corner() {
    run_tutorial("supersonicCorner", 2);
}

#[test]
fn wedge15_ma5() {
    run_tutorial("wedge15Ma5", 5);
}
