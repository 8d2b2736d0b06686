//! blockMesh benchmark: a 100x100x100 box (1M cells), rarefoam's blockMesh against Debian's, in the
//! same run. Wall time and peak memory (VmHWM / "Maximum resident set size") of each, measured
//! with /usr/bin/time -v around the complete command (read dictionary, mesh, write polyMesh).
//! Also the in-process time of `generate` alone. Run with `cargo bench --bench block_mesh`.
//! Set BLOCKMESH_BENCH_N to change the number of cells per direction.

use std::path::Path;
use std::process::Command;
use std::time::Instant;

fn case(dir: &Path, n: usize, format: &str) {
    std::fs::create_dir_all(dir.join("system")).unwrap();
    std::fs::write(
        dir.join("system/controlDict"),
        format!(
            "FoamFile {{ version 2.0; format ascii; class dictionary; object controlDict; }}
application blockMesh; startFrom startTime; startTime 0; stopAt endTime; endTime 1; deltaT 1;
writeControl timeStep; writeInterval 1; writeFormat {format}; writePrecision 6; writeCompression off;
timeFormat general; timePrecision 6;
"
        ),
    )
    .unwrap();
    std::fs::write(
        dir.join("system/blockMeshDict"),
        format!(
            "FoamFile {{ version 2.0; format ascii; class dictionary; object blockMeshDict; }}
scale 1;
vertices ( (0 0 0) (1 0 0) (1 1 0) (0 1 0) (0 0 1) (1 0 1) (1 1 1) (0 1 1) );
blocks ( hex (0 1 2 3 4 5 6 7) ({n} {n} {n}) simpleGrading (1 2 0.5) );
boundary (
  walls {{ type wall; faces ((0 4 7 3) (1 2 6 5) (0 1 5 4) (3 7 6 2)); }}
  bottom {{ type patch; faces ((0 3 2 1)); }}
  top {{ type patch; faces ((4 5 6 7)); }}
);
"
        ),
    )
    .unwrap();
}

/// Run under /usr/bin/time -v: (wall seconds, peak RSS MiB).
fn timed(cmd: &mut Command) -> Option<(f64, f64)> {
    let mut t = Command::new("/usr/bin/time");
    t.arg("-v").arg(cmd.get_program()).args(cmd.get_args());
    if let Some(d) = cmd.get_current_dir() {
        t.current_dir(d);
    }
    for (k, v) in cmd.get_envs() {
        if let Some(v) = v {
            t.env(k, v);
        }
    }
    let start = Instant::now();
    let out = t.output().ok()?;
    let wall = start.elapsed().as_secs_f64();
    let err = String::from_utf8_lossy(&out.stderr);
    if !out.status.success() {
        eprintln!(
            "command failed: {}",
            err.lines().rev().take(10).collect::<Vec<_>>().join("\n")
        );
        return None;
    }
    let kb: f64 = err
        .lines()
        .find(|l| l.contains("Maximum resident set size"))
        .and_then(|l| l.rsplit(':').next())
        .and_then(|x| x.trim().parse().ok())?;
    Some((wall, kb / 1024.0))
}

fn main() {
    let n: usize = std::env::var("BLOCKMESH_BENCH_N")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(100);
    let exe = env!("CARGO_BIN_EXE_rarefoam");
    let have_time = Path::new("/usr/bin/time").exists();
    let have_debian = Path::new("/usr/bin/blockMesh").exists();
    println!(
        "blockMesh benchmark: {n}x{n}x{n} box = {} cells, {} threads",
        n * n * n,
        rayon::current_num_threads()
    );

    // in-process: generate only
    let tmp = tempfile::tempdir().unwrap();
    let c = tmp.path().join("inproc");
    case(&c, n, "ascii");
    let d = rarefoam::foam::dict::Dict::read(&c.join("system/blockMeshDict")).unwrap();
    let t = Instant::now();
    let m = rarefoam::apps::block_mesh::generate(&d).unwrap();
    println!(
        "  rarefoam generate (in memory):  {:7.2} s  ({} points, {} faces)",
        t.elapsed().as_secs_f64(),
        m.n_points(),
        m.n_faces()
    );
    drop(m);

    for format in ["ascii", "binary"] {
        let a = tmp.path().join(format!("ours_{format}"));
        let b = tmp.path().join(format!("debian_{format}"));
        case(&a, n, format);
        case(&b, n, format);
        if !have_time {
            println!("  /usr/bin/time missing: no process measurements");
            break;
        }
        let ours = timed(Command::new(exe).arg("blockMesh").arg("-case").arg(&a));
        match ours {
            Some((w, mb)) => {
                println!("  rarefoam blockMesh ({format:6}):     {w:7.2} s  peak {mb:8.1} MiB")
            }
            None => println!("  rarefoam blockMesh ({format:6}): failed"),
        }
        if have_debian {
            let deb = timed(
                Command::new("/usr/bin/blockMesh")
                    .current_dir(&b)
                    .env("WM_PROJECT_DIR", "/usr/share/openfoam"),
            );
            match deb {
                Some((w, mb)) => {
                    println!("  Debian blockMesh ({format:6}):       {w:7.2} s  peak {mb:8.1} MiB")
                }
                None => println!("  Debian blockMesh ({format:6}): failed"),
            }
            // same files?
            let same = ["points", "faces", "owner", "neighbour", "boundary"]
                .iter()
                .all(|f| {
                    std::fs::read(a.join("constant/polyMesh").join(f)).ok()
                        == std::fs::read(b.join("constant/polyMesh").join(f)).ok()
                });
            println!("  files identical: {same}");
        } else {
            println!("  Debian blockMesh not installed: no comparison");
        }
    }
}
