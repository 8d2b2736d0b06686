//! Damaged blockMeshDicts never panic: every line of two multi-block dictionaries removed in
//! turn, and every number replaced by odd values, gives a mesh or an error, never a panic.

use rarefoam::apps::block_mesh::generate;
use rarefoam::foam::dict::Dict;
use std::path::Path;

const DICT: &str = "FoamFile { version 2.0; format ascii; class dictionary; object blockMeshDict; }
convertToMeters 0.1;
vertices ( (0 0 0) (1 0 0) (2 0 0) (0 1 0) (1 1 0) (2 1 0)
           (0 0 1) (1 0 1) (2 0 1) (0 1 1) (1 1 1) (2 1 1)
           (0 0 0) (1 0 0.1) );
edges ( arc 4 10 (1.1 1.05 0.5) polyLine 1 4 ((1.05 0.5 0)) );
blocks ( hex (0 1 4 3 6 7 10 9) zoneA (3 2 2) simpleGrading (2 ((0.5 0.5 2) (0.5 0.5 0.5)) 1)
         hex (1 2 5 4 7 8 11 10) (4 2 2) edgeGrading (1 1 1 1 ((0.5 0.5 2) (0.5 0.5 0.5))
             ((0.5 0.5 2) (0.5 0.5 0.5)) ((0.5 0.5 2) (0.5 0.5 0.5)) ((0.5 0.5 2) (0.5 0.5 0.5)) 1 1 1 1) );
boundary (
  left { type cyclic; neighbourPatch right; faces ((0 6 9 3)); }
  right { type cyclic; neighbourPatch left; faces ((2 5 11 8)); }
  walls { type wall; faces ((0 1 7 6) (1 2 8 7)); }
);
defaultPatch { name rest; type empty; }
mergePatchPairs ();
";

fn try_text(text: &str) {
    let r = std::panic::catch_unwind(|| {
        if let Ok(d) = Dict::parse_str(text, Path::new("blockMeshDict")) {
            let _ = generate(&d);
        }
    });
    assert!(r.is_ok(), "panic for:\n{text}");
}

#[test]
fn base_dictionary_meshes() {
    let d = Dict::parse_str(DICT, Path::new("blockMeshDict")).unwrap();
    let m = generate(&d).unwrap();
    assert_eq!(m.n_cells(), 3 * 2 * 2 + 4 * 2 * 2);
    assert_eq!(m.cell_zones.len(), 1);
    assert_eq!(m.patches.last().unwrap().name, "rest");
}

#[test]
fn removing_any_line_never_panics() {
    let lines: Vec<&str> = DICT.lines().collect();
    for i in 1..lines.len() {
        let text: Vec<&str> = lines
            .iter()
            .enumerate()
            .filter(|(k, _)| *k != i)
            .map(|(_, l)| *l)
            .collect();
        try_text(&text.join("\n"));
    }
}

#[test]
fn odd_numbers_never_panic() {
    // every number token in turn replaced by odd values
    let bytes = DICT.as_bytes();
    let mut starts = Vec::new();
    let mut i = DICT.find('}').unwrap();
    while i < bytes.len() {
        if bytes[i].is_ascii_digit()
            && !bytes[i - 1].is_ascii_alphanumeric()
            && bytes[i - 1] != b'.'
        {
            let s = i;
            while i < bytes.len() && (bytes[i].is_ascii_digit() || bytes[i] == b'.') {
                i += 1;
            }
            starts.push((s, i));
        }
        i += 1;
    }
    for (s, e) in starts {
        for odd in ["0", "-1", "1e300", "99999", "1e-300", "7"] {
            let text = format!("{}{}{}", &DICT[..s], odd, &DICT[e..]);
            try_text(&text);
        }
    }
}
