//! A FreeStream inflow with a tiny nEquivalentParticles would fill the machine's memory step by
//! step (or in one step). The run stops with a named error before the inflow allocates past the
//! memory it may use (`RAREFOAM_MEMORY_LIMIT` caps it here at 100 MB: about 4e5 simulators at
//! 256 bytes each), and writes no time directory.
#[path = "common/dsmc.rs"]
mod dsmc_common;
use dsmc_common::*;
use std::process::Command;

#[test]
fn an_inflow_past_the_memory_stops_the_run_with_a_named_error() {
    let d = tempfile::tempdir().unwrap();
    let c = d.path();
    let o = BoxCase {
        n_eq: 1e9,
        init_density: Some(0.0),
        end_steps: 1000,
        write_steps: 1000,
        ..BoxCase::default()
    };
    box_case(c, &o);
    rarefoam(c, &["blockMesh"]);
    rarefoam(c, &["dsmcInitialise"]);
    let t = std::time::Instant::now();
    let out = Command::new(BIN)
        .args(["run", "-case"])
        .arg(c)
        .env("RAREFOAM_MEMORY_LIMIT", "1e8")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{err}");
    assert!(
        err.contains("the inflow would add more than")
            && err.contains("raise nEquivalentParticles (now 1e9)"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    assert!(t.elapsed().as_secs() < 30);
    // Nothing half-written: only the start time.
    let times: Vec<String> = std::fs::read_dir(c)
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.parse::<f64>().is_ok())
        .collect();
    assert_eq!(times, vec!["0".to_string()], "{times:?}");
}
