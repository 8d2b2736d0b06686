//! nom parser for the FoamFile syntax (owned by the parser work; see dict.rs for the data model).

use super::dict::Dict;
use super::error::{FoamError, Result};
use std::path::Path;

pub(crate) fn read_file(path: &Path) -> Result<Dict> {
    Err(FoamError::file(
        path,
        "the dictionary parser is not built yet",
    ))
}

pub(crate) fn parse_text(_text: String, name: &Path) -> Result<Dict> {
    Err(FoamError::file(
        name,
        "the dictionary parser is not built yet",
    ))
}
