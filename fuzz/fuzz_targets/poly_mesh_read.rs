//! `PolyMesh::read` with one of the five polyMesh files replaced by the fuzz input, the other
//! four from a valid 2-cell mesh. The first byte picks the file (low 3 bits mod 5) and whether it
//! is written gzipped-named (`<name>.gz`, bit 3); the rest is the file's contents. An `Err` is
//! fine; a panic, an abort or a hang is a bug. The mesh, once read, must pass its own validation
//! without a panic as well, and `checkMesh` (`apps::check_mesh::command`) must report on it.
#![no_main]

use libfuzzer_sys::fuzz_target;
use rarefoam::foam::mesh_io::PolyMesh;

#[path = "common.rs"]
#[allow(dead_code)]
mod common;

fuzz_target!(|data: &[u8]| {
    let Some((&sel, body)) = data.split_first() else {
        return;
    };
    let case = common::scratch().join("case");
    let dir = case.join("constant").join("polyMesh");
    common::write_mesh(&dir);
    let (name, _) = common::MESH_FILES[(sel & 7) as usize % 5];
    if sel & 8 != 0 {
        let _ = std::fs::remove_file(dir.join(name));
        std::fs::write(dir.join(format!("{name}.gz")), body).expect("write");
    } else {
        std::fs::write(dir.join(name), body).expect("write");
    }
    if let Ok(mesh) = PolyMesh::read(&dir) {
        let _ = mesh.validate();
        let _ = mesh.find_problem();
        // checkMesh: geometry and quality of whatever mesh the reader accepted.
        let _ = rarefoam::apps::check_mesh::command(&case);
    }
});
