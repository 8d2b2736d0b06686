//! `packingModel none | explicit | implicit;` and the coefficients (`solid/mppic/packing/`), with
//! the explicit model's `correctionLimitingMethod`.

use super::particle_stress::{read_stress, ParticleStress, PARTICLE_STRESS_MODEL};
use super::{coeffs, FILE, MPPIC_ON};
use crate::config::{Key, Keyword, Kind, Rule, Section};
use crate::foam::{Dict, Result};
use crate::keyword_enum;

keyword_enum! {
    /// `packingModel`: the correction that keeps the volume fraction below close packing.
    pub enum PackingModel {
        None = "none",
        /// Snider (2001), `packing/explicit.rs`.
        Explicit = "explicit",
        /// OpenFOAM's implicit volume-fraction equation, `packing/implicit.rs`.
        Implicit = "implicit",
    }
}

keyword_enum! {
    /// `correctionLimitingMethod { type ...; }`.
    pub enum CorrectionLimiting {
        NoCorrectionLimiting = "noCorrectionLimiting",
        Absolute = "absolute",
        Relative = "relative",
    }
}

pub const PACKING_MODEL: Key =
    Key::choice::<PackingModel>("packingModel", "the packing model").optional(MPPIC_ON);

pub const EXPLICIT_COEFFS: Key = Key::of(
    "explicitCoeffs",
    Kind::Dict,
    "",
    "the explicit packing model's coefficients",
)
.optional("required with packingModel explicit");

pub const IMPLICIT_COEFFS: Key = Key::of(
    "implicitCoeffs",
    Kind::Dict,
    "",
    "the implicit packing model's coefficients",
)
.optional("required with packingModel implicit");

pub const CORRECTION_LIMITING_METHOD: Key = Key::of(
    "correctionLimitingMethod",
    Kind::Dict,
    "",
    "the limiter of the correction",
);

pub const ALPHA_MIN: Key = Key::scalar(
    "alphaMin",
    Rule::Open(0.0, 1.0),
    "1",
    "a volume fraction (the floor of the cell volume fraction)",
);

pub const RHO_MIN: Key = Key::positive(
    "rhoMin",
    "kg/m3",
    "rhoMin (the floor of the density average)",
);

pub const APPLY_LIMITING: Key = Key::of(
    "applyLimiting",
    Kind::Switch,
    "",
    "limit the correction flux against the mean parcel flux",
);

pub const APPLY_GRAVITY: Key = Key::of(
    "applyGravity",
    Kind::Switch,
    "",
    "the correction carries the cloud's gravity (constant/g; then particleForces has none)",
);

pub const LIMITER_TYPE: Key = Key::choice::<CorrectionLimiting>("type", "the limiter");

pub const LIMITER_E: Key = Key::fraction(
    "e",
    "a coefficient of restitution (of the rebound the limiter allows)",
)
.optional("required by absolute and relative");

pub const SECTIONS: &[Section] = &[
    Section {
        file: FILE,
        path: "subModels/explicitCoeffs",
        doc: "Explicit packing (Snider 2001, `solid/mppic/packing/explicit.rs`, docs/mppic.md): a \
              parcel moving towards denser packing gets `dU = -dt grad tau / (rho_p alpha)`, then \
              the limiter.",
        keys: &[PARTICLE_STRESS_MODEL, CORRECTION_LIMITING_METHOD],
    },
    Section {
        file: FILE,
        path: "subModels/implicitCoeffs",
        doc: "Implicit packing (OpenFOAM's `PackingModels/Implicit`, \
              `solid/mppic/packing/implicit.rs`): the volume-fraction equation \
              `(alpha - alpha*)/dt - div((dt tau'/rho)_f grad alpha) + div(phi_G alpha) = 0` \
              solved per step, its flux the correction.",
        keys: &[
            ALPHA_MIN,
            RHO_MIN,
            APPLY_LIMITING,
            APPLY_GRAVITY,
            PARTICLE_STRESS_MODEL,
        ],
    },
    Section {
        file: FILE,
        path: "subModels/explicitCoeffs/correctionLimitingMethod",
        doc: "The limiter of the explicit correction (`solid/mppic/packing/explicit.rs`): none, \
              or the minMod of the correction and a rebound of restitution e (absolute: scaled \
              by the parcel speed; relative: of the velocity relative to the mean).",
        keys: &[LIMITER_TYPE, LIMITER_E],
    },
];

/// The explicit model's limiter (`solid/mppic/packing/explicit.rs`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Limiter {
    None,
    Absolute { e: f64 },
    Relative { e: f64 },
}

impl Limiter {
    pub fn name(&self) -> &'static str {
        match self {
            Limiter::None => CorrectionLimiting::NoCorrectionLimiting,
            Limiter::Absolute { .. } => CorrectionLimiting::Absolute,
            Limiter::Relative { .. } => CorrectionLimiting::Relative,
        }
        .keyword()
    }
}

/// `explicitCoeffs`.
#[derive(Clone, Debug, PartialEq)]
pub struct ExplicitCoeffs {
    pub stress: ParticleStress,
    pub limiter: Limiter,
}

/// `implicitCoeffs`.
#[derive(Clone, Debug, PartialEq)]
pub struct ImplicitCoeffs {
    pub stress: ParticleStress,
    pub alpha_min: f64,
    /// kg/m3.
    pub rho_min: f64,
    pub apply_limiting: bool,
    pub apply_gravity: bool,
}

/// A packing model with its coefficients.
#[derive(Clone, Debug, PartialEq)]
pub enum PackingCoeffs {
    Explicit(ExplicitCoeffs),
    Implicit(ImplicitCoeffs),
}

/// `packingModel` and its coefficients.
pub(super) fn read_packing(sub: &Dict) -> Result<Option<PackingCoeffs>> {
    let model = PACKING_MODEL.choice_of::<PackingModel>(sub)?;
    Ok(match model {
        PackingModel::None => None,
        PackingModel::Explicit => {
            let d = coeffs(sub, &PACKING_MODEL, model, &EXPLICIT_COEFFS)?;
            Some(PackingCoeffs::Explicit(ExplicitCoeffs {
                stress: read_stress(d)?,
                limiter: read_limiter(CORRECTION_LIMITING_METHOD.dict(d)?)?,
            }))
        }
        PackingModel::Implicit => {
            let d = coeffs(sub, &PACKING_MODEL, model, &IMPLICIT_COEFFS)?;
            let stress = read_stress(d)?;
            Some(PackingCoeffs::Implicit(ImplicitCoeffs {
                stress,
                alpha_min: ALPHA_MIN.number(d)?,
                rho_min: RHO_MIN.number(d)?,
                apply_limiting: APPLY_LIMITING.value(d)?,
                apply_gravity: APPLY_GRAVITY.value(d)?,
            }))
        }
    })
}

/// `correctionLimitingMethod { type ...; e ...; }`.
pub(super) fn read_limiter(d: &Dict) -> Result<Limiter> {
    Ok(match LIMITER_TYPE.choice_of::<CorrectionLimiting>(d)? {
        CorrectionLimiting::NoCorrectionLimiting => Limiter::None,
        CorrectionLimiting::Absolute => Limiter::Absolute {
            e: LIMITER_E.number(d)?,
        },
        CorrectionLimiting::Relative => Limiter::Relative {
            e: LIMITER_E.number(d)?,
        },
    })
}
