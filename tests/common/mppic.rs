//! Shared helpers for the MPPIC and sedimentation tests: the tutorial's settling column as a case
//! directory (any cross-section), run in-process or through the binary.
#![allow(dead_code)]

use rarefoam::foam::case::Case;
use rarefoam::mesh::track::TrackMesh;
use rarefoam::solid::SolidCloud;
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::Arc;

pub fn tutorial() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tutorials/sedimentation")
}

/// Grains per parcel, grain diameter (m), column height (m), the tutorial's.
pub const N_GRAINS: f64 = 749.0;
pub const D_P: f64 = 3e-4;
pub const H: f64 = 0.3;
pub const DZ: f64 = 0.3 / 40.0;

/// The tutorial's column with `nxy` x `nxy` x 40 cells of the tutorial's width into `c`, filled at
/// volume fraction `fill` (0.3 in the tutorial; uniform random positions, fixed seed), `end` and
/// `write` in seconds. `edit` changes the kinematicCloudProperties text. Returns (parcels,
/// alpha0).
pub fn column_case(
    c: &Path,
    nxy: usize,
    fill: f64,
    end: f64,
    write: f64,
    edit: impl Fn(String) -> String,
) -> (usize, f64) {
    fs::create_dir_all(c.join("system")).unwrap();
    fs::create_dir_all(c.join("constant")).unwrap();
    let half = 0.0046 * nxy as f64;
    let bm = fs::read_to_string(tutorial().join("system/blockMeshDict"))
        .unwrap()
        .replace("0.069", &half.to_string())
        .replace("(15 15 40)", &format!("({nxy} {nxy} 40)"));
    fs::write(c.join("system/blockMeshDict"), bm).unwrap();
    let steps = (write / 1e-3).round() as usize;
    let cd = fs::read_to_string(tutorial().join("system/controlDict"))
        .unwrap()
        .replace("writeInterval   50;", &format!("writeInterval   {steps};"))
        .replace("endTime         0.6;", &format!("endTime         {end};"));
    fs::write(c.join("system/controlDict"), cd).unwrap();
    fs::copy(tutorial().join("constant/g"), c.join("constant/g")).unwrap();
    let cloud = fs::read_to_string(tutorial().join("constant/kinematicCloudProperties")).unwrap();
    fs::write(c.join("constant/kinematicCloudProperties"), edit(cloud)).unwrap();
    let w = 2.0 * half;
    let v_parcel = N_GRAINS * std::f64::consts::PI * D_P * D_P * D_P / 6.0;
    let n = (fill * w * w * H / v_parcel).round() as usize;
    let alpha0 = n as f64 * v_parcel / (w * w * H);
    let mut s = 12345u64;
    let mut u = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut text = String::from(
        "FoamFile\n{\n    version 2.0;\n    format ascii;\n    class vectorField;\n    object kinematicCloudPositions;\n}\n",
    );
    text.push_str(&format!("{n}\n(\n"));
    let m = 1e-6;
    for _ in 0..n {
        let x = -half + m + (w - 2.0 * m) * u();
        let y = -half + m + (w - 2.0 * m) * u();
        let z = m + (H - 2.0 * m) * u();
        text.push_str(&format!("({x} {y} {z})\n"));
    }
    text.push_str(")\n");
    fs::write(c.join("constant/kinematicCloudPositions"), text).unwrap();
    (n, alpha0)
}

/// Stochastic collisions (with the thermal properties they need) and a regime switch added to
/// the tutorial's cloud text.
pub fn with_regime_switch(text: String, on: f64, off: f64) -> String {
    text.replace(
        "rho0            2500;       // grain density, kg/m3",
        "rho0            2500;       // grain density, kg/m3\n    T0 300;\n    Cp0 800;",
    )
    .replace(
        "stochasticCollisionModel none;",
        &format!(
            "stochasticCollisionModel stochasticHardSphere;\n    stochasticHardSphereCoeffs {{ e \
             0.85; initialRelativeSpeed 0.1; }}\n    regimeSwitch {{ alphaMppic {on}; \
             alphaStochastic {off}; }}"
        ),
    )
}

/// Run the binary with `args` on case `c`; panics with the output on failure.
pub fn run_bin(c: &Path, args: &[&str]) -> String {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_rarefoam"))
        .args(args)
        .arg("-case")
        .arg(c)
        .output()
        .unwrap();
    let log = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "{args:?}: {log}");
    log
}

/// The case's mesh (after blockMesh) and its solid cloud at the start time, in-process.
pub fn engine(c: &Path) -> (Arc<TrackMesh>, SolidCloud) {
    let case = Case::open(c).expect("case");
    let mesh = Arc::new(rarefoam::scene::read_mesh(&case).expect("mesh"));
    let config =
        rarefoam::config::cloud::CloudConfig::read(&case.constant_dir(), "kinematicCloud", &mesh)
            .expect("config");
    let cloud = SolidCloud::new(config, mesh.clone()).expect("cloud");
    (mesh, cloud)
}

/// Layer-averaged profile (40 layers) of a cell field on an `nxy` x `nxy` x 40 column.
pub fn layers(cells: &[f64], nxy: usize) -> Vec<f64> {
    let k = nxy * nxy;
    (0..40)
        .map(|l| cells[l * k..(l + 1) * k].iter().sum::<f64>() / k as f64)
        .collect()
}

/// The bed top: where the layer profile first exceeds 0.3 (alpha_cp / 2) from the top, linearly
/// interpolated within the layer pair.
pub fn bed_top(layers: &[f64]) -> f64 {
    let top = (0..layers.len())
        .rev()
        .find(|&k| layers[k] > 0.3)
        .expect("no layer above half close packing");
    let (lo, hi) = (layers[top], layers.get(top + 1).copied().unwrap_or(0.0));
    (top as f64 + 0.5) * DZ + DZ * (lo - 0.3) / (lo - hi).max(1e-12)
}

/// internalField of a volScalarField file (`uniform`: one value), read with the library's reader.
pub fn internal_field(path: &Path) -> Vec<f64> {
    let f = rarefoam::foam::field_io::VolField::read(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let d = f.internal_data();
    d.expand(d.n_elements().unwrap_or(1))
}
