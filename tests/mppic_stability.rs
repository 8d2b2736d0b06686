//! Stiff and extreme MPPIC cases (issue 6): no NaN, no parcel lost, a correct answer or a warning.

use rarefoam::foam::dict::Dict;
use rarefoam::foam::mesh_io::Vec3;
use rarefoam::solid::mppic::column::{front_from_top, uniform_positions, wall_box, Column, Grains};
use rarefoam::solid::mppic::{parcel_volume, Mppic};
use rarefoam::verification::mppic::column_run;
use rarefoam::verification::mppic::sedimentation::{self, cloud_dict, TUTORIAL_CLOUD};
use std::path::Path;

const NZ: usize = 40;
const DZ: f64 = 0.3 / 40.0;

fn sane(c: &Column, mesh: &rarefoam::mesh::track::TrackMesh) {
    for i in 0..c.len() {
        assert!(
            c.velocity[i].iter().all(|x| x.is_finite()),
            "parcel {i}: velocity {:?}",
            c.velocity[i]
        );
        assert!(
            mesh.is_in_cell(c.tet[i].cell as usize, &c.position[i]),
            "parcel {i} is not in its cell"
        );
    }
}

fn column(
    text: &str,
    positions: &[Vec3],
    nxy: usize,
    dt: f64,
) -> (rarefoam::mesh::track::TrackMesh, Column) {
    let l = sedimentation::DX * nxy as f64;
    let mesh = wall_box(
        [nxy, nxy, NZ],
        Vec3::new(-0.5 * l, -0.5 * l, 0.0),
        Vec3::new(0.5 * l, 0.5 * l, 0.3),
    );
    let (d, e_wall) = cloud_dict(text, None).unwrap();
    let m = mppic_of(&d, &mesh).unwrap();
    let c = Column::new(
        &mesh,
        positions,
        Grains {
            d: sedimentation::D,
            rho: sedimentation::RHO,
            n_particle: sedimentation::N_PARTICLE,
        },
        Vec3::new(0.0, 0.0, -sedimentation::G),
        e_wall,
        dt,
        m,
    )
    .unwrap();
    (mesh, c)
}

#[test]
fn bed_started_above_close_packing_warns_or_expands() {
    // 3 x 3 cells, the bottom 0.1 m filled at alpha 0.7 > alpha_cp = 0.6.
    let nxy = 3;
    let l = sedimentation::DX * nxy as f64;
    let h0 = 0.1;
    let alpha0 = 0.7;
    let n = (alpha0 * l * l * h0 / (sedimentation::N_PARTICLE * parcel_volume(sedimentation::D)))
        .round() as usize;
    let pos = uniform_positions(
        n,
        Vec3::new(-0.5 * l, -0.5 * l, 0.0),
        Vec3::new(0.5 * l, 0.5 * l, h0),
        2,
    );
    // Explicit packing (the tutorial's) stops compaction but cannot expand the bed: it warns.
    let (mesh, mut c) = column(TUTORIAL_CLOUD, &pos, nxy, 1e-3);
    let mut warning = None;
    for _ in 0..100 {
        c.step(&mesh).unwrap();
        warning = warning.or(c
            .mppic
            .as_ref()
            .unwrap()
            .step_warning(&mesh, &c.view(), c.dt));
    }
    sane(&c, &mesh);
    assert_eq!(c.len(), n);
    let w = warning.expect("no warning for a bed above close packing");
    assert!(w.contains("alphaPacked") && w.contains("implicit"), "{w}");
    // Implicit packing diffuses the volume fraction: the bed expands at least to close packing,
    // height h0 alpha0 / alpha_cp (within one layer, the resolution of the profile), and no layer
    // stays above close packing (0.6 plus 3 sigma of the counting noise of a layer of 9 cells with
    // ~40 parcels each: 0.6 / sqrt(360) = 0.03).
    let implicit = TUTORIAL_CLOUD.replace("packingModel explicit;", "packingModel implicit;
    implicitCoeffs
    {
        alphaMin 0.0001; rhoMin 1.0; applyLimiting true; applyGravity false;
        particleStressModel { type HarrisCrighton; alphaPacked 0.6; pSolid 10.0; beta 2.0; eps 1.0e-2; }
    }");
    let (mesh, mut c) = column(&implicit, &pos, nxy, 1e-3);
    for _ in 0..300 {
        c.step(&mesh).unwrap();
    }
    sane(&c, &mesh);
    let prof = c.layer_profile(&mesh, nxy * nxy, NZ);
    let top = front_from_top(&prof, DZ, 0.3);
    let want = h0 * alpha0 / 0.6;
    assert!(top > want - DZ, "bed top {top} vs {want}: {prof:?}");
    assert!(prof.iter().all(|a| *a < 0.6 + 0.09), "{prof:?}");
}

#[test]
fn a_hundred_times_the_solid_pressure_stays_bounded() {
    let text = TUTORIAL_CLOUD.replace("pSolid      10.0;", "pSolid      1000.0;");
    assert_ne!(text, TUTORIAL_CLOUD);
    let r = column_run::run_text(&text, 3, 0.4, None, 1).unwrap();
    assert_eq!(r.lost, 0);
    assert!(r.max_alpha <= 1.0, "max alpha {}", r.max_alpha);
    // A stiffer bed packs less: its top is higher than the 0.150 m of alpha_cp, never lower by
    // more than a layer.
    assert!(r.final_top > 0.150 - DZ, "top {}", r.final_top);
    assert!(r.final_top.is_finite());
}

#[test]
fn ten_times_the_time_step_stays_bounded_and_warns() {
    let nxy = 3;
    let l = sedimentation::DX * nxy as f64;
    let n = 6489;
    let pos = uniform_positions(
        n,
        Vec3::new(-0.5 * l, -0.5 * l, 0.0),
        Vec3::new(0.5 * l, 0.5 * l, 0.3),
        1,
    );
    let (mesh, mut c) = column(TUTORIAL_CLOUD, &pos, nxy, 1e-2);
    let mut warned = false;
    for _ in 0..60 {
        c.step(&mesh).unwrap();
        if let Some(w) = c
            .mppic
            .as_ref()
            .unwrap()
            .step_warning(&mesh, &c.view(), c.dt)
        {
            assert!(w.contains("deltaT"), "{w}");
            warned = true;
        }
    }
    sane(&c, &mesh);
    assert_eq!(c.len(), n);
    assert!(c.mppic.as_ref().unwrap().max_alpha().is_finite());
    assert!(
        warned,
        "no warning for a time step that moves parcels over a cell per step"
    );
}

#[test]
fn a_single_parcel_falls_and_bounces() {
    let pos = [Vec3::new(0.001, 0.002, 0.2)];
    let (mesh, mut c) = column(TUTORIAL_CLOUD, &pos, 3, 1e-3);
    let mut zmax_late: f64 = 0.0;
    for s in 0..600 {
        c.step(&mesh).unwrap();
        if s > 250 {
            zmax_late = zmax_late.max(c.position[0].z);
        }
    }
    sane(&c, &mesh);
    // Alone it feels no packing: it falls freely, hits the floor at t = sqrt(2 0.2 / g) = 0.202 s
    // and bounces with the wall restitution 0.85 to 0.85^2 0.2 = 0.1445 m (+- a step's travel).
    assert!(
        (zmax_late - 0.85f64.powi(2) * 0.2).abs() < 0.005,
        "{zmax_late}"
    );
}

#[test]
fn an_empty_domain_does_nothing() {
    let (mesh, mut c) = column(TUTORIAL_CLOUD, &[], 3, 1e-3);
    for _ in 0..3 {
        c.step(&mesh).unwrap();
    }
    let m = c.mppic.as_ref().unwrap();
    assert_eq!(m.max_alpha(), 0.0);
    assert!(m.alpha().iter().all(|a| *a == 0.0));
    let d = Dict::parse_str(TUTORIAL_CLOUD, Path::new("k")).unwrap();
    assert!(mppic_of(&d, &mesh).unwrap().is_some());
}

#[test]
fn the_column_is_the_same_for_any_thread_count() {
    // Deposits run in parcel order, isotropy draws one stream per cell: bit-identical results.
    let nxy = 3;
    let l = sedimentation::DX * nxy as f64;
    let pos = uniform_positions(
        3000,
        Vec3::new(-0.5 * l, -0.5 * l, 0.0),
        Vec3::new(0.5 * l, 0.5 * l, 0.3),
        4,
    );
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let (mesh, mut c) = column(TUTORIAL_CLOUD, &pos, nxy, 1e-3);
            for _ in 0..150 {
                c.step(&mesh).unwrap();
            }
            (c.position.clone(), c.velocity.clone())
        })
    };
    let a = run(1);
    let b = run(3);
    assert!(a == b, "results differ between 1 and 3 threads");
}

/// The MPPIC models of a parsed kinematicCloudProperties (read by the configuration layer, then
/// built on the mesh).
fn mppic_of(
    d: &rarefoam::foam::dict::Dict,
    mesh: &rarefoam::mesh::track::TrackMesh,
) -> rarefoam::foam::error::Result<Option<Mppic>> {
    Ok(rarefoam::config::cloud::MppicConfig::read(d)?.map(|c| Mppic::from_config(&c, mesh)))
}
