//! Crash safety (issue 7): kill the solver with SIGKILL at random moments, many times, including
//! during writes; after every kill each visible time directory must be complete, and restarting
//! (`startFrom latestTime`) until the end must give, byte for byte, the result of a run that was
//! never interrupted (the restart is exact).
#[path = "common/dsmc.rs"]
mod dsmc_common;
use dsmc_common::*;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const END_STEPS: usize = 40;
const DT: f64 = 2e-6;

fn time_dirs(case: &Path) -> Vec<String> {
    let mut v: Vec<(f64, String)> = fs::read_dir(case)
        .unwrap()
        .flatten()
        .filter_map(|e| {
            let n = e.file_name().to_string_lossy().to_string();
            n.parse::<f64>().ok().map(|t| (t, n))
        })
        .collect();
    v.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap());
    v.into_iter().map(|x| x.1).collect()
}

fn hidden(case: &Path) -> Vec<String> {
    fs::read_dir(case)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().to_string())
        .filter(|n| n.starts_with('.'))
        .collect()
}

/// Every written time (other than 0) holds exactly the files of a complete write, each non-empty.
fn assert_complete(case: &Path, complete: &[PathBuf], when: &str) {
    for t in time_dirs(case) {
        if t == "0" {
            continue;
        }
        let got = files(&case.join(&t));
        assert_eq!(got, complete, "{when}: time {t} is incomplete");
        for f in &got {
            let len = fs::metadata(case.join(&t).join(f)).unwrap().len();
            assert!(len > 0, "{when}: {t}/{} is empty", f.display());
        }
    }
}

/// A tiny deterministic generator for the kill delays (the test must not depend on the clock's
/// randomness to be reproducible in what it tries).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[test]
fn sigkill_at_random_moments_loses_nothing() {
    let d = tempfile::tempdir().unwrap();
    let base = d.path().join("base");
    box_case(
        &base,
        &BoxCase {
            cells: [16, 10, 10],
            n_eq: 2e13,
            end_steps: END_STEPS,
            write_steps: 2,
            dt: DT,
            wall_model: "MixedDiffuseSpecular".into(),
            extra_control: "purgeWrite 4;".into(),
            ..Default::default()
        },
    );
    prepare(&base);
    let reference = d.path().join("reference");
    copy_dir(&base, &reference);
    let t0 = Instant::now();
    rarefoam(&reference, &["run", "--threads", "2"]);
    let run_time = t0.elapsed();
    let times = time_dirs(&reference);
    let end = times.last().unwrap().clone();
    assert!(
        (end.parse::<f64>().unwrap() / (END_STEPS as f64 * DT) - 1.0).abs() < 1e-9,
        "{times:?}"
    );
    let complete = files(&reference.join(&end));
    assert!(complete.len() > 20, "{complete:?}");

    let mut rng = Lcg(20261213);
    let mut kills = 0;
    let mut kills_while_writing = 0;
    let mut completions = 0;
    let mut attempts = 0;
    let case = d.path().join("killed");
    copy_dir(&base, &case);
    while kills < 24 {
        attempts += 1;
        assert!(attempts < 200, "the runs finish before they can be killed");
        let before = hidden(&case);
        let mut child = Command::new(BIN)
            .args(["run", "--threads", "2", "-case"])
            .arg(&case)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // Uniform over the whole run (start-up and mesh reading included).
        let delay = run_time.mul_f64(0.05 + 1.0 * rng.next());
        let start = Instant::now();
        let mut finished = None;
        while start.elapsed() < delay {
            if let Some(status) = child.try_wait().unwrap() {
                finished = Some(status);
                break;
            }
            std::thread::sleep(Duration::from_millis(2));
        }
        match finished {
            Some(status) => {
                let mut err = String::new();
                use std::io::Read;
                child
                    .stderr
                    .take()
                    .unwrap()
                    .read_to_string(&mut err)
                    .unwrap();
                assert!(
                    status.success(),
                    "restart failed after {kills} kills:\n{err}"
                );
                assert!(!err.contains("panicked"), "{err}");
                // Finished: the result must be the uninterrupted run's, byte for byte.
                assert_complete(&case, &complete, "after completion");
                for f in &complete {
                    let a = fs::read(reference.join(&end).join(f)).unwrap();
                    let b = fs::read(case.join(&end).join(f)).unwrap();
                    assert!(
                        a == b,
                        "{end}/{} differs from the uninterrupted run after {kills} kills:\n{}\n---\n{}",
                        f.display(),
                        String::from_utf8_lossy(&a[..a.len().min(2000)]),
                        String::from_utf8_lossy(&b[..b.len().min(2000)])
                    );
                }
                completions += 1;
                fs::remove_dir_all(&case).unwrap();
                copy_dir(&base, &case);
            }
            None => {
                child.kill().unwrap(); // SIGKILL
                child.wait().unwrap();
                kills += 1;
                if hidden(&case)
                    .iter()
                    .any(|n| !before.contains(n) && (n.contains(".tmp-") || n.contains(".old-")))
                {
                    kills_while_writing += 1;
                }
                assert_complete(&case, &complete, &format!("after kill {kills}"));
            }
        }
    }
    // Finish the last interrupted run and compare it too.
    rarefoam(&case, &["run", "--threads", "1"]);
    assert_complete(&case, &complete, "after the final restart");
    for f in &complete {
        let a = fs::read(reference.join(&end).join(f)).unwrap();
        let b = fs::read(case.join(&end).join(f)).unwrap();
        assert!(a == b, "{end}/{} differs after {kills} kills", f.display());
    }
    assert!(
        hidden(&case).is_empty(),
        "staging left after a clean finish: {:?}",
        hidden(&case)
    );
    eprintln!(
        "{kills} SIGKILLs ({kills_while_writing} caught a write in progress), {completions} \
         completed runs, reference run {:.2} s",
        run_time.as_secs_f64()
    );
}
