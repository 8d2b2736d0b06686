//! `rarefoam checkMesh`: mesh statistics and quality as OpenFOAM's checkMesh reports them.

use crate::foam::error::{FoamError, Result};
use std::path::Path;

/// Run the command on `<case>/constant/polyMesh`; returns the report to print.
pub fn command(case: &Path) -> Result<String> {
    Err(FoamError::file(case, "checkMesh is not built yet"))
}
