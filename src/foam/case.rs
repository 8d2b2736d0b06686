//! The case directory and time control, as OpenFOAM v1912's `Time` class does it.
//!
//! - [`Case::open`] checks the directory and reads `system/controlDict` into a typed [`ControlDict`].
//! - [`time_name`] names a time directory exactly as `Time::timeName` does (`general` is C's `%g`).
//! - [`Case::times`] lists the time directories as `fileOperation::findTimes` does (a directory
//!   whose whole name reads as a number; sorted by value; `constant`, `0.orig`, hidden names out).
//! - [`RunTime`] is the time loop state of `Time::operator++`: the write decision per
//!   `writeControl` (`writeTimeIndex` logic for `runTime`/`adjustableRunTime`), `stopAt`, the
//!   automatic increase of the time precision when a time name would not change, `purgeWrite`.
//! - [`TimeWriter`] writes a time directory atomically: everything goes into a hidden
//!   `<case>/.<time>.tmp-<pid>` directory that is renamed to `<case>/<time>` when complete.

use super::dict::Dict;
use super::error::{FoamError, Result};
use super::format::{fmt_scalar, foam_header, FOOTER};
use std::collections::VecDeque;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

/// OpenFOAM's `Time::maxPrecision_` (`3 - log10(SMALL)` with `SMALL = 1e-15`).
pub const MAX_TIME_PRECISION: usize = 18;
/// OpenFOAM's `SMALL` for double precision.
const SMALL: f64 = 1e-15;

/// `startFrom`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StartFrom {
    FirstTime,
    StartTime,
    LatestTime,
}

/// `stopAt`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopAt {
    EndTime,
    WriteNow,
    NoWriteNow,
    NextWrite,
}

/// `writeControl` (`clockTime` and `cpuTime` are refused: a run must write the same times on
/// every machine).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WriteControl {
    /// `none`: the write control never asks for a write (`writeNow` still does).
    None,
    TimeStep,
    RunTime,
    AdjustableRunTime,
}

/// `writeFormat`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WriteFormat {
    Ascii,
    Binary,
}

/// `timeFormat`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TimeFormat {
    General,
    Fixed,
    Scientific,
}

/// How files are written: format, precision and compression (OpenFOAM's `IOstreamOption` plus
/// the stream precision).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct WriteOptions {
    pub format: WriteFormat,
    /// Significant digits of ascii numbers (`writePrecision`).
    pub precision: usize,
    /// gzip the files (`writeCompression`); never together with binary (OpenFOAM disables it).
    pub compress: bool,
}

impl Default for WriteOptions {
    fn default() -> Self {
        WriteOptions {
            format: WriteFormat::Ascii,
            precision: 6,
            compress: false,
        }
    }
}

impl WriteOptions {
    pub fn binary(&self) -> bool {
        self.format == WriteFormat::Binary
    }
}

/// `system/controlDict`, typed.
#[derive(Clone, Debug, PartialEq)]
pub struct ControlDict {
    /// The file it was read from.
    pub path: PathBuf,
    pub application: Option<String>,
    pub start_from: StartFrom,
    /// `startTime` (required with `startFrom startTime`; 0 otherwise when absent).
    pub start_time: f64,
    pub stop_at: StopAt,
    pub end_time: f64,
    pub delta_t: f64,
    pub write_control: WriteControl,
    pub write_interval: f64,
    pub purge_write: usize,
    pub write_format: WriteFormat,
    pub write_precision: usize,
    /// As written in the file; see [`ControlDict::write_options`] for the effective setting.
    pub write_compression: bool,
    pub time_format: TimeFormat,
    pub time_precision: usize,
    pub run_time_modifiable: bool,
    /// `adjustTimeStep` (solvers that adapt their time step): on restart the time step is
    /// taken from `<start>/uniform/time`, as OpenFOAM does.
    pub adjust_time_step: bool,
    /// `maxCo` and `maxDeltaT`, when given (used by solvers that adapt their time step).
    pub max_co: Option<f64>,
    pub max_delta_t: Option<f64>,
    /// `seed`: the root of every random stream of the run (`crate::rng`), 1 when absent; not a
    /// physical parameter: the same case and seed give the same result for any thread count.
    pub seed: u64,
    /// Notes about settings that were adjusted as OpenFOAM adjusts them (binary + compression).
    pub warnings: Vec<String>,
}

const START_FROM: &[&str] = &["firstTime", "startTime", "latestTime"];
const STOP_AT: &[&str] = &["endTime", "writeNow", "noWriteNow", "nextWrite"];
const WRITE_CONTROL: &[&str] = &[
    "timeStep",
    "runTime",
    "adjustableRunTime",
    "adjustable",
    "none",
    "clockTime",
    "cpuTime",
];
const WRITE_FORMAT: &[&str] = &["ascii", "binary"];
const COMPRESSION: &[&str] = &[
    "on",
    "off",
    "true",
    "false",
    "yes",
    "no",
    "compressed",
    "uncompressed",
];
const TIME_FORMAT: &[&str] = &["general", "fixed", "scientific"];

impl ControlDict {
    /// Read and check `path` (normally `<case>/system/controlDict`).
    pub fn read(path: &Path) -> Result<ControlDict> {
        let dict = Dict::read(path)?;
        Self::from_dict(&dict, path)
    }

    /// Build from a parsed dictionary; `path` is recorded for messages.
    pub fn from_dict(d: &Dict, path: &Path) -> Result<ControlDict> {
        let mut warnings = Vec::new();
        let application = d.lookup_opt::<String>("application")?;
        let start_from = match opt_choice(d, "startFrom", START_FROM)? {
            None | Some("latestTime") => StartFrom::LatestTime,
            Some("firstTime") => StartFrom::FirstTime,
            Some(_) => StartFrom::StartTime,
        };
        let start_time = if start_from == StartFrom::StartTime {
            d.lookup::<f64>("startTime")?
        } else {
            d.lookup_opt::<f64>("startTime")?.unwrap_or(0.0)
        };
        let stop_at = match opt_choice(d, "stopAt", STOP_AT)? {
            None | Some("endTime") => StopAt::EndTime,
            Some("writeNow") => StopAt::WriteNow,
            Some("noWriteNow") => StopAt::NoWriteNow,
            Some(_) => StopAt::NextWrite,
        };
        let end_time = d.lookup::<f64>("endTime")?;
        let delta_t = d.lookup::<f64>("deltaT")?;
        if !(delta_t.is_finite() && delta_t > 0.0) {
            return Err(value_error(d, "deltaT", "must be a positive number"));
        }
        let write_control = match opt_choice(d, "writeControl", WRITE_CONTROL)? {
            None | Some("timeStep") => WriteControl::TimeStep,
            Some("runTime") => WriteControl::RunTime,
            Some("adjustableRunTime" | "adjustable") => WriteControl::AdjustableRunTime,
            Some("none") => WriteControl::None,
            Some(other) => {
                return Err(value_error(
                    d,
                    "writeControl",
                    &format!(
                        "'{other}' is not supported: writes driven by wall-clock or CPU time \
                         differ from machine to machine; use timeStep, runTime or \
                         adjustableRunTime"
                    ),
                ))
            }
        };
        let write_interval = d.lookup::<f64>("writeInterval")?;
        if !(write_interval.is_finite() && write_interval > 0.0) {
            return Err(value_error(d, "writeInterval", "must be a positive number"));
        }
        if write_control == WriteControl::TimeStep
            && (write_interval < 1.0 || write_interval.fract() != 0.0)
        {
            return Err(value_error(
                d,
                "writeInterval",
                "with writeControl timeStep it is a number of time steps: a whole number >= 1",
            ));
        }
        let purge_write = match d.lookup_opt::<i64>("purgeWrite")? {
            None => 0,
            Some(n) if n >= 0 => n as usize,
            Some(_) => {
                return Err(value_error(
                    d,
                    "purgeWrite",
                    "must be >= 0 (0 keeps every time)",
                ))
            }
        };
        let write_format = match opt_choice(d, "writeFormat", WRITE_FORMAT)? {
            Some("binary") => WriteFormat::Binary,
            _ => WriteFormat::Ascii,
        };
        let write_precision = precision_entry(d, "writePrecision", 6, 30)?;
        let write_compression = matches!(
            opt_choice(d, "writeCompression", COMPRESSION)?,
            Some("on" | "true" | "yes" | "compressed")
        );
        if write_compression && write_format == WriteFormat::Binary {
            warnings.push(format!(
                "{}: writeCompression is disabled with writeFormat binary (as OpenFOAM does: \
                 inefficient/ineffective)",
                path.display()
            ));
        }
        let time_format = match opt_choice(d, "timeFormat", TIME_FORMAT)? {
            Some("fixed") => TimeFormat::Fixed,
            Some("scientific") => TimeFormat::Scientific,
            _ => TimeFormat::General,
        };
        let time_precision = precision_entry(d, "timePrecision", 6, MAX_TIME_PRECISION)?;
        let run_time_modifiable = d.lookup_opt::<bool>("runTimeModifiable")?.unwrap_or(true);
        let adjust_time_step = d.lookup_opt::<bool>("adjustTimeStep")?.unwrap_or(false);
        let max_co = d.lookup_opt::<f64>("maxCo")?;
        let max_delta_t = d.lookup_opt::<f64>("maxDeltaT")?;
        for (k, v) in [("maxCo", max_co), ("maxDeltaT", max_delta_t)] {
            if v.is_some_and(|x| !(x.is_finite() && x > 0.0)) {
                return Err(value_error(d, k, "must be a positive number"));
            }
        }
        let seed = match d.lookup_opt::<i64>("seed")? {
            None => 1,
            Some(s) if s >= 0 => s as u64,
            Some(s) => {
                return Err(FoamError::at_key(
                    &d.entry("seed")?.key_loc,
                    "seed",
                    format!("the run seed must be a non-negative integer, not {s}"),
                ))
            }
        };
        Ok(ControlDict {
            path: path.to_path_buf(),
            application,
            start_from,
            start_time,
            stop_at,
            end_time,
            delta_t,
            write_control,
            write_interval,
            purge_write,
            write_format,
            write_precision,
            write_compression,
            time_format,
            time_precision,
            run_time_modifiable,
            adjust_time_step,
            max_co,
            max_delta_t,
            seed,
            warnings,
        })
    }

    /// A control dictionary built in code: the given time stepping and write control, OpenFOAM's
    /// defaults for the rest (startTime 0, stopAt endTime, ascii, writePrecision 6, general
    /// time names with timePrecision 6).
    pub fn new(
        delta_t: f64,
        end_time: f64,
        write_control: WriteControl,
        write_interval: f64,
    ) -> Self {
        ControlDict {
            path: PathBuf::from("<built in code>"),
            application: None,
            start_from: StartFrom::StartTime,
            start_time: 0.0,
            stop_at: StopAt::EndTime,
            end_time,
            delta_t,
            write_control,
            write_interval,
            purge_write: 0,
            write_format: WriteFormat::Ascii,
            write_precision: 6,
            write_compression: false,
            time_format: TimeFormat::General,
            time_precision: 6,
            run_time_modifiable: false,
            adjust_time_step: false,
            max_co: None,
            max_delta_t: None,
            seed: 1,
            warnings: Vec::new(),
        }
    }

    /// The effective write options (compression is off for binary, as in OpenFOAM).
    pub fn write_options(&self) -> WriteOptions {
        WriteOptions {
            format: self.write_format,
            precision: self.write_precision,
            compress: self.write_compression && self.write_format == WriteFormat::Ascii,
        }
    }

    /// The name of time `t` with the configured format and precision (no precision increase).
    pub fn time_name(&self, t: f64) -> String {
        time_name(t, self.time_format, self.time_precision)
    }
}

fn opt_choice<'a>(d: &Dict, key: &str, choices: &[&'a str]) -> Result<Option<&'a str>> {
    if d.contains(key) {
        d.lookup_choice(key, choices).map(Some)
    } else {
        Ok(None)
    }
}

fn value_error(d: &Dict, key: &str, msg: &str) -> FoamError {
    match d.value(key) {
        Ok(v) => FoamError::at_key(&v.loc, key, msg),
        Err(e) => e,
    }
}

fn precision_entry(d: &Dict, key: &str, default: usize, max: usize) -> Result<usize> {
    match d.lookup_opt::<i64>(key)? {
        None => Ok(default),
        Some(p) if p >= 1 && p as usize <= max => Ok(p as usize),
        Some(_) => Err(value_error(
            d,
            key,
            &format!("must be a whole number from 1 to {max}"),
        )),
    }
}

/// The name of time `t` as `Time::timeName(t, precision)` writes it: an `ostringstream` with the
/// `timeFormat` float field and `precision` (general = `%.{p}g`, fixed = `%.{p}f`, scientific =
/// `%.{p}e`).
pub fn time_name(t: f64, format: TimeFormat, precision: usize) -> String {
    match format {
        TimeFormat::General => fmt_scalar(t, precision),
        TimeFormat::Fixed => {
            if t.is_finite() {
                format!("{:.*}", precision, t)
            } else {
                fmt_scalar(t, precision)
            }
        }
        TimeFormat::Scientific => fmt_scientific(t, precision),
    }
}

/// C's `%.{p}e`: `1.500e-06`, `2.000e+01`.
pub fn fmt_scientific(x: f64, precision: usize) -> String {
    if !x.is_finite() {
        return fmt_scalar(x, 6);
    }
    let s = format!("{:.*e}", precision, x);
    let (m, e) = s.split_once('e').expect("exponent in {:e} output");
    let e: i32 = e.parse().expect("integer exponent");
    let sign = if e < 0 { '-' } else { '+' };
    format!("{m}e{sign}{:02}", e.abs())
}

/// Read a time directory name as OpenFOAM's `readScalar` does: the whole name must be a number
/// (trailing white space allowed).
pub fn parse_time_name(name: &str) -> Option<f64> {
    let s = name.trim_end();
    if s.is_empty() || s.starts_with(char::is_whitespace) {
        return None;
    }
    // strtod accepts what Rust accepts for decimal numbers, plus inf/nan spellings that Rust
    // also accepts; an explicit '+' is fine for both.
    s.parse::<f64>().ok()
}

/// One time directory: its value and its name as found on disk.
#[derive(Clone, Debug, PartialEq)]
pub struct Instant {
    pub value: f64,
    pub name: String,
}

/// An OpenFOAM case directory.
#[derive(Clone, Debug)]
pub struct Case {
    root: PathBuf,
    pub control: ControlDict,
    /// Modification time of system/controlDict when it was read (for `runTimeModifiable`).
    control_mtime: Option<std::time::SystemTime>,
}

impl Case {
    /// Open a case: the directory must exist and hold `system/controlDict`, which is read.
    pub fn open(dir: &Path) -> Result<Case> {
        let meta = fs::metadata(dir).map_err(|e| {
            if e.kind() == std::io::ErrorKind::NotFound {
                FoamError::file(dir, "the case directory does not exist")
            } else {
                FoamError::io(dir, e)
            }
        })?;
        if !meta.is_dir() {
            return Err(FoamError::file(dir, "the case path is not a directory"));
        }
        let cd = dir.join("system").join("controlDict");
        if !cd.is_file() && !dir.join("system").join("controlDict.gz").is_file() {
            return Err(FoamError::file(
                dir,
                "not an OpenFOAM case: system/controlDict is missing",
            ));
        }
        let control_mtime = control_dict_mtime(dir);
        let control = ControlDict::read(&cd)?;
        Ok(Case {
            root: dir.to_path_buf(),
            control,
            control_mtime,
        })
    }

    /// With `runTimeModifiable`, read system/controlDict again if it changed since it was read;
    /// returns whether it was re-read. A run applies the new settings with
    /// [`RunTime::apply_control`]. An error in the edited file is returned (the old settings
    /// stay).
    pub fn reread_control_if_modified(&mut self) -> Result<bool> {
        if !self.control.run_time_modifiable {
            return Ok(false);
        }
        let now = control_dict_mtime(&self.root);
        if now.is_none() || now == self.control_mtime {
            return Ok(false);
        }
        let control = ControlDict::read(&self.root.join("system").join("controlDict"))?;
        self.control = control;
        self.control_mtime = now;
        Ok(true)
    }

    /// Undo what a killed write left behind: a time directory swapped out (`.NAME.old-PID`)
    /// whose replacement never arrived is put back; staging directories (`.NAME.tmp-PID`) of
    /// dead writes, purged times not yet deleted (`.NAME.purge-PID`) and old copies whose time
    /// is present are removed. Returns one line per
    /// action, for the log. Called at the start of a run, never by read-only commands.
    pub fn recover_interrupted_writes(&self) -> Result<Vec<String>> {
        let mut done = Vec::new();
        let me = std::process::id().to_string();
        let rd = fs::read_dir(&self.root).map_err(|e| FoamError::io(&self.root, e))?;
        let mut entries: Vec<(String, PathBuf)> = rd
            .flatten()
            .map(|e| (e.file_name().to_string_lossy().to_string(), e.path()))
            .collect();
        entries.sort();
        for (name, path) in entries {
            let Some(rest) = name.strip_prefix('.') else {
                continue;
            };
            for tag in [".old-", ".tmp-", ".purge-"] {
                let Some(pos) = rest.rfind(tag) else {
                    continue;
                };
                let (time, pid) = (&rest[..pos], &rest[pos + tag.len()..]);
                if parse_time_name(time).is_none() || pid == me || !path.is_dir() {
                    continue;
                }
                let fin = self.root.join(time);
                if tag == ".old-" && !fin.exists() {
                    fs::rename(&path, &fin).map_err(|e| FoamError::io(&path, e))?;
                    done.push(format!(
                        "restored time {time} from {name} (a write of it was interrupted)"
                    ));
                } else {
                    fs::remove_dir_all(&path).map_err(|e| FoamError::io(&path, e))?;
                    done.push(format!("removed {name}, left by an interrupted write"));
                }
            }
        }
        Ok(done)
    }

    /// A case with a control dictionary built in code (tests, tools).
    pub fn with_control(dir: &Path, control: ControlDict) -> Case {
        Case {
            root: dir.to_path_buf(),
            control,
            control_mtime: None,
        }
    }

    pub fn root(&self) -> &Path {
        &self.root
    }
    pub fn system_dir(&self) -> PathBuf {
        self.root.join("system")
    }
    pub fn constant_dir(&self) -> PathBuf {
        self.root.join("constant")
    }
    pub fn poly_mesh_dir(&self) -> PathBuf {
        self.root.join("constant").join("polyMesh")
    }
    pub fn time_dir(&self, name: &str) -> PathBuf {
        self.root.join(name)
    }

    /// The time directories (without `constant`), sorted by value.
    pub fn times(&self) -> Result<Vec<Instant>> {
        list_times(&self.root)
    }

    /// The latest time directory, if there is one.
    pub fn latest_time(&self) -> Result<Option<Instant>> {
        Ok(self.times()?.pop())
    }

    /// The start time per `startFrom`: `firstTime` is the earliest time directory, `latestTime`
    /// the latest one (0 when there is none, as in OpenFOAM), `startTime` the given value.
    pub fn start_time_value(&self) -> Result<f64> {
        Ok(match self.control.start_from {
            StartFrom::StartTime => self.control.start_time,
            StartFrom::FirstTime => self.times()?.first().map_or(0.0, |i| i.value),
            StartFrom::LatestTime => self.times()?.last().map_or(0.0, |i| i.value),
        })
    }

    /// The existing time directory whose value equals `value` (OpenFOAM's `findInstancePath`:
    /// equal within 1e-15, whatever the formatting of the name), if any.
    pub fn find_time_dir(&self, value: f64) -> Result<Option<String>> {
        Ok(self
            .times()?
            .into_iter()
            .rev()
            .find(|i| (i.value - value).abs() < SMALL)
            .map(|i| i.name))
    }

    /// Remove a time directory safely: it is first renamed to a hidden name (so that no reader
    /// ever sees it half removed), then deleted.
    pub fn remove_time(&self, name: &str) -> Result<()> {
        remove_time_dir(&self.root, name)
    }
}

fn control_dict_mtime(root: &Path) -> Option<std::time::SystemTime> {
    let p = root.join("system").join("controlDict");
    fs::metadata(&p)
        .or_else(|_| fs::metadata(p.with_extension("gz")))
        .and_then(|m| m.modified())
        .ok()
}

/// List the time directories of `root` as OpenFOAM's `findTimes` does: directories whose whole
/// name reads as a number, sorted by value (hidden names, `constant`, `0.orig` are not times).
pub fn list_times(root: &Path) -> Result<Vec<Instant>> {
    let rd = fs::read_dir(root).map_err(|e| FoamError::io(root, e))?;
    let mut out = Vec::new();
    for entry in rd {
        let entry = entry.map_err(|e| FoamError::io(root, e))?;
        let name = match entry.file_name().into_string() {
            Ok(n) => n,
            Err(_) => continue,
        };
        if name.starts_with('.') {
            continue;
        }
        let is_dir = entry
            .file_type()
            .map(|t| t.is_dir() || (t.is_symlink() && entry.path().is_dir()))
            .unwrap_or(false);
        if !is_dir {
            continue;
        }
        if let Some(value) = parse_time_name(&name) {
            out.push(Instant { value, name });
        }
    }
    out.sort_by(|a, b| {
        a.value
            .total_cmp(&b.value)
            .then_with(|| a.name.cmp(&b.name))
    });
    Ok(out)
}

fn remove_time_dir(root: &Path, name: &str) -> Result<()> {
    let dir = root.join(name);
    if !dir.exists() {
        return Ok(());
    }
    let hidden = root.join(format!(".{name}.purge-{}", std::process::id()));
    if hidden.exists() {
        fs::remove_dir_all(&hidden).map_err(|e| FoamError::io(&hidden, e))?;
    }
    fs::rename(&dir, &hidden).map_err(|e| FoamError::io(&dir, e))?;
    fs::remove_dir_all(&hidden).map_err(|e| FoamError::io(&hidden, e))
}

/// The time loop state, as OpenFOAM's `Time` keeps it: value, index, name, the time step and the
/// previous one, the write decision and the time-name precision (which grows when two different
/// times would get the same name).
#[derive(Clone, Debug)]
pub struct RunTime {
    write_control: WriteControl,
    write_interval: f64,
    stop_at: StopAt,
    purge_write: usize,
    time_format: TimeFormat,
    precision: usize,
    start_time: f64,
    end_time: f64,
    value: f64,
    index: i64,
    start_index: i64,
    name: String,
    delta_t: f64,
    delta_t0: f64,
    delta_t_save: f64,
    /// The solver changed the time step ([`RunTime::set_delta_t`]): a re-read controlDict
    /// does not reset it (OpenFOAM's `deltaTchanged_`).
    delta_t_changed: bool,
    write_time_index: i64,
    write_time: bool,
    previous_writes: VecDeque<String>,
    /// The directory the start time is read from (may be named differently from the time name,
    /// e.g. `0` for `0.000000` in fixed format).
    start_dir: Option<String>,
    /// Notes for the log (precision increases), drained by [`RunTime::take_warnings`].
    warnings: Vec<String>,
}

impl RunTime {
    /// The time state at the start of a run of `case`: start time per `startFrom`; the start time
    /// name is the existing directory's (with a higher precision if that is how it was written);
    /// `index` and `deltaT0` come from `<start>/uniform/time` when it exists.
    pub fn start(case: &Case) -> Result<RunTime> {
        let recovered = case.recover_interrupted_writes()?;
        let c = &case.control;
        let start = case.start_time_value()?;
        let mut rt = RunTime::new(c, start, 0);
        rt.warnings.extend(recovered);
        // Find the directory of the start time if it was written with a higher precision.
        let old_precision = rt.precision;
        let mut required = None;
        let mut old_name = rt.name.clone();
        let mut p = MAX_TIME_PRECISION;
        while p > old_precision {
            let new_name = time_name(start, rt.time_format, p);
            if new_name == old_name {
                break;
            }
            if case.time_dir(&new_name).is_dir() {
                required = Some(p);
            }
            old_name = new_name;
            p -= 1;
        }
        if let Some(p) = required {
            if !case.time_dir(&rt.name).is_dir() {
                rt.warnings.push(format!(
                    "Increasing the timePrecision from {} to {p} to support the formatting of \
                     the current time directory",
                    rt.precision
                ));
                rt.precision = p;
                rt.name = time_name(start, rt.time_format, p);
            }
        }
        rt.start_dir = if case.time_dir(&rt.name).is_dir() {
            Some(rt.name.clone())
        } else {
            case.find_time_dir(start)?
        };
        let dir = rt.start_dir.clone().unwrap_or_else(|| rt.name.clone());
        let time_dict = case.time_dir(&dir).join("uniform").join("time");
        if time_dict.is_file() || time_dict.with_extension("gz").is_file() {
            let d = Dict::read(&time_dict)?;
            if c.adjust_time_step {
                if let Some(dt) = d.lookup_opt::<f64>("deltaT")? {
                    rt.delta_t = dt;
                    rt.delta_t_save = dt;
                    rt.delta_t0 = dt;
                }
            }
            if let Some(dt0) = d.lookup_opt::<f64>("deltaT0")? {
                rt.delta_t0 = dt0;
            }
            if let Some(i) = d.lookup_opt::<i64>("index")? {
                rt.index = i;
                rt.start_index = i;
            }
            // The stored value (written to 17+ digits) rather than the value of the name: the
            // time goes on accumulating exactly as in a run that was never stopped.
            if let Some(v) = d.lookup_opt::<f64>("value")? {
                if v.is_finite() && time_name(v, rt.time_format, rt.precision) == rt.name {
                    rt.value = v;
                }
            }
        }
        Ok(rt)
    }

    /// A time state starting at `start_time` with time index `start_index`.
    pub fn new(c: &ControlDict, start_time: f64, start_index: i64) -> RunTime {
        let mut rt = RunTime {
            write_control: c.write_control,
            write_interval: c.write_interval,
            stop_at: c.stop_at,
            purge_write: c.purge_write,
            time_format: c.time_format,
            precision: c.time_precision,
            start_time,
            end_time: c.end_time,
            value: start_time,
            index: start_index,
            start_index,
            name: String::new(),
            delta_t: c.delta_t,
            delta_t0: c.delta_t,
            delta_t_save: c.delta_t,
            delta_t_changed: false,
            write_time_index: 0,
            write_time: false,
            previous_writes: VecDeque::new(),
            start_dir: None,
            warnings: Vec::new(),
        };
        rt.name = rt.format_name(start_time);
        rt.write_time_index = rt.run_time_write_index();
        rt
    }

    fn format_name(&self, t: f64) -> String {
        time_name(t, self.time_format, self.precision)
    }

    fn set_time(&mut self, value: f64, index: i64) {
        self.value = value;
        self.index = index;
        self.name = self.format_name(value);
    }

    fn run_time_write_index(&self) -> i64 {
        (((self.value - self.start_time) + 0.5 * self.delta_t) / self.write_interval) as i64
    }

    pub fn value(&self) -> f64 {
        self.value
    }
    pub fn index(&self) -> i64 {
        self.index
    }
    /// The existing directory holding the start time (None when there is none).
    pub fn start_dir(&self) -> Option<&str> {
        self.start_dir.as_deref()
    }
    pub fn start_index(&self) -> i64 {
        self.start_index
    }
    /// The name of the current time (its directory name).
    pub fn name(&self) -> &str {
        &self.name
    }
    pub fn delta_t(&self) -> f64 {
        self.delta_t
    }
    pub fn delta_t0(&self) -> f64 {
        self.delta_t0
    }
    pub fn end_time(&self) -> f64 {
        self.end_time
    }
    /// The current time-name precision (it only grows).
    pub fn precision(&self) -> usize {
        self.precision
    }
    /// Whether the current time is to be written.
    pub fn is_write_time(&self) -> bool {
        self.write_time
    }

    /// Change the time step (before the next [`advance`](Self::advance)).
    pub fn set_delta_t(&mut self, dt: f64) {
        self.delta_t = dt;
        self.delta_t_changed = true;
    }

    /// `Time::setDeltaT(dt, adjust = true)`: set the time step, then with `adjustableRunTime`
    /// stretch or shrink it so that a whole number of steps lands on the next write time
    /// (`Time::adjustDeltaT`: the change is kept within a factor 2 up and 5 down).
    pub fn set_delta_t_adjusted(&mut self, dt: f64) {
        self.set_delta_t(dt);
        if self.write_control != WriteControl::AdjustableRunTime {
            return;
        }
        let to_next_write = (((self.write_time_index + 1) as f64) * self.write_interval
            - (self.value - self.start_time))
            .max(0.0);
        let n_steps = to_next_write / self.delta_t;
        if n_steps < i32::MAX as f64 {
            let n = n_steps.round().max(1.0) as i64;
            let new_dt = to_next_write / n as f64;
            self.delta_t = if new_dt >= self.delta_t {
                new_dt.min(2.0 * self.delta_t)
            } else {
                new_dt.max(0.2 * self.delta_t)
            };
        }
    }

    /// Apply a re-read controlDict as OpenFOAM's `Time::readDict` does: `deltaT` (unless the
    /// solver set its own), `writeControl`/`writeInterval` (the run-time write index is
    /// recomputed when the interval changes), `stopAt`, `endTime`, `purgeWrite`, `timeFormat`,
    /// `timePrecision`.
    pub fn apply_control(&mut self, c: &ControlDict) {
        if !self.delta_t_changed {
            self.delta_t = c.delta_t;
        }
        let old_interval = self.write_interval;
        self.write_control = c.write_control;
        self.write_interval = c.write_interval;
        if old_interval != self.write_interval
            && matches!(
                self.write_control,
                WriteControl::RunTime | WriteControl::AdjustableRunTime
            )
        {
            self.write_time_index = self.run_time_write_index();
        }
        self.stop_at = c.stop_at;
        self.end_time = c.end_time;
        self.purge_write = c.purge_write;
        self.time_format = c.time_format;
        self.precision = c.time_precision;
    }

    /// Ask for a stop (as a `stopAt` change in a modified controlDict would).
    pub fn set_stop_at(&mut self, s: StopAt) {
        self.stop_at = s;
    }

    /// `Time::running()`: the loop goes on while `value < endTime - deltaT/2`.
    pub fn running(&self) -> bool {
        self.value < self.end_time - 0.5 * self.delta_t
    }

    /// `Time::end()`.
    pub fn end(&self) -> bool {
        self.value > self.end_time + 0.5 * self.delta_t
    }

    /// Drain the notes for the log.
    pub fn take_warnings(&mut self) -> Vec<String> {
        std::mem::take(&mut self.warnings)
    }

    /// `Time::operator++`: step the time, decide whether to write, apply `stopAt`, and raise the
    /// time-name precision if the new name would not tell this time from the previous one.
    pub fn advance(&mut self) {
        self.delta_t0 = self.delta_t_save;
        self.delta_t_save = self.delta_t;
        let old_value = self.value;
        let old_name = self.name.clone();
        self.set_time(self.value + self.delta_t, self.index + 1);
        if self.value.abs() < 10.0 * SMALL * self.delta_t {
            self.set_time(0.0, self.index);
        }
        self.write_time = false;
        match self.write_control {
            WriteControl::None => {}
            WriteControl::TimeStep => {
                let every = self.write_interval as i64;
                self.write_time = self.index % every == 0;
            }
            WriteControl::RunTime | WriteControl::AdjustableRunTime => {
                let wi = self.run_time_write_index();
                if wi > self.write_time_index {
                    self.write_time = true;
                    self.write_time_index = wi;
                }
            }
        }
        if !self.end() {
            match self.stop_at {
                StopAt::NoWriteNow => self.end_time = self.value,
                StopAt::WriteNow => {
                    self.end_time = self.value;
                    self.write_time = true;
                }
                StopAt::NextWrite if self.write_time => self.end_time = self.value,
                _ => {}
            }
        }
        if self.write_time {
            self.adjust_precision(old_value, &old_name);
        }
    }

    fn adjust_precision(&mut self, old_value: f64, old_name: &str) {
        let tol = (10f64.powi(-(self.precision as i32)))
            .min(0.1 * self.delta_t)
            .max(SMALL);
        let off = |name: &str| -> Option<bool> {
            parse_time_name(name).map(|v| (v - old_value - self.delta_t).abs() > tol)
        };
        if off(&self.name) != Some(true) {
            return;
        }
        let old_precision = self.precision;
        while self.precision < MAX_TIME_PRECISION && off(&self.name) == Some(true) {
            self.precision += 1;
            self.name = self.format_name(self.value);
        }
        if self.precision != old_precision {
            self.warnings.push(format!(
                "Increased the timePrecision from {old_precision} to {} to distinguish between \
                 timeNames at time {}",
                self.precision, self.name
            ));
            if self.precision == MAX_TIME_PRECISION {
                self.warnings.push(format!(
                    "Current time name {}: the maximum time precision has been reached, which \
                     might result in overwriting previous results",
                    self.name
                ));
            }
            if let Some(prev) = parse_time_name(old_name) {
                if let Some(now) = parse_time_name(&self.name) {
                    if (now - prev).signum() != self.delta_t.signum() {
                        self.warnings.push(format!(
                            "Current time name {} is set to an instance prior to the previous \
                             one {old_name}: this might result in temporal discontinuities",
                            self.name
                        ));
                    }
                }
            }
        }
    }

    /// Record that the current time was written; returns the names of the time directories to
    /// remove per `purgeWrite` (the oldest ones written in this run beyond the last N). Call it
    /// only after the new time directory is complete.
    pub fn record_write(&mut self) -> Vec<String> {
        let mut purge = Vec::new();
        if self.purge_write == 0 {
            return purge;
        }
        if self.previous_writes.back() != Some(&self.name) {
            self.previous_writes.push_back(self.name.clone());
        }
        while self.previous_writes.len() > self.purge_write {
            if let Some(old) = self.previous_writes.pop_front() {
                purge.push(old);
            }
        }
        purge
    }

    /// The `<time>/uniform/time` dictionary as OpenFOAM writes it (always ascii, uncompressed):
    /// `value` with 18 digits in the time format, `name`, `index`, `deltaT`, `deltaT0`.
    pub fn time_dict_text(&self, write_precision: usize) -> String {
        let mut s = foam_header(
            "dictionary",
            Some(&format!("{}/uniform", self.name)),
            "time",
            false,
            None,
        );
        let entries = [
            (
                "value",
                time_name(self.value, self.time_format, MAX_TIME_PRECISION),
            ),
            ("name", format!("\"{}\"", self.name)),
            ("index", self.index.to_string()),
            ("deltaT", fmt_scalar(self.delta_t, write_precision)),
            ("deltaT0", fmt_scalar(self.delta_t0, write_precision)),
        ];
        for (i, (k, v)) in entries.iter().enumerate() {
            if i > 0 {
                s.push('\n');
            }
            s.push_str(&keyword_line(k, v, 0));
        }
        s.push_str(FOOTER);
        s
    }
}

/// One `keyword value;` line as OpenFOAM's `writeKeyword` lays it out: `indent` levels of four
/// spaces, the keyword padded to 16 columns (at least one space).
pub fn keyword_line(key: &str, value: &str, indent: usize) -> String {
    let pad = 16usize.saturating_sub(key.len()).max(1);
    format!(
        "{}{key}{}{value};\n",
        "    ".repeat(indent),
        " ".repeat(pad)
    )
}

/// Writes one time directory atomically.
///
/// Files go into a hidden temporary directory next to the final one; [`TimeWriter::commit`]
/// renames it into place. OpenFOAM (and [`list_times`]) never list hidden names, so a crash
/// leaves no visible half-written time. If the time directory already exists, the files of it
/// that were not rewritten are carried over (OpenFOAM overwrites files and keeps the others),
/// then the old directory is swapped out and removed. Dropping an uncommitted writer removes the
/// temporary directory.
#[derive(Debug)]
pub struct TimeWriter {
    root: PathBuf,
    name: String,
    tmp: PathBuf,
    committed: bool,
}

impl TimeWriter {
    /// Start writing time `name` of the case at `root`.
    pub fn begin(root: &Path, name: &str) -> Result<TimeWriter> {
        if name.is_empty() || name.contains('/') || name.starts_with('.') {
            return Err(FoamError::file(
                root,
                format!("'{name}' is not a valid time directory name"),
            ));
        }
        if !root.is_dir() {
            return Err(FoamError::file(
                root,
                "the case directory does not exist: cannot write a time into it",
            ));
        }
        // Leftovers of an earlier crashed write of this time (any process) go first.
        let stale_prefix = format!(".{name}.tmp-");
        if let Ok(rd) = fs::read_dir(root) {
            for e in rd.flatten() {
                if e.file_name().to_string_lossy().starts_with(&stale_prefix) {
                    let p = e.path();
                    fs::remove_dir_all(&p).map_err(|err| FoamError::io(&p, err))?;
                }
            }
        }
        let tmp = root.join(format!(".{name}.tmp-{}", std::process::id()));
        fs::create_dir_all(&tmp).map_err(|e| FoamError::io(&tmp, e))?;
        Ok(TimeWriter {
            root: root.to_path_buf(),
            name: name.to_string(),
            tmp,
            committed: false,
        })
    }

    /// The time name being written.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The temporary directory the files go into.
    pub fn dir(&self) -> &Path {
        &self.tmp
    }

    /// The final directory (`<case>/<time>`).
    pub fn final_dir(&self) -> PathBuf {
        self.root.join(&self.name)
    }

    /// The path of `rel` inside the temporary directory, its parent directories created.
    pub fn path(&self, rel: &str) -> Result<PathBuf> {
        let p = self.tmp.join(rel);
        if let Some(parent) = p.parent() {
            fs::create_dir_all(parent).map_err(|e| FoamError::io(parent, e))?;
        }
        Ok(p)
    }

    /// Write `bytes` to `rel` (relative to the time directory, e.g. `lagrangian/cloud/U`);
    /// with `compress` the file is `rel.gz`, gzip-compressed. Returns the written path.
    pub fn write_file(&self, rel: &str, bytes: &[u8], compress: bool) -> Result<PathBuf> {
        let p = self.path(rel)?;
        write_file_maybe_gz(&p, bytes, compress)
    }

    /// Move the complete directory into place.
    pub fn commit(mut self) -> Result<PathBuf> {
        let fin = self.final_dir();
        if fin.is_dir() {
            carry_over(&fin, &self.tmp)?;
            // One atomic exchange where the file system offers it: at no moment is the time
            // missing, whatever kills the process.
            if exchange(&self.tmp, &fin) {
                self.committed = true;
                fs::remove_dir_all(&self.tmp).map_err(|e| FoamError::io(&self.tmp, e))?;
                return Ok(fin);
            }
            // Otherwise two renames; a kill between them leaves `.NAME.old-PID`, which
            // `Case::recover_interrupted_writes` puts back at the start of the next run.
            let old = self
                .root
                .join(format!(".{}.old-{}", self.name, std::process::id()));
            if old.exists() {
                fs::remove_dir_all(&old).map_err(|e| FoamError::io(&old, e))?;
            }
            fs::rename(&fin, &old).map_err(|e| FoamError::io(&fin, e))?;
            if let Err(e) = fs::rename(&self.tmp, &fin) {
                // Put the old one back: never leave the case without the time.
                let _ = fs::rename(&old, &fin);
                return Err(FoamError::io(&fin, e));
            }
            self.committed = true;
            fs::remove_dir_all(&old).map_err(|e| FoamError::io(&old, e))?;
        } else {
            if fin.exists() {
                return Err(FoamError::file(
                    &fin,
                    "exists and is not a directory: cannot write the time here",
                ));
            }
            fs::rename(&self.tmp, &fin).map_err(|e| FoamError::io(&fin, e))?;
            self.committed = true;
        }
        Ok(fin)
    }
}

impl Drop for TimeWriter {
    fn drop(&mut self) {
        if !self.committed {
            let _ = fs::remove_dir_all(&self.tmp);
        }
    }
}

/// Swap two directories atomically (Linux `renameat2(RENAME_EXCHANGE)`); false where the system
/// or the file system does not offer it.
fn exchange(a: &Path, b: &Path) -> bool {
    #[cfg(target_os = "linux")]
    {
        use std::ffi::CString;
        use std::os::unix::ffi::OsStrExt;
        let (Ok(ca), Ok(cb)) = (
            CString::new(a.as_os_str().as_bytes()),
            CString::new(b.as_os_str().as_bytes()),
        ) else {
            return false;
        };
        // SAFETY: both paths are valid NUL-terminated strings that outlive the call.
        let rc = unsafe {
            libc::renameat2(
                libc::AT_FDCWD,
                ca.as_ptr(),
                libc::AT_FDCWD,
                cb.as_ptr(),
                libc::RENAME_EXCHANGE,
            )
        };
        rc == 0
    }
    #[cfg(not(target_os = "linux"))]
    {
        let _ = (a, b);
        false
    }
}

/// Copy (hard-link where possible) the entries of `from` that `to` lacks; a file `X` written
/// anew replaces an old `X.gz` and the other way round.
fn carry_over(from: &Path, to: &Path) -> Result<()> {
    let rd = fs::read_dir(from).map_err(|e| FoamError::io(from, e))?;
    for entry in rd {
        let entry = entry.map_err(|e| FoamError::io(from, e))?;
        let name = entry.file_name();
        let name_s = name.to_string_lossy().to_string();
        let src = entry.path();
        let dst = to.join(&name);
        let ft = entry.file_type().map_err(|e| FoamError::io(&src, e))?;
        if ft.is_dir() {
            if !dst.exists() {
                fs::create_dir_all(&dst).map_err(|e| FoamError::io(&dst, e))?;
            }
            if dst.is_dir() {
                carry_over(&src, &dst)?;
            }
            continue;
        }
        if dst.exists() {
            continue;
        }
        let twin = match name_s.strip_suffix(".gz") {
            Some(base) => to.join(base),
            None => to.join(format!("{name_s}.gz")),
        };
        if twin.exists() {
            continue;
        }
        if fs::hard_link(&src, &dst).is_err() {
            fs::copy(&src, &dst).map_err(|e| FoamError::io(&src, e))?;
        }
    }
    Ok(())
}

/// Write a file, gzip-compressed to `path.gz` when `compress`; returns the path written.
pub fn write_file_maybe_gz(path: &Path, bytes: &[u8], compress: bool) -> Result<PathBuf> {
    if compress {
        let mut p = path.as_os_str().to_owned();
        p.push(".gz");
        let p = PathBuf::from(p);
        let f = fs::File::create(&p).map_err(|e| FoamError::io(&p, e))?;
        let mut enc = flate2::write::GzEncoder::new(f, flate2::Compression::default());
        enc.write_all(bytes).map_err(|e| FoamError::io(&p, e))?;
        enc.finish().map_err(|e| FoamError::io(&p, e))?;
        Ok(p)
    } else {
        fs::write(path, bytes).map_err(|e| FoamError::io(path, e))?;
        Ok(path.to_path_buf())
    }
}

impl Case {
    /// Write the current time of `rt` atomically: the volume fields, the clouds and
    /// `uniform/time`, with the controlDict's write options; then, once the new directory is in
    /// place, remove the times that `purgeWrite` no longer keeps. Returns the time directory.
    pub fn write_time(
        &self,
        rt: &mut RunTime,
        fields: &[&super::field_io::VolField],
        clouds: &[&super::cloud_io::Cloud],
    ) -> Result<PathBuf> {
        let opts = self.control.write_options();
        let w = TimeWriter::begin(&self.root, rt.name())?;
        for f in fields {
            f.write(&w, &opts)?;
        }
        for c in clouds {
            c.write(&w, &opts)?;
        }
        write_time_dict(&w, rt, opts.precision)?;
        let dir = w.commit()?;
        for old in rt.record_write() {
            if old != rt.name() {
                self.remove_time(&old)?;
            }
        }
        Ok(dir)
    }
}

/// Write `<time>/uniform/time` into a time writer.
pub fn write_time_dict(w: &TimeWriter, rt: &RunTime, write_precision: usize) -> Result<PathBuf> {
    w.write_file(
        "uniform/time",
        rt.time_dict_text(write_precision).as_bytes(),
        false,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn control(
        dt: f64,
        wc: WriteControl,
        wi: f64,
        tf: TimeFormat,
        tp: usize,
        end: f64,
    ) -> ControlDict {
        ControlDict {
            path: PathBuf::from("<test>"),
            application: None,
            start_from: StartFrom::StartTime,
            start_time: 0.0,
            stop_at: StopAt::EndTime,
            end_time: end,
            delta_t: dt,
            write_control: wc,
            write_interval: wi,
            purge_write: 0,
            write_format: WriteFormat::Ascii,
            write_precision: 6,
            write_compression: false,
            time_format: tf,
            time_precision: tp,
            run_time_modifiable: true,
            adjust_time_step: false,
            max_co: None,
            max_delta_t: None,
            seed: 1,
            warnings: vec![],
        }
    }

    /// Run the loop like a solver and collect the names of the written times.
    fn written(
        start: f64,
        dt: f64,
        n: usize,
        wc: WriteControl,
        wi: f64,
        tf: TimeFormat,
        tp: usize,
    ) -> Vec<String> {
        let end = start + n as f64 * dt + 0.1 * dt;
        let mut c = control(dt, wc, wi, tf, tp, end);
        c.start_time = start;
        let mut rt = RunTime::new(&c, start, 0);
        let mut out = Vec::new();
        while rt.running() {
            rt.advance();
            if rt.is_write_time() {
                out.push(rt.name().to_string());
            }
        }
        out
    }

    // The expected names below are the directories Debian's OpenFOAM v1912 icoFoam created for
    // the same controlDict settings (cavity case, 2x2 cells).
    #[test]
    fn names_like_openfoam_general() {
        use TimeFormat::General as G;
        use WriteControl::TimeStep as TS;
        assert_eq!(
            written(0.0, 0.1, 5, TS, 1.0, G, 6),
            ["0.1", "0.2", "0.3", "0.4", "0.5"]
        );
        assert_eq!(
            written(0.0, 1e-5, 3, TS, 1.0, G, 6),
            ["1e-05", "2e-05", "3e-05"]
        );
        assert_eq!(
            written(0.0, 1.5e-6, 3, TS, 1.0, G, 6),
            ["1.5e-06", "3e-06", "4.5e-06"]
        );
        let big = written(0.0, 1e5, 12, TS, 1.0, G, 6);
        assert_eq!(big[0], "100000");
        assert_eq!(big[9], "1e+06");
        assert_eq!(big[11], "1.2e+06");
    }

    #[test]
    fn precision_grows_like_openfoam() {
        use TimeFormat::General as G;
        use WriteControl::TimeStep as TS;
        assert_eq!(
            written(1.0, 1e-7, 3, TS, 1.0, G, 6),
            ["1.0000001", "1.0000002", "1.0000003"]
        );
        assert_eq!(
            written(0.0, 1.0 / 3.0, 4, TS, 1.0, G, 6),
            ["0.333333", "0.666667", "1", "1.333333"]
        );
        assert_eq!(
            written(100.0, 1e-6, 2, TS, 1.0, G, 6),
            ["100.000001", "100.000002"]
        );
        assert_eq!(
            written(0.0, 2.5e-7, 3, TS, 1.0, TimeFormat::Fixed, 6),
            ["0.00000025", "0.00000050", "0.00000075"]
        );
    }

    #[test]
    fn fixed_and_scientific() {
        use WriteControl::TimeStep as TS;
        assert_eq!(
            written(0.0, 0.1, 3, TS, 1.0, TimeFormat::Fixed, 3),
            ["0.100", "0.200", "0.300"]
        );
        assert_eq!(
            written(0.0, 0.1, 3, TS, 1.0, TimeFormat::Scientific, 3),
            ["1.000e-01", "2.000e-01", "3.000e-01"]
        );
        assert_eq!(fmt_scientific(123456.0, 2), "1.23e+05");
        assert_eq!(fmt_scientific(0.0, 1), "0.0e+00");
    }

    #[test]
    fn run_time_write_index_like_openfoam() {
        use TimeFormat::General as G;
        assert_eq!(
            written(0.0, 0.003, 12, WriteControl::RunTime, 0.01, G, 6),
            ["0.009", "0.021", "0.03"]
        );
        assert_eq!(
            written(
                0.0,
                0.001,
                12,
                WriteControl::AdjustableRunTime,
                0.0025,
                G,
                6
            ),
            ["0.002", "0.005", "0.007", "0.01", "0.012"]
        );
        // Every 20 steps.
        let w = written(0.0, 0.005, 100, WriteControl::TimeStep, 20.0, G, 6);
        assert_eq!(w, ["0.1", "0.2", "0.3", "0.4", "0.5"]);
    }

    #[test]
    fn stop_at_write_now_and_next_write() {
        let c = control(
            0.1,
            WriteControl::TimeStep,
            5.0,
            TimeFormat::General,
            6,
            10.0,
        );
        let mut rt = RunTime::new(&c, 0.0, 0);
        rt.advance();
        rt.set_stop_at(StopAt::WriteNow);
        rt.advance();
        assert!(rt.is_write_time());
        assert!(!rt.running());
        assert_eq!(rt.name(), "0.2");

        let mut rt = RunTime::new(&c, 0.0, 0);
        rt.set_stop_at(StopAt::NextWrite);
        let mut steps = 0;
        while rt.running() {
            rt.advance();
            steps += 1;
        }
        assert_eq!(steps, 5);
        assert_eq!(rt.name(), "0.5");
    }

    #[test]
    fn purge_keeps_last_n() {
        let mut c = control(
            1.0,
            WriteControl::TimeStep,
            1.0,
            TimeFormat::General,
            6,
            10.0,
        );
        c.purge_write = 2;
        let mut rt = RunTime::new(&c, 0.0, 0);
        let mut purged = Vec::new();
        while rt.running() {
            rt.advance();
            if rt.is_write_time() {
                purged.extend(rt.record_write());
            }
        }
        assert_eq!(purged, ["1", "2", "3", "4", "5", "6", "7", "8"]);
    }

    #[test]
    fn time_dict_like_openfoam() {
        let c = control(
            0.1,
            WriteControl::TimeStep,
            1.0,
            TimeFormat::General,
            6,
            1.0,
        );
        let mut rt = RunTime::new(&c, 0.0, 0);
        for _ in 0..3 {
            rt.advance();
        }
        let t = rt.time_dict_text(6);
        let body = t
            .split_once(
                "// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //\n",
            )
            .unwrap()
            .1;
        assert_eq!(
            body,
            "\nvalue           0.300000000000000044;\n\nname            \"0.3\";\n\n\
             index           3;\n\ndeltaT          0.1;\n\ndeltaT0         0.1;\n\n\n\
             // ************************************************************************* //\n"
        );
        assert!(t.contains("    location    \"0.3/uniform\";\n    object      time;\n"));
    }

    #[test]
    fn parse_names() {
        assert_eq!(parse_time_name("0"), Some(0.0));
        assert_eq!(parse_time_name("1e-05"), Some(1e-5));
        assert_eq!(parse_time_name("0.orig"), None);
        assert_eq!(parse_time_name("constant"), None);
        assert_eq!(parse_time_name(""), None);
        assert_eq!(parse_time_name("1.5e+06"), Some(1.5e6));
    }

    #[test]
    fn list_times_like_find_times() {
        let d = tempfile::tempdir().unwrap();
        for n in [
            "0",
            "0.orig",
            "constant",
            "system",
            "1e-05",
            "0.5",
            "10",
            "2",
            ".0.3.tmp-1",
        ] {
            fs::create_dir(d.path().join(n)).unwrap();
        }
        fs::write(d.path().join("3"), "a file, not a time").unwrap();
        let names: Vec<String> = list_times(d.path())
            .unwrap()
            .into_iter()
            .map(|i| i.name)
            .collect();
        assert_eq!(names, ["0", "1e-05", "0.5", "2", "10"]);
    }

    #[test]
    fn atomic_writer_commit_and_failure() {
        let d = tempfile::tempdir().unwrap();
        let root = d.path();
        // A failed write (writer dropped before commit) leaves nothing visible.
        {
            let w = TimeWriter::begin(root, "0.1").unwrap();
            w.write_file("U", b"half", false).unwrap();
            w.write_file("lagrangian/cloud/positions", b"x", false)
                .unwrap();
            assert!(!root.join("0.1").exists());
            assert_eq!(list_times(root).unwrap(), vec![]);
            // simulated failure: the writer goes out of scope without commit
        }
        assert_eq!(fs::read_dir(root).unwrap().count(), 0, "temp dir removed");

        let w = TimeWriter::begin(root, "0.1").unwrap();
        w.write_file("U", b"first", false).unwrap();
        w.write_file("p", b"pp", true).unwrap();
        w.commit().unwrap();
        assert_eq!(fs::read(root.join("0.1/U")).unwrap(), b"first");
        assert!(root.join("0.1/p.gz").is_file());

        // Rewriting replaces rewritten files, keeps the others, swaps p.gz for p.
        fs::write(root.join("0.1/extra"), "kept").unwrap();
        let w = TimeWriter::begin(root, "0.1").unwrap();
        w.write_file("U", b"second", false).unwrap();
        w.write_file("p", b"plain", false).unwrap();
        // Before commit, readers still see the complete old time.
        assert_eq!(fs::read(root.join("0.1/U")).unwrap(), b"first");
        w.commit().unwrap();
        assert_eq!(fs::read(root.join("0.1/U")).unwrap(), b"second");
        assert_eq!(fs::read(root.join("0.1/extra")).unwrap(), b"kept");
        assert!(root.join("0.1/p").is_file());
        assert!(!root.join("0.1/p.gz").exists());
        let visible: Vec<_> = fs::read_dir(root)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        assert_eq!(visible, ["0.1"]);
    }

    #[test]
    fn writer_needs_the_case() {
        let d = tempfile::tempdir().unwrap();
        let e = TimeWriter::begin(&d.path().join("missing"), "0.1").unwrap_err();
        assert!(e.to_string().contains("does not exist"), "{e}");
        assert!(!d.path().join("missing").exists());
        for bad in ["", ".hidden", "a/b"] {
            assert!(TimeWriter::begin(d.path(), bad).is_err(), "{bad:?}");
        }
    }

    #[test]
    fn gz_is_readable() {
        use std::io::Read;
        let d = tempfile::tempdir().unwrap();
        let p = write_file_maybe_gz(&d.path().join("f"), b"hello gz", true).unwrap();
        let mut s = String::new();
        flate2::read::GzDecoder::new(fs::File::open(p).unwrap())
            .read_to_string(&mut s)
            .unwrap();
        assert_eq!(s, "hello gz");
    }
}
