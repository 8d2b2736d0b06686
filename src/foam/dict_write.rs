//! Writing dictionaries in OpenFOAM's layout (owned by the parser work).

use super::dict::Dict;

pub fn write_entries(_d: &Dict, _indent: usize) -> String {
    String::new()
}
