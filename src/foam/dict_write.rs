//! Writing dictionaries and FoamFile headers in OpenFOAM's layout (owned by the parser work).
