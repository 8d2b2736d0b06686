//! Parser throughput on synthetic polyMesh files of a 1M-cell-like mesh (100^3 hex cells):
//! points (1.03e6 vectors), faces (3.03e6 quads), owner (3.03e6 labels).
//! Run: `cargo bench --bench dict_parse` (add `-- N` for an N^3 mesh).

use rarefoam::foam::{Dict, ValueKind};
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

fn header(class: &str, object: &str) -> String {
    format!(
        "FoamFile\n{{\n    version     2.0;\n    format      ascii;\n    class       {class};\n    \
         location    \"constant/polyMesh\";\n    object      {object};\n}}\n\
         // * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //\n\n\n"
    )
}

fn main() {
    let n: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(100);
    let np = n + 1;
    let dir = tempfile::tempdir().expect("temp dir");

    let mut pts = header("vectorField", "points");
    writeln!(pts, "{}\n(", np * np * np).unwrap();
    for k in 0..np {
        for j in 0..np {
            for i in 0..np {
                let (x, y, z) = (
                    i as f64 * 0.0123457,
                    j as f64 * 0.0234567,
                    k as f64 * 0.0345679,
                );
                writeln!(pts, "({} {} {})", x, y, z).unwrap();
            }
        }
    }
    pts.push_str(")\n");

    // Faces: 3 n^2 (n+1) quads (a structured mesh's face count), labels of the right magnitude.
    let nf = 3 * n * n * np;
    let mut faces = header("faceList", "faces");
    let mut owner = header("labelList", "owner");
    writeln!(faces, "{nf}\n(").unwrap();
    writeln!(owner, "{nf}\n(").unwrap();
    let npts = np * np * np;
    for f in 0..nf {
        let a = (f * 7919) % (npts - np * np - 2);
        writeln!(faces, "4({} {} {} {})", a, a + 1, a + np + 1, a + np).unwrap();
        writeln!(owner, "{}", f / 3 % (n * n * n)).unwrap();
    }
    faces.push_str(")\n");
    owner.push_str(")\n");

    let mut total_mb = 0.0;
    let mut total_s = 0.0;
    for (name, text) in [("points", pts), ("faces", faces), ("owner", owner)] {
        let path = dir.path().join(name);
        std::fs::write(&path, &text).expect("write");
        let mb = text.len() as f64 / 1e6;
        drop(text);
        let mut best = f64::INFINITY;
        let mut len = 0;
        for _ in 0..3 {
            let t = Instant::now();
            let d = Dict::read(Path::new(&path)).expect("parse");
            let s = t.elapsed().as_secs_f64();
            best = best.min(s);
            len = match &d.value("").expect("list").kind {
                ValueKind::Vectors(v) => v.len(),
                ValueKind::LabelLists(l) => l.len(),
                ValueKind::Labels(l) => l.len(),
                k => panic!("{name}: unexpected {k:?}"),
            };
        }
        println!(
            "{name:>7}: {len:>9} elements, {mb:7.1} MB, {best:6.3} s, {:7.1} MB/s",
            mb / best
        );
        total_mb += mb;
        total_s += best;
    }
    println!(
        "  total: {total_mb:.1} MB in {total_s:.3} s ({:.1} MB/s) for a {n}^3-cell mesh",
        total_mb / total_s
    );
}
