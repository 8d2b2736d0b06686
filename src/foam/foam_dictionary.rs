//! `rarefoam foamDictionary`: print a dictionary or one entry, like OpenFOAM's foamDictionary.

use super::error::{FoamError, Result};
use std::path::Path;

/// Options of the command, as OpenFOAM's foamDictionary takes them.
#[derive(Debug, Default, Clone)]
pub struct Options {
    pub entry: Option<String>,
    pub value: bool,
    pub keywords: bool,
}

/// Run the command: returns the text to print.
pub fn command(file: &Path, _opts: &Options) -> Result<String> {
    Err(FoamError::file(file, "foamDictionary is not built yet"))
}
