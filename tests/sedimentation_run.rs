//! The sedimentation column through `rarefoam run` (the engine, not the MPPIC test harness): a
//! 3 x 3 x 40 column of the tutorial's cells (the same parcels per cell as the paper's 15 x 15 x 40
//! case) with the tutorial's own kinematicCloudProperties, settled for 0.6 s. The bed top must be at
//! H alpha0 / alpha_cp = 0.150 m within one cell layer (7.5 mm, the resolution of a layer profile)
//! and no layer more than one layer above it may hold solid (alpha < 1 % of alpha0).
//! This caught the correction move adding the wall-reflected MPPIC correction to the velocity
//! (the bed blew up to alpha 0.2-0.47 over the whole column).
#[path = "common/mppic.rs"]
mod common;
use common::{bed_top, column_case, internal_field, layers, run_bin, DZ, H};

#[test]
fn the_column_settles_at_the_close_packed_height() {
    let d = tempfile::tempdir().unwrap();
    let c = d.path().join("col");
    let (_, alpha0) = column_case(&c, 3, 0.3, 0.6, 0.6, |t| t);
    run_bin(&c, &["blockMesh"]);
    run_bin(&c, &["run", "--threads", "2"]);
    let a = internal_field(&c.join("0.6/alpha.kinematicCloud"));
    assert_eq!(a.len(), 3 * 3 * 40);
    let layers = layers(&a, 3);
    let z_top = bed_top(&layers);
    let target = H * alpha0 / 0.6;
    assert!(
        (z_top - target).abs() < DZ,
        "bed top {z_top:.4} m, expected {target:.4} m +- {DZ} m; layers {layers:.3?}"
    );
    for (k, &l) in layers.iter().enumerate() {
        if (k as f64) * DZ > target + DZ {
            assert!(
                l < 0.01 * alpha0,
                "solid above the bed: layer {k} alpha {l:.4}; layers {layers:.3?}"
            );
        }
    }
    assert!(
        a.iter().all(|x| x.is_finite() && *x <= 1.0),
        "alpha out of range"
    );
}
