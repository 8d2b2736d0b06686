//! `subModels { heatTransferModel ...; }`: heat from the gas to the parcels.

use super::loc_of;
use crate::config::Key;
use crate::foam::{Dict, FoamError, Result};
use crate::keyword_enum;

keyword_enum! {
    /// `heatTransferModel`: heat from the gas to the parcels.
    pub enum HeatTransfer {
        /// The parcel temperature changes only by collisions.
        None = "none",
        /// Gallis et al. (2001) free-molecular heat from the DSMC simulators.
        FreeMolecular = "freeMolecular",
    }
}

pub const HEAT_TRANSFER_MODEL: Key =
    Key::choice::<HeatTransfer>("heatTransferModel", "heat from the gas to the parcels")
        .optional("none");

/// `heatTransferModel`; freeMolecular needs the gas coupling (`has_drag`).
pub(super) fn read_heat_transfer(sm: &Dict, has_drag: bool) -> Result<HeatTransfer> {
    let heat_transfer = if HEAT_TRANSFER_MODEL.is_in(sm) {
        let v = sm.value(HEAT_TRANSFER_MODEL.name)?;
        if v.as_text().ok() == Some("RanzMarshall") {
            return Err(FoamError::at_key(
                &v.loc,
                HEAT_TRANSFER_MODEL.name,
                "RanzMarshall is a continuum Nusselt-number correlation, and rarefoam's gas \
                 is DSMC: use 'freeMolecular' (Gallis et al. 2001 heat from the simulators); \
                 valid choices: none, freeMolecular",
            ));
        }
        HEAT_TRANSFER_MODEL.choice_of::<HeatTransfer>(sm)?
    } else {
        HeatTransfer::None
    };
    if heat_transfer == HeatTransfer::FreeMolecular && !has_drag {
        return Err(FoamError::at_key(
            &loc_of(sm, &HEAT_TRANSFER_MODEL)?,
            HEAT_TRANSFER_MODEL.name,
            "freeMolecular heat transfer comes with the gas coupling: add \
             'freeMolecularDrag { ... }' to particleForces",
        ));
    }
    Ok(heat_transfer)
}
