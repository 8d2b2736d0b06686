//! Shared by the fuzz targets: a scratch directory per process and the small valid mesh of the
//! bad-input corpus (2 hexahedra, 3 patches) to put the fuzzed file next to.

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// `<tmp>/rarefoam-fuzz-<pid>/`, created once; removed by the OS's tmp cleaning, not per run.
pub fn scratch() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let d = std::env::temp_dir().join(format!("rarefoam-fuzz-{}", std::process::id()));
        fs::create_dir_all(&d).expect("scratch directory");
        d
    })
}

pub const MESH_FILES: [(&str, &[u8]); 5] = [
    (
        "points",
        include_bytes!("../../tests/bad_input/_base/cube/constant/polyMesh/points"),
    ),
    (
        "faces",
        include_bytes!("../../tests/bad_input/_base/cube/constant/polyMesh/faces"),
    ),
    (
        "owner",
        include_bytes!("../../tests/bad_input/_base/cube/constant/polyMesh/owner"),
    ),
    (
        "neighbour",
        include_bytes!("../../tests/bad_input/_base/cube/constant/polyMesh/neighbour"),
    ),
    (
        "boundary",
        include_bytes!("../../tests/bad_input/_base/cube/constant/polyMesh/boundary"),
    ),
];

/// Write the valid mesh into `dir` (every file, plain, no `.gz`).
pub fn write_mesh(dir: &Path) {
    fs::create_dir_all(dir).expect("mesh directory");
    for (name, bytes) in MESH_FILES {
        let _ = fs::remove_file(dir.join(format!("{name}.gz")));
        fs::write(dir.join(name), bytes).expect("write mesh file");
    }
}
