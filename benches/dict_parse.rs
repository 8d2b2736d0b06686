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
        "  total: {total_mb:.1} MB in {total_s:.3} s ({:.1} MB/s) for a {n}^3-cell ascii mesh",
        total_mb / total_s
    );

    // The same sizes in binary (OpenFOAM's `format binary`): points, faces (faceCompactList), owner.
    let bin_header = |class: &str| {
        format!(
            "FoamFile\n{{\n    version     2.0;\n    format      binary;\n    arch        \
             \"LSB;label=32;scalar=64\";\n    class       {class};\n    object      x;\n}}\n\n"
        )
        .into_bytes()
    };
    let mut bp = bin_header("vectorField");
    bp.extend(format!("{}\n(", npts).bytes());
    for i in 0..npts * 3 {
        bp.extend((i as f64 * 1.0e-3).to_le_bytes());
    }
    bp.extend(b")\n");
    let mut bf = bin_header("faceCompactList");
    bf.extend(format!("{}\n(", nf + 1).bytes());
    for f in 0..=nf {
        bf.extend(((4 * f) as i32).to_le_bytes());
    }
    bf.extend(format!(")\n{}\n(", 4 * nf).bytes());
    for f in 0..4 * nf {
        bf.extend(((f % npts) as i32).to_le_bytes());
    }
    bf.extend(b")\n");
    let mut bo = bin_header("labelList");
    bo.extend(format!("{nf}\n(").bytes());
    for f in 0..nf {
        bo.extend(((f / 3) as i32).to_le_bytes());
    }
    bo.extend(b")\n");
    let (mut tmb, mut ts) = (0.0, 0.0);
    for (name, bytes) in [("points", bp), ("faces", bf), ("owner", bo)] {
        let path = dir.path().join(format!("{name}.bin"));
        std::fs::write(&path, &bytes).expect("write");
        let mb = bytes.len() as f64 / 1e6;
        let mut best = f64::INFINITY;
        for _ in 0..3 {
            let t = Instant::now();
            let d = Dict::read(&path).expect("parse binary");
            best = best.min(t.elapsed().as_secs_f64());
            assert!(d.value("").is_ok());
        }
        println!(
            "{name:>7}: binary {mb:7.1} MB, {best:6.3} s, {:7.1} MB/s",
            mb / best
        );
        tmb += mb;
        ts += best;
    }
    println!(
        "  total: {tmb:.1} MB in {ts:.3} s ({:.1} MB/s) binary",
        tmb / ts
    );
}
