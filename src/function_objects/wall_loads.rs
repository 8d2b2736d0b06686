//! `type wallLoads`: per named patch, the force (N) and the power (W) the gas and the grains
//! give it, each row the mean over the steps since the previous row, in two files:
//!
//! ```text
//! # wallLoads: force on the patches, N (mean over the steps since the previous row)
//! # Time  bottom:gas  bottom:grains
//! 1e-06  (0.12 0 0)  (0.003 0 0)
//! ```
//!
//! and `power.dat` with a number per column. The gas's loads are its wall fluxes of the last
//! step (`Gas::wall_fd`, `Gas::wall_q`: per unit area, as the written `fD` and `q`) times the
//! face areas; the grains' are the impulse and kinetic energy the parcels lost on the patch
//! (`SolidCloud::wall_loads`) over the step. In the 2-D axisymmetric mode both are loads on
//! the whole surface of revolution: the radial components cancel and only x is kept.

use super::{create_file, fmt_vector};
use crate::config::functions::WallLoadsConfig;
use crate::context::RunResult;
use crate::foam::error::FoamError;
use crate::foam::format::fmt_scalar;
use crate::foam::mesh_io::Vec3;
use crate::mesh::boundary::PatchKind;
use crate::scene::Scene;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

pub struct WallLoads {
    patches: Vec<usize>,
    names: Vec<String>,
    /// Sums over the steps since the last row of force dt (N s) and power dt (J).
    gas_impulse: Vec<Vec3>,
    gas_energy: Vec<f64>,
    grain_impulse: Vec<Vec3>,
    grain_energy: Vec<f64>,
    time: f64,
    force: (PathBuf, BufWriter<File>),
    power: (PathBuf, BufWriter<File>),
}

impl WallLoads {
    /// Resolve the patch names (an unknown one is an error listing the mesh's wall patches)
    /// and create `force.dat` and `power.dat`.
    pub fn new(cfg: &WallLoadsConfig, scene: &Scene, dir: &Path) -> RunResult<WallLoads> {
        let b = &scene.mesh.boundary;
        let mut patches = Vec::with_capacity(cfg.patches.len());
        for (name, loc) in &cfg.patches {
            let Some(p) = b.names.iter().position(|n| n == name) else {
                let walls: Vec<&str> = b
                    .names
                    .iter()
                    .zip(&b.kinds)
                    .filter(|(_, k)| matches!(k, PatchKind::Wall))
                    .map(|(n, _)| n.as_str())
                    .collect();
                return Err(FoamError::at_key(
                    loc,
                    "patches",
                    format!(
                        "the mesh has no patch '{name}'; its wall patches: {}",
                        walls.join(", ")
                    ),
                )
                .into());
            };
            patches.push(p);
        }
        let names: Vec<String> = cfg.patches.iter().map(|p| p.0.clone()).collect();
        let columns = |unit: &str| {
            let cols: Vec<String> = names
                .iter()
                .flat_map(|n| [format!("{n}:gas"), format!("{n}:grains")])
                .collect();
            format!(
                "# wallLoads: {unit} (mean over the steps since the previous row)\n# Time  {}\n",
                cols.join("  ")
            )
        };
        let n = patches.len();
        Ok(WallLoads {
            force: (
                dir.join("force.dat"),
                create_file(dir, "force.dat", &columns("force on the patches, N"))?,
            ),
            power: (
                dir.join("power.dat"),
                create_file(dir, "power.dat", &columns("power to the patches, W"))?,
            ),
            patches,
            names,
            gas_impulse: vec![Vec3::zeros(); n],
            gas_energy: vec![0.0; n],
            grain_impulse: vec![Vec3::zeros(); n],
            grain_energy: vec![0.0; n],
            time: 0.0,
        })
    }

    pub fn describe(&self) -> String {
        format!(
            "force and power of the gas and the grains on {}",
            self.names.join(", ")
        )
    }

    /// Add the loads of a step of length `dt`.
    pub fn gather(&mut self, scene: &Scene, dt: f64) {
        let mesh = &scene.mesh;
        let axisymmetric = mesh.axi.is_some();
        let n_internal = mesh.boundary.n_internal_faces;
        for (k, &p) in self.patches.iter().enumerate() {
            if let Some(g) = &scene.gas {
                let start = mesh.boundary.starts[p] - n_internal;
                let end = start + mesh.mesh.patches[p].n_faces;
                let mut f = Vec3::zeros();
                let mut q = 0.0;
                for b in start..end {
                    f += g.wall_fd[b] * g.axi.bface_area[b];
                    q += g.wall_q[b] * g.axi.bface_area[b];
                }
                if axisymmetric {
                    f.y = 0.0;
                    f.z = 0.0;
                }
                self.gas_impulse[k] += f * dt;
                self.gas_energy[k] += q * dt;
            }
            if let Some(c) = &scene.cloud {
                if let Some(i) = c.wall_loads.impulse.get(p) {
                    self.grain_impulse[k] += *i;
                    self.grain_energy[k] += c.wall_loads.energy[p];
                }
            }
        }
        self.time += dt;
    }

    /// One row in each file: the mean force and power since the previous row; then start anew.
    pub fn write_row(&mut self, time: &str, precision: usize) -> RunResult<()> {
        let inv = if self.time > 0.0 {
            1.0 / self.time
        } else {
            0.0
        };
        let mut force = time.to_string();
        let mut power = time.to_string();
        for k in 0..self.patches.len() {
            for (i, e) in [
                (self.gas_impulse[k], self.gas_energy[k]),
                (self.grain_impulse[k], self.grain_energy[k]),
            ] {
                force.push_str("  ");
                force.push_str(&fmt_vector(&(i * inv), precision));
                power.push_str("  ");
                power.push_str(&fmt_scalar(e * inv, precision));
            }
        }
        for ((path, w), row) in [(&mut self.force, force), (&mut self.power, power)] {
            w.write_all(row.as_bytes())
                .and_then(|_| w.write_all(b"\n"))
                .and_then(|_| w.flush())
                .map_err(|e| FoamError::io(path.clone(), e))?;
        }
        self.gas_impulse.fill(Vec3::zeros());
        self.gas_energy.fill(0.0);
        self.grain_impulse.fill(Vec3::zeros());
        self.grain_energy.fill(0.0);
        self.time = 0.0;
        Ok(())
    }
}
