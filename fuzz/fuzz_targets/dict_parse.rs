//! The dictionary parser on arbitrary input: as text (`Dict::parse_str`, when the bytes are
//! UTF-8) and as a file (`Dict::read`, which also takes binary lists and gzip). Any `Err` is
//! fine; a panic, an abort or a hang is a bug.
#![no_main]

use libfuzzer_sys::fuzz_target;
use rarefoam::foam::dict::Dict;
use std::path::Path;

#[path = "common.rs"]
#[allow(dead_code)]
mod common;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = Dict::parse_str(text, Path::new("fuzz/dict"));
    }
    let dir = common::scratch();
    // gzip magic: the reader decompresses files named *.gz
    let name = if data.starts_with(&[0x1f, 0x8b]) {
        "dict.gz"
    } else {
        "dict"
    };
    let path = dir.join(name);
    if std::fs::write(&path, data).is_ok() {
        let _ = Dict::read(&dir.join("dict"));
    }
    let _ = std::fs::remove_file(&path);
});
