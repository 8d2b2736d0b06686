//! The numerical watchdog (issue 7): a cell whose collision count explodes (a time step thousands
//! of times the mean collision time) stops the run with the phase, the cell and the likely cause,
//! and leaves the last complete time directory exactly as it was.
#[path = "common/dsmc.rs"]
mod dsmc_common;
use dsmc_common::*;
use std::fs;

#[test]
fn exploding_collisions_stop_the_run_and_keep_the_last_time() {
    let d = tempfile::tempdir().unwrap();
    let c = d.path().join("c");
    // Argon at 1e24 m^-3: mean collision time ~2e-10 s, against a 2e-6 s step.
    box_case(
        &c,
        &BoxCase {
            density: 1e24,
            n_eq: 2e18,
            end_steps: 4,
            write_steps: 2,
            inflow: false,
            velocity: [0.0, 0.0, 0.0],
            ..Default::default()
        },
    );
    prepare(&c);
    let before: Vec<(std::path::PathBuf, Vec<u8>)> = files(&c.join("0"))
        .into_iter()
        .map(|f| {
            let b = fs::read(c.join("0").join(&f)).unwrap();
            (f, b)
        })
        .collect();
    let err = rarefoam_fails(&c, &["run", "--threads", "2"]);
    assert!(err.contains("gas phase stopped"), "{err}");
    assert!(err.contains("collisions among its"), "{err}");
    assert!(
        err.contains("deltaT is far longer than the mean collision time"),
        "{err}"
    );
    assert!(
        err.contains("last complete time directory is left untouched"),
        "{err}"
    );
    // Nothing written past the failure, and the start time untouched byte for byte.
    let times: Vec<String> = fs::read_dir(&c)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().to_string())
        .filter(|n| n.parse::<f64>().is_ok() || n.starts_with('.'))
        .collect();
    assert_eq!(times, ["0"], "{times:?}");
    for (f, b) in before {
        assert!(
            fs::read(c.join("0").join(&f)).unwrap() == b,
            "0/{} changed",
            f.display()
        );
    }
}

/// The write-time check that every particle lies in the cell it records: an independent
/// point-in-cell test finds the first particle whose recorded cell is wrong, and none otherwise.
#[test]
fn the_write_check_finds_a_particle_outside_its_cell() {
    use rarefoam::foam::mesh_io::Vec3;
    use rarefoam::mesh::generate::hex_box;
    use rarefoam::mesh::locate::Tet;
    use rarefoam::mesh::track::TrackMesh;
    let mesh = TrackMesh::new(hex_box([4, 4, 4], Vec3::zeros(), Vec3::repeat(1.0))).unwrap();
    let mut pos = Vec::new();
    let mut tet = Vec::new();
    for k in 0..500 {
        let f = |j: usize| ((k * 7919 + j * 104729) % 1000) as f64 / 1000.0 * 0.98 + 0.01;
        let x = Vec3::new(f(1), f(2), f(3));
        tet.push(mesh.locate(&x).unwrap());
        pos.push(x);
    }
    assert_eq!(mesh.first_outside(&pos, &tet), None);
    // Record a neighbouring cell for particles 123 and 321: the first of them is reported.
    for i in [321usize, 123] {
        let c = tet[i].cell;
        tet[i] = Tet::in_cell(if c == 0 { 1 } else { c - 1 });
    }
    assert_eq!(mesh.first_outside(&pos, &tet), Some(123));
}
