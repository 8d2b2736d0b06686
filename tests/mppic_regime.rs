//! The per-cell regime switch (issue 6): stochastic NTC collisions in dilute cells, MPPIC in dense
//! ones, by a volume-fraction threshold with hysteresis (`subModels { regimeSwitch { alphaMppic;
//! alphaStochastic; } }`, src/solid/mppic/regime.rs).
//!
//! Thresholds of the settling column (3 x 3 x 40 cells, 18 parcels per cell at alpha0 = 0.3): the
//! counting noise of a suspension cell is 1/sqrt(18) = 24 %, so alpha0 = 0.3 reaches 0.5 at
//! about 3 sigma; the bed is at alpha_cp = 0.6. alphaMppic 0.5 keeps the suspension stochastic
//! (nearly always) and switches the bed; alphaStochastic 0.35 is a 2-sigma gap below it.
#[path = "common/mppic.rs"]
mod common;

use common::*;
use rarefoam::foam::dict::Dict;
use rarefoam::foam::mesh_io::Vec3;
use rarefoam::scene::StepContext;
use rarefoam::solid::mppic::column::wall_box;
use rarefoam::solid::mppic::Mppic;
use rarefoam::solid::SolidCloud;
use rarefoam::verification::mppic::sedimentation::TUTORIAL_CLOUD;
use std::path::Path;

fn ctx(step: u64) -> StepContext {
    StepContext {
        seed: 1,
        step,
        time: (step - 1) as f64 * 1e-3,
        dt: 1e-3,
    }
}

fn steps(c: &mut SolidCloud, n: u64, mut each: impl FnMut(&SolidCloud)) {
    for s in 1..=n {
        c.advance(&ctx(s)).expect("step");
        each(c);
    }
}

fn cell_alpha(c: &SolidCloud) -> Vec<f64> {
    let mut a = vec![0.0; c.mesh.n_cells()];
    let p = &c.parcels;
    for i in 0..p.len() {
        let k = p.tet[i].cell as usize;
        a[k] += p.n_particle[i] * std::f64::consts::PI / 6.0 * p.d[i].powi(3);
    }
    for (x, v) in a.iter_mut().zip(&c.mesh.geom.cell_volumes) {
        *x /= v;
    }
    a
}

/// A dilute column (alpha0 = 0.005: even the whole cloud in the bottom layer is alpha 0.2 <
/// alphaMppic 0.5) falling and bouncing for 0.3 s with the switch on: no cell ever enters MPPIC,
/// the MPPIC models compute nothing and allocate none of their per-parcel or per-slot arrays, and
/// the run is bit for bit the run with stochastic collisions alone.
#[test]
fn a_dilute_cloud_never_pays_for_mppic() {
    let d = tempfile::tempdir().unwrap();
    let (a, b) = (d.path().join("switch"), d.path().join("collide"));
    column_case(&a, 3, 0.005, 0.3, 0.3, |t| with_regime_switch(t, 0.5, 0.35));
    column_case(&b, 3, 0.005, 0.3, 0.3, |t| {
        with_regime_switch(t, 0.5, 0.35)
            .replace("regimeSwitch { alphaMppic 0.5; alphaStochastic 0.35; }", "")
            .replace("packingModel explicit;", "packingModel none;")
            .replace("isotropyModel stochastic;", "isotropyModel none;")
    });
    let mut runs = Vec::new();
    for c in [&a, &b] {
        run_bin(c, &["blockMesh"]);
        let (_, mut cloud) = engine(c);
        let mut max_dense = 0;
        steps(&mut cloud, 300, |c| {
            if let Some(r) = c.mppic.as_ref().and_then(|m| m.regime.as_ref()) {
                max_dense = max_dense.max(r.n_dense);
            }
        });
        runs.push((cloud, max_dense));
    }
    let (sw, n_dense) = &runs[0];
    let (pure, _) = &runs[1];
    assert!(pure.mppic.is_none());
    let m = sw
        .mppic
        .as_ref()
        .expect("the switch keeps the MPPIC models");
    assert_eq!(*n_dense, 0, "a dilute cell entered the MPPIC regime");
    assert_eq!(m.avg.stencil.capacity(), 0, "MPPIC stencils were allocated");
    assert_eq!(m.avg.au.capacity(), 0, "MPPIC averages were allocated");
    assert!(m.timings().iter().all(|(_, t)| t.is_zero()));
    assert!(
        sw.stats.collide.collisions > 100,
        "collisions: {:?}",
        sw.stats.collide
    );
    assert_eq!(sw.stats.collide, pure.stats.collide);
    assert_eq!(sw.parcels.position, pure.parcels.position);
    assert_eq!(sw.parcels.velocity, pure.parcels.velocity);
    assert_eq!(sw.parcels.temperature, pure.parcels.temperature);
}

/// The settling column with the switch: the bed's cells switch to MPPIC, the cells above the bed
/// stay (or return to) stochastic, the bed settles at H alpha0 / alpha_cp = 0.150 m within one
/// layer (as with pure MPPIC, tests/sedimentation_run.rs), no cell above 1; and the hysteresis
/// keeps the cells from flickering: against a gap of 0.01 (alphaStochastic 0.49) the switches per
/// cell drop several-fold.
#[test]
fn a_settling_column_switches_its_bed_to_mppic_and_settles() {
    let d = tempfile::tempdir().unwrap();
    let mut total = Vec::new();
    for (name, off) in [("hyst", 0.35), ("narrow", 0.49)] {
        let c = d.path().join(name);
        let (_, alpha0) = column_case(&c, 3, 0.3, 0.6, 0.6, |t| with_regime_switch(t, 0.5, off));
        run_bin(&c, &["blockMesh"]);
        let (_, mut cloud) = engine(&c);
        let mut max_alpha = 0.0f64;
        steps(&mut cloud, 600, |c| {
            max_alpha = cell_alpha(c).iter().copied().fold(max_alpha, f64::max);
        });
        let r = cloud
            .mppic
            .as_ref()
            .and_then(|m| m.regime.as_ref())
            .unwrap();
        let switches: u32 = r.switches.iter().sum();
        total.push((switches, *r.switches.iter().max().unwrap()));
        if name != "hyst" {
            continue;
        }
        let a = cell_alpha(&cloud);
        let l = layers(&a, 3);
        let top = bed_top(&l);
        let target = H * alpha0 / 0.6;
        assert!(
            (top - target).abs() < DZ,
            "bed top {top:.4} m, expected {target:.4} +- {DZ} m; layers {l:.3?}"
        );
        for (k, &x) in l.iter().enumerate() {
            if (k as f64) * DZ > target + DZ {
                assert!(x < 0.01 * alpha0, "solid above the bed: layer {k} {x:.4}");
            }
        }
        assert!(max_alpha <= 1.0, "max alpha {max_alpha}");
        // The bed's cells (the bottom 15 layers, 0.113 m, all below the top layer) are MPPIC; the
        // cells more than a layer above the bed are stochastic.
        for k in 0..40 {
            for j in 0..9 {
                let cell = k * 9 + j;
                if ((k + 1) as f64) * DZ < target - DZ {
                    assert!(r.dense[cell], "bed cell {cell} (layer {k}) is not MPPIC");
                }
                if (k as f64) * DZ > target + DZ {
                    assert!(
                        !r.dense[cell],
                        "cell {cell} (layer {k}) above the bed is MPPIC"
                    );
                }
            }
        }
    }
    let (hyst, narrow) = (total[0], total[1]);
    eprintln!("switches (total, max per cell): hysteresis {hyst:?}, narrow gap {narrow:?}");
    // Measured (seed 1): hysteresis 283 switches in all, 5 at most in a cell (once into MPPIC
    // when the bed arrives, plus the bounces of the impact); the 0.01 gap 1339 and 55. A cell
    // whose fraction sits at one threshold flips on every noise excursion without the gap.
    assert!(
        narrow.0 >= 3 * hyst.0 && narrow.1 >= 3 * hyst.1,
        "hysteresis does not reduce flicker: {hyst:?} vs {narrow:?}"
    );
    assert!(hyst.1 <= 10, "a cell switched {} times", hyst.1);
}

/// A restart from a time written while cells are MPPIC continues bit for bit: the regime state
/// is in `uniform/mppicState`.
#[test]
fn restart_with_the_switch_is_bit_exact() {
    let d = tempfile::tempdir().unwrap();
    let c = d.path().join("col");
    column_case(&c, 2, 0.3, 0.1, 0.05, |t| with_regime_switch(t, 0.5, 0.35));
    run_bin(&c, &["blockMesh"]);
    run_bin(&c, &["run"]);
    let r = d.path().join("restart");
    std::fs::create_dir_all(&r).unwrap();
    for sub in ["system", "constant", "0.05"] {
        copy_dir(&c.join(sub), &r.join(sub));
    }
    let cd = std::fs::read_to_string(r.join("system/controlDict"))
        .unwrap()
        .replace("startFrom       startTime;", "startFrom       latestTime;");
    std::fs::write(r.join("system/controlDict"), cd).unwrap();
    let state = std::fs::read_to_string(r.join("0.05/uniform/mppicState")).unwrap();
    assert!(state.contains("\n1\n"), "no MPPIC cell at 0.05 s");
    run_bin(&r, &["run"]);
    for f in ["uniform/solidState", "uniform/mppicState"] {
        let x = std::fs::read(c.join("0.1").join(f)).unwrap();
        let y = std::fs::read(r.join("0.1").join(f)).unwrap();
        assert!(x == y, "0.1/{f} differs after the restart");
    }
}

fn copy_dir(a: &Path, b: &Path) {
    std::fs::create_dir_all(b).unwrap();
    for e in std::fs::read_dir(a).unwrap() {
        let e = e.unwrap();
        let t = b.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &t);
        } else {
            std::fs::copy(e.path(), t).unwrap();
        }
    }
}

fn err(text: &str) -> String {
    let mesh = wall_box([2, 2, 2], Vec3::zeros(), Vec3::new(0.01, 0.01, 0.01));
    let d = Dict::parse_str(text, Path::new("constant/kinematicCloudProperties")).unwrap();
    match mppic_of(&d, &mesh) {
        Ok(_) => panic!("accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_regime_switch_input_is_refused_with_the_key() {
    let with = |on: &str, off: &str| {
        with_regime_switch(TUTORIAL_CLOUD.to_string(), 0.5, 0.35).replace(
            "regimeSwitch { alphaMppic 0.5; alphaStochastic 0.35; }",
            &format!("regimeSwitch {{ alphaMppic {on}; alphaStochastic {off}; }}"),
        )
    };
    let e = err(&with("0.3", "0.3"));
    assert!(
        e.contains("alphaStochastic") && e.contains("below alphaMppic") && e.contains(':'),
        "{e}"
    );
    let e = err(&with("1.2", "0.3"));
    assert!(e.contains("alphaMppic") && e.contains("(0, 1)"), "{e}");
    let e = err(&with("0.5", "0"));
    assert!(e.contains("alphaStochastic") && e.contains("(0, 1)"), "{e}");
    let e = err(&with("0.5", "0.35").replace(
        "stochasticCollisionModel stochasticHardSphere;",
        "stochasticCollisionModel none;",
    ));
    assert!(
        e.contains("regimeSwitch") && e.contains("stochasticHardSphere"),
        "{e}"
    );
    let none = with("0.5", "0.35")
        .replace("packingModel explicit;", "packingModel none;")
        .replace("isotropyModel stochastic;", "isotropyModel none;");
    let e = err(&none);
    assert!(
        e.contains("regimeSwitch") && e.contains("packingModel"),
        "{e}"
    );
    let e = err(&with("0.5", "0.35").replace(
        "regimeSwitch { alphaMppic 0.5; alphaStochastic 0.35; }",
        "regimeSwitch on;",
    ));
    assert!(
        e.contains("regimeSwitch") && e.contains("dictionary"),
        "{e}"
    );
}

/// The engine with the switch (parcels sorted by cell, MPPIC in the bed, collisions above it) gives
/// the same parcels for 1 and 3 threads.
#[test]
fn the_switched_column_is_the_same_for_any_thread_count() {
    let d = tempfile::tempdir().unwrap();
    let c = d.path().join("col");
    column_case(&c, 3, 0.3, 0.6, 0.6, |t| with_regime_switch(t, 0.5, 0.35));
    run_bin(&c, &["blockMesh"]);
    let mut out = Vec::new();
    for threads in [1, 3] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let cloud = pool.install(|| {
            let (_, mut cloud) = engine(&c);
            steps(&mut cloud, 200, |_| {});
            cloud
        });
        let n_dense = cloud
            .mppic
            .as_ref()
            .unwrap()
            .regime
            .as_ref()
            .unwrap()
            .n_dense;
        assert!(n_dense > 0 && cloud.stats.collide.collisions > 0);
        out.push(cloud);
    }
    assert_eq!(out[0].parcels.position, out[1].parcels.position);
    assert_eq!(out[0].parcels.velocity, out[1].parcels.velocity);
    assert_eq!(out[0].parcels.temperature, out[1].parcels.temperature);
}

/// The MPPIC models of a parsed kinematicCloudProperties (read by the configuration layer, then
/// built on the mesh).
fn mppic_of(
    d: &rarefoam::foam::dict::Dict,
    mesh: &rarefoam::mesh::track::TrackMesh,
) -> rarefoam::foam::error::Result<Option<Mppic>> {
    Ok(rarefoam::config::cloud::MppicConfig::read(d)?.map(|c| Mppic::from_config(&c, mesh)))
}
