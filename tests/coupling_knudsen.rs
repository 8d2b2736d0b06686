//! The particle Knudsen number `Knp.<cloud>` is the cell's equilibrium VHS mean free path over the
//! parcel diameter (physics.md 1.4, Bird 1994 eq. 4.65): after one step of a oneWay box it equals
//! the written `meanFreePath` (the means of that one step, the same simulators) over d, cell by
//! cell. Argon with omega 0.81 at 300 K and Tref 273 K: the VHS factor (300/273)^0.31 = 1.03, so
//! the hard-sphere path of the reference diameter reads 3 % off and fails the 1e-9 tolerance
//! (only the order of the floating-point operations differs between the two computations).
#[path = "common/dsmc.rs"]
mod dsmc_common;
use dsmc_common::*;

#[test]
fn knp_is_the_vhs_mean_free_path_over_the_diameter() {
    let d = tempfile::tempdir().unwrap();
    let c = d.path();
    let o = BoxCase {
        cells: [5, 5, 5],
        n_eq: 1e12,
        inflow: false,
        velocity: [0.0, 0.0, 0.0],
        wall_t: 300.0,
        end_steps: 1,
        write_steps: 1,
        ..BoxCase::default()
    };
    box_case(c, &o);
    let n = write_positions(c, &o);
    write_cloud(c, "oneWay", 1e3);
    rarefoam(c, &["blockMesh"]);
    rarefoam(c, &["dsmcInitialise"]);
    rarefoam(c, &["run"]);
    let t = c.join("2e-06");
    let n_cells = 125;
    let kn = cell_values(&t.join("Knp.kinematicCloud"), n_cells);
    let mfp = cell_values(&t.join("meanFreePath"), n_cells);
    let mut compared = 0;
    for (k, l) in kn.iter().zip(&mfp) {
        if *k == 0.0 {
            continue; // no parcel in the cell
        }
        let expected = l / 1e-5;
        assert!(
            (k - expected).abs() <= 1e-9 * expected,
            "Knp {k} vs meanFreePath / d = {expected}"
        );
        compared += 1;
    }
    assert_eq!(compared, n, "one parcel in every interior cell");
}
