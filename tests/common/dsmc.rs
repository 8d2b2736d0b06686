//! Small DSMC cases written from code, and helpers to run the binary on them.
#![allow(dead_code)]

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

pub const BIN: &str = env!("CARGO_BIN_EXE_rarefoam");

/// The collision model the small cases use.
pub const COLLISION: &str = "VariableHardSphere";

pub fn header(class: &str, location: &str, object: &str) -> String {
    format!(
        "FoamFile\n{{\n    version 2.0;\n    format ascii;\n    class {class};\n    location \"{location}\";\n    object {object};\n}}\n"
    )
}

/// Options of [`box_case`].
#[derive(Clone, Debug)]
pub struct BoxCase {
    pub cells: [usize; 3],
    pub size: f64,
    pub n_eq: f64,
    pub density: f64,
    pub end_steps: usize,
    pub write_steps: usize,
    pub dt: f64,
    pub wall_model: String,
    /// Inflow on the x-min and x-max `patch` patches (otherwise all walls).
    pub inflow: bool,
    pub velocity: [f64; 3],
    pub wall_t: f64,
    pub collision: String,
    pub extra_control: String,
    /// Every face of the box is a `patch` (FreeStream on all six sides, no wall).
    pub all_patch: bool,
    /// Number density of dsmcInitialise (default: `density`).
    pub init_density: Option<f64>,
}

impl Default for BoxCase {
    fn default() -> Self {
        BoxCase {
            cells: [8, 6, 6],
            size: 0.1,
            n_eq: 2e14,
            density: 1e20,
            end_steps: 10,
            write_steps: 5,
            dt: 2e-6,
            wall_model: "MaxwellianThermal".into(),
            inflow: true,
            velocity: [1000.0, 0.0, 0.0],
            wall_t: 500.0,
            collision: COLLISION.into(),
            extra_control: String::new(),
            all_patch: false,
            init_density: None,
        }
    }
}

/// Write an argon box case: blockMeshDict, controlDict, dsmcProperties, dsmcInitialiseDict,
/// 0/boundaryT, 0/boundaryU.
pub fn box_case(dir: &Path, o: &BoxCase) {
    fs::create_dir_all(dir.join("system")).unwrap();
    fs::create_dir_all(dir.join("constant")).unwrap();
    fs::create_dir_all(dir.join("0")).unwrap();
    let l = o.size;
    let [nx, ny, nz] = o.cells;
    let (inlet_type, wall_faces) = if o.inflow {
        ("patch", "(0 1 5 4) (3 7 6 2) (0 3 2 1) (4 5 6 7)")
    } else {
        ("wall", "(0 1 5 4) (3 7 6 2) (0 3 2 1) (4 5 6 7)")
    };
    fs::write(
        dir.join("system/blockMeshDict"),
        format!(
            "{}scale 1;\nvertices ( (0 0 0) ({l} 0 0) ({l} {l} 0) (0 {l} 0) (0 0 {l}) ({l} 0 {l}) ({l} {l} {l}) (0 {l} {l}) );\n\
             blocks ( hex (0 1 2 3 4 5 6 7) ({nx} {ny} {nz}) simpleGrading (1 1 1) );\n\
             boundary (\n  flow {{ type {inlet_type}; faces ( (0 4 7 3) (1 2 6 5) {extra} ); }}\n  {walls}\n);\n",
            header("dictionary", "system", "blockMeshDict"),
            extra = if o.all_patch { wall_faces } else { "" },
            walls = if o.all_patch {
                String::new()
            } else {
                format!("walls {{ type wall; faces ( {wall_faces} ); }}")
            }
        ),
    )
    .unwrap();
    fs::write(
        dir.join("system/controlDict"),
        format!(
            "{}application dsmcFoam;\nstartFrom latestTime;\nstartTime 0;\nstopAt endTime;\nendTime {};\ndeltaT {};\n\
             writeControl timeStep;\nwriteInterval {};\npurgeWrite 0;\nwriteFormat ascii;\nwritePrecision 10;\n\
             writeCompression off;\ntimeFormat general;\ntimePrecision 6;\nrunTimeModifiable true;\n{}\n",
            header("dictionary", "system", "controlDict"),
            o.end_steps as f64 * o.dt,
            o.dt,
            o.write_steps,
            o.extra_control
        ),
    )
    .unwrap();
    let inflow = if o.inflow {
        format!("InflowBoundaryModel FreeStream;\nFreeStreamCoeffs {{ numberDensities {{ Ar {}; }} }}\n", o.density)
    } else {
        "InflowBoundaryModel none;\n".to_string()
    };
    fs::write(
        dir.join("constant/dsmcProperties"),
        format!(
            "{}nEquivalentParticles {};\nWallInteractionModel {};\nMixedDiffuseSpecularCoeffs {{ diffuseFraction 0.5; }}\n\
             BinaryCollisionModel {};\nVariableHardSphereCoeffs {{ Tref 273; }}\n{inflow}\
             typeIdList (Ar);\nmoleculeProperties {{ Ar {{ mass 66.3e-27; diameter 4.17e-10; internalDegreesOfFreedom 0; omega 0.81; }} }}\n",
            header("dictionary", "constant", "dsmcProperties"),
            o.n_eq,
            o.wall_model,
            o.collision
        ),
    )
    .unwrap();
    let [u, v, w] = o.velocity;
    // Without inflow the x-min/x-max faces are walls, which may only slide: at rest.
    let flow_u = if o.inflow {
        format!("type fixedValue; value uniform ({u} {v} {w});")
    } else {
        "type noSlip;".to_string()
    };
    fs::write(
        dir.join("system/dsmcInitialiseDict"),
        format!(
            "{}numberDensities {{ Ar {}; }}\ntemperature 300;\nvelocity ({u} {v} {w});\n",
            header("dictionary", "system", "dsmcInitialiseDict"),
            o.init_density.unwrap_or(o.density)
        ),
    )
    .unwrap();
    fs::write(
        dir.join("0/boundaryT"),
        format!(
            "{}dimensions [0 0 0 1 0 0 0];\ninternalField uniform 0;\nboundaryField {{\n  flow {{ type fixedValue; value uniform 300; }}\n  walls {{ type fixedValue; value uniform {}; }}\n}}\n",
            header("volScalarField", "0", "boundaryT"),
            o.wall_t
        ),
    )
    .unwrap();
    fs::write(
        dir.join("0/boundaryU"),
        format!(
            "{}dimensions [0 1 -1 0 0 0 0];\ninternalField uniform (0 0 0);\nboundaryField {{\n  flow {{ {flow_u} }}\n  walls {{ type noSlip; }}\n}}\n",
            header("volVectorField", "0", "boundaryU")
        ),
    )
    .unwrap();
}

/// Run `rarefoam ARGS` in `dir`; panics with the output on failure.
pub fn rarefoam(dir: &Path, args: &[&str]) -> String {
    let out = Command::new(BIN)
        .args(args)
        .arg("-case")
        .arg(dir)
        .output()
        .expect("run rarefoam");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "rarefoam {args:?} failed:\n{text}");
    text
}

/// Run `rarefoam ARGS` expecting failure; returns stderr.
pub fn rarefoam_fails(dir: &Path, args: &[&str]) -> String {
    let out = Command::new(BIN)
        .args(args)
        .arg("-case")
        .arg(dir)
        .output()
        .expect("run rarefoam");
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(
        !out.status.success(),
        "rarefoam {args:?} should have failed:\n{}{err}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert!(!err.contains("panicked"), "panic:\n{err}");
    err
}

/// Mesh and initialise a case.
pub fn prepare(dir: &Path) {
    rarefoam(dir, &["blockMesh"]);
    rarefoam(dir, &["dsmcInitialise"]);
}

/// Set `key value;` in system/controlDict.
pub fn set_control(dir: &Path, key: &str, value: &str) {
    let p = dir.join("system/controlDict");
    let text = fs::read_to_string(&p).unwrap();
    let mut found = false;
    let mut out: Vec<String> = text
        .lines()
        .map(|l| {
            if l.split_whitespace().next() == Some(key) {
                found = true;
                format!("{key} {value};")
            } else {
                l.to_string()
            }
        })
        .collect();
    if !found {
        out.push(format!("{key} {value};"));
    }
    fs::write(&p, out.join("\n") + "\n").unwrap();
}

/// Every file under `dir`, relative, sorted.
pub fn files(dir: &Path) -> Vec<PathBuf> {
    let mut v = Vec::new();
    fn walk(base: &Path, d: &Path, v: &mut Vec<PathBuf>) {
        for e in fs::read_dir(d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(base, &p, v);
            } else {
                v.push(p.strip_prefix(base).unwrap().to_path_buf());
            }
        }
    }
    walk(dir, dir, &mut v);
    v.sort();
    v
}

/// Copy a directory tree.
pub fn copy_dir(from: &Path, to: &Path) {
    fs::create_dir_all(to).unwrap();
    for e in fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let p = e.path();
        let t = to.join(e.file_name());
        if p.is_dir() {
            copy_dir(&p, &t);
        } else {
            fs::copy(&p, &t).unwrap();
        }
    }
}

/// The internal field of a volScalarField file, one value per cell (`uniform` expanded), read
/// with the library's reader.
pub fn cell_values(path: &Path, n_cells: usize) -> Vec<f64> {
    rarefoam::foam::field_io::VolField::read(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .internal_data()
        .expand(n_cells)
}

/// The cloud file: parcels of `w_s` grains of 10 um at rest, T = 150 K, free-molecular drag and
/// heat with the given coupling.
pub fn write_cloud(dir: &Path, coupling: &str, w_s: f64) {
    let (d, rho, cp, tp) = (1e-5, 3000.0, 800.0, 150.0);
    let c = dir.join("constant");
    fs::write(
        c.join("kinematicCloudProperties"),
        format!(
            "{}solution {{ active true; coupled true; transient yes; }}\n\
             constantProperties {{ rho0 {rho}; T0 {tp}; Cp0 {cp}; }}\n\
             subModels {{ particleForces {{ freeMolecularDrag {{ specularFraction 0; \
             thermalAccommodation 1; coupling {coupling}; }} }}\n\
             injectionModels {{ m {{ type manualInjection; parcelBasisType fixed; nParticle {w_s}; \
             SOI 0; positionsFile \"parcelPositions\"; U0 (0 0 0); sizeDistribution {{ type \
             fixedValue; fixedValueDistribution {{ value {d}; }} }} }} }}\n\
             patchInteractionModel standardWallInteraction; standardWallInteractionCoeffs {{ \
             type rebound; e 1; mu 0; }}\nheatTransferModel freeMolecular; }}\n",
            header("dictionary", "constant", "kinematicCloudProperties")
        ),
    )
    .unwrap();
}

/// One parcel at the centre of every interior cell; returns how many.
pub fn write_positions(dir: &Path, o: &BoxCase) -> usize {
    let [nx, ny, nz] = o.cells;
    let h = [o.size / nx as f64, o.size / ny as f64, o.size / nz as f64];
    let mut pts = String::new();
    let mut n = 0;
    for k in 1..nz - 1 {
        for j in 1..ny - 1 {
            for i in 1..nx - 1 {
                pts.push_str(&format!(
                    "({} {} {})\n",
                    (i as f64 + 0.5) * h[0],
                    (j as f64 + 0.5) * h[1],
                    (k as f64 + 0.5) * h[2]
                ));
                n += 1;
            }
        }
    }
    fs::write(
        dir.join("constant/parcelPositions"),
        format!(
            "{}{n}\n(\n{pts})\n",
            header("vectorField", "constant", "parcelPositions")
        ),
    )
    .unwrap();
    n
}
