//! Files go both ways between rarefoam and Debian's dsmcFoam on freeSpacePeriodic:
//! Debian's dsmcInitialise -> rarefoam run, and rarefoam's time directory -> dsmcFoam restart.
//! Fails (does not skip) under CI when Debian's tools are missing.
#[path = "common/dsmc.rs"]
mod dsmc_common;
use dsmc_common::*;
use std::path::Path;
use std::process::Command;

const TUT: &str =
    "/usr/share/doc/openfoam-examples/examples/discreteMethods/dsmcFoam/freeSpacePeriodic";

fn foam(dir: &Path, app: &str) -> String {
    let out = Command::new("bash")
        .arg("-c")
        .arg(format!(
            "export WM_PROJECT_DIR=${{WM_PROJECT_DIR:-/usr/share/openfoam}}; \
             [ -f $WM_PROJECT_DIR/etc/bashrc ] && . $WM_PROJECT_DIR/etc/bashrc >/dev/null 2>&1; \
             cd '{}' && {app}",
            dir.display()
        ))
        .output()
        .unwrap();
    let text =
        String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success() && !text.contains("FOAM FATAL"),
        "{app}:\n{text}"
    );
    text
}

fn have_debian() -> bool {
    let ok = Path::new(TUT).is_dir()
        && Command::new("bash")
            .arg("-c")
            .arg("command -v dsmcFoam && command -v dsmcInitialise && command -v blockMesh")
            .output()
            .map(|o| o.status.success())
            .unwrap_or(false);
    if !ok {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI: Debian's dsmcFoam is missing"
        );
        eprintln!("skipping: Debian's dsmcFoam is not installed");
    }
    ok
}

#[test]
fn debian_initialise_then_rarefoam_then_dsmcfoam_restart() {
    if !have_debian() {
        return;
    }
    let d = tempfile::tempdir().unwrap();
    let c = d.path().join("fsp");
    copy_dir(Path::new(TUT), &c);
    for f in ["system/controlDict"] {
        if !c.join(f).exists() {
            assert!(Command::new("gunzip")
                .arg(c.join(format!("{f}.gz")))
                .status()
                .unwrap()
                .success());
        }
    }
    set_control(&c, "endTime", "2e-6");
    set_control(&c, "writeInterval", "2e-6");
    foam(
        &c,
        "blockMesh > log.blockMesh 2>&1 && dsmcInitialise > log.dsmcInitialise 2>&1",
    );
    // rarefoam starts from Debian's dsmcInitialise output (no uniform/dsmcState there).
    let log = rarefoam(&c, &["run", "--threads", "2"]);
    assert!(log.contains("Time = 2e-06"), "{log}");
    assert!(c.join("2e-06/uniform/dsmcState").is_file());
    // dsmcFoam continues from rarefoam's time directory.
    set_control(&c, "startFrom", "latestTime");
    set_control(&c, "endTime", "4e-6");
    let out = foam(&c, "dsmcFoam 2>&1");
    let n: Vec<&str> = out
        .lines()
        .filter(|l| l.contains("Number of dsmc particles"))
        .collect();
    assert_eq!(n.len(), 2, "{out}");
    let count = |l: &str| {
        l.split('=')
            .nth(1)
            .unwrap()
            .trim()
            .parse::<usize>()
            .unwrap()
    };
    // Periodic box, specular walls: the particles are conserved through both codes.
    let init =
        std::fs::read_to_string(c.join("0/uniform/lagrangian/dsmc/cloudProperties")).unwrap();
    let n0: usize = init
        .lines()
        .find(|l| l.contains("particleCount"))
        .and_then(|l| l.split_whitespace().nth(1))
        .map(|v| v.trim_end_matches(';').parse().unwrap())
        .unwrap();
    assert_eq!(count(n[1]), n0, "{out}");
    assert!(c.join("4e-06/rhoNMean").is_file());
}
