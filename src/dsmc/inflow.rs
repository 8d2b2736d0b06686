//! Gas inflow boundaries: dsmcFoam's `FreeStream` (optionally restricted to named patches) and
//! `NozzleInflow`, a named patch with per-face number densities, temperatures and velocities from
//! a table (radius or face index -> n, T, U, interpolated at each face centre) or from the patch
//! values of field files, optionally varying in time. Keywords: docs/dsmc.md, "Inflow boundaries".
//!
//! Entering molecules (both models, Bird 1994 eqs 4.22 and 12.5): per face and species the number
//! flux of a Maxwellian drifting with velocity `U` through the face,
//!
//! ```text
//! Gamma = n c_mp / (2 sqrt(pi)) [exp(-s^2) + sqrt(pi) s (1 + erf s)],  c_mp = sqrt(2 k T_tr / m),
//! s = U . n_in / c_mp
//! ```
//!
//! (`n_in` the unit normal into the domain) times the face area and the time step, divided by the
//! number of real molecules a simulator stands for, is added to a remainder; its whole part is
//! inserted, and one more with the probability of the fractional part. Positions are uniform on
//! the face (its triangles `(centre, p_i, p_i+1)` chosen by area); the normal velocity is drawn
//! from the flux-weighted distribution `(c_n) exp(-(c_n/c_mp - s)^2)`, `c_n > 0` (Bird's
//! acceptance-rejection, as dsmcFoam), the tangential ones are Maxwellian about the tangential
//! drift; the rotational energy and vibrational levels are drawn from the species' equilibrium at
//! the face's rotational and vibrational temperatures. Each molecule moves a uniformly random
//! fraction of its first step (it crossed the face at a random time within the step).
//!
//! In the 2-D axisymmetric mode (`mesh.axi`) a face stands for the surface it sweeps about the x
//! axis: its flux area is `2 pi r_c A / h` (`r_c` the face centre's radius, `A / h` its length in
//! the (x, r) plane, `h` the mesh thickness at the face), divided by the radial weight of the
//! owner cell (a simulator there stands for that many times `nEquivalentParticles`), and the
//! entry point is drawn with a density proportional to the radius (uniform on the surface of
//! revolution).
//!
//! Random numbers: face `f` draws from `stream(seed, step, GasInflow, f)`, so the inflow is the
//! same for any number of threads and needs no state on restart beyond the remainders.

use super::models::{SpeciesTable, KB};
use super::particles::Particles;
use crate::context::{RunError, RunResult, StepContext};
use crate::foam::dict::{Dict, Value, ValueKind};
use crate::foam::error::{FoamError, Loc, Result, SourceFile};
use crate::foam::field_io::VolField;
use crate::foam::mesh_io::Vec3;
use crate::math::erf;
use crate::mesh::axisym::revolution_area;
use crate::mesh::boundary::PatchKind;
use crate::mesh::geometry::{cross, dot};
use crate::mesh::locate::Tet;
use crate::mesh::track::TrackMesh;
use crate::rng::{stream, Purpose};
use rand::Rng as _;
use rand_distr::{Distribution, StandardNormal};
use std::path::{Path, PathBuf};

/// `NozzleInflowCoeffs/profile`.
pub const PROFILES: &[&str] = &["table", "field"];
/// `NozzleInflowCoeffs/temperatureModel`.
pub const TEMPERATURE_MODELS: &[&str] = &["equilibrium", "nonEquilibrium"];
/// `NozzleInflowCoeffs/coordinate` (table profiles).
pub const COORDINATES: &[&str] = &["radius", "faceIndex"];
/// `NozzleInflowCoeffs/outOfBounds` (time-varying profiles).
pub const OUT_OF_BOUNDS: &[&str] = &["clamp", "error"];

/// The table's independent variable.
#[derive(Clone, Debug, PartialEq)]
pub enum Coordinate {
    /// Distance of the face centre from the axis through `origin` along `axis` (unit); the
    /// velocity columns are (axial, radial, swirl) components.
    Radius { origin: Vec3, axis: Vec3 },
    /// The face's index in the patch (0 ..); one row per face, in order; Cartesian velocity.
    FaceIndex,
}

/// One table row.
#[derive(Clone, Debug)]
pub struct Row {
    pub x: f64,
    /// Number density of each column species, m^-3.
    pub n: Vec<f64>,
    /// Translational, rotational, vibrational temperature, K.
    pub t: [f64; 3],
    /// Velocity, m/s (see [`Coordinate`] for the components).
    pub u: Vec3,
    pub loc: Loc,
}

/// A profile at one time.
#[derive(Clone, Debug)]
pub enum Profile {
    Table(Vec<Row>),
    /// The time directory holding the fields.
    Field {
        time_name: String,
    },
}

/// Field names of `profile field`.
#[derive(Clone, Debug)]
pub struct FieldNames {
    /// Per column species: the field of its number density.
    pub n: Vec<String>,
    /// Translational, rotational, vibrational temperature fields (one name three times for
    /// `temperatureModel equilibrium`).
    pub t: [String; 3],
    pub u: String,
    pub loc: Loc,
}

/// `InflowBoundaryModel NozzleInflow`.
#[derive(Clone, Debug)]
pub struct NozzleInflow {
    pub patch: String,
    pub patch_loc: Loc,
    /// Species of the number-density columns (indices into the species table).
    pub species: Vec<usize>,
    /// 1 (`equilibrium`: one temperature for every mode) or 3 (`nonEquilibrium`).
    pub n_temperatures: usize,
    pub coordinate: Option<Coordinate>,
    pub fields: Option<FieldNames>,
    /// One profile per time (a single profile: steady).
    pub times: Vec<f64>,
    pub profiles: Vec<Profile>,
    /// Outside `times`: hold the first/last profile (`clamp`) or stop the run (`error`).
    pub clamp: bool,
    pub out_of_bounds_loc: Option<Loc>,
    pub case_root: PathBuf,
}

fn err(loc: &Loc, key: &str, msg: impl Into<String>) -> FoamError {
    FoamError::at_key(loc, key, msg)
}

/// All numbers of a (possibly nested) value, in order.
fn flatten(v: &Value, key: &str, out: &mut Vec<f64>) -> Result<()> {
    match &v.kind {
        ValueKind::Int(i) => out.push(*i as f64),
        ValueKind::Float(x) => out.push(*x),
        ValueKind::List(_)
        | ValueKind::Scalars(_)
        | ValueKind::Labels(_)
        | ValueKind::Vectors(_)
        | ValueKind::LabelLists(_) => {
            for e in v.as_list()?.iter() {
                flatten(e, key, out)?;
            }
        }
        _ => {
            return Err(err(
                &v.loc,
                key,
                format!("expected a number, found {}", v.describe()),
            ))
        }
    }
    Ok(())
}

/// The column layout, for messages.
fn layout(species: &[String], n_t: usize, radius: bool) -> String {
    let n: Vec<String> = species.iter().map(|s| format!("n_{s}")).collect();
    let t = if n_t == 1 { "T" } else { "Ttr Trot Tvib" };
    let u = if radius {
        "Uaxial Uradial Uswirl"
    } else {
        "Ux Uy Uz"
    };
    format!("x {} {t} {u}", n.join(" "))
}

struct Layout<'a> {
    names: &'a [String],
    n_t: usize,
    radius: bool,
    key: &'a str,
}

impl Layout<'_> {
    fn width(&self) -> usize {
        1 + self.names.len() + self.n_t + 3
    }
    /// One row from its numbers, checked.
    fn row(&self, v: &[f64], loc: &Loc, index: usize) -> Result<Row> {
        let key = self.key;
        let coord = if self.radius { "radius" } else { "face index" };
        if v.len() != self.width() {
            return Err(err(
                loc,
                key,
                format!(
                    "row {index} has {} numbers; a row is `{}` ({} numbers: the {coord}, a number \
                     density per species, {} temperature(s), 3 velocity components)",
                    v.len(),
                    layout(self.names, self.n_t, self.radius),
                    self.width(),
                    self.n_t
                ),
            ));
        }
        if v.iter().any(|x| !x.is_finite()) {
            return Err(err(
                loc,
                key,
                format!("row {index}: a number is not finite"),
            ));
        }
        let ns = self.names.len();
        let n = v[1..1 + ns].to_vec();
        for (s, &x) in n.iter().enumerate() {
            if x < 0.0 {
                return Err(err(
                    loc,
                    key,
                    format!(
                        "row {index}: the number density of {} is negative ({x}); it must be >= 0",
                        self.names[s]
                    ),
                ));
            }
        }
        if n.iter().sum::<f64>() <= 0.0 {
            return Err(err(
                loc,
                key,
                format!(
                    "row {index}: zero number density on the inflow patch (every species is 0): \
                     an inflow face must carry gas; leave the face out of the nozzle patch instead"
                ),
            ));
        }
        let mut t = [0.0; 3];
        for (k, slot) in t.iter_mut().enumerate() {
            let x = v[1 + ns + k.min(self.n_t - 1)];
            if x <= 0.0 {
                return Err(err(
                    loc,
                    key,
                    format!("row {index}: the temperature must be positive, not {x} K"),
                ));
            }
            *slot = x;
        }
        let o = 1 + ns + self.n_t;
        Ok(Row {
            x: v[0],
            n,
            t,
            u: Vec3::new(v[o], v[o + 1], v[o + 2]),
            loc: loc.clone(),
        })
    }

    /// The rows of a table, checked: strictly increasing coordinates (radius >= 0; face
    /// indices 0, 1, 2 ... in order).
    fn check(&self, rows: &[Row], at: &Loc) -> Result<()> {
        let key = self.key;
        if rows.is_empty() {
            return Err(err(at, key, "the profile table has no rows"));
        }
        for (i, r) in rows.iter().enumerate() {
            if self.radius {
                if r.x < 0.0 {
                    return Err(err(
                        &r.loc,
                        key,
                        format!("row {i}: the radius must be >= 0, not {}", r.x),
                    ));
                }
                if i > 0 && r.x <= rows[i - 1].x {
                    return Err(err(
                        &r.loc,
                        key,
                        format!(
                            "row {i}: the radii must increase strictly from row to row ({} after {})",
                            r.x,
                            rows[i - 1].x
                        ),
                    ));
                }
            } else if r.x != i as f64 {
                return Err(err(
                    &r.loc,
                    key,
                    format!(
                        "row {i}: face index {} where {i} is expected (one row per face of the \
                         patch, in order, starting at 0)",
                        r.x
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// A path of the dictionary, relative to the case directory (`$FOAM_CASE/` and `<case>/`
/// prefixes accepted).
fn case_path(root: &Path, s: &str) -> PathBuf {
    let s = s
        .strip_prefix("$FOAM_CASE/")
        .or_else(|| s.strip_prefix("<case>/"))
        .unwrap_or(s);
    let p = Path::new(s);
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        root.join(p)
    }
}

/// Rows of a plain text file: numbers separated by blanks or commas (brackets ignored, so the
/// rows of a dictionary list can be pasted), `#` and `//` start comments, blank lines skipped.
fn read_rows_file(path: &Path, lay: &Layout, at: &Loc) -> Result<Vec<Row>> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        err(
            at,
            lay.key,
            format!("cannot read the profile file {}: {e}", path.display()),
        )
    })?;
    let src = SourceFile::new(path, text.clone());
    let mut rows = Vec::new();
    for (ln, line) in text.lines().enumerate() {
        let body = line.split('#').next().unwrap_or("");
        let body = body.split("//").next().unwrap_or("");
        let loc = Loc::new(src.clone(), ln as u32 + 1, 1);
        let mut v = Vec::new();
        for tok in body
            .split(|c: char| c.is_whitespace() || c == ',' || c == '(' || c == ')')
            .filter(|t| !t.is_empty())
        {
            match tok.parse::<f64>() {
                Ok(x) => v.push(x),
                Err(_) => {
                    let col = body.find(tok).unwrap_or(0) as u32 + 1;
                    return Err(err(
                        &Loc::new(src.clone(), ln as u32 + 1, col),
                        lay.key,
                        format!("'{tok}' is not a number"),
                    ));
                }
            }
        }
        if v.is_empty() {
            continue;
        }
        let i = rows.len();
        rows.push(lay.row(&v, &loc, i)?);
    }
    lay.check(&rows, &Loc::new(src, 1, 1))?;
    Ok(rows)
}

/// Rows of an inline list `( (x n.. T.. (u v w)) ... )`.
fn inline_rows(v: &Value, lay: &Layout) -> Result<Vec<Row>> {
    let list = v.as_list().map_err(|e| e.with_key(lay.key))?;
    let mut rows = Vec::new();
    for (i, r) in list.iter().enumerate() {
        let mut nums = Vec::new();
        flatten(r, lay.key, &mut nums)?;
        rows.push(lay.row(&nums, &r.loc, i)?);
    }
    lay.check(&rows, &v.loc)?;
    Ok(rows)
}

impl NozzleInflow {
    /// Parse `NozzleInflowCoeffs` (`c`). `root` is the case directory (profile files are
    /// relative to it).
    pub fn from_dict(c: &Dict, species: &SpeciesTable, root: &Path) -> Result<NozzleInflow> {
        let patch: String = c.lookup("patch")?;
        let patch_loc = c.entry("patch")?.key_loc.clone();
        // Species of the columns.
        let sp_val = c.value("species")?;
        let mut sp = Vec::new();
        let mut names = Vec::new();
        for e in sp_val.as_list().map_err(|e| e.with_key("species"))?.iter() {
            let w = e.as_word().map_err(|x| x.with_key("species"))?;
            let Some(i) = species.index_of(w) else {
                return Err(err(
                    &e.loc,
                    "species",
                    format!(
                        "species '{w}' is not in typeIdList ({})",
                        species
                            .species
                            .iter()
                            .map(|s| s.name.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                ));
            };
            if sp.contains(&i) {
                return Err(err(&e.loc, "species", format!("species '{w}' twice")));
            }
            sp.push(i);
            names.push(w.to_string());
        }
        if sp.is_empty() {
            return Err(err(
                &sp_val.loc,
                "species",
                "list the species whose number densities the profile gives",
            ));
        }
        let n_t = match c.lookup_choice("temperatureModel", TEMPERATURE_MODELS)? {
            "equilibrium" => 1,
            _ => 3,
        };
        let profile = c.lookup_choice("profile", PROFILES)?;
        let mut me = NozzleInflow {
            patch,
            patch_loc,
            species: sp,
            n_temperatures: n_t,
            coordinate: None,
            fields: None,
            times: Vec::new(),
            profiles: Vec::new(),
            clamp: true,
            out_of_bounds_loc: None,
            case_root: root.to_path_buf(),
        };
        let varying = c.contains("times");
        if varying {
            me.clamp = c.lookup_choice("outOfBounds", OUT_OF_BOUNDS)? == "clamp";
            me.out_of_bounds_loc = Some(c.entry("outOfBounds")?.key_loc.clone());
        }
        if profile == "table" {
            let coord = c.lookup_choice("coordinate", COORDINATES)?;
            let radius = coord == "radius";
            me.coordinate = Some(if radius {
                let o: [f64; 3] = c
                    .value("origin")?
                    .as_vector()
                    .map_err(|e| e.with_key("origin"))?;
                let a: [f64; 3] = c
                    .value("axis")?
                    .as_vector()
                    .map_err(|e| e.with_key("axis"))?;
                let a = Vec3::new(a[0], a[1], a[2]);
                if !(a.norm() > 0.0 && a.norm().is_finite()) {
                    return Err(err(
                        &c.entry("axis")?.key_loc,
                        "axis",
                        "the axis direction must be a non-zero vector",
                    ));
                }
                Coordinate::Radius {
                    origin: Vec3::new(o[0], o[1], o[2]),
                    axis: a / a.norm(),
                }
            } else {
                Coordinate::FaceIndex
            });
            let one = |key: &str| -> Result<Vec<Row>> {
                let lay = Layout {
                    names: &names,
                    n_t,
                    radius,
                    key,
                };
                let v = c.value(key)?;
                match key {
                    "table" | "tables" => inline_rows(v, &lay),
                    _ => {
                        let s = v.as_text().map_err(|e| e.with_key(key))?;
                        read_rows_file(&case_path(root, s), &lay, &v.loc)
                    }
                }
            };
            let given: Vec<&str> = ["table", "file", "tables", "files"]
                .into_iter()
                .filter(|k| c.contains(k))
                .collect();
            let want: &[&str] = if varying {
                &["tables", "files"]
            } else {
                &["table", "file"]
            };
            if given.len() != 1 || !want.contains(&given[0]) {
                let at = given
                    .first()
                    .and_then(|k| c.get(k))
                    .map(|e| e.key_loc.clone())
                    .unwrap_or_else(|| c.loc.clone());
                return Err(err(
                    &at,
                    given.first().copied().unwrap_or("table"),
                    format!(
                        "a {} table profile needs exactly one of `{}` (found: {})",
                        if varying {
                            "time-varying (`times`)"
                        } else {
                            "steady"
                        },
                        want.join("` or `"),
                        if given.is_empty() {
                            "none".to_string()
                        } else {
                            given.join(", ")
                        }
                    ),
                ));
            }
            if !varying {
                me.times = vec![0.0];
                me.profiles = vec![Profile::Table(one(given[0])?)];
            } else {
                let key = given[0];
                let items = c.value(key)?;
                let list = items.as_list().map_err(|e| e.with_key(key))?;
                let lay = Layout {
                    names: &names,
                    n_t,
                    radius,
                    key,
                };
                for v in list.iter() {
                    let rows = if key == "tables" {
                        inline_rows(v, &lay)?
                    } else {
                        let s = v.as_text().map_err(|e| e.with_key(key))?;
                        read_rows_file(&case_path(root, s), &lay, &v.loc)?
                    };
                    me.profiles.push(Profile::Table(rows));
                }
                me.times = read_times(c, me.profiles.len(), key)?;
            }
        } else {
            // Field profiles.
            let nd = c.sub_dict("numberDensityFields")?;
            let mut n = Vec::new();
            for name in &names {
                n.push(nd.lookup::<String>(name)?);
            }
            for e in &nd.entries {
                if !names.contains(&e.key) {
                    return Err(err(
                        &e.key_loc,
                        &e.key,
                        format!(
                            "numberDensityFields: '{}' is not one of the nozzle's species ({})",
                            e.key,
                            names.join(", ")
                        ),
                    ));
                }
            }
            let t = if n_t == 1 {
                let t: String = c.lookup("temperatureField")?;
                [t.clone(), t.clone(), t]
            } else {
                [
                    c.lookup("translationalTemperatureField")?,
                    c.lookup("rotationalTemperatureField")?,
                    c.lookup("vibrationalTemperatureField")?,
                ]
            };
            me.fields = Some(FieldNames {
                n,
                t,
                u: c.lookup("velocityField")?,
                loc: c.loc.clone(),
            });
            let time_names: Vec<(String, Loc)> = if varying {
                let v = c.value("times")?;
                v.as_list()
                    .map_err(|e| e.with_key("times"))?
                    .iter()
                    .map(|x| (time_token(x), x.loc.clone()))
                    .collect()
            } else {
                let v = c.value("time")?;
                vec![(time_token(v), v.loc.clone())]
            };
            let key = if varying { "times" } else { "time" };
            let instants = crate::foam::case::list_times(root)?;
            for (name, loc) in &time_names {
                let Some(value) = crate::foam::case::parse_time_name(name) else {
                    return Err(err(loc, key, format!("'{name}' is not a time")));
                };
                let Some(inst) = instants
                    .iter()
                    .find(|i| i.name == *name || (i.value - value).abs() <= 1e-12 * value.abs())
                else {
                    return Err(err(
                        loc,
                        key,
                        format!(
                            "the case has no time directory {name} (times: {})",
                            instants
                                .iter()
                                .map(|i| i.name.as_str())
                                .collect::<Vec<_>>()
                                .join(" ")
                        ),
                    ));
                };
                me.times.push(value);
                me.profiles.push(Profile::Field {
                    time_name: inst.name.clone(),
                });
            }
            if varying {
                check_times(&me.times, &c.value("times")?.loc)?;
            }
        }
        Ok(me)
    }
}

fn time_token(v: &Value) -> String {
    match &v.kind {
        ValueKind::Word(w) | ValueKind::Str(w) => w.clone(),
        ValueKind::Int(i) => i.to_string(),
        ValueKind::Float(x) => format!("{x}"),
        _ => String::new(),
    }
}

fn check_times(t: &[f64], loc: &Loc) -> Result<()> {
    if t.len() < 2 {
        return Err(err(
            loc,
            "times",
            "a time-varying profile needs at least two times (a steady one: `table`/`file`/`time`)",
        ));
    }
    for i in 1..t.len() {
        if t[i].partial_cmp(&t[i - 1]) != Some(std::cmp::Ordering::Greater) {
            return Err(err(
                loc,
                "times",
                format!(
                    "the times must increase strictly ({} after {})",
                    t[i],
                    t[i - 1]
                ),
            ));
        }
    }
    Ok(())
}

fn read_times(c: &Dict, n: usize, key: &str) -> Result<Vec<f64>> {
    let v = c.value("times")?;
    let mut t = Vec::new();
    flatten(v, "times", &mut t)?;
    if t.len() != n {
        return Err(err(
            &v.loc,
            "times",
            format!("{} times for {n} profiles in `{key}`", t.len()),
        ));
    }
    check_times(&t, &v.loc)?;
    Ok(t)
}

/// Per-face inflow state: `n[face * n_species + s]`, temperatures (translational, rotational,
/// vibrational) and velocity of each face.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FaceStates {
    pub n: Vec<f64>,
    pub t: Vec<[f64; 3]>,
    pub u: Vec<Vec3>,
}

impl FaceStates {
    fn with_faces(nf: usize, ns: usize) -> FaceStates {
        FaceStates {
            n: vec![0.0; nf * ns],
            t: vec![[0.0; 3]; nf],
            u: vec![Vec3::zeros(); nf],
        }
    }
}

/// The inflow of a gas, resolved on the mesh: which faces inject, and their state.
#[derive(Clone, Debug, Default)]
pub struct InflowFaces {
    /// Whether [`InflowFaces::resolve`] ran (a gas built without it resolves in `Gas::new`).
    pub resolved: bool,
    /// Inflow faces (global face labels).
    pub faces: Vec<u32>,
    /// The order in which the species of a face are injected (FreeStream: its `numberDensities`
    /// order, as before; nozzle: the species table's order).
    pub order: Vec<usize>,
    /// The state of the faces now (FreeStream: fixed; nozzle: at the middle of the last step).
    pub now: FaceStates,
    /// Nozzle profiles resolved per face, one per time (empty for FreeStream).
    pub times: Vec<f64>,
    pub profiles: Vec<FaceStates>,
    pub clamp: bool,
    pub out_of_bounds_loc: Option<Loc>,
    /// `NozzleInflow` (for reports).
    pub nozzle_patch: Option<String>,
    /// An error found when resolving inside `Gas::new` (which cannot fail), reported at the first
    /// inflow step.
    pub error: Option<String>,
}

/// The patches of a mesh, for messages.
fn patch_list(mesh: &TrackMesh) -> String {
    mesh.mesh
        .patches
        .iter()
        .map(|p| format!("{} ({})", p.name, p.patch_type))
        .collect::<Vec<_>>()
        .join(", ")
}

impl InflowFaces {
    /// Resolve the inflow of `props` on the mesh: the FreeStream faces (every `patch` patch, or
    /// those of `FreeStreamCoeffs/patches`) with the boundaryT/boundaryU values of the faces, or
    /// the nozzle patch with its profiles interpolated at the face centres.
    pub fn resolve(
        props: &super::props::DsmcProperties,
        mesh: &TrackMesh,
        bt: &[f64],
        bu: &[Vec3],
    ) -> Result<InflowFaces> {
        let ns = props.species.species.len();
        let n_int = mesh.mesh.n_internal_faces();
        let mut me = InflowFaces {
            resolved: true,
            clamp: true,
            ..Default::default()
        };
        if let Some(fs) = &props.inflow {
            let selected: Vec<usize> = match &fs.patches {
                None => (0..mesh.mesh.patches.len())
                    .filter(|&i| mesh.boundary.kinds[i] == PatchKind::Outflow)
                    .collect(),
                Some(list) => {
                    let mut v = Vec::new();
                    for (name, loc) in list {
                        let Some(i) = mesh.mesh.patches.iter().position(|p| &p.name == name) else {
                            return Err(err(
                                loc,
                                "patches",
                                format!(
                                    "FreeStreamCoeffs/patches: the mesh has no patch '{name}' \
                                     (patches: {})",
                                    patch_list(mesh)
                                ),
                            ));
                        };
                        if mesh.boundary.kinds[i] != PatchKind::Outflow {
                            return Err(err(
                                loc,
                                "patches",
                                format!(
                                    "FreeStreamCoeffs/patches: patch '{name}' is of type {}; an \
                                     inflow patch must be of type `patch`",
                                    mesh.mesh.patches[i].patch_type
                                ),
                            ));
                        }
                        if !v.contains(&i) {
                            v.push(i);
                        }
                    }
                    v.sort_unstable();
                    v
                }
            };
            for i in selected {
                let p = &mesh.mesh.patches[i];
                me.faces
                    .extend((p.start_face..p.start_face + p.n_faces).map(|f| f as u32));
            }
            me.order = fs.densities.iter().map(|d| d.0).collect();
            let nf = me.faces.len();
            me.now = FaceStates::with_faces(nf, ns);
            for (k, &f) in me.faces.iter().enumerate() {
                let b = f as usize - n_int;
                for &(s, n) in &fs.densities {
                    me.now.n[k * ns + s] = n;
                }
                me.now.t[k] = [bt[b]; 3];
                me.now.u[k] = bu[b];
            }
        } else if let Some(nz) = &props.nozzle {
            let Some(pi) = mesh.mesh.patches.iter().position(|p| p.name == nz.patch) else {
                return Err(err(
                    &nz.patch_loc,
                    "patch",
                    format!(
                        "NozzleInflowCoeffs: the mesh has no patch '{}' (patches: {})",
                        nz.patch,
                        patch_list(mesh)
                    ),
                ));
            };
            let p = &mesh.mesh.patches[pi];
            if mesh.boundary.kinds[pi] != PatchKind::Outflow {
                return Err(err(
                    &nz.patch_loc,
                    "patch",
                    format!(
                        "NozzleInflowCoeffs: patch '{}' is of type {}; the nozzle patch must be of \
                         type `patch` (molecules reaching it leave the domain)",
                        nz.patch, p.patch_type
                    ),
                ));
            }
            me.faces = (p.start_face..p.start_face + p.n_faces)
                .map(|f| f as u32)
                .collect();
            me.order = (0..ns).collect();
            me.nozzle_patch = Some(nz.patch.clone());
            me.times = nz.times.clone();
            me.clamp = nz.clamp;
            me.out_of_bounds_loc = nz.out_of_bounds_loc.clone();
            for prof in &nz.profiles {
                me.profiles.push(resolve_profile(nz, prof, mesh, pi, ns)?);
            }
            me.now = me.profiles[0].clone();
        }
        Ok(me)
    }

    /// Simulators entering per step of length `dt` with the faces' state now (for reports).
    pub fn simulators_per_step(
        &self,
        mesh: &TrackMesh,
        species: &SpeciesTable,
        n_equivalent: f64,
        dt: f64,
    ) -> f64 {
        let ns = species.species.len();
        let mut total = 0.0;
        for (k, &f) in self.faces.iter().enumerate() {
            let f = f as usize;
            let a = mesh.geom.face_areas[f];
            if a.norm() <= 0.0 {
                continue;
            }
            let n_in = -a / a.norm();
            let (fa, _) = flux_area(mesh, f);
            for (s, sp) in species.species.iter().enumerate() {
                let nd = self.now.n[k * ns + s];
                if nd > 0.0 {
                    let mps = (2.0 * KB * self.now.t[k][0] / sp.mass).sqrt();
                    total += fa * number_flux(nd, mps, dot(&self.now.u[k], &n_in) / mps) * dt
                        / n_equivalent;
                }
            }
        }
        total
    }

    /// Set [`InflowFaces::now`] for the step starting at `time` of length `dt` (nozzle profiles:
    /// linear in time at the middle of the step).
    pub fn update(&mut self, time: f64, dt: f64) -> RunResult<()> {
        if self.profiles.len() < 2 {
            return Ok(());
        }
        let t = time + 0.5 * dt;
        let last = self.times.len() - 1;
        let (i, w) = if t <= self.times[0] || t >= self.times[last] {
            if !self.clamp && (t < self.times[0] || t > self.times[last]) {
                let msg = format!(
                    "NozzleInflow: the time {t:e} s (middle of the step) is outside the profile \
                     times [{:e}, {:e}] s and outOfBounds is `error`",
                    self.times[0], self.times[last]
                );
                return Err(RunError::Foam(match &self.out_of_bounds_loc {
                    Some(l) => err(l, "outOfBounds", msg),
                    None => FoamError::file("constant/dsmcProperties", msg),
                }));
            }
            if t <= self.times[0] {
                (0, 0.0)
            } else {
                (last - 1, 1.0)
            }
        } else {
            let i = self.times.partition_point(|&x| x <= t) - 1;
            (i, (t - self.times[i]) / (self.times[i + 1] - self.times[i]))
        };
        let (a, b) = (&self.profiles[i], &self.profiles[i + 1]);
        for (o, (x, y)) in self.now.n.iter_mut().zip(a.n.iter().zip(&b.n)) {
            *o = (1.0 - w) * x + w * y;
        }
        for (o, (x, y)) in self.now.t.iter_mut().zip(a.t.iter().zip(&b.t)) {
            for k in 0..3 {
                o[k] = (1.0 - w) * x[k] + w * y[k];
            }
        }
        for (o, (x, y)) in self.now.u.iter_mut().zip(a.u.iter().zip(&b.u)) {
            *o = x * (1.0 - w) + y * w;
        }
        Ok(())
    }
}

/// The radial frame of a face centre: (radius, e_radial, e_swirl).
fn radial_frame(mesh: &TrackMesh, fc: &Vec3, origin: &Vec3, axis: &Vec3) -> (f64, Vec3, Vec3) {
    if mesh.axi.is_some() {
        // The 2-D axisymmetric mode: the radius is y, the azimuth z.
        return (fc.y, Vec3::y(), Vec3::z());
    }
    let d = fc - origin;
    let rv = d - axis * dot(&d, axis);
    let r = rv.norm();
    let er = if r > 1e-300 {
        rv / r
    } else {
        crate::mesh::geometry::tangents(axis).0
    };
    (r, er, cross(axis, &er))
}

fn resolve_profile(
    nz: &NozzleInflow,
    prof: &Profile,
    mesh: &TrackMesh,
    pi: usize,
    ns: usize,
) -> Result<FaceStates> {
    let p = &mesh.mesh.patches[pi];
    let nf = p.n_faces;
    let mut st = FaceStates::with_faces(nf, ns);
    match prof {
        Profile::Table(rows) => {
            let coord = nz
                .coordinate
                .as_ref()
                .expect("table profiles have a coordinate");
            if let Coordinate::Radius { origin, axis } = coord {
                if mesh.axi.is_some() && (cross(axis, &Vec3::x()).norm() > 1e-9 || origin.y != 0.0)
                {
                    return Err(err(
                        &nz.patch_loc,
                        "axis",
                        "in the 2-D axisymmetric mode the radius is y: give `origin (0 0 0); \
                         axis (1 0 0);` (the x axis)",
                    ));
                }
            }
            if *coord == Coordinate::FaceIndex && rows.len() != nf {
                return Err(err(
                    &rows[0].loc,
                    "table",
                    format!(
                        "{} rows for the {nf} faces of patch '{}' (coordinate faceIndex: one row \
                         per face)",
                        rows.len(),
                        nz.patch
                    ),
                ));
            }
            for k in 0..nf {
                let f = p.start_face + k;
                let fc = mesh.geom.face_centres[f];
                let (row, u) = match coord {
                    Coordinate::FaceIndex => (rows[k].clone(), rows[k].u),
                    Coordinate::Radius { origin, axis } => {
                        let (r, er, es) = radial_frame(mesh, &fc, origin, axis);
                        let row = interpolate(rows, r).ok_or_else(|| {
                            err(
                                &rows[0].loc,
                                "table",
                                format!(
                                    "face {k} of patch '{}' (centre {} {} {}) is at radius {r:e} \
                                     m, outside the table's radii [{:e}, {:e}] m",
                                    nz.patch,
                                    fc.x,
                                    fc.y,
                                    fc.z,
                                    rows[0].x,
                                    rows[rows.len() - 1].x
                                ),
                            )
                        })?;
                        let ax = *axis;
                        let u = ax * row.u.x + er * row.u.y + es * row.u.z;
                        (row, u)
                    }
                };
                for (j, &s) in nz.species.iter().enumerate() {
                    st.n[k * ns + s] = row.n[j];
                }
                st.t[k] = row.t;
                st.u[k] = u;
            }
        }
        Profile::Field { time_name } => {
            let names = nz.fields.as_ref().expect("field profiles have names");
            let dir = nz.case_root.join(time_name);
            let values = |name: &str, ncomp: usize| -> Result<Vec<f64>> {
                let path = dir.join(name);
                let f = VolField::read(&path)?;
                let Some(pf) = f.patch_for(&p.name, &p.in_groups) else {
                    return Err(FoamError::file(
                        &path,
                        format!(
                            "boundaryField has no entry for the nozzle patch '{}'",
                            p.name
                        ),
                    ));
                };
                let Some(v) = pf.value() else {
                    return Err(FoamError::file(
                        &path,
                        format!(
                            "boundaryField/{}: the nozzle patch needs a `value` (uniform or \
                             nonuniform List)",
                            p.name
                        ),
                    ));
                };
                if v.kind.n_comp() != ncomp {
                    return Err(FoamError::file(
                        &path,
                        format!(
                            "boundaryField/{}/value: {} components where {ncomp} are expected",
                            p.name,
                            v.kind.n_comp()
                        ),
                    ));
                }
                if let Some(m) = v.n_elements() {
                    if m != nf {
                        return Err(FoamError::file(
                            &path,
                            format!(
                                "boundaryField/{}/value: {m} values for the {nf} faces of the patch",
                                p.name
                            ),
                        ));
                    }
                }
                let x = v.expand(nf);
                if let Some(i) = x.iter().position(|x| !x.is_finite()) {
                    return Err(FoamError::file(
                        &path,
                        format!(
                            "boundaryField/{}/value: value {} is not finite",
                            p.name,
                            i / ncomp
                        ),
                    ));
                }
                Ok(x)
            };
            let bad = |name: &str, msg: String| {
                FoamError::file(
                    dir.join(name),
                    format!("boundaryField/{}/value: {msg}", p.name),
                )
            };
            for (j, &s) in nz.species.iter().enumerate() {
                let v = values(&names.n[j], 1)?;
                for (k, &x) in v.iter().enumerate() {
                    if x < 0.0 {
                        return Err(bad(
                            &names.n[j],
                            format!("face {k}: negative number density {x}"),
                        ));
                    }
                    st.n[k * ns + s] = x;
                }
            }
            for k in 0..nf {
                if nz.species.iter().map(|&s| st.n[k * ns + s]).sum::<f64>() <= 0.0 {
                    return Err(bad(
                        &names.n[0],
                        format!(
                            "face {k}: zero number density on the inflow patch (every species is 0)"
                        ),
                    ));
                }
            }
            for m in 0..3 {
                let v = values(&names.t[m], 1)?;
                for (k, &x) in v.iter().enumerate() {
                    if x <= 0.0 {
                        return Err(bad(
                            &names.t[m],
                            format!("face {k}: the temperature must be positive, not {x}"),
                        ));
                    }
                    st.t[k][m] = x;
                }
            }
            let v = values(&names.u, 3)?;
            for k in 0..nf {
                st.u[k] = Vec3::new(v[3 * k], v[3 * k + 1], v[3 * k + 2]);
            }
        }
    }
    Ok(st)
}

/// Linear interpolation of the rows at `x` (rows sorted by x); `None` outside the table (a
/// relative round-off of 1e-9 of the largest coordinate is accepted at either end).
pub fn interpolate(rows: &[Row], x: f64) -> Option<Row> {
    let (lo, hi) = (rows[0].x, rows[rows.len() - 1].x);
    let tol = 1e-9 * hi.abs().max(lo.abs()).max(1e-300);
    if x < lo - tol || x > hi + tol {
        return None;
    }
    if rows.len() == 1 || x <= lo {
        return Some(rows[0].clone());
    }
    if x >= hi {
        return Some(rows[rows.len() - 1].clone());
    }
    let i = rows.partition_point(|r| r.x <= x) - 1;
    let (a, b) = (&rows[i], &rows[i + 1]);
    let w = (x - a.x) / (b.x - a.x);
    let mix = |p: f64, q: f64| (1.0 - w) * p + w * q;
    Some(Row {
        x,
        n: a.n.iter().zip(&b.n).map(|(p, q)| mix(*p, *q)).collect(),
        t: [
            mix(a.t[0], b.t[0]),
            mix(a.t[1], b.t[1]),
            mix(a.t[2], b.t[2]),
        ],
        u: a.u * (1.0 - w) + b.u * w,
        loc: a.loc.clone(),
    })
}

/// Number flux per unit area of a Maxwellian (density `n`, most probable speed `c_mp`) drifting
/// with the normal component `s c_mp` into the domain (Bird 1994 eq. 4.22), m^-2 s^-1.
pub fn number_flux(n: f64, c_mp: f64, s: f64) -> f64 {
    let sqrt_pi = std::f64::consts::PI.sqrt();
    n * c_mp * ((-s * s).exp() + sqrt_pi * s * (1.0 + erf(s))) / (2.0 * sqrt_pi)
}

/// Normal momentum flux per unit area (per unit mass) of the molecules entering through a face:
/// `int_{c_n > 0} c_n^2 f dc = n c_mp^2 / (2 sqrt(pi)) [s exp(-s^2) + sqrt(pi) (s^2 + 1/2)
/// (1 + erf s)]`, m^-1 s^-2 (for tests of the velocity distribution).
pub fn normal_momentum_flux(n: f64, c_mp: f64, s: f64) -> f64 {
    let sqrt_pi = std::f64::consts::PI.sqrt();
    n * c_mp * c_mp * (s * (-s * s).exp() + sqrt_pi * (s * s + 0.5) * (1.0 + erf(s)))
        / (2.0 * sqrt_pi)
}

/// The flux area of face `f` (see the module documentation) and, in the axisymmetric mode, the
/// largest radius of its points (for the radius-weighted entry point).
pub fn flux_area(mesh: &TrackMesh, f: usize) -> (f64, f64) {
    let a = mesh.geom.face_areas[f].norm();
    let Some(_) = &mesh.axi else {
        return (a, 0.0);
    };
    let ymax = mesh
        .mesh
        .faces
        .get(f)
        .iter()
        .map(|&l| mesh.mesh.points[l as usize].y)
        .fold(0.0f64, f64::max);
    // A front/back face (normal to z) cannot be an inflow face of the axisymmetric mode.
    let rev = revolution_area(&mesh.mesh, &mesh.geom, f).unwrap_or(0.0);
    let owner = mesh.mesh.owner[f] as usize;
    (rev / mesh.radial_weight(owner), ymax)
}

/// Insert this step's entering molecules of every inflow face into `out` (and their entry
/// fractions of the step into `fraction`). `acc[face * n_species + s]` are the remainders.
#[allow(clippy::too_many_arguments)]
pub fn inject(
    mesh: &TrackMesh,
    species: &SpeciesTable,
    n_equivalent: f64,
    inflow: &mut InflowFaces,
    acc: &mut [f64],
    ctx: &StepContext,
    out: &mut Particles,
    fraction: &mut Vec<f64>,
) -> RunResult<()> {
    if let Some(e) = &inflow.error {
        return Err(RunError::Other(e.clone()));
    }
    inflow.update(ctx.time, ctx.dt)?;
    let ns = species.species.len();
    let stride = species.vib_stride;
    let axi = mesh.axi.is_some();
    let st = &inflow.now;
    for (k, &f) in inflow.faces.iter().enumerate() {
        let f = f as usize;
        let area_v = mesh.geom.face_areas[f];
        let fa = area_v.norm();
        if fa <= 0.0 {
            continue;
        }
        let (flux_a, ymax) = flux_area(mesh, f);
        if flux_a <= 0.0 {
            continue;
        }
        let n_in = -area_v / fa;
        let [t_tr, t_rot, t_vib] = st.t[k];
        let uf = st.u[k];
        let mut rng = stream(ctx.seed, ctx.step, Purpose::GasInflow, f as u64);
        let fc = mesh.geom.face_centres[f];
        let pts = mesh.mesh.faces.get(f);
        let t1v = fc - mesh.mesh.points[pts[0] as usize];
        let t1 = t1v / t1v.norm();
        let t2v = cross(&n_in, &t1);
        let t2 = t2v / t2v.norm();
        let nt = pts.len();
        let owner = mesh.mesh.owner[f];
        for &s in &inflow.order {
            let nd = st.n[k * ns + s];
            if nd <= 0.0 {
                continue;
            }
            let sp = &species.species[s];
            let mps = (2.0 * KB * t_tr / sp.mass).sqrt();
            let s_cos = dot(&uf, &n_in) / mps;
            let a = &mut acc[k * ns + s];
            *a += flux_a * number_flux(nd, mps, s_cos) * ctx.dt / n_equivalent;
            let mut ni = a.max(0.0).floor();
            if *a - ni > rng.gen::<f64>() {
                ni += 1.0;
            }
            *a -= ni;
            let ca = s_cos + (s_cos * s_cos + 2.0).sqrt();
            let cb = 0.5 * (1.0 + s_cos * (s_cos - (s_cos * s_cos + 2.0).sqrt()));
            let scaling = if s_cos < -3.0 { s_cos.abs() + 1.0 } else { 3.0 };
            let mut vib = [0u16; 16];
            for _ in 0..ni as u64 {
                let (x, tri) = loop {
                    // Triangle by area.
                    let sel = rng.gen::<f64>();
                    let mut cum = 0.0;
                    let mut tri = nt - 1;
                    for i in 0..nt {
                        let a = mesh.mesh.points[pts[i] as usize];
                        let c = mesh.mesh.points[pts[(i + 1) % nt] as usize];
                        cum += 0.5 * cross(&(a - fc), &(c - fc)).norm() / fa;
                        if cum >= sel {
                            tri = i;
                            break;
                        }
                    }
                    let a = mesh.mesh.points[pts[tri] as usize];
                    let c = mesh.mesh.points[pts[(tri + 1) % nt] as usize];
                    let s1 = rng.gen::<f64>().sqrt();
                    let t = rng.gen::<f64>();
                    let x = fc * (1.0 - s1) + a * (s1 * (1.0 - t)) + c * (s1 * t);
                    // Axisymmetric: uniform on the surface of revolution (density ~ radius).
                    if !axi || x.y >= ymax * rng.gen::<f64>() {
                        break (x, tri);
                    }
                };
                let un = loop {
                    let th = scaling * (2.0 * rng.gen::<f64>() - 1.0);
                    let un = th + s_cos;
                    let p = if un < 0.0 {
                        -1.0
                    } else {
                        2.0 * un / ca * (cb - th * th).exp()
                    };
                    if p >= rng.gen::<f64>() {
                        break un;
                    }
                };
                let sig = (KB * t_tr / sp.mass).sqrt();
                let g1: f64 = StandardNormal.sample(&mut rng);
                let g2: f64 = StandardNormal.sample(&mut rng);
                let u = (t1 * g1 + t2 * g2) * sig
                    + t1 * dot(&t1, &uf)
                    + t2 * dot(&t2, &uf)
                    + n_in * (mps * un);
                let erot = sp.sample_rotational_energy(t_rot, &mut rng);
                sp.sample_vibrational_levels(t_vib, &mut rng, &mut vib[..stride]);
                // (0, 1]: a particle never stays exactly on the face.
                fraction.push(1.0 - rng.gen::<f64>());
                out.push(
                    x,
                    u,
                    Tet {
                        cell: owner,
                        face: f as u32,
                        pt: tri as u32,
                    },
                    s as u16,
                    erot,
                    &vib[..stride],
                );
            }
        }
    }
    Ok(())
}
