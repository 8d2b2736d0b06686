//! OpenFOAM formats only; this module knows nothing about physics.

pub mod case;
pub mod cloud_io;
pub mod dict;
pub(crate) mod dict_parse;
pub mod dict_write;
pub mod error;
pub mod field_io;
pub mod format;
pub mod mesh_io;

pub use dict::{Dict, Entry, EntryKind, FromValue, Value, ValueKind};
pub use error::{FoamError, Loc, Result};
