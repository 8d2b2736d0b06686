//! `rarefoam verify` cases of the solid phase.
