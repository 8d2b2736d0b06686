//! Shared helpers for the solid-phase tests: box meshes, cloud cases in a temporary directory.
#![allow(dead_code)]

use rarefoam::config::cloud::CloudConfig;
use rarefoam::foam::mesh_io::Vec3;
use rarefoam::mesh::generate::hex_box;
use rarefoam::mesh::track::TrackMesh;
use rarefoam::scene::StepContext;
use rarefoam::solid::SolidCloud;
use std::fs;
use std::path::Path;
use std::sync::Arc;

pub const HEADER: &str = "FoamFile { version 2.0; format ascii; class dictionary; object x; }\n";

/// A box mesh with every patch of type `kind` ("wall" or "patch").
pub fn box_mesh(n: [usize; 3], lo: [f64; 3], hi: [f64; 3], kind: &str) -> Arc<TrackMesh> {
    let mut m = hex_box(n, Vec3::from(lo), Vec3::from(hi));
    for p in &mut m.patches {
        p.patch_type = kind.to_string();
    }
    Arc::new(TrackMesh::new(m).expect("mesh"))
}

/// A box mesh with the patch types given per patch (xMin xMax yMin yMax zMin zMax).
pub fn box_mesh_types(
    n: [usize; 3],
    lo: [f64; 3],
    hi: [f64; 3],
    kinds: [&str; 6],
) -> Arc<TrackMesh> {
    let mut m = hex_box(n, Vec3::from(lo), Vec3::from(hi));
    for (p, k) in m.patches.iter_mut().zip(kinds) {
        p.patch_type = k.to_string();
    }
    Arc::new(TrackMesh::new(m).expect("mesh"))
}

/// Write `constant/` files into `dir`: `(name, text)`; the FoamFile header is added.
pub fn write_constant(dir: &Path, files: &[(&str, &str)]) {
    let c = dir.join("constant");
    fs::create_dir_all(&c).unwrap();
    for (name, text) in files {
        fs::write(c.join(name), format!("{HEADER}{text}")).unwrap();
    }
}

/// The usual cloud file around the given subModels body and constantProperties.
pub fn cloud_text(constant_properties: &str, sub_models: &str) -> String {
    format!(
        "solution {{ active true; coupled false; transient yes; cellValueSourceCorrection off; }}\n\
         constantProperties {{ {constant_properties} }}\n\
         subModels {{ {sub_models} }}\n"
    )
}

pub fn read_config(dir: &Path, mesh: &TrackMesh) -> rarefoam::foam::Result<CloudConfig> {
    CloudConfig::read(&dir.join("constant"), "kinematicCloud", mesh)
}

pub fn cloud(dir: &Path, mesh: &Arc<TrackMesh>) -> SolidCloud {
    let c = read_config(dir, mesh).expect("config");
    SolidCloud::new(c, mesh.clone()).expect("cloud")
}

pub fn ctx(step: u64, dt: f64) -> StepContext {
    StepContext {
        seed: 12345,
        step,
        time: (step - 1) as f64 * dt,
        dt,
    }
}

/// Run `n` steps starting at step index `first`.
pub fn run(c: &mut SolidCloud, first: u64, n: u64, dt: f64) {
    for s in first..first + n {
        c.advance(&ctx(s, dt)).expect("step");
    }
}

/// A positions file body.
pub fn positions(points: &[[f64; 3]]) -> String {
    let mut s = format!("{}\n(\n", points.len());
    for p in points {
        s.push_str(&format!("({} {} {})\n", p[0], p[1], p[2]));
    }
    s.push_str(")\n");
    s
}

/// A manual injector of the given points' file, fixed diameter.
pub fn manual(file: &str, u0: [f64; 3], d: f64, n_particle: f64) -> String {
    format!(
        "model1 {{ type manualInjection; massTotal 0; parcelBasisType fixed; nParticle \
         {n_particle}; SOI 0; positionsFile \"{file}\"; U0 ({} {} {}); sizeDistribution {{ type \
         fixedValue; fixedValueDistribution {{ value {d}; }} }} }}",
        u0[0], u0[1], u0[2]
    )
}

pub fn rebound_all(e: f64, mu: f64) -> String {
    format!(
        "patchInteractionModel standardWallInteraction; standardWallInteractionCoeffs {{ type \
         rebound; e {e}; mu {mu}; }}"
    )
}
