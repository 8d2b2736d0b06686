//! The averaging windows of the gas's `*Mean` fields: the first `fieldAverage` function object
//! of `system/controlDict` with `periodicRestart yes; restartPeriod T;` or `restartTime T;`
//! (OpenFOAM's keywords; without them the averages run from the start of the run, as dsmcFoam's
//! tutorials have them). The windows are applied in `src/dsmc/gas.rs`.

use crate::config::{Key, Kind, Section};
use crate::foam::case::Case;
use crate::foam::dict::{Dict, EntryKind};
use crate::foam::error::Result;

pub const FILE: &str = "system/controlDict";

pub const FUNCTIONS: Key = Key::of(
    "functions",
    Kind::Dict,
    "",
    "the function objects; the first of `type fieldAverage` sets the gas's averaging windows",
)
.optional("the averages run from the start of the run");
pub const TYPE: Key = Key::of(
    "type",
    Kind::Text,
    "",
    "the function object's type: `fieldAverage` is read here, the others are ignored",
)
.optional("not a fieldAverage");
pub const PERIODIC_RESTART: Key = Key::of(
    "periodicRestart",
    Kind::Switch,
    "",
    "reset the averages whenever the time passes a multiple of `restartPeriod`",
)
.optional("no periodic reset");
pub const RESTART_PERIOD: Key = Key::positive("restartPeriod", "s", "the period of the resets")
    .optional("required by `periodicRestart yes`");
pub const RESTART_TIME: Key = Key::scalar(
    "restartTime",
    crate::config::Rule::Finite,
    "s",
    "reset the averages once, when the time first exceeds it",
)
.optional("no single reset");

pub const SECTIONS: &[Section] = &[
    Section {
        file: FILE,
        path: "",
        doc: "The function objects of the case, for the gas's averaging windows.",
        keys: &[FUNCTIONS],
    },
    Section {
        file: FILE,
        path: "functions/<name>",
        doc: "A `fieldAverage` function object: the averaging windows of the gas's `*Mean` \
              fields (`dsmc/gas.rs`; docs/dsmc.md, \"Averaging windows\").",
        keys: &[TYPE, PERIODIC_RESTART, RESTART_PERIOD, RESTART_TIME],
    },
];

/// Averaging windows (fieldAverage's `periodicRestart`/`restartPeriod`, `restartTime`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Averaging {
    pub restart_period: Option<f64>,
    pub restart_time: Option<f64>,
}

impl Averaging {
    /// The averaging windows of the case.
    pub fn read(case: &Case) -> Result<Averaging> {
        let path = case.system_dir().join("controlDict");
        let d = Dict::read(&path)?;
        let Some(funcs) = FUNCTIONS.opt_dict(&d)? else {
            return Ok(Averaging::default());
        };
        for e in &funcs.entries {
            let EntryKind::Dict(f) = &e.kind else {
                continue;
            };
            if TYPE.opt_value::<String>(f)?.as_deref() == Some("fieldAverage") {
                return Self::of_field_average(f);
            }
        }
        Ok(Averaging::default())
    }

    /// The windows of one `fieldAverage` dictionary.
    fn of_field_average(f: &Dict) -> Result<Averaging> {
        let mut a = Averaging::default();
        if PERIODIC_RESTART.opt_value::<bool>(f)?.unwrap_or(false) {
            a.restart_period = Some(RESTART_PERIOD.number(f)?);
        }
        a.restart_time = RESTART_TIME.opt_number(f)?;
        Ok(a)
    }
}
