//! `subModels { regimeSwitch { ... } }`: the per-cell switch between stochastic collisions and
//! MPPIC (`solid/mppic/regime.rs`).

use super::super::collision::{CollisionModel, STOCHASTIC_COLLISION_MODEL};
use super::FILE;
use crate::config::{Key, Keyword, Kind, Rule, Section};
use crate::foam::{Dict, EntryKind, FoamError, Result};

pub const REGIME_SWITCH: Key = Key::of(
    "regimeSwitch",
    Kind::Dict,
    "",
    "the per-cell switch between stochastic collisions and MPPIC",
)
.optional("MPPIC in every cell");

pub const ALPHA_MPPIC: Key = Key::scalar(
    "alphaMppic",
    Rule::Open(0.0, 1.0),
    "1",
    "a volume fraction (a stochastic cell becomes MPPIC above it)",
);

pub const ALPHA_STOCHASTIC: Key = Key::scalar(
    "alphaStochastic",
    Rule::Open(0.0, 1.0),
    "1",
    "a volume fraction (an MPPIC cell becomes stochastic below it; below alphaMppic)",
);

pub const SECTIONS: &[Section] = &[Section {
    file: FILE,
    path: "subModels/regimeSwitch",
    doc: "Per-cell regime switch (`solid/mppic/regime.rs`, docs/mppic.md): stochastic \
              collisions in dilute cells, MPPIC in dense ones, with hysteresis; needs \
              `stochasticCollisionModel stochasticHardSphere`.",
    keys: &[ALPHA_MPPIC, ALPHA_STOCHASTIC],
}];

/// `regimeSwitch { alphaMppic; alphaStochastic; }`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RegimeSwitchCoeffs {
    /// alpha above which a stochastic cell switches to MPPIC.
    pub alpha_mppic: f64,
    /// alpha below which an MPPIC cell switches back to stochastic collisions.
    pub alpha_stochastic: f64,
}

/// `regimeSwitch` given while packing, damping and isotropy are all none: an error.
pub(super) fn refuse_without_models(sub: &Dict) -> Result<()> {
    match sub.get(REGIME_SWITCH.name) {
        Some(e) => Err(FoamError::at_key(
            &e.key_loc,
            REGIME_SWITCH.name,
            "regimeSwitch switches dense cells to MPPIC, but packingModel, dampingModel \
             and isotropyModel are all none: select an MPPIC model (valid choices: \
             packingModel explicit | implicit, dampingModel relaxation, isotropyModel \
             stochastic) or remove regimeSwitch",
        )),
        None => Ok(()),
    }
}

/// `subModels { regimeSwitch { alphaMppic A; alphaStochastic B; } }`; `None` without the entry.
/// Errors: a value instead of a dictionary, a threshold outside (0, 1), `alphaStochastic >=
/// alphaMppic` (no hysteresis), no stochastic collision model.
pub(super) fn read_regime_switch(sub: &Dict) -> Result<Option<RegimeSwitchCoeffs>> {
    let Some(e) = sub.get(REGIME_SWITCH.name) else {
        return Ok(None);
    };
    let d = match &e.kind {
        EntryKind::Dict(d) => d,
        EntryKind::Value(_) => {
            return Err(FoamError::at_key(
                &e.key_loc,
                REGIME_SWITCH.name,
                "expected a dictionary 'regimeSwitch { alphaMppic A; alphaStochastic B; }'",
            ))
        }
    };
    let on = ALPHA_MPPIC.number(d)?;
    let off = ALPHA_STOCHASTIC.number(d)?;
    if off >= on {
        return Err(FoamError::at_key(
            &d.value(ALPHA_STOCHASTIC.name)?.loc,
            ALPHA_STOCHASTIC.name,
            format!(
                "alphaStochastic {off} must be below alphaMppic {on}: a cell switches to MPPIC \
                 above alphaMppic and back to stochastic collisions below alphaStochastic \
                 (the gap is the hysteresis that keeps a cell from flickering)"
            ),
        ));
    }
    let collisions = match sub.get(STOCHASTIC_COLLISION_MODEL.name) {
        Some(_) => {
            sub.value(STOCHASTIC_COLLISION_MODEL.name)?.as_text()? != CollisionModel::None.keyword()
        }
        None => false,
    };
    if !collisions {
        return Err(FoamError::at_key(
            &e.key_loc,
            REGIME_SWITCH.name,
            "regimeSwitch needs a stochastic collision model for the dilute cells: set \
             'stochasticCollisionModel stochasticHardSphere;' with its \
             stochasticHardSphereCoeffs (valid choices of the model: stochasticHardSphere)",
        ));
    }
    Ok(Some(RegimeSwitchCoeffs {
        alpha_mppic: on,
        alpha_stochastic: off,
    }))
}
