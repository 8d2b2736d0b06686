//! `particleStressModel { type ...; }`: the isotropic inter-particle stress of the packing models
//! (`solid/mppic/particle_stress/`).

use super::FILE;
use crate::config::{Key, Keyword, Kind, Rule, Section};
use crate::foam::{Dict, Result};
use crate::keyword_enum;

keyword_enum! {
    /// `particleStressModel { type ...; }`.
    pub enum ParticleStressModel {
        HarrisCrighton = "HarrisCrighton",
        Lun = "Lun",
        Exponential = "exponential",
    }
}

pub const PARTICLE_STRESS_MODEL: Key = Key::of(
    "particleStressModel",
    Kind::Dict,
    "",
    "the inter-particle stress",
);

pub const STRESS_TYPE: Key =
    Key::choice::<ParticleStressModel>("type", "the particle stress model");

pub const ALPHA_PACKED: Key = Key::scalar(
    "alphaPacked",
    Rule::Open(0.0, 1.0),
    "1",
    "a volume fraction (close packing)",
);

pub const P_SOLID: Key = Key::positive("pSolid", "Pa", "pSolid (the stress scale P_s)")
    .optional("required by HarrisCrighton");

pub const BETA: Key = Key::positive("beta", "1", "beta (the exponent of alpha)")
    .optional("required by HarrisCrighton");

pub const EPS: Key = Key::positive(
    "eps",
    "1",
    "eps (the floor of the distance to close packing)",
)
.optional("required by HarrisCrighton and Lun");

pub const LUN_E: Key = Key::fraction("e", "a coefficient of restitution (grain-grain collisions)")
    .optional("required by Lun");

pub const PRE_EXP: Key = Key::positive("preExp", "1", "preExp (the rate of the exponential)")
    .optional("required by exponential");

pub const EXP_MAX: Key = Key::positive("expMax", "1", "expMax (the cap of the exponential)")
    .optional("required by exponential");

pub const G0: Key =
    Key::positive("g0", "Pa", "g0 (the stress scale)").optional("required by exponential");

pub const SECTIONS: &[Section] = &[Section {
    file: FILE,
    path: "subModels/<explicitCoeffs|implicitCoeffs>/particleStressModel",
    doc: "The isotropic inter-particle stress tau(alpha) (`solid/mppic/particle_stress/`): \
              HarrisCrighton `tau = pSolid alpha^beta / max(alphaPacked - alpha, eps (1 - \
              alpha))`; Lun, the kinetic-collisional pressure with restitution e; exponential \
              `d tau / d alpha = g0 min(exp(preExp (alpha - alphaPacked)), expMax)`.",
    keys: &[
        STRESS_TYPE,
        ALPHA_PACKED,
        P_SOLID,
        BETA,
        EPS,
        LUN_E,
        PRE_EXP,
        EXP_MAX,
        G0,
    ],
}];

/// Harris & Crighton (1994) particle stress (`solid/mppic/particle_stress/harris_crighton.rs`).
#[derive(Clone, Debug, PartialEq)]
pub struct HarrisCrighton {
    /// P_s, Pa.
    pub p_solid: f64,
    pub beta: f64,
    pub alpha_packed: f64,
    pub eps: f64,
}

/// Lun et al. (1984) granular pressure (`solid/mppic/particle_stress/lun.rs`).
#[derive(Clone, Debug, PartialEq)]
pub struct Lun {
    pub alpha_packed: f64,
    /// Restitution.
    pub e: f64,
    pub eps: f64,
}

/// Exponential particle stress (`solid/mppic/particle_stress/exponential.rs`).
#[derive(Clone, Debug, PartialEq)]
pub struct Exponential {
    pub alpha_packed: f64,
    pub pre_exp: f64,
    pub exp_max: f64,
    /// Pa.
    pub g0: f64,
}

/// A particle stress model (a closed set).
#[derive(Clone, Debug, PartialEq)]
pub enum ParticleStress {
    HarrisCrighton(HarrisCrighton),
    Lun(Lun),
    Exponential(Exponential),
}

impl ParticleStress {
    pub fn model(&self) -> ParticleStressModel {
        match self {
            ParticleStress::HarrisCrighton(_) => ParticleStressModel::HarrisCrighton,
            ParticleStress::Lun(_) => ParticleStressModel::Lun,
            ParticleStress::Exponential(_) => ParticleStressModel::Exponential,
        }
    }

    pub fn name(&self) -> &'static str {
        self.model().keyword()
    }

    /// Close packing.
    pub fn alpha_packed(&self) -> f64 {
        match self {
            ParticleStress::HarrisCrighton(m) => m.alpha_packed,
            ParticleStress::Lun(m) => m.alpha_packed,
            ParticleStress::Exponential(m) => m.alpha_packed,
        }
    }
}

/// The `particleStressModel { type ...; alphaPacked ...; ... }` dictionary of a packing model's
/// coefficients.
pub(super) fn read_stress(coeffs: &Dict) -> Result<ParticleStress> {
    let d = PARTICLE_STRESS_MODEL.dict(coeffs)?;
    let alpha_packed = ALPHA_PACKED.number(d)?;
    Ok(match STRESS_TYPE.choice_of::<ParticleStressModel>(d)? {
        ParticleStressModel::HarrisCrighton => ParticleStress::HarrisCrighton(HarrisCrighton {
            p_solid: P_SOLID.number(d)?,
            beta: BETA.number(d)?,
            alpha_packed,
            eps: EPS.number(d)?,
        }),
        ParticleStressModel::Lun => ParticleStress::Lun(Lun {
            alpha_packed,
            e: LUN_E.number(d)?,
            eps: EPS.number(d)?,
        }),
        ParticleStressModel::Exponential => ParticleStress::Exponential(Exponential {
            alpha_packed,
            pre_exp: PRE_EXP.number(d)?,
            exp_max: EXP_MAX.number(d)?,
            g0: G0.number(d)?,
        }),
    })
}
