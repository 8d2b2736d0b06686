//! A volScalarField / volVectorField file from the fuzz input, read with the field reader and
//! checked against a valid 2-cell, 3-patch mesh (as `rarefoam toVTK` does). An `Err` is fine; a
//! panic, an abort or a hang is a bug.
#![no_main]

use libfuzzer_sys::fuzz_target;
use rarefoam::foam::field_io::VolField;
use rarefoam::foam::mesh_io::PolyMesh;
use std::sync::OnceLock;

#[path = "common.rs"]
#[allow(dead_code)]
mod common;

fn mesh() -> &'static PolyMesh {
    static MESH: OnceLock<PolyMesh> = OnceLock::new();
    MESH.get_or_init(|| {
        let dir = common::scratch().join("meshForFields");
        common::write_mesh(&dir);
        PolyMesh::read(&dir).expect("the valid mesh reads")
    })
}

fuzz_target!(|data: &[u8]| {
    let mesh = mesh();
    let path = common::scratch().join("T");
    std::fs::write(&path, data).expect("write");
    if let Ok(f) = VolField::read(&path) {
        if f.check_against(mesh, &path).is_ok() {
            // What toVTK does next with a field that passed the check.
            let _ = f.internal_data().expand(mesh.n_cells());
        }
    }
});
