//! `type probes`: the gas fields in the cells holding the given points, one file per field in
//! OpenFOAM's probes layout:
//!
//! ```text
//! # Probe 0 (0.01 0.002 0)
//! #        Probe             0
//! #         Time
//! 1e-06    1.2e+20
//! ```
//!
//! A vector field writes `(x y z)` per point. The values are computed from the gas's cell sums
//! by the same arithmetic as the fields `rarefoam run` writes (src/dsmc/io.rs), so a probe row at
//! a write time repeats the written value of its cell.

use super::{create_file, fmt_vector};
use crate::config::functions::{ProbeField, ProbesConfig};
use crate::context::RunResult;
use crate::dsmc::gas::{CellSum, Gas};
use crate::dsmc::models::KB;
use crate::foam::error::FoamError;
use crate::foam::format::fmt_scalar;
use crate::foam::mesh_io::Vec3;
use crate::scene::Scene;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// OpenFOAM's VSMALL: below it a cell counts as empty (zero means), as in the written fields.
const VSMALL: f64 = 1e-300;

pub struct Probes {
    fields: Vec<ProbeField>,
    cells: Vec<usize>,
    files: Vec<(PathBuf, BufWriter<File>)>,
}

/// A probed value.
enum Value {
    Scalar(f64),
    Vector(Vec3),
}

impl Probes {
    /// Locate the points (an error names a point outside the mesh) and create one file per
    /// field with its header.
    pub fn new(cfg: &ProbesConfig, scene: &Scene, dir: &Path) -> RunResult<Probes> {
        if scene.gas.is_none() {
            let loc = &cfg.locations[0].1;
            return Err(FoamError::at(
                loc,
                "probes sample the gas fields, and this case has no gas (constant/dsmcProperties)",
            )
            .into());
        }
        let mut cells = Vec::with_capacity(cfg.locations.len());
        let mut header = String::new();
        for (i, (x, loc)) in cfg.locations.iter().enumerate() {
            let t = scene.mesh.locate(x).map_err(|_| {
                FoamError::at(
                    loc,
                    format!(
                        "probe location {i} ({} {} {}) lies outside the mesh",
                        x.x, x.y, x.z
                    ),
                )
            })?;
            cells.push(t.cell as usize);
            header.push_str(&format!("# Probe {i} ({} {} {})\n", x.x, x.y, x.z));
        }
        header.push_str(&format!("# {:>12}", "Probe"));
        for i in 0..cells.len() {
            header.push_str(&format!(" {i:>14}"));
        }
        header.push_str(&format!("\n# {:>12}\n", "Time"));
        let mut files = Vec::with_capacity(cfg.fields.len());
        for f in &cfg.fields {
            let name = f.to_string();
            files.push((dir.join(&name), create_file(dir, &name, &header)?));
        }
        Ok(Probes {
            fields: cfg.fields.clone(),
            cells,
            files,
        })
    }

    pub fn describe(&self) -> String {
        let names: Vec<String> = self.fields.iter().map(|f| f.to_string()).collect();
        format!(
            "probes of {} at {} points",
            names.join(" "),
            self.cells.len()
        )
    }

    /// One row per field: the time and the value at each point.
    pub fn write_row(&mut self, scene: &Scene, time: &str, precision: usize) -> RunResult<()> {
        let gas = scene
            .gas
            .as_ref()
            .expect("probes are built for a scene with gas");
        for (field, (path, w)) in self.fields.iter().zip(&mut self.files) {
            let mut row = format!("{time:>14}");
            for &c in &self.cells {
                let v = match value(*field, gas, c) {
                    Value::Scalar(x) => fmt_scalar(x, precision),
                    Value::Vector(v) => fmt_vector(&v, precision),
                };
                row.push_str(&format!(" {v:>14}"));
            }
            row.push('\n');
            w.write_all(row.as_bytes())
                .and_then(|_| w.flush())
                .map_err(|e| FoamError::io(path.clone(), e))?;
        }
        Ok(())
    }
}

/// The cell sums' densities as the written fields have them: `sum Fn w_c / (V_c steps)`.
struct Densities {
    rho_n: f64,
    rho_m: f64,
    dsmc_rho_n: f64,
    lke: f64,
    mom: Vec3,
}

fn densities(gas: &Gas, s: &CellSum, c: usize, steps: f64) -> Densities {
    let w = if steps > 0.0 {
        gas.axi.real_per_volume[c] / steps
    } else {
        0.0
    };
    Densities {
        rho_n: s.n * w,
        rho_m: s.mass * w,
        dsmc_rho_n: if steps > 0.0 { s.n / steps } else { 0.0 },
        lke: s.lke * w,
        mom: s.mom * w,
    }
}

fn value(field: ProbeField, gas: &Gas, c: usize) -> Value {
    use ProbeField::*;
    let inst = || densities(gas, &gas.inst[c], c, 1.0);
    let mean = || densities(gas, &gas.acc.cells[c], c, gas.acc.steps as f64);
    let s = Value::Scalar;
    match field {
        RhoN => s(inst().rho_n),
        RhoM => s(inst().rho_m),
        DsmcRhoN => s(inst().dsmc_rho_n),
        LinearKE => s(inst().lke),
        Momentum => Value::Vector(inst().mom),
        RhoNMean => s(mean().rho_n),
        RhoMMean => s(mean().rho_m),
        DsmcRhoNMean => s(mean().dsmc_rho_n),
        LinearKEMean => s(mean().lke),
        MomentumMean => Value::Vector(mean().mom),
        UMean => Value::Vector(derived(&mean()).map_or(Vec3::zeros(), |d| d.0)),
        TranslationalT => s(derived(&mean()).map_or(0.0, |d| d.1)),
        P => s(derived(&mean()).map_or(0.0, |d| d.2 * KB * d.1)),
    }
}

/// (U, T_tr, n) of the means, `None` where the cell sampled nothing (the fields write zero).
fn derived(m: &Densities) -> Option<(Vec3, f64, f64)> {
    let rn = m.rho_n;
    if rn <= VSMALL || m.rho_m <= VSMALL {
        return None;
    }
    let u = m.mom / m.rho_m;
    let thermal = m.lke - 0.5 * m.rho_m * u.norm_squared();
    Some((u, 2.0 / (3.0 * KB * rn) * thermal, rn))
}
