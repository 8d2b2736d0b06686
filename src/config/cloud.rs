//! Keywords of `constant/kinematicCloudProperties` (the solid cloud, MPPICFoam's schema extended
//! for a DSMC carrier gas).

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

keyword_enum! {
    /// `heatTransferModel`: heat from the gas to the parcels.
    pub enum HeatTransfer {
        /// The parcel temperature changes only by collisions.
        None = "none",
        /// Gallis et al. (2001) free-molecular heat from the DSMC simulators.
        FreeMolecular = "freeMolecular",
    }
}

keyword_enum! {
    /// `patchInteractionModel`: what walls and outflow patches do to a parcel.
    pub enum PatchInteraction {
        /// One action per patch (`localInteractionCoeffs { patches ( ... ); }`).
        LocalInteraction = "localInteraction",
        /// One action for every wall (`standardWallInteractionCoeffs`); outflow patches let
        /// parcels escape.
        StandardWallInteraction = "standardWallInteraction",
    }
}
