//! Barycentric `coordinates` (what v1912 dsmcFoam stores, `geometry coordinates;`) converted to
//! Cartesian positions through our tet decomposition equal the `positions` dsmcFoam writes
//! beside them, parcel by parcel.

#[path = "common/fields.rs"]
mod fields_common;

use fields_common::*;
use rarefoam::foam::cloud_io::{Cloud, CloudGeometry, TetDecomposition};
use rarefoam::foam::mesh_io::PolyMesh;
use rarefoam::mesh::geometry::MeshGeometry;
use std::fs;
use std::path::Path;

fn check(format: &str, tol: f64) {
    let Some((_d, case)) = dsmc_one_step(format) else {
        return;
    };
    let mesh = PolyMesh::read(&case.join("constant/polyMesh")).unwrap_or_else(|e| panic!("{e}"));
    let geo = MeshGeometry::new(&mesh);
    let t = case.join("1e-06");
    let from_coords =
        Cloud::read(&t, "dsmc", Some((&mesh, &geo.cell_centres))).unwrap_or_else(|e| panic!("{e}"));
    let from_positions =
        Cloud::read_geometry(&t, "dsmc", Some(CloudGeometry::Positions), None).unwrap();
    assert_eq!(from_coords.len(), from_positions.len());
    assert_eq!(from_coords.cells, from_positions.cells);
    let mut worst = 0.0f64;
    for (a, b) in from_coords.positions.iter().zip(&from_positions.positions) {
        worst = worst.max((a - b).abs().max());
    }
    eprintln!("{format}: largest |coordinates->position - positions| = {worst:e} m");
    assert!(
        worst <= tol,
        "{format}: worst difference {worst:e} m > {tol:e}"
    );
    // The base points: the hex mesh is convex, every face has a good decomposition from 0.
    let tets = TetDecomposition::new(&mesh, &geo.cell_centres);
    assert!(tets.base_points.iter().all(|b| *b == 0));

    // Locating each parcel again finds OpenFOAM's tet and barycentric coordinates.
    let theirs = raw_coordinates(&t.join("lagrangian/dsmc/coordinates"), format == "binary");
    let cells = rarefoam::foam::mesh_io::CellFaces::new(&mesh);
    let (mut same_tet, mut worst_l) = (0usize, 0.0f64);
    for (x, r) in from_coords.positions.iter().zip(&theirs) {
        let c = r.1 as usize;
        let ours = tets.locate(c, cells.get(c), x);
        if (ours.tet_facei, ours.tet_pti) == (r.2, r.3) {
            same_tet += 1;
            for k in 0..4 {
                worst_l = worst_l.max((ours.coords[k] - r.0[k]).abs());
            }
        } else {
            // A parcel on a tet boundary: either tet is right, the point is on both.
            assert!(ours.coords.iter().all(|l| *l > -1e-9), "{ours:?} vs {r:?}");
        }
    }
    eprintln!(
        "{format}: {same_tet} of {} parcels located in OpenFOAM's tet, largest coordinate \
         difference {worst_l:e}",
        theirs.len()
    );
    assert!(same_tet as f64 > 0.999 * theirs.len() as f64);
    assert!(worst_l < 1e-8, "{worst_l:e}");
}

/// The records of a v1912 `coordinates` file: (coordinates, celli, tetFacei, tetPti).
fn raw_coordinates(path: &Path, binary: bool) -> Vec<([f64; 4], i64, i64, i64)> {
    let b = fs::read(path).unwrap();
    let body = &b[b.windows(3).position(|w| w == b"\n(\n").unwrap() + 3..];
    let mut out = Vec::new();
    if binary {
        let mut i = 0;
        while body[i] == b'(' {
            let f = |k: usize| {
                f64::from_le_bytes(body[i + 1 + 8 * k..i + 9 + 8 * k].try_into().unwrap())
            };
            let l = |k: usize| {
                i32::from_le_bytes(body[i + 33 + 4 * k..i + 37 + 4 * k].try_into().unwrap()) as i64
            };
            out.push(([f(0), f(1), f(2), f(3)], l(0), l(1), l(2)));
            i += 47;
        }
    } else {
        for line in String::from_utf8_lossy(body).lines() {
            if !line.starts_with('(') {
                break;
            }
            let t: Vec<&str> = line
                .split(|c: char| c == '(' || c == ')' || c.is_whitespace())
                .filter(|s| !s.is_empty())
                .collect();
            let f = |k: usize| t[k].parse::<f64>().unwrap();
            let l = |k: usize| t[k].parse::<i64>().unwrap();
            out.push(([f(0), f(1), f(2), f(3)], l(4), l(5), l(6)));
        }
    }
    out
}

#[test]
fn ascii_coordinates_give_the_positions() {
    // Both files hold 10 significant digits (writePrecision 10) of coordinates in a 0.1 m box.
    check("ascii", 2e-11);
}

#[test]
fn binary_coordinates_give_the_positions_exactly() {
    check("binary", 0.0);
}
