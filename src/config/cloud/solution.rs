//! `solution { ... }` of the cloud: the switches, and the settings of a continuum carrier gas that
//! a DSMC gas does not use (read, checked and noted in the log).

use super::mppic::averaging::AVERAGING_METHOD;
use super::{loc_of, FILE};
use crate::config::{Key, Kind, Section};
use crate::foam::{Dict, FoamError, Result};
use crate::keyword_enum;

keyword_enum! {
    /// `integrationSchemes { U ...; T ...; }`: accepted; the drag and heat equations are
    /// integrated exactly over the step with either.
    pub enum IntegrationScheme {
        Euler = "Euler",
        Analytical = "analytical",
    }
}

pub const ACTIVE: Key = Key::of(
    "active",
    Kind::Switch,
    "",
    "whether the parcels move (false: the cloud is read and written only)",
);

pub const COUPLED: Key = Key::of(
    "coupled",
    Kind::Switch,
    "",
    "MPPICFoam's two-way switch (read; the coupling scheme is freeMolecularDrag's)",
);

pub const TRANSIENT: Key = Key::of(
    "transient",
    Kind::Switch,
    "",
    "a transient cloud (yes is required: the DSMC gas is transient)",
);

pub const CELL_VALUE_SOURCE_CORRECTION: Key = Key::of(
    "cellValueSourceCorrection",
    Kind::Switch,
    "",
    "the correction of continuum carrier cell values (no effect with a DSMC gas; noted in the log)",
)
.optional("off");

pub const INTERPOLATION_SCHEMES: Key = Key::of(
    "interpolationSchemes",
    Kind::Dict,
    "",
    "the interpolation of continuum carrier fields (not used: the gas is summed over simulators)",
)
.optional("nothing");

pub const SOURCE_TERMS: Key = Key::of(
    "sourceTerms",
    Kind::Dict,
    "",
    "the source terms of a continuum carrier (not used)",
)
.optional("nothing");

pub const INTEGRATION_SCHEMES: Key = Key::of(
    "integrationSchemes",
    Kind::Dict,
    "",
    "the integration of the drag and heat equations (exact over the step with any scheme)",
)
.optional("the exact integration");

pub const INTEGRATION_U: Key = Key::choice::<IntegrationScheme>("U", "the velocity's scheme")
    .optional("the exact integration");

pub const INTEGRATION_T: Key = Key::choice::<IntegrationScheme>("T", "the temperature's scheme")
    .optional("the exact integration");

pub const SECTIONS: &[Section] = &[
    Section {
        file: FILE,
        path: "solution",
        doc: "How the cloud is solved.",
        keys: &[
            ACTIVE,
            COUPLED,
            TRANSIENT,
            CELL_VALUE_SOURCE_CORRECTION,
            INTERPOLATION_SCHEMES,
            SOURCE_TERMS,
            INTEGRATION_SCHEMES,
            AVERAGING_METHOD,
        ],
    },
    Section {
        file: FILE,
        path: "solution/integrationSchemes",
        doc: "Accepted for MPPICFoam's files; the drag and heat equations are integrated with the \
              exact exponential relaxation over the step (stable for any time step, \
              `solid/gallis.rs`).",
        keys: &[INTEGRATION_U, INTEGRATION_T],
    },
];

/// `solution`: (active, coupled); the settings that concern a continuum carrier go to `notes`.
pub(super) fn read_solution(sol: &Dict, notes: &mut Vec<String>) -> Result<(bool, bool)> {
    let active: bool = ACTIVE.value(sol)?;
    let coupled: bool = COUPLED.value(sol)?;
    let transient: bool = TRANSIENT.value(sol)?;
    if !transient {
        return Err(FoamError::at_key(
            &loc_of(sol, &TRANSIENT)?,
            TRANSIENT.name,
            "a steady-state cloud needs a steady continuum carrier flow; rarefoam's DSMC gas \
             is transient: set 'transient yes'",
        ));
    }
    if let Some(e) = sol.get(CELL_VALUE_SOURCE_CORRECTION.name) {
        let on: bool = CELL_VALUE_SOURCE_CORRECTION.value(sol)?;
        if on {
            notes.push(format!(
                "{}: cellValueSourceCorrection corrects continuum carrier cell values; the \
                 DSMC gas is coupled through its simulators, so it has no effect",
                e.key_loc
            ));
        }
    }
    for key in [INTERPOLATION_SCHEMES, SOURCE_TERMS] {
        if let Some(e) = sol.get(key.name) {
            notes.push(format!(
                "{}: solution/{} concerns a continuum carrier gas and is not used: the \
                 gas-parcel coupling sums over the DSMC simulators of the parcel's cell",
                e.key_loc, key.name
            ));
        }
    }
    if let Some(is) = INTEGRATION_SCHEMES.opt_dict(sol)? {
        for key in [INTEGRATION_U, INTEGRATION_T] {
            key.opt_choice_of::<IntegrationScheme>(is)?;
        }
        notes.push(
            "integrationSchemes: the drag and heat equations are integrated with the exact \
             exponential relaxation over the step (stable for any time step)"
                .into(),
        );
    }
    Ok((active, coupled))
}
