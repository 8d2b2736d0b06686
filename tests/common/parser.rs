//! Shared helpers for the parser tests.
#![allow(dead_code)]

use rarefoam::foam::{Dict, EntryKind, Value, ValueKind};
use std::path::Path;

pub fn parse(text: &str) -> Dict {
    Dict::parse_str(text, Path::new("test/dict")).unwrap_or_else(|e| panic!("parse failed:\n{e}"))
}

pub fn parse_err(text: &str) -> String {
    match Dict::parse_str(text, Path::new("test/dict")) {
        Ok(d) => panic!("expected an error, parsed: {d:?}"),
        Err(e) => e.to_string(),
    }
}

pub fn vals<'a>(d: &'a Dict, key: &str) -> &'a [Value] {
    d.values(key).unwrap_or_else(|e| panic!("{e}"))
}

pub fn kinds(v: &[Value]) -> Vec<&ValueKind> {
    v.iter().map(|x| &x.kind).collect()
}

pub fn is_dict(d: &Dict, key: &str) -> bool {
    matches!(d.get(key).map(|e| &e.kind), Some(EntryKind::Dict(_)))
}
