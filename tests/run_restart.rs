//! Exact restart and thread independence: a run of 2N steps equals a run of N steps followed
//! by a restart (`startFrom latestTime`) for N more, byte for byte, with 1 and 2 threads.
#[path = "common/dsmc.rs"]
mod dsmc_common;
use dsmc_common::*;
use std::fs;

fn compare_times(a: &std::path::Path, b: &std::path::Path, time: &str) {
    let fa = files(&a.join(time));
    let fb = files(&b.join(time));
    assert_eq!(fa, fb, "different files in {time}");
    assert!(fa.len() > 20, "too few files written: {fa:?}");
    for f in &fa {
        let x = fs::read(a.join(time).join(f)).unwrap();
        let y = fs::read(b.join(time).join(f)).unwrap();
        assert!(x == y, "{time}/{} differs", f.display());
    }
}

#[test]
fn restart_is_bit_exact_for_1_and_2_threads() {
    let d = tempfile::tempdir().unwrap();
    let base = d.path().join("base");
    box_case(
        &base,
        &BoxCase {
            end_steps: 12,
            write_steps: 6,
            wall_model: "MixedDiffuseSpecular".into(),
            ..Default::default()
        },
    );
    prepare(&base);
    let full1 = d.path().join("full1");
    let full2 = d.path().join("full2");
    let split = d.path().join("split");
    for c in [&full1, &full2, &split] {
        copy_dir(&base, c);
    }
    rarefoam(&full1, &["run", "--threads", "1"]);
    rarefoam(&full2, &["run", "--threads", "2"]);
    set_control(&split, "endTime", &format!("{:e}", 6.0 * 2e-6));
    rarefoam(&split, &["run", "--threads", "2"]);
    set_control(&split, "endTime", &format!("{:e}", 12.0 * 2e-6));
    let log = rarefoam(&split, &["run", "--threads", "1"]);
    assert!(log.contains("start time 1.2e-05"), "{log}");
    let end = "2.4e-05";
    assert!(full1.join(end).is_dir());
    compare_times(&full1, &full2, end);
    compare_times(&full1, &split, end);
    compare_times(&full1, &full2, "1.2e-05");
}

#[test]
fn sigterm_finishes_the_step_and_writes() {
    let d = tempfile::tempdir().unwrap();
    let c = d.path().join("c");
    box_case(
        &c,
        &BoxCase {
            end_steps: 1_000_000,
            write_steps: 1_000_000,
            ..Default::default()
        },
    );
    prepare(&c);
    let child = std::process::Command::new(BIN)
        .args(["run", "--threads", "1", "-case"])
        .arg(&c)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    // SIGTERM through the kill command (no libc dependency in the tests).
    let st = std::process::Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(st.success());
    let out = child.wait_with_output().unwrap();
    let log = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "exit {:?}\n{log}", out.status);
    assert!(log.contains("stopped by a signal"), "{log}");
    let times: Vec<String> = fs::read_dir(&c)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .filter(|n| n.parse::<f64>().is_ok() && n != "0")
        .collect();
    assert_eq!(times.len(), 1, "{times:?}");
    assert!(c.join(&times[0]).join("uniform/dsmcState").is_file());
    assert!(c.join(&times[0]).join("rhoNMean").is_file());
}
