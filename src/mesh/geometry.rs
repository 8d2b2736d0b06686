//! Face and cell geometry as OpenFOAM computes it (triangle and pyramid decomposition).
