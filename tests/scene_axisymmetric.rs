//! `constant/axisymmetricProperties` switches the case's mesh to the 2-D axisymmetric mode for
//! every phase: `rarefoam check` reports the volume of revolution and the radial weights, and bad
//! settings are refused before anything runs (the corpus cases 113-115 cover the messages).
#[path = "common/dsmc.rs"]
mod dsmc_common;
use dsmc_common::*;
use std::fs;
use std::path::Path;

/// An x-r rectangle L x R, `nx` x `ny` cells, one cell thick in z with empty front and back.
fn axisymmetric_case(dir: &Path, l: f64, r: f64, nx: usize, ny: usize, factor: f64, r_max: f64) {
    fs::create_dir_all(dir.join("system")).unwrap();
    fs::create_dir_all(dir.join("constant")).unwrap();
    let h = 1e-3;
    fs::write(
        dir.join("system/blockMeshDict"),
        format!(
            "{}scale 1;\nvertices ( (0 0 -{h}) ({l} 0 -{h}) ({l} {r} -{h}) (0 {r} -{h}) \
             (0 0 {h}) ({l} 0 {h}) ({l} {r} {h}) (0 {r} {h}) );\n\
             blocks ( hex (0 1 2 3 4 5 6 7) ({nx} {ny} 1) simpleGrading (1 1 1) );\n\
             boundary ( axis {{ type symmetryPlane; faces ((0 1 5 4)); }}\n\
             outer {{ type wall; faces ((3 7 6 2) (0 4 7 3) (1 2 6 5)); }}\n\
             frontAndBack {{ type empty; faces ((0 3 2 1) (4 5 6 7)); }} );\n",
            header("dictionary", "system", "blockMeshDict")
        ),
    )
    .unwrap();
    fs::write(
        dir.join("system/controlDict"),
        format!(
            "{}application rarefoam;\nstartFrom startTime;\nstartTime 0;\nstopAt endTime;\n\
             endTime 1e-5;\ndeltaT 1e-6;\nwriteControl timeStep;\nwriteInterval 5;\n\
             purgeWrite 0;\nwriteFormat ascii;\nwritePrecision 10;\nwriteCompression off;\n\
             timeFormat general;\ntimePrecision 6;\nrunTimeModifiable false;\n",
            header("dictionary", "system", "controlDict")
        ),
    )
    .unwrap();
    fs::write(
        dir.join("constant/axisymmetricProperties"),
        format!(
            "{}radialExtent {r_max};\nmaxRadialWeightingFactor {factor};\n",
            header("dictionary", "constant", "axisymmetricProperties")
        ),
    )
    .unwrap();
    rarefoam(dir, &["blockMesh"]);
}

/// The number after `key` in `line`, up to the next space, ';' or end.
fn number_after(line: &str, key: &str) -> f64 {
    let i = line
        .find(key)
        .unwrap_or_else(|| panic!("'{key}' in: {line}"))
        + key.len();
    let rest = &line[i..];
    let end = rest.find([' ', ';']).unwrap_or(rest.len());
    rest[..end]
        .parse()
        .unwrap_or_else(|e| panic!("{e}: '{}' in {line}", &rest[..end]))
}

#[test]
fn check_reports_the_volume_of_revolution_and_the_radial_weights() {
    let d = tempfile::tempdir().unwrap();
    let c = d.path().join("axi");
    let (l, r, nx, ny, factor, r_max) = (0.02, 0.01, 4, 5, 50.0, 0.01);
    axisymmetric_case(&c, l, r, nx, ny, factor, r_max);
    let out = rarefoam(&c, &["check"]);
    let line = out
        .lines()
        .find(|l| l.starts_with("geometry: 2-D axisymmetric"))
        .unwrap_or_else(|| panic!("no geometry line in:\n{out}"));
    // The cylinder pi R^2 L exactly (Pappus on straight edges is exact; round-off only).
    let v = number_after(line, "volume of revolution ");
    let exact = std::f64::consts::PI * r * r * l;
    assert!((v / exact - 1.0).abs() < 1e-6, "{v} vs {exact} ({line})");
    // The weights 1 + factor r_c / r_max with r_c the cell centre's radius (the area centroid in
    // x-r, dsmcFoam+'s convention, physics.md 7.2), for the first and the last row of cells.
    let dr = r / ny as f64;
    let rc = |r1: f64, r2: f64| 0.5 * (r1 + r2);
    let w_lo = 1.0 + factor * rc(0.0, dr) / r_max;
    let w_hi = 1.0 + factor * rc(r - dr, r) / r_max;
    let lo = number_after(line, "cell weights ");
    let hi = number_after(line, " to ");
    assert!((lo - w_lo).abs() < 1e-4, "{lo} vs {w_lo} ({line})");
    assert!((hi - w_hi).abs() < 1e-4, "{hi} vs {w_hi} ({line})");
}
