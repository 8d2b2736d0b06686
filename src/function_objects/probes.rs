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
//! A vector field writes `(x y z)` per point. The values come from the gas's cell sums through
//! the functions that make the written fields (`dsmc::io::CellDensities`), so a probe row at a
//! write time repeats the written value of its cell.

use super::{create_file, fmt_vector};
use crate::config::functions::{ProbeField, ProbesConfig};
use crate::context::RunResult;
use crate::dsmc::gas::Gas;
use crate::dsmc::io::{pressure, CellDensities};
use crate::foam::error::FoamError;
use crate::foam::format::fmt_scalar;
use crate::foam::mesh_io::Vec3;
use crate::scene::Scene;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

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

fn value(field: ProbeField, gas: &Gas, c: usize) -> Value {
    use ProbeField::*;
    let rpv = gas.axi.real_per_volume[c];
    let inst = || CellDensities::of(rpv, &gas.inst[c], 1.0);
    let mean = || CellDensities::of(rpv, &gas.acc.cells[c], gas.acc.steps as f64);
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
        UMean => Value::Vector(mean().flow().map_or(Vec3::zeros(), |f| f.0)),
        TranslationalT => s(mean().flow().map_or(0.0, |f| f.1)),
        P => {
            let m = mean();
            s(m.flow().map_or(0.0, |f| pressure(m.rho_n, f.1)))
        }
    }
}
