//! Built-in blockMesh: blockMeshDict -> polyMesh, identical to Debian's OpenFOAM v1912 blockMesh.

use crate::foam::error::{FoamError, Result};
use std::path::Path;

/// `rarefoam blockMesh`: read `dict` (default `<case>/system/blockMeshDict`), write
/// `<case>/constant/polyMesh`.
pub fn command(case: &Path, _dict: Option<&Path>) -> Result<()> {
    Err(FoamError::file(case, "blockMesh is not built yet"))
}
