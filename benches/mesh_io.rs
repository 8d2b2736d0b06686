//! Mesh I/O and checkMesh on a 1M-cell hexahedral box (100 x 100 x 100), built in code.
//!
//! `cargo bench --bench mesh_io` (optionally `-- N` for an N x N x N box). Reports wall-clock
//! seconds and the peak resident memory of each phase (Linux: VmHWM after resetting it through
//! /proc/self/clear_refs), and times Debian's checkMesh on the same mesh when it is installed.

use rarefoam::foam::mesh_io::{PolyMesh, Vec3, WriteOptions};
use rarefoam::mesh::generate::hex_box;
use std::fs;
use std::path::Path;
use std::process::Command;
use std::time::Instant;

fn reset_peak() {
    let _ = fs::write("/proc/self/clear_refs", "5");
}

/// A `/proc/self/status` memory entry (`VmHWM`, `VmRSS`) in MiB.
fn status_mib(key: &str) -> f64 {
    let s = fs::read_to_string("/proc/self/status").unwrap_or_default();
    s.lines()
        .find_map(|l| l.strip_prefix(key)?.strip_prefix(':'))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

/// Peak resident set size (MiB) since the last reset.
fn peak_mib() -> f64 {
    status_mib("VmHWM")
}

fn rss_mib() -> f64 {
    status_mib("VmRSS")
}

fn phase<T>(name: &str, f: impl FnOnce() -> T) -> T {
    reset_peak();
    let base = rss_mib();
    let t = Instant::now();
    let r = f();
    let s = t.elapsed().as_secs_f64();
    println!(
        "{name:<34} {s:>8.3} s   peak RSS {:>8.1} MiB (+{:.1} over the {:.1} MiB before)",
        peak_mib(),
        peak_mib() - base,
        base
    );
    r
}

fn dir_size(d: &Path) -> u64 {
    fs::read_dir(d)
        .map(|it| {
            it.filter_map(|e| e.ok())
                .filter_map(|e| e.metadata().ok())
                .map(|m| m.len())
                .sum()
        })
        .unwrap_or(0)
}

fn main() {
    let n: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(100);
    println!(
        "mesh_io benchmark: {n}^3 = {} cells, {} threads",
        n * n * n,
        rayon::current_num_threads()
    );
    let tmp = tempfile::tempdir().expect("temporary directory");
    let mesh = phase("generate box", || {
        hex_box([n, n, n], Vec3::zeros(), Vec3::new(1.0, 1.0, 1.0))
    });
    println!(
        "  {} points, {} faces, {} internal faces",
        mesh.n_points(),
        mesh.n_faces(),
        mesh.n_internal_faces()
    );
    for (label, opts) in [
        ("ascii", WriteOptions::ascii()),
        ("binary", WriteOptions::binary()),
    ] {
        let case = tmp.path().join(label);
        let dir = case.join("constant/polyMesh");
        phase(&format!("write {label}"), || {
            mesh.write(&dir, &opts).expect("write")
        });
        println!("  {:.1} MiB on disk", dir_size(&dir) as f64 / 1048576.0);
        let back = phase(&format!("read {label}"), || PolyMesh::read(&dir));
        match back {
            Ok(m) => assert!(
                m == mesh,
                "{label}: the mesh read back differs from the one written"
            ),
            Err(e) => println!("  read failed: {e}"),
        }
    }
    // checkMesh, ours and Debian's, on the ascii case.
    let case = tmp.path().join("ascii");
    fs::create_dir_all(case.join("system")).unwrap();
    fs::write(
        case.join("system/controlDict"),
        "FoamFile { version 2.0; format ascii; class dictionary; object controlDict; }\n\
         application none; startFrom startTime; startTime 0; stopAt endTime; endTime 1;\n\
         deltaT 1; writeControl timeStep; writeInterval 1; writePrecision 6;\n",
    )
    .unwrap();
    // Debian's checkMesh reads these too.
    let head = "FoamFile { version 2.0; format ascii; class dictionary; object";
    fs::write(
        case.join("system/fvSchemes"),
        format!(
            "{head} fvSchemes; }}\nddtSchemes {{ default Euler; }}\ngradSchemes {{ default Gauss linear; }}\n\
             divSchemes {{ default none; }}\nlaplacianSchemes {{ default Gauss linear corrected; }}\n\
             interpolationSchemes {{ default linear; }}\nsnGradSchemes {{ default corrected; }}\n"
        ),
    )
    .unwrap();
    fs::write(
        case.join("system/fvSolution"),
        format!("{head} fvSolution; }}\nsolvers {{ }}\n"),
    )
    .unwrap();
    let report = phase("checkMesh (ours, read + check)", || {
        rarefoam::apps::check_mesh::command(&case)
    });
    match report {
        Ok(r) => {
            let ok = r.contains("Mesh OK.");
            println!("  ours: {}", if ok { "Mesh OK." } else { "checks failed" });
        }
        Err(e) => println!("  ours failed: {e}"),
    }
    let ours_only = phase("checkMesh (ours, check only)", || {
        rarefoam::apps::check_mesh::report(&mesh, 6)
    });
    assert!(ours_only.contains("Mesh OK."));
    if Path::new("/usr/bin/checkMesh").exists() {
        let t = Instant::now();
        let out = Command::new("/usr/bin/time")
            .args(["-f", "%M", "/usr/bin/checkMesh"])
            .current_dir(&case)
            .env("WM_PROJECT_DIR", "/usr/share/openfoam")
            .output()
            .or_else(|_| {
                Command::new("/usr/bin/checkMesh")
                    .current_dir(&case)
                    .env("WM_PROJECT_DIR", "/usr/share/openfoam")
                    .output()
            })
            .expect("run checkMesh");
        let s = t.elapsed().as_secs_f64();
        let peak = String::from_utf8_lossy(&out.stderr)
            .lines()
            .last()
            .and_then(|l| l.trim().parse::<f64>().ok())
            .map(|kb| format!("peak RSS {:.1} MiB", kb / 1024.0))
            .unwrap_or_else(|| "peak RSS not measured".to_string());
        let ok = String::from_utf8_lossy(&out.stdout).contains("Mesh OK.");
        println!(
            "{:<34} {s:>8.3} s   {peak}   ({})",
            "checkMesh (Debian, read + check)",
            if ok { "Mesh OK." } else { "checks failed" }
        );
    } else {
        println!("Debian's checkMesh is not installed: not timed");
    }
}
