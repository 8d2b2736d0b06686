//! `InflowBoundaryModel NozzleInflow` (`NozzleInflowCoeffs` of `constant/dsmcProperties`): a named
//! patch with per-face number densities, temperatures and velocities from a table (radius or
//! face index -> n, T, U; rows in [`super::nozzle_profile`]) or from the patch values of field
//! files, optionally varying in time. The profiles are read and checked here; the engine
//! (`src/dsmc/inflow.rs`) resolves them on the patch's faces.

use super::nozzle_profile::{self, case_path, flatten, Layout, Row};
use super::species::SpeciesTable;
use crate::config::{Key, Kind, Section};
use crate::foam::dict::{Dict, Value, ValueKind};
use crate::foam::error::{FoamError, Loc, Result};
use crate::foam::mesh_io::Vec3;
use crate::keyword_enum;
use std::path::{Path, PathBuf};

keyword_enum! {
    /// `temperatureModel`: the temperatures of the entering gas.
    pub enum TemperatureModel {
        /// One temperature (column or field) for the translational, rotational and vibrational
        /// energy.
        Equilibrium = "equilibrium",
        /// Three: T_tr, T_rot, T_vib.
        NonEquilibrium = "nonEquilibrium",
    }
}

keyword_enum! {
    /// `profile`: where the face states come from.
    pub enum ProfileSource {
        /// Rows of a table, interpolated at the face centres.
        Table = "table",
        /// The patch values of field files in a time directory.
        Field = "field",
    }
}

keyword_enum! {
    /// `coordinate`: the independent variable of a table profile.
    pub enum CoordinateKind {
        /// The distance of the face centre from the nozzle axis.
        Radius = "radius",
        /// The face's index in the patch.
        FaceIndex = "faceIndex",
    }
}

keyword_enum! {
    /// `outOfBounds`: a time-varying profile before its first or after its last time.
    pub enum OutOfBounds {
        /// Hold the first / last profile.
        Clamp = "clamp",
        /// Stop the run, naming the key.
        Error = "error",
    }
}

pub const PATCH: Key = Key::of(
    "patch",
    Kind::Text,
    "",
    "the nozzle patch: a `patch`-type patch of the mesh",
);
pub const SPECIES: Key = Key::of(
    "species",
    Kind::Other("list of species names"),
    "",
    "the species (of typeIdList) whose number densities the profile gives, in column order; the \
     others do not enter",
);
pub const TEMPERATURE_MODEL: Key = Key::choice::<TemperatureModel>(
    "temperatureModel",
    "one temperature for every energy mode, or three (T_tr, T_rot, T_vib)",
);
pub const PROFILE: Key = Key::choice::<ProfileSource>(
    "profile",
    "where the per-face number densities, temperatures and velocities come from",
);
pub const COORDINATE: Key = Key::choice::<CoordinateKind>(
    "coordinate",
    "the table's independent variable: rows `r n.. T.. (U_axial U_radial U_swirl)` interpolated \
     at each face centre's distance from the axis (2-D axisymmetric mode: r is y), or rows \
     `i n.. T.. (Ux Uy Uz)`, one per face in the patch's order",
)
.optional("required by `profile table`");
pub const ORIGIN: Key = Key::of("origin", Kind::Vector, "m", "a point of the nozzle axis")
    .optional("required by `coordinate radius`");
pub const AXIS: Key = Key::of(
    "axis",
    Kind::Vector,
    "1",
    "the direction of the nozzle axis, pointing into the domain",
)
.optional("required by `coordinate radius`");
pub const TABLE: Key = Key::of(
    "table",
    Kind::Other("list of rows"),
    "",
    "a steady profile's rows inline (nesting of brackets free)",
)
.optional("a steady table profile needs exactly one of `table` or `file`");
pub const FILE: Key = Key::of(
    "file",
    Kind::Text,
    "",
    "a steady profile's rows in a text file, relative to the case (`constant/nozzleExitProfile`)",
)
.optional("a steady table profile needs exactly one of `table` or `file`");
pub const TABLES: Key = Key::of(
    "tables",
    Kind::Other("list of tables"),
    "",
    "a time-varying profile: one table of rows per time",
)
.optional("a time-varying table profile needs exactly one of `tables` or `files`");
pub const FILES: Key = Key::of(
    "files",
    Kind::Other("list of file names"),
    "",
    "a time-varying profile: one profile file per time",
)
.optional("a time-varying table profile needs exactly one of `tables` or `files`");
pub const TIMES: Key = Key::of(
    "times",
    Kind::Other("list of times (at least two, strictly increasing)"),
    "s",
    "the times of a time-varying profile; the face states are linear in time in between, at the \
     middle of each step (field profiles: time directory names or values)",
)
.optional("a steady profile");
pub const OUT_OF_BOUNDS: Key = Key::choice::<OutOfBounds>(
    "outOfBounds",
    "what a step before the first or after the last profile time does",
)
.optional("required with `times`");
pub const TIME: Key = Key::of(
    "time",
    Kind::Text,
    "",
    "the time directory (name or value) whose field files hold a steady field profile",
)
.optional("required by a steady `profile field`");
pub const NUMBER_DENSITY_FIELDS: Key = Key::of(
    "numberDensityFields",
    Kind::Dict,
    "",
    "per nozzle species, the volScalarField of its number density: `{ <species> <field>; }`",
)
.optional("required by `profile field`");
pub const TEMPERATURE_FIELD: Key = Key::of(
    "temperatureField",
    Kind::Text,
    "",
    "the volScalarField of the temperature",
)
.optional("required by `profile field` with `temperatureModel equilibrium`");
pub const TRANSLATIONAL_TEMPERATURE_FIELD: Key = Key::of(
    "translationalTemperatureField",
    Kind::Text,
    "",
    "the volScalarField of the translational temperature",
)
.optional("required by `profile field` with `temperatureModel nonEquilibrium`");
pub const ROTATIONAL_TEMPERATURE_FIELD: Key = Key::of(
    "rotationalTemperatureField",
    Kind::Text,
    "",
    "the volScalarField of the rotational temperature",
)
.optional("required by `profile field` with `temperatureModel nonEquilibrium`");
pub const VIBRATIONAL_TEMPERATURE_FIELD: Key = Key::of(
    "vibrationalTemperatureField",
    Kind::Text,
    "",
    "the volScalarField of the vibrational temperature",
)
.optional("required by `profile field` with `temperatureModel nonEquilibrium`");
pub const VELOCITY_FIELD: Key = Key::of(
    "velocityField",
    Kind::Text,
    "",
    "the volVectorField of the velocity",
)
.optional("required by `profile field`");

pub const SECTIONS: &[Section] = &[Section {
    file: super::FILE,
    path: "NozzleInflowCoeffs",
    doc: "`InflowBoundaryModel NozzleInflow` (`dsmc/inflow.rs`): molecules enter through one \
          patch with per-face number densities, temperatures and velocities from a table \
          (radius or face index; rows `x n.. T.. (U..)`) or from the patch values of field files, \
          optionally varying in time (docs/dsmc.md, \"NozzleInflow\"). Every other `patch` patch \
          is outflow only.",
    keys: &[
        PATCH,
        SPECIES,
        TEMPERATURE_MODEL,
        PROFILE,
        COORDINATE,
        ORIGIN,
        AXIS,
        TABLE,
        FILE,
        TIMES,
        TABLES,
        FILES,
        OUT_OF_BOUNDS,
        TIME,
        NUMBER_DENSITY_FIELDS,
        TEMPERATURE_FIELD,
        TRANSLATIONAL_TEMPERATURE_FIELD,
        ROTATIONAL_TEMPERATURE_FIELD,
        VIBRATIONAL_TEMPERATURE_FIELD,
        VELOCITY_FIELD,
    ],
}];

/// The table's independent variable.
#[derive(Clone, Debug, PartialEq)]
pub enum Coordinate {
    /// Distance of the face centre from the axis through `origin` along `axis` (unit); the
    /// velocity columns are (axial, radial, swirl) components.
    Radius { origin: Vec3, axis: Vec3 },
    /// The face's index in the patch (0 ..); one row per face, in order; Cartesian velocity.
    FaceIndex,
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
    pub temperature_model: TemperatureModel,
    pub coordinate: Option<Coordinate>,
    pub fields: Option<FieldNames>,
    /// One profile per time (a single profile: steady).
    pub times: Vec<f64>,
    pub profiles: Vec<Profile>,
    /// Outside `times`: hold the first/last profile or stop the run.
    pub out_of_bounds: OutOfBounds,
    pub out_of_bounds_loc: Option<Loc>,
    pub case_root: PathBuf,
}

fn err(loc: &Loc, key: &str, msg: impl Into<String>) -> FoamError {
    FoamError::at_key(loc, key, msg)
}

impl TemperatureModel {
    /// The temperature columns or fields: 1 or 3.
    pub fn n_temperatures(self) -> usize {
        match self {
            TemperatureModel::Equilibrium => 1,
            TemperatureModel::NonEquilibrium => 3,
        }
    }
}

impl NozzleInflow {
    /// Read `NozzleInflowCoeffs` (`c`). `root` is the case directory (profile files and time
    /// directories are relative to it).
    pub fn read(c: &Dict, species: &SpeciesTable, root: &Path) -> Result<NozzleInflow> {
        let patch: String = PATCH.value(c)?;
        let patch_loc = c.entry(PATCH.name)?.key_loc.clone();
        let (columns, names) = read_species(c, species)?;
        let temperature_model = TEMPERATURE_MODEL.choice_of::<TemperatureModel>(c)?;
        let profile = PROFILE.choice_of::<ProfileSource>(c)?;
        let mut me = NozzleInflow {
            patch,
            patch_loc,
            species: columns,
            temperature_model,
            coordinate: None,
            fields: None,
            times: Vec::new(),
            profiles: Vec::new(),
            out_of_bounds: OutOfBounds::Clamp,
            out_of_bounds_loc: None,
            case_root: root.to_path_buf(),
        };
        let varying = TIMES.is_in(c);
        if varying {
            me.out_of_bounds = OUT_OF_BOUNDS.choice_of::<OutOfBounds>(c)?;
            me.out_of_bounds_loc = Some(c.entry(OUT_OF_BOUNDS.name)?.key_loc.clone());
        }
        match profile {
            ProfileSource::Table => me.read_tables(c, &names, varying)?,
            ProfileSource::Field => me.read_fields(c, &names, varying)?,
        }
        Ok(me)
    }

    /// `profile table`: the coordinate and one table per time.
    fn read_tables(&mut self, c: &Dict, names: &[String], varying: bool) -> Result<()> {
        let coordinate = read_coordinate(c)?;
        let radius = matches!(coordinate, Coordinate::Radius { .. });
        self.coordinate = Some(coordinate);
        let key = table_key(c, varying)?;
        let inline = key == &TABLE || key == &TABLES;
        let lay = Layout {
            names,
            n_t: self.temperature_model.n_temperatures(),
            radius,
            key: key.name,
        };
        let root = &self.case_root;
        let rows = |v: &Value| -> Result<Vec<Row>> {
            if inline {
                nozzle_profile::inline(v, &lay)
            } else {
                let s = v.as_text().map_err(|e| e.with_key(lay.key))?;
                nozzle_profile::read_file(&case_path(root, s), &lay, &v.loc)
            }
        };
        let v = c.value(key.name)?;
        if !varying {
            self.profiles = vec![Profile::Table(rows(v)?)];
            self.times = vec![0.0];
            return Ok(());
        }
        let list = v.as_list().map_err(|e| e.with_key(key.name))?;
        for item in list.iter() {
            let table = rows(item)?;
            self.profiles.push(Profile::Table(table));
        }
        self.times = read_times(c, self.profiles.len(), key.name)?;
        Ok(())
    }

    /// `profile field`: the field names and the time directories.
    fn read_fields(&mut self, c: &Dict, names: &[String], varying: bool) -> Result<()> {
        self.fields = Some(read_field_names(c, names, self.temperature_model)?);
        let time_names: Vec<(String, Loc)> = if varying {
            let v = c.value(TIMES.name)?;
            v.as_list()
                .map_err(|e| e.with_key(TIMES.name))?
                .iter()
                .map(|x| (time_token(x), x.loc.clone()))
                .collect()
        } else {
            let v = c.value(TIME.name)?;
            vec![(time_token(v), v.loc.clone())]
        };
        let key = if varying { TIMES.name } else { TIME.name };
        let instants = crate::foam::case::list_times(&self.case_root)?;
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
            self.times.push(value);
            self.profiles.push(Profile::Field {
                time_name: inst.name.clone(),
            });
        }
        if varying {
            check_times(&self.times, &c.value(TIMES.name)?.loc)?;
        }
        Ok(())
    }
}

/// `species`: the column species (indices into the table, and their names), none twice.
fn read_species(c: &Dict, species: &SpeciesTable) -> Result<(Vec<usize>, Vec<String>)> {
    let key = SPECIES.name;
    let sp_val = c.value(key)?;
    let mut columns = Vec::new();
    let mut names = Vec::new();
    for e in sp_val.as_list().map_err(|e| e.with_key(key))?.iter() {
        let w = e.as_word().map_err(|x| x.with_key(key))?;
        let Some(i) = species.index_of(w) else {
            return Err(err(
                &e.loc,
                key,
                format!("species '{w}' is not in typeIdList ({})", species.names()),
            ));
        };
        if columns.contains(&i) {
            return Err(err(&e.loc, key, format!("species '{w}' twice")));
        }
        columns.push(i);
        names.push(w.to_string());
    }
    if columns.is_empty() {
        return Err(err(
            &sp_val.loc,
            key,
            "list the species whose number densities the profile gives",
        ));
    }
    Ok((columns, names))
}

/// `coordinate` (and for a radius the axis: `origin`, a non-zero `axis`, made a unit vector).
fn read_coordinate(c: &Dict) -> Result<Coordinate> {
    match COORDINATE.choice_of::<CoordinateKind>(c)? {
        CoordinateKind::FaceIndex => Ok(Coordinate::FaceIndex),
        CoordinateKind::Radius => {
            let origin = ORIGIN.vector(c)?;
            let a = AXIS.vector(c)?;
            if !(a.norm() > 0.0 && a.norm().is_finite()) {
                return Err(err(
                    &c.entry(AXIS.name)?.key_loc,
                    AXIS.name,
                    "the axis direction must be a non-zero vector",
                ));
            }
            Ok(Coordinate::Radius {
                origin,
                axis: a / a.norm(),
            })
        }
    }
}

/// The one keyword that gives the rows: `table` or `file` for a steady profile, `tables` or
/// `files` for a time-varying one.
fn table_key(c: &Dict, varying: bool) -> Result<&'static Key> {
    let given: Vec<&'static Key> = [&TABLE, &FILE, &TABLES, &FILES]
        .into_iter()
        .filter(|k| k.is_in(c))
        .collect();
    let want: &[&Key] = if varying {
        &[&TABLES, &FILES]
    } else {
        &[&TABLE, &FILE]
    };
    if given.len() == 1 && want.contains(&given[0]) {
        return Ok(given[0]);
    }
    let at = given
        .first()
        .and_then(|k| c.get(k.name))
        .map(|e| e.key_loc.clone())
        .unwrap_or_else(|| c.loc.clone());
    let names =
        |keys: &[&Key], sep: &str| keys.iter().map(|k| k.name).collect::<Vec<_>>().join(sep);
    Err(err(
        &at,
        given.first().map_or(TABLE.name, |k| k.name),
        format!(
            "a {} table profile needs exactly one of `{}` (found: {})",
            if varying {
                "time-varying (`times`)"
            } else {
                "steady"
            },
            names(want, "` or `"),
            if given.is_empty() {
                "none".to_string()
            } else {
                names(&given, ", ")
            }
        ),
    ))
}

/// The field names of `profile field`: a number-density field per column species (no other
/// species), the temperature field(s) and the velocity field.
fn read_field_names(c: &Dict, names: &[String], model: TemperatureModel) -> Result<FieldNames> {
    let nd = NUMBER_DENSITY_FIELDS.dict(c)?;
    let mut n = Vec::new();
    for name in names {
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
    let t = match model {
        TemperatureModel::Equilibrium => {
            let t: String = TEMPERATURE_FIELD.value(c)?;
            [t.clone(), t.clone(), t]
        }
        TemperatureModel::NonEquilibrium => [
            TRANSLATIONAL_TEMPERATURE_FIELD.value(c)?,
            ROTATIONAL_TEMPERATURE_FIELD.value(c)?,
            VIBRATIONAL_TEMPERATURE_FIELD.value(c)?,
        ],
    };
    Ok(FieldNames {
        n,
        t,
        u: VELOCITY_FIELD.value(c)?,
        loc: c.loc.clone(),
    })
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
            TIMES.name,
            "a time-varying profile needs at least two times (a steady one: `table`/`file`/`time`)",
        ));
    }
    for i in 1..t.len() {
        if t[i].partial_cmp(&t[i - 1]) != Some(std::cmp::Ordering::Greater) {
            return Err(err(
                loc,
                TIMES.name,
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

/// `times` of a table profile: one per profile of `key`, strictly increasing.
fn read_times(c: &Dict, n: usize, key: &str) -> Result<Vec<f64>> {
    let v = c.value(TIMES.name)?;
    let mut t = Vec::new();
    flatten(v, TIMES.name, &mut t)?;
    if t.len() != n {
        return Err(err(
            &v.loc,
            TIMES.name,
            format!("{} times for {n} profiles in `{key}`", t.len()),
        ));
    }
    check_times(&t, &v.loc)?;
    Ok(t)
}
