//! The sub-models of OpenFOAM that need a continuum carrier gas or are not modelled:
//! `dispersionModel` and `surfaceFilmModel` other than none, `radiation on`; refused with the
//! reason.

use super::loc_of;
use crate::config::{Key, Kind};
use crate::foam::{Dict, FoamError, Result};

pub const DISPERSION_MODEL: Key = Key::of(
    "dispersionModel",
    Kind::Choice(&["none"]),
    "",
    "turbulent dispersion (needs a continuum turbulence model: only none)",
)
.optional("none");

pub const SURFACE_FILM_MODEL: Key = Key::of(
    "surfaceFilmModel",
    Kind::Choice(&["none"]),
    "",
    "surface films (need a continuum film model: only none)",
)
.optional("none");

pub const RADIATION: Key = Key::of(
    "radiation",
    Kind::Switch,
    "",
    "parcel radiation (not modelled: only off)",
)
.optional("off");

/// `dispersionModel`, `surfaceFilmModel` other than none, and `radiation on`: refused.
pub(super) fn refuse_continuum_models(sm: &Dict) -> Result<()> {
    for (key, why) in [
        (
            DISPERSION_MODEL,
            "turbulent dispersion needs a continuum turbulence model",
        ),
        (
            SURFACE_FILM_MODEL,
            "surface films need a continuum film model",
        ),
    ] {
        if key.is_in(sm) {
            let v = sm.value(key.name)?;
            if v.as_text().ok() != Some("none") {
                return Err(FoamError::at_key(
                    &v.loc,
                    key.name,
                    format!("{why}, and rarefoam's gas is DSMC; valid choices: none"),
                ));
            }
        }
    }
    if RADIATION.is_in(sm) {
        let on: bool = RADIATION.value(sm)?;
        if on {
            return Err(FoamError::at_key(
                &loc_of(sm, &RADIATION)?,
                RADIATION.name,
                "parcel radiation is not modelled (the paper has none); valid: off",
            ));
        }
    }
    Ok(())
}
