//! The function objects of `system/controlDict` that rarefoam runs besides the gas's
//! `fieldAverage` (src/dsmc): `probes` (cell values of the gas fields at points, every step or
//! every write) and `wallLoads` (the force and the power the gas and the grains give each of the
//! named patches). Both write `postProcessing/<name>/<start time>/` as OpenFOAM's function
//! objects do. The runtime side is `src/function_objects/`.

use super::{Key, Keyword, Kind, Section};
use crate::foam::case::Case;
use crate::foam::dict::{Dict, EntryKind};
use crate::foam::error::{FoamError, Loc, Result};
use crate::foam::mesh_io::Vec3;
use crate::keyword_enum;

pub const FILE: &str = "system/controlDict";

keyword_enum! {
    /// `type` of a function object.
    pub enum FunctionType {
        /// The gas's running means (read by the gas configuration).
        FieldAverage = "fieldAverage",
        /// dsmcFoam's derived fields: rarefoam always writes them with the means.
        DsmcFields = "dsmcFields",
        /// Gas field values in the cells holding the given points.
        Probes = "probes",
        /// Force and power of the gas and the grains on patches.
        WallLoads = "wallLoads",
    }
}

keyword_enum! {
    /// `writeControl` of `probes` and `wallLoads`.
    pub enum WriteControl {
        /// Every `writeInterval` time steps.
        TimeStep = "timeStep",
        /// At the case's write times (system/controlDict `writeControl`).
        WriteTime = "writeTime",
    }
}

keyword_enum! {
    /// A field `probes` samples: the gas fields rarefoam writes, instantaneous (the last step)
    /// or the running means of the averaging window.
    pub enum ProbeField {
        RhoN = "rhoN",
        RhoM = "rhoM",
        DsmcRhoN = "dsmcRhoN",
        LinearKE = "linearKE",
        Momentum = "momentum",
        RhoNMean = "rhoNMean",
        RhoMMean = "rhoMMean",
        DsmcRhoNMean = "dsmcRhoNMean",
        LinearKEMean = "linearKEMean",
        MomentumMean = "momentumMean",
        UMean = "UMean",
        TranslationalT = "translationalT",
        P = "p",
    }
}

pub const FUNCTIONS: Key = Key::of(
    "functions",
    Kind::Dict,
    "",
    "the function objects, one sub-dictionary each",
)
.optional("no function object runs");
pub const TYPE: Key = Key::of(
    "type",
    Kind::Text,
    "",
    "the function object's type; rarefoam runs fieldAverage, dsmcFields, probes and wallLoads \
     and warns about any other",
);
pub const WRITE_CONTROL: Key = Key::choice::<WriteControl>("writeControl", "when a row is written")
    .optional("timeStep, as OpenFOAM's function objects");
pub const WRITE_INTERVAL: Key = Key::of(
    "writeInterval",
    Kind::Integer(1),
    "1",
    "time steps between rows with `writeControl timeStep`",
)
.optional("1, as OpenFOAM's function objects");
pub const FIELDS: Key = Key::of(
    "fields",
    Kind::Other("list of field names: rhoN rhoM dsmcRhoN linearKE momentum rhoNMean rhoMMean dsmcRhoNMean linearKEMean momentumMean UMean translationalT p"),
    "",
    "the gas fields to sample, one file each",
);
pub const PROBE_LOCATIONS: Key = Key::of(
    "probeLocations",
    Kind::Other("list of points ((x y z) ...)"),
    "m",
    "the points whose cells are sampled",
);
pub const PATCHES: Key = Key::of(
    "patches",
    Kind::Other("list of patch names"),
    "",
    "the patches whose loads are written",
);

pub const SECTIONS: &[Section] = &[
    Section {
        file: FILE,
        path: "",
        doc: "The function objects. (The time control of this file, `startTime` ... \
              `writePrecision`, is OpenFOAM's and is read by src/foam/case.rs.)",
        keys: &[FUNCTIONS],
    },
    Section {
        file: FILE,
        path: "functions/<name>",
        doc: "A function object. `type` says which; `writeControl` and `writeInterval` apply to \
              `probes` and `wallLoads` (src/function_objects/).",
        keys: &[TYPE, WRITE_CONTROL, WRITE_INTERVAL],
    },
    Section {
        file: FILE,
        path: "functions/<name> (type probes)",
        doc: "The gas fields in the cells holding the points, written to \
              `postProcessing/<name>/<start time>/<field>` in OpenFOAM's probes layout (a `# Probe \
              i (x y z)` line per point, then one row per write: the time and a value per point). \
              The values are those `rarefoam run` writes for the same cells (the instantaneous \
              fields of the last step, or the running means).",
        keys: &[FIELDS, PROBE_LOCATIONS],
    },
    Section {
        file: FILE,
        path: "functions/<name> (type wallLoads)",
        doc: "Per patch, the force (N) and the power (W) the gas and the grains give it, \
              written to `postProcessing/<name>/<start time>/force.dat` and `power.dat`: each row \
              the mean over the steps since the previous row. The gas's are its wall momentum and \
              energy fluxes (the `fD` and `q` of the written fields, times the face areas); the \
              grains' the momentum and kinetic energy the parcels that struck the patch lost, over \
              the grains they stand for. In the 2-D axisymmetric mode the loads are those on the \
              whole surface of revolution, whose radial components cancel: only x is written \
              non-zero.",
        keys: &[PATCHES],
    },
];

/// How often a function object writes a row.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Every {
    Steps(u64),
    WriteTime,
}

/// `type probes`.
#[derive(Clone, Debug)]
pub struct ProbesConfig {
    pub fields: Vec<ProbeField>,
    /// The points and where each is written (for the error when one lies outside the mesh).
    pub locations: Vec<(Vec3, Loc)>,
}

/// `type wallLoads`.
#[derive(Clone, Debug)]
pub struct WallLoadsConfig {
    /// The patch names and where each is written (for the error when the mesh has no such
    /// patch).
    pub patches: Vec<(String, Loc)>,
}

#[derive(Clone, Debug)]
pub enum FunctionKind {
    Probes(ProbesConfig),
    WallLoads(WallLoadsConfig),
}

/// One function object rarefoam runs itself.
#[derive(Clone, Debug)]
pub struct FunctionConfig {
    pub name: String,
    pub every: Every,
    pub kind: FunctionKind,
}

/// The function objects of the case: those rarefoam runs here, and a warning for each one of a
/// type it does not run.
pub fn read(case: &Case) -> Result<(Vec<FunctionConfig>, Vec<String>)> {
    let d = Dict::read(&case.system_dir().join("controlDict"))?;
    let Some(funcs) = FUNCTIONS.opt_dict(&d)? else {
        return Ok((Vec::new(), Vec::new()));
    };
    let (mut out, mut warnings) = (Vec::new(), Vec::new());
    for e in &funcs.entries {
        let EntryKind::Dict(f) = &e.kind else {
            continue;
        };
        let word: String = TYPE.value(f)?;
        match FunctionType::from_keyword(&word) {
            Some(FunctionType::Probes) => out.push(function(&e.key, f, probes(f)?)?),
            Some(FunctionType::WallLoads) => out.push(function(&e.key, f, wall_loads(f)?)?),
            Some(FunctionType::FieldAverage | FunctionType::DsmcFields) => {}
            None => warnings.push(format!(
                "{}: function object '{}' of type '{word}' is not run by rarefoam (it runs {})",
                f.value(TYPE.name)?.loc,
                e.key,
                FunctionType::KEYWORDS.join(", ")
            )),
        }
    }
    Ok((out, warnings))
}

fn function(name: &str, f: &Dict, kind: FunctionKind) -> Result<FunctionConfig> {
    let interval = match WRITE_INTERVAL.opt_value::<i64>(f)? {
        None => 1,
        Some(n) if n >= 1 => n as u64,
        Some(n) => {
            return Err(FoamError::at_key(
                &f.value(WRITE_INTERVAL.name)?.loc,
                WRITE_INTERVAL.name,
                format!("{} must be at least 1, not {n}", WRITE_INTERVAL.what),
            ))
        }
    };
    let every = match WRITE_CONTROL.opt_choice_of::<WriteControl>(f)? {
        None | Some(WriteControl::TimeStep) => Every::Steps(interval),
        Some(WriteControl::WriteTime) => Every::WriteTime,
    };
    Ok(FunctionConfig {
        name: name.to_string(),
        every,
        kind,
    })
}

fn probes(f: &Dict) -> Result<FunctionKind> {
    let mut fields = Vec::new();
    for v in f.value(FIELDS.name)?.as_list()?.iter() {
        let w = v.as_word()?;
        let field = ProbeField::from_keyword(w).ok_or_else(|| {
            FoamError::at_key(
                &v.loc,
                FIELDS.name,
                format!(
                    "'{w}' is not a field probes can sample; valid fields: {}",
                    ProbeField::KEYWORDS.join(", ")
                ),
            )
        })?;
        fields.push(field);
    }
    let value = f.value(PROBE_LOCATIONS.name)?;
    let points = value.as_vector_list()?;
    if points.is_empty() || fields.is_empty() {
        return Err(FoamError::at(
            &f.loc,
            "probes needs at least one field in `fields` and one point in `probeLocations`",
        ));
    }
    let locations = points
        .iter()
        .map(|p| (Vec3::new(p[0], p[1], p[2]), value.loc.clone()))
        .collect();
    Ok(FunctionKind::Probes(ProbesConfig { fields, locations }))
}

fn wall_loads(f: &Dict) -> Result<FunctionKind> {
    let mut patches = Vec::new();
    for v in f.value(PATCHES.name)?.as_list()?.iter() {
        patches.push((v.as_word()?.to_string(), v.loc.clone()));
    }
    if patches.is_empty() {
        return Err(FoamError::at_key(
            &f.value(PATCHES.name)?.loc,
            PATCHES.name,
            "wallLoads needs at least one patch",
        ));
    }
    Ok(FunctionKind::WallLoads(WallLoadsConfig { patches }))
}
