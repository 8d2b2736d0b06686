//! The case directories the verification cases write and run: FoamFile headers, writing
//! `(relative path, text)` files, and temporary folders under the system's temporary directory.

use crate::scene::{RunError, RunResult};
use std::fs;
use std::path::{Path, PathBuf};

/// A `FoamFile` header with a `location` entry.
pub fn header(class: &str, location: &str, object: &str) -> String {
    format!(
        "FoamFile\n{{\n    version 2.0;\n    format ascii;\n    class {class};\n    location \"{location}\";\n    object {object};\n}}\n"
    )
}

/// An I/O result with the path it concerns in its error.
fn io<T>(r: std::io::Result<T>, p: &Path) -> RunResult<T> {
    r.map_err(|e| RunError::Other(format!("{}: {e}", p.display())))
}

/// Write `(relative path, text)` files under `dir`, creating their folders.
pub fn write_files(dir: &Path, files: &[(&str, String)]) -> RunResult<()> {
    for (f, text) in files {
        let p = dir.join(f);
        if let Some(d) = p.parent() {
            io(fs::create_dir_all(d), d)?;
        }
        io(fs::write(&p, text), &p)?;
    }
    Ok(())
}

/// `<temp>/rarefoam-verify-{name}-{pid}-{k}`: a case folder of this process.
pub fn temp_case_dir(name: &str, k: u64) -> PathBuf {
    std::env::temp_dir().join(format!("rarefoam-verify-{name}-{}-{k}", std::process::id()))
}

/// A temporary case folder, removed on drop.
pub struct TempCase(pub PathBuf);
impl TempCase {
    pub fn new(tag: &str) -> TempCase {
        use std::sync::atomic::{AtomicU64, Ordering};
        static N: AtomicU64 = AtomicU64::new(0);
        TempCase(temp_case_dir(tag, N.fetch_add(1, Ordering::Relaxed)))
    }
}
impl Drop for TempCase {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.0);
    }
}

/// A `FoamFile` header without a `location` entry.
pub fn header_unlocated(class: &str, object: &str) -> String {
    format!(
        "FoamFile\n{{\n    version 2.0;\n    format ascii;\n    class {class};\n    object {object};\n}}\n"
    )
}
