//! The sedimentation column through `rarefoam run` (the engine, not the MPPIC test harness): a
//! 3 x 3 x 40 column of the tutorial's cells (the same parcels per cell as the paper's 15 x 15 x 40
//! case) with the tutorial's own kinematicCloudProperties, settled for 0.6 s. The bed top must be at
//! H alpha0 / alpha_cp = 0.150 m within one cell layer (7.5 mm, the resolution of a layer profile)
//! and no layer more than one layer above it may hold solid (alpha < 1 % of alpha0).
//! This caught the correction move adding the wall-reflected MPPIC correction to the velocity
//! (the bed blew up to alpha 0.2-0.47 over the whole column).
use std::fs;
use std::path::Path;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_rarefoam");

fn tutorial() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tutorials/sedimentation")
}

#[test]
fn the_column_settles_at_the_close_packed_height() {
    let d = tempfile::tempdir().unwrap();
    let c = d.path().join("col");
    fs::create_dir_all(c.join("system")).unwrap();
    fs::create_dir_all(c.join("constant")).unwrap();
    let half = 0.0138;
    let bm = fs::read_to_string(tutorial().join("system/blockMeshDict"))
        .unwrap()
        .replace("0.069", &half.to_string())
        .replace("(15 15 40)", "(3 3 40)");
    fs::write(c.join("system/blockMeshDict"), bm).unwrap();
    let cd = fs::read_to_string(tutorial().join("system/controlDict"))
        .unwrap()
        .replace("writeInterval   50;", "writeInterval   600;");
    fs::write(c.join("system/controlDict"), cd).unwrap();
    fs::copy(tutorial().join("constant/g"), c.join("constant/g")).unwrap();
    let cloud = tutorial().join("constant/kinematicCloudProperties");
    fs::copy(&cloud, c.join("constant/kinematicCloudProperties")).unwrap();
    // alpha0 = 0.3 of 749 grains of 0.3 mm per parcel, uniform random positions (fixed seed).
    let (w, h, d_p, n_grains) = (2.0 * half, 0.3, 3e-4, 749.0);
    let v_parcel = n_grains * std::f64::consts::PI * d_p * d_p * d_p / 6.0;
    let n = (0.3 * w * w * h / v_parcel).round() as usize;
    let alpha0 = n as f64 * v_parcel / (w * w * h);
    let mut s = 12345u64;
    let mut u = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut text = String::from(
        "FoamFile\n{\n    version 2.0;\n    format ascii;\n    class vectorField;\n    object kinematicCloudPositions;\n}\n",
    );
    text.push_str(&format!("{n}\n(\n"));
    let m = 1e-6;
    for _ in 0..n {
        let x = -half + m + (w - 2.0 * m) * u();
        let y = -half + m + (w - 2.0 * m) * u();
        let z = m + (h - 2.0 * m) * u();
        text.push_str(&format!("({x} {y} {z})\n"));
    }
    text.push_str(")\n");
    fs::write(c.join("constant/kinematicCloudPositions"), text).unwrap();
    for args in [&["blockMesh"][..], &["run", "--threads", "2"][..]] {
        let out = Command::new(BIN)
            .args(args)
            .arg("-case")
            .arg(&c)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{args:?}: {}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
    // Layer profile of the last time.
    let f = fs::read_to_string(c.join("0.6/alpha.kinematicCloud")).unwrap();
    let body = &f[f.find("internalField").unwrap()..];
    let open = body.find('(').unwrap();
    let close = body.find(')').unwrap();
    let a: Vec<f64> = body[open + 1..close]
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    assert_eq!(a.len(), 3 * 3 * 40);
    let layers: Vec<f64> = (0..40)
        .map(|k| a[k * 9..(k + 1) * 9].iter().sum::<f64>() / 9.0)
        .collect();
    let dz = 0.3 / 40.0;
    let top_layer = (0..40)
        .rev()
        .find(|&k| layers[k] > 0.3)
        .expect("no layer above half close packing");
    // Linear interpolation of the alpha = 0.3 crossing within the top layer pair.
    let (lo, hi) = (
        layers[top_layer],
        layers.get(top_layer + 1).copied().unwrap_or(0.0),
    );
    let z_top = (top_layer as f64 + 0.5) * dz + dz * (lo - 0.3) / (lo - hi).max(1e-12);
    let target = 0.3 * alpha0 / 0.6;
    assert!(
        (z_top - target).abs() < dz,
        "bed top {z_top:.4} m, expected {target:.4} m +- {dz} m; layers {layers:.3?}"
    );
    for (k, &l) in layers.iter().enumerate() {
        if (k as f64) * dz > target + dz {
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
