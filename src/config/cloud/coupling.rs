//! `particleForces { freeMolecularDrag { ... } }`: the free-molecular force and heat from the DSMC
//! simulators (Gallis et al. 2001) and the coupling keywords: the scheme (`src/coupling/`, one
//! file per scheme) and the transition-regime correction.

use super::{loc_of, FILE};
use crate::config::{Key, Section};
use crate::foam::error::Loc;
use crate::foam::{Dict, FoamError, Result};
use crate::keyword_enum;

keyword_enum! {
    /// `freeMolecularDrag { coupling ...; }`: how the gas and the parcels exchange momentum and
    /// heat (physics.md 2). One file per scheme in `src/coupling/`.
    pub enum CouplingScheme {
        /// The Gallis cell sum acts on the parcels; the gas does not feel them.
        OneWay = "oneWay",
        /// The cell sum acts on the parcels; sampled deflections act on the gas (conserving on
        /// average).
        TwoWayIndirect = "twoWayIndirect",
        /// Burt & Boyd (2004): the sampled deflections act on both, exactly opposite.
        TwoWayDirect = "twoWayDirect",
    }
}

keyword_enum! {
    /// `freeMolecularDrag { transitionCorrection ...; }`: the transition-regime correction of the
    /// free-molecular drag (physics.md 1.5).
    pub enum TransitionCorrection {
        /// The free-molecular force as it is.
        None = "none",
        /// Loth et al. (2021): the force scaled by C_Loth / C_FM at the cell's Kn_p and Mach
        /// number.
        Loth = "Loth",
    }
}

pub const SPECULAR_FRACTION: Key = Key::fraction("specularFraction", "the specular fraction");

pub const THERMAL_ACCOMMODATION: Key = Key::fraction(
    "thermalAccommodation",
    "the thermal accommodation coefficient",
);

pub const COUPLING: Key = Key::choice::<CouplingScheme>(
    "coupling",
    "how the gas and the parcels exchange momentum and heat",
);

pub const TRANSITION_CORRECTION: Key = Key::choice::<TransitionCorrection>(
    "transitionCorrection",
    "the transition-regime correction (Loth needs coupling oneWay)",
)
.optional("none");

pub const SECTIONS: &[Section] = &[Section {
    file: FILE,
    path: "subModels/particleForces/freeMolecularDrag",
    doc: "Free-molecular force and heat from the DSMC simulators of the parcel's cell \
              (Gallis et al. 2001, `solid/gallis.rs`, physics.md 1.1-1.5); the coupling schemes \
              are in `src/coupling/` (physics.md 2).",
    keys: &[
        SPECULAR_FRACTION,
        THERMAL_ACCOMMODATION,
        COUPLING,
        TRANSITION_CORRECTION,
    ],
}];

/// The gas-parcel momentum and heat model (Gallis et al. 2001), physics.md 1.1-1.5.
#[derive(Clone, Debug)]
pub struct FreeMolecularDrag {
    /// Fraction of molecules reflected specularly, epsilon.
    pub specular_fraction: f64,
    /// Thermal accommodation of the diffusely reflected molecules, alpha.
    pub accommodation: f64,
    pub coupling: CouplingScheme,
    pub transition: TransitionCorrection,
    /// Where `freeMolecularDrag` is written (for messages).
    pub key: Loc,
}

/// `freeMolecularDrag { ... }`, written at `key`.
pub(super) fn read_drag(d: &Dict, key: &Loc) -> Result<FreeMolecularDrag> {
    let coupling = COUPLING.choice_of::<CouplingScheme>(d)?;
    let transition = TRANSITION_CORRECTION
        .opt_choice_of::<TransitionCorrection>(d)?
        .unwrap_or(TransitionCorrection::None);
    if transition == TransitionCorrection::Loth && coupling != CouplingScheme::OneWay {
        // twoWayDirect takes the force from the sampled deflections (Loth would be ignored) and
        // twoWayIndirect deflects the gas with the free-molecular kernel (the exchange would not
        // balance).
        return Err(FoamError::at_key(
            &loc_of(d, &TRANSITION_CORRECTION)?,
            TRANSITION_CORRECTION.name,
            format!(
                "transitionCorrection Loth is applied to the parcels only, so it needs coupling \
                 oneWay; with coupling {coupling} the gas side stays free-molecular and momentum \
                 would not balance. Valid: transitionCorrection none with any coupling, or Loth \
                 with oneWay"
            ),
        ));
    }
    Ok(FreeMolecularDrag {
        specular_fraction: SPECULAR_FRACTION.number(d)?,
        accommodation: THERMAL_ACCOMMODATION.number(d)?,
        coupling,
        transition,
        key: key.clone(),
    })
}
