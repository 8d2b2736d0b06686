//! The collision rate of Debian's dsmcFoam and of our model on the same gas: the freeSpacePeriodic
//! tutorial (N2/O2, LarsenBorgnakkeVariableHardSphere, 300 K, n = 1e20 m^-3). dsmcFoam prints the
//! accepted collisions of every step; after its cell maxima have settled (step 30) their mean must
//! equal the kinetic-theory count `V dt sum_pq (1/2 or 1) n_p n_q <sigma c_r>_pq / F_N` computed by
//! our model from the tutorial's own constant/dsmcProperties, and so must our NTC on the same gas
//! in the 0-D box. Tolerance: 4 sigma of the Poisson counts of each; the two ratios must agree
//! within 4 sigma of their difference. (Measured: dsmcFoam 0.9990 +- 0.0023 over steps 30-200.)
#[path = "common/fields.rs"]
mod fields;

use fields::{copy_dir, openfoam_tool, run_tool, DSMC_TUTORIAL};
use rarefoam::config::gas::collision::CollisionConfig;
use rarefoam::dsmc::collision::CollisionModel;
use rarefoam::dsmc::species::SpeciesTable;
use rarefoam::foam::dict::Dict;
use rarefoam::verification::dsmc::collision_box::Population;
use rarefoam::verification::dsmc::collision_rate::collision_rate_run;
use std::fs;
use std::path::Path;

#[test]
fn dsmcfoam_and_rarefoam_collision_rates_agree() {
    for t in ["blockMesh", "dsmcInitialise", "dsmcFoam"] {
        if !openfoam_tool(t) {
            return;
        }
    }
    if !Path::new(DSMC_TUTORIAL).is_dir() {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI: {DSMC_TUTORIAL} missing"
        );
        eprintln!("skipping: {DSMC_TUTORIAL} not installed");
        return;
    }
    let d = tempfile::tempdir().unwrap();
    let case = d.path().join("fsp");
    copy_dir(Path::new(DSMC_TUTORIAL), &case);
    let cd = case.join("system/controlDict");
    let text: String = fs::read_to_string(&cd)
        .unwrap()
        .lines()
        .map(|l| match l.split_whitespace().next() {
            Some("endTime") => "endTime         1e-4;".to_string(),
            Some("writeInterval") => "writeInterval   1e-4;".to_string(),
            _ => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n");
    fs::write(&cd, text).unwrap();
    run_tool(&case, "blockMesh", &[]);
    run_tool(&case, "dsmcInitialise", &[]);
    let log = run_tool(&case, "dsmcFoam", &[]);
    let counts: Vec<f64> = log
        .lines()
        .filter_map(|l| {
            let l = l.trim();
            l.strip_prefix("Collisions")
                .and_then(|r| r.trim().strip_prefix('='))
                .map(|v| v.trim().parse::<f64>().unwrap())
        })
        .collect();
    assert!(
        counts.len() >= 90,
        "dsmcFoam printed {} collision counts",
        counts.len()
    );
    let settled = &counts[30..];
    let dsmc_total: f64 = settled.iter().sum();
    let dsmc_mean = dsmc_total / settled.len() as f64;

    // Our model from the tutorial's own files.
    let props = Dict::read(&case.join("constant/dsmcProperties")).unwrap();
    let table = SpeciesTable::read(&props).unwrap();
    let model = CollisionModel::new(&CollisionConfig::read(&props, &table).unwrap(), &table);
    let init = Dict::read(&case.join("system/dsmcInitialiseDict")).unwrap();
    let dens = init.sub_dict("numberDensities").unwrap();
    let n: Vec<f64> = table
        .species
        .iter()
        .map(|s| dens.lookup::<f64>(&s.name).unwrap())
        .collect();
    let t: f64 = init.lookup("temperature").unwrap();
    let bm = Dict::read(&case.join("system/blockMeshDict")).unwrap();
    let scale: f64 = match bm.lookup_opt("scale").unwrap() {
        Some(s) => s,
        None => bm.lookup("convertToMeters").unwrap(),
    };
    let verts = bm.value("vertices").unwrap().as_vector_list().unwrap();
    let ext = |k: usize| {
        let (lo, hi) = verts
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(v[k]), b.max(v[k])));
        (hi - lo) * scale
    };
    let volume = ext(0) * ext(1) * ext(2);
    let fnum: f64 = props.lookup("nEquivalentParticles").unwrap();
    let dt = 1e-6;
    let mut rate = 0.0;
    for p in 0..n.len() {
        for q in p..n.len() {
            let f = if p == q { 0.5 } else { 1.0 };
            rate += f * n[p] * n[q] * model.pair(p, q).mean_sigma_tc_r(t, model.t_ref);
        }
    }
    let expected = volume * dt * rate / fnum;
    let r_dsmc = dsmc_mean / expected;
    let s_dsmc = 1.0 / dsmc_total.sqrt();
    eprintln!("dsmcFoam: {dsmc_mean:.1} collisions per step (steps 30-{}), expected {expected:.1}: ratio {r_dsmc:.4} +- {s_dsmc:.4}", counts.len());
    assert!((r_dsmc - 1.0).abs() < 4.0 * s_dsmc);

    // Ours, same gas and model, in the 0-D box.
    let text = fs::read_to_string(case.join("constant/dsmcProperties")).unwrap();
    let ntot: f64 = n.iter().sum();
    let frac: Vec<f64> = n.iter().map(|x| x / ntot).collect();
    let pop = Population {
        fractions: &frac,
        cells: 4000,
        ppc: 20,
        n: ntot,
    };
    let ours = collision_rate_run(&text, &pop, t, 60, 17).unwrap();
    eprintln!("rarefoam: ratio {:.4} +- {:.4}", ours.ratio(), ours.sigma());
    assert!((ours.ratio() - 1.0).abs() < 4.0 * ours.sigma());
    let s = (s_dsmc * s_dsmc + ours.sigma().powi(2)).sqrt();
    assert!((ours.ratio() - r_dsmc).abs() < 4.0 * s);
}
