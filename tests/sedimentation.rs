//! `rarefoam verify sedimentation`, quick ladder (3 x 3 x 40 cells, 6,489 parcels, 0.6 s): the
//! settled bed top within a layer of 0.150 m, the fronts within a layer of the kinematic solution,
//! max alpha <= 1, and restitution 1.0 bouncing higher than 0.85.

#[test]
fn sedimentation_quick_ladder_passes() {
    let reports = rarefoam::verification::mppic::sedimentation::sedimentation(true).unwrap();
    let json = serde_json::to_string_pretty(&reports).unwrap();
    for r in &reports {
        assert!(r.pass, "{}: failed\n{json}", r.quantity);
    }
    assert_eq!(reports.len(), 5);
    let reg = rarefoam::verification::registry();
    assert!(reg.iter().any(|(n, _, _)| *n == "sedimentation"));
}
