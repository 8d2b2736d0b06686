//! The parser never panics: thousands of deterministic mutations (byte flips, deletions, insertions
//! of syntax characters, truncations) of representative dictionaries, ascii and binary, each must
//! parse or give an error.

use rand::{Rng, SeedableRng};
use rarefoam::foam::Dict;
use std::path::Path;

const SAMPLES: &[&str] = &[
    "FoamFile { version 2.0; format ascii; class dictionary; object d; }\n\
     a 1; b (1 2 3); c { d \"s\\\"q\"; e [0 1 -1 0 0 0 0] 1e-5; } f 3(1 2 3); g 2{(1 0 0)};\n\
     h nonuniform List<scalar> 3(1 2 3); \"(U|k)\" { x $a; y $..a; z ${:c.d}; } div(phi,U) Gauss linear;\n\
     /* comment */ // line\n k ( w { type wall; } ); l ((0 0 0) (1 2 3)); m (4(0 1 2 3) 3(1 2 3));\n\
     #inputMode merge\n#remove (a)\n code #{ int x; #};\n",
    "FoamFile { version 2.0; format ascii; class faceList; object faces; }\n3\n(\n4(0 1 2 3)\n3(4 5 6)\n4(1 2 3 4)\n)\n",
    "FoamFile { version 2.0; format ascii; class polyBoundaryMesh; object boundary; }\n\
     2\n(\n    inlet\n    {\n        type patch;\n        nFaces 2;\n        startFace 0;\n        inGroups 1(wall);\n    }\n    out { type wall; }\n)\n",
];

fn binary_sample() -> Vec<u8> {
    let mut b = b"FoamFile { version 2.0; format binary; arch \"LSB;label=32;scalar=64\"; class vectorField; object points; }\n2\n(".to_vec();
    for x in [0.0f64, 1.0, 2.0, 3.0, 4.0, 5.0] {
        b.extend(x.to_le_bytes());
    }
    b.extend(b")\n");
    b
}

#[test]
fn mutated_inputs_never_panic() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("d");
    // FUZZ_ROUNDS / FUZZ_SEED run a longer or different campaign locally.
    let env = |k: &str, d: u64| {
        std::env::var(k)
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(d)
    };
    let rounds = env("FUZZ_ROUNDS", 3000) as usize;
    let mut rng = rand_pcg::Pcg64::seed_from_u64(env("FUZZ_SEED", 20261213));
    let specials = b"(){}[];\"$#/*\\\n 0123456789.-+eE";
    let mut inputs: Vec<Vec<u8>> = SAMPLES.iter().map(|s| s.as_bytes().to_vec()).collect();
    inputs.push(binary_sample());
    let mut n_ok = 0;
    let mut n_err = 0;
    for round in 0..rounds {
        let mut b = inputs[round % inputs.len()].clone();
        for _ in 0..rng.gen_range(1..4) {
            if b.is_empty() {
                break;
            }
            let i = rng.gen_range(0..b.len());
            match rng.gen_range(0..4) {
                0 => b[i] = specials[rng.gen_range(0..specials.len())],
                1 => {
                    b.remove(i);
                }
                2 => b.insert(i, specials[rng.gen_range(0..specials.len())]),
                _ => b.truncate(i),
            }
        }
        let r = if round % 10 == 0 && rounds <= 3000 {
            std::fs::write(&path, &b).unwrap();
            Dict::read(&path)
        } else {
            Dict::parse_str(&String::from_utf8_lossy(&b), Path::new("d"))
        };
        match r {
            Ok(_) => n_ok += 1,
            Err(e) => {
                // Every error renders (with its source line) without panicking.
                assert!(!e.to_string().is_empty());
                n_err += 1;
            }
        }
    }
    println!("{n_ok} parsed, {n_err} errors");
    assert!(n_ok > 100 && n_err > 100);
}
