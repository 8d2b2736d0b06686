//! The function objects rarefoam runs after each step besides the gas's running means:
//! `probes` ([`probes`]) and `wallLoads` ([`wall_loads`]), configured in system/controlDict
//! (`config::functions`). Each writes its rows under `postProcessing/<name>/<start time>/`, as
//! OpenFOAM's function objects do, so that a user plots them against time with the tools they
//! use for OpenFOAM's.

pub mod probes;
pub mod wall_loads;

use crate::config::functions::{self, Every, FunctionConfig, FunctionKind};
use crate::context::RunResult;
use crate::foam::case::{Case, RunTime};
use crate::foam::error::FoamError;
use crate::foam::format::fmt_scalar;
use crate::scene::Scene;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// The function objects of a run.
#[derive(Default)]
pub struct FunctionObjects {
    objects: Vec<Object>,
    /// Digits of the numbers written (the case's `writePrecision`).
    precision: usize,
}

struct Object {
    config: FunctionConfig,
    kind: Kind,
    steps: u64,
}

enum Kind {
    Probes(probes::Probes),
    WallLoads(wall_loads::WallLoads),
}

impl FunctionObjects {
    /// The function objects of the case, their files created under
    /// `postProcessing/<name>/<start time>/`; warnings for the types rarefoam does not run.
    pub fn build(case: &Case, rt: &RunTime, scene: &Scene) -> RunResult<(Self, Vec<String>)> {
        let (configs, warnings) = functions::read(case)?;
        let precision = case.control.write_precision;
        let mut objects = Vec::with_capacity(configs.len());
        for config in configs {
            let dir = case
                .root()
                .join("postProcessing")
                .join(&config.name)
                .join(rt.name());
            let kind = match &config.kind {
                FunctionKind::Probes(p) => Kind::Probes(probes::Probes::new(p, scene, &dir)?),
                FunctionKind::WallLoads(w) => {
                    Kind::WallLoads(wall_loads::WallLoads::new(w, scene, &dir)?)
                }
            };
            objects.push(Object {
                config,
                kind,
                steps: 0,
            });
        }
        Ok((FunctionObjects { objects, precision }, warnings))
    }

    /// After a step of length `dt` that ended at `rt`'s time: gather what the step gave and
    /// write the rows that are due.
    pub fn after_step(&mut self, scene: &Scene, rt: &RunTime, dt: f64) -> RunResult<()> {
        if self.objects.is_empty() {
            return Ok(());
        }
        let time = fmt_scalar(rt.value(), self.precision);
        for o in &mut self.objects {
            if let Kind::WallLoads(w) = &mut o.kind {
                w.gather(scene, dt);
            }
            o.steps += 1;
            let due = match o.config.every {
                Every::Steps(n) => o.steps % n == 0,
                Every::WriteTime => rt.is_write_time(),
            };
            if !due {
                continue;
            }
            let written = match &mut o.kind {
                Kind::Probes(p) => p.write_row(scene, &time, self.precision),
                Kind::WallLoads(w) => w.write_row(&time, self.precision),
            };
            written?;
        }
        Ok(())
    }

    /// The log's lines: what each function object writes, and where.
    pub fn report(&self) -> Vec<String> {
        self.objects
            .iter()
            .map(|o| {
                let what = match &o.kind {
                    Kind::Probes(p) => p.describe(),
                    Kind::WallLoads(w) => w.describe(),
                };
                let when = match o.config.every {
                    Every::Steps(1) => "every step".to_string(),
                    Every::Steps(n) => format!("every {n} steps"),
                    Every::WriteTime => "at write times".to_string(),
                };
                format!("function object {}: {what}, {when}", o.config.name)
            })
            .collect()
    }
}

/// A file of rows under `dir`, created with its header. An existing file of the same name (a
/// rerun from the same start time) is kept: the new one is named `<name>_1`, `<name>_2`, ...
/// (OpenFOAM appends the start time instead, which a rerun from the same time repeats).
pub(crate) fn create_file(dir: &Path, name: &str, header: &str) -> RunResult<BufWriter<File>> {
    std::fs::create_dir_all(dir).map_err(|e| FoamError::io(dir, e))?;
    let mut path: PathBuf = dir.join(name);
    let mut n = 1;
    while path.exists() {
        path = dir.join(format!("{name}_{n}"));
        n += 1;
    }
    let f = File::create(&path).map_err(|e| FoamError::io(&path, e))?;
    let mut w = BufWriter::new(f);
    w.write_all(header.as_bytes())
        .and_then(|_| w.flush())
        .map_err(|e| FoamError::io(&path, e))?;
    Ok(w)
}

/// A vector as OpenFOAM writes it: `(x y z)`.
pub(crate) fn fmt_vector(v: &crate::foam::mesh_io::Vec3, precision: usize) -> String {
    format!(
        "({} {} {})",
        fmt_scalar(v.x, precision),
        fmt_scalar(v.y, precision),
        fmt_scalar(v.z, precision)
    )
}
