//! The solid cloud without gas: configuration in MPPICFoam's schema, injection, gravity, walls,
//! output and exact restart.

#[path = "common/solid.rs"]
mod solid_common;
use rarefoam::foam::case::{ControlDict, RunTime, TimeWriter};
use rarefoam::foam::cloud_io::Cloud;
use rarefoam::foam::Dict;
use rarefoam::scene::WriteContext;
use rarefoam::solid::io::CouplingCells;
use rarefoam::solid::SolidCloud;
use solid_common::*;
use std::path::Path;

#[test]
fn free_fall_is_exact_to_round_off() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = box_mesh([2, 2, 4], [0.0, 0.0, 0.0], [1.0, 1.0, 10.0], "wall");
    let body = format!(
        "particleForces {{ gravity; }} injectionModels {{ {} }} {}",
        manual("pos", [0.3, 0.0, 2.0], 1e-4, 1.0),
        rebound_all(1.0, 0.0)
    );
    write_constant(
        dir.path(),
        &[
            ("kinematicCloudProperties", &cloud_text("rho0 3100;", &body)),
            ("pos", &positions(&[[0.1, 0.5, 5.0]])),
            ("g", "dimensions [0 1 -2 0 0 0 0]; value (0 0 -9.81);"),
        ],
    );
    let mut c = cloud(dir.path(), &mesh);
    let dt = 0.01;
    for s in 1..=60u64 {
        c.advance(&ctx(s, dt)).unwrap();
        let t = s as f64 * dt;
        let x = c.parcels.position[0];
        let u = c.parcels.velocity[0];
        let z = 5.0 + 2.0 * t - 0.5 * 9.81 * t * t;
        assert!((x.z - z).abs() < 1e-12 * 10.0, "step {s}: z {} vs {z}", x.z);
        assert!((x.x - (0.1 + 0.3 * t)).abs() < 1e-13);
        assert!((u.z - (2.0 - 9.81 * t)).abs() < 1e-12);
        assert!(mesh.is_in_cell(c.parcels.tet[0].cell as usize, &x));
    }
}

#[test]
fn wall_rebound_with_restitution_is_exact() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = box_mesh([4, 1, 1], [0.0, 0.0, 0.0], [1.0, 1.0, 1.0], "wall");
    let body = format!(
        "injectionModels {{ {} }} {}",
        manual("pos", [1.0, 0.0, 0.0], 1e-4, 1.0),
        "patchInteractionModel localInteraction; localInteractionCoeffs { patches ( \
         \"(xMin|xMax)\" { type rebound; e 0.5; mu 0; } \"y.*\" { type rebound; e 1; mu 0; } \
         \"z.*\" { type rebound; e 1; mu 0; } ); }"
    );
    write_constant(
        dir.path(),
        &[
            ("kinematicCloudProperties", &cloud_text("rho0 3100;", &body)),
            ("pos", &positions(&[[0.8, 0.5, 0.5]])),
        ],
    );
    let mut c = cloud(dir.path(), &mesh);
    // 0.8 -> wall at 1.0 after 0.2 s, back at 0.5 m/s: at t = 0.3 s x = 1 - 0.05 = 0.95.
    c.advance(&ctx(1, 0.3)).unwrap();
    let x = c.parcels.position[0];
    assert!((x.x - 0.95).abs() < 1e-14, "x {}", x.x);
    assert_eq!(c.parcels.velocity[0].x, -0.5);
    assert_eq!(c.stats.bounces, 1);
    // Friction: tangential velocity reduced by (1 - mu) at each hit.
}

#[test]
fn friction_stick_and_escape() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = box_mesh_types(
        [2, 2, 2],
        [0.0, 0.0, 0.0],
        [1.0, 1.0, 1.0],
        ["wall", "patch", "wall", "wall", "wall", "wall"],
    );
    let body = format!(
        "injectionModels {{ {} }} patchInteractionModel localInteraction; \
         localInteractionCoeffs {{ patches ( xMin {{ type stick; }} xMax {{ type escape; }} \
         yMin {{ type rebound; e 1; mu 0.25; }} yMax {{ type rebound; e 1; mu 0; }} \
         zMin {{ type rebound; e 1; mu 0; }} zMax {{ type rebound; e 1; mu 0; }} ); }}",
        "model1 { type manualInjection; parcelBasisType fixed; nParticle 1; SOI 0; \
         positionsFile \"pos\"; U0 (0 0 0); sizeDistribution { type fixedValue; \
         fixedValueDistribution { value 1e-4; } } }"
    );
    write_constant(
        dir.path(),
        &[
            ("kinematicCloudProperties", &cloud_text("rho0 3100;", &body)),
            (
                "pos",
                &positions(&[[0.2, 0.5, 0.5], [0.8, 0.5, 0.5], [0.5, 0.2, 0.5]]),
            ),
        ],
    );
    let mut c = cloud(dir.path(), &mesh);
    c.advance(&ctx(1, 1e-9)).unwrap(); // inject, tiny move
    c.parcels.velocity[0] = rarefoam::foam::mesh_io::Vec3::new(-1.0, 0.0, 0.0);
    c.parcels.velocity[1] = rarefoam::foam::mesh_io::Vec3::new(1.0, 0.0, 0.0);
    c.parcels.velocity[2] = rarefoam::foam::mesh_io::Vec3::new(0.4, -1.0, 0.0);
    c.advance(&ctx(2, 0.5)).unwrap();
    assert_eq!(c.parcels.len(), 2, "the parcel at xMax escaped");
    assert!(!c.parcels.active[0], "stuck at xMin");
    assert_eq!(c.parcels.velocity[0].norm(), 0.0);
    assert!(c.parcels.position[0].x.abs() < 1e-14);
    let u = c.parcels.velocity[1];
    assert!(
        (u.y - 1.0).abs() < 1e-14 && (u.x - 0.3).abs() < 1e-14,
        "{u:?}"
    );
    let before = c.parcels.position[0];
    c.advance(&ctx(3, 0.5)).unwrap();
    assert_eq!(c.parcels.position[0], before, "a stuck parcel stays");
    assert_eq!((c.stats.escaped, c.stats.stuck), (1, 1));
}

#[test]
fn gravity_is_off_inside_the_excluded_region() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = box_mesh([2, 2, 4], [0.0, 0.0, 0.0], [1.0, 1.0, 4.0], "wall");
    let body = format!(
        "particleForces {{ gravity {{ value (0 0 -1.62); excludeRegion {{ type box; min (0 0 0); \
         max (1 1 1); }} }} }} injectionModels {{ {} }} {}",
        manual("pos", [0.0, 0.0, 0.0], 1e-4, 1.0),
        rebound_all(1.0, 0.0)
    );
    write_constant(
        dir.path(),
        &[
            ("kinematicCloudProperties", &cloud_text("rho0 3100;", &body)),
            ("pos", &positions(&[[0.5, 0.5, 0.5], [0.5, 0.5, 3.0]])),
        ],
    );
    let mut c = cloud(dir.path(), &mesh);
    run(&mut c, 1, 10, 0.01);
    assert_eq!(c.parcels.velocity[0].z, 0.0);
    assert!((c.parcels.velocity[1].z + 1.62 * 0.1).abs() < 1e-13);
}

#[test]
fn region_fill_gives_the_number_density() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = box_mesh([4, 4, 4], [0.0, 0.0, 0.0], [1.0, 1.0, 1.0], "wall");
    let n = 2.0e5;
    let w = 10.0;
    let body = format!(
        "injectionModels {{ fill {{ type regionFill; parcelBasisType fixed; nParticle {w}; SOI 0; \
         U0 (0 0 0); numberDensity {n}; region {{ type cylinder; p1 (0.5 0.5 0); p2 (0.5 0.5 \
         0.5); radius 0.4; }} sizeDistribution {{ type RosinRammler; RosinRammlerDistribution {{ \
         minValue 1e-5; maxValue 1e-4; d 5e-5; n 2; }} }} }} }} {}",
        rebound_all(1.0, 0.0)
    );
    write_constant(
        dir.path(),
        &[("kinematicCloudProperties", &cloud_text("rho0 3100;", &body))],
    );
    let mut c = cloud(dir.path(), &mesh);
    c.advance(&ctx(1, 1e-6)).unwrap();
    let vol = std::f64::consts::PI * 0.16 * 0.5;
    let expected = n * vol / w;
    let got = c.parcels.len() as f64;
    // Poisson-like count: 4 sigma.
    assert!(
        (got - expected).abs() < 4.0 * expected.sqrt() + 1.0,
        "{got} vs {expected}"
    );
    for (x, d) in c.parcels.position.iter().zip(&c.parcels.d) {
        let r = ((x.x - 0.5).powi(2) + (x.y - 0.5).powi(2)).sqrt();
        assert!(r <= 0.4 && x.z <= 0.5 + 1e-5);
        assert!(*d >= 1e-5 && *d <= 1e-4);
    }
}

#[test]
fn region_fill_by_volume_fraction_in_a_cell_zone_like_box() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = box_mesh([2, 2, 2], [0.0, 0.0, 0.0], [0.01, 0.01, 0.01], "wall");
    let body = format!(
        "injectionModels {{ fill {{ type regionFill; parcelBasisType fixed; nParticle 100; SOI 0; \
         U0 (0 0 0); volumeFraction 0.1; region {{ type box; min (0 0 0); max (0.01 0.01 \
         0.005); }} sizeDistribution {{ type normal; normalDistribution {{ expectation 1e-4; \
         variance 2e-5; minValue 5e-5; maxValue 1.5e-4; }} }} }} }} {}",
        rebound_all(1.0, 0.0)
    );
    write_constant(
        dir.path(),
        &[("kinematicCloudProperties", &cloud_text("rho0 3100;", &body))],
    );
    let mut c = cloud(dir.path(), &mesh);
    c.advance(&ctx(1, 1e-9)).unwrap();
    let (alpha, count, _, _) = rarefoam::solid::io::cell_fields(&c);
    // Bottom 4 cells: 0.1 (one parcel of 100 grains overshoots by at most one parcel volume).
    for cell in 0..4 {
        assert!(
            (alpha[cell] - 0.1).abs() < 0.01,
            "cell {cell}: {}",
            alpha[cell]
        );
        assert!(count[cell] > 0.0);
    }
    assert!(alpha[4..8].iter().all(|&a| a == 0.0));
}

fn control(dir: &Path, dt: f64) -> RunTime {
    let text = format!(
        "{HEADER}application rarefoam; startFrom latestTime; startTime 0; stopAt endTime; endTime 1; \
         deltaT {dt}; writeControl timeStep; writeInterval 1; writeFormat ascii; writePrecision 6; \
         writeCompression off; timeFormat general; timePrecision 6; runTimeModifiable false;"
    );
    std::fs::create_dir_all(dir.join("system")).unwrap();
    std::fs::write(dir.join("system/controlDict"), &text).unwrap();
    let d = Dict::parse_str(&text, Path::new("controlDict")).unwrap();
    let cd = ControlDict::from_dict(&d, Path::new("controlDict")).unwrap();
    RunTime::new(&cd, 0.0, 0)
}

#[test]
fn write_then_restart_continues_bit_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = box_mesh([3, 3, 3], [0.0, 0.0, 0.0], [0.01, 0.01, 0.01], "wall");
    let body = format!(
        "particleForces {{ gravity {{ value (0 -3 -9.81); }} }} injectionModels {{ fill {{ type regionFill; \
         parcelBasisType fixed; nParticle 50; SOI 0; U0 (0.3 0.1 0); numberDensity 2e9; region \
         {{ type box; min (0 0 0.005); max (0.01 0.01 0.01); }} sizeDistribution {{ type \
         fixedValue; fixedValueDistribution {{ value 1e-4; }} }} }} }} \
         {} stochasticCollisionModel stochasticHardSphere; stochasticHardSphereCoeffs {{ e 0.8; \
         initialRelativeSpeed 1; }}",
        rebound_all(0.9, 0.1)
    );
    write_constant(
        dir.path(),
        &[(
            "kinematicCloudProperties",
            &cloud_text("rho0 3100; T0 200; Cp0 2180;", &body),
        )],
    );
    let dt = 2e-3;
    let rt = control(dir.path(), dt);
    let mut a = cloud(dir.path(), &mesh);
    run(&mut a, 1, 10, dt);
    assert!(a.stats.collide.collisions > 0, "collisions happen");
    let w = TimeWriter::begin(dir.path(), "0.02").unwrap();
    let wc = WriteContext {
        writer: &w,
        options: Default::default(),
        run_time: &rt,
    };
    a.write(CouplingCells::default(), &wc).unwrap();
    w.commit().unwrap();
    run(&mut a, 11, 10, dt);

    let mut b = cloud(dir.path(), &mesh);
    b.restart(&dir.path().join("0.02"), 0.02).unwrap();
    run(&mut b, 11, 10, dt);
    assert_eq!(a.parcels.len(), b.parcels.len());
    assert_eq!(a.parcels.position, b.parcels.position);
    assert_eq!(a.parcels.velocity, b.parcels.velocity);
    assert_eq!(a.parcels.temperature, b.parcels.temperature);
    assert_eq!(a.parcels.orig_id, b.parcels.orig_id);
    assert_eq!(a.sigma_cr_max, b.sigma_cr_max);

    // The cloud reads back with the generic reader, and the cell fields exist.
    let t = dir.path().join("0.02");
    let cl = Cloud::read(
        &t,
        "kinematicCloud",
        Some((&mesh.mesh, &mesh.geom.cell_centres)),
    )
    .unwrap();
    assert_eq!(cl.len(), a.parcels.len());
    for f in [
        "alpha.kinematicCloud",
        "nParcels.kinematicCloud",
        "U.kinematicCloud",
        "T.kinematicCloud",
    ] {
        assert!(t.join(f).is_file(), "{f}");
    }
    // A restart from the cloud alone (no solidState, e.g. MPPICFoam's) locates every parcel.
    std::fs::remove_file(t.join("uniform/solidState")).unwrap();
    let mut c = cloud(dir.path(), &mesh);
    c.restart(&t, 0.02).unwrap();
    assert_eq!(c.parcels.len(), cl.len());
    assert!(c.injected.iter().all(|&i| i));
}

#[test]
fn same_result_for_any_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = box_mesh([3, 3, 3], [0.0, 0.0, 0.0], [0.01, 0.01, 0.01], "wall");
    let body = format!(
        "injectionModels {{ fill {{ type regionFill; parcelBasisType fixed; nParticle 50; SOI 0; \
         U0 (0.3 0.1 0); numberDensity 2e9; region {{ type box; min (0 0 0); max (0.01 0.01 \
         0.01); }} sizeDistribution {{ type fixedValue; fixedValueDistribution {{ value 1e-4; }} \
         }} }} }} {} stochasticCollisionModel stochasticHardSphere; stochasticHardSphereCoeffs \
         {{ e 0.8; initialRelativeSpeed 1; }}",
        rebound_all(0.9, 0.1)
    );
    write_constant(
        dir.path(),
        &[(
            "kinematicCloudProperties",
            &cloud_text("rho0 3100; T0 200; Cp0 2180;", &body),
        )],
    );
    let go = |threads: usize| -> SolidCloud {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut c = cloud(dir.path(), &mesh);
            c.advance(&ctx(1, 1e-3)).unwrap();
            for v in c.parcels.velocity.iter_mut() {
                v.x += 0.0;
            }
            run(&mut c, 2, 20, 1e-3);
            c
        })
    };
    let (a, b) = (go(1), go(3));
    assert!(a.stats.collide.collisions > 0);
    assert_eq!(a.parcels.position, b.parcels.position);
    assert_eq!(a.parcels.velocity, b.parcels.velocity);
}

#[test]
fn reads_the_mppicfoam_column_tutorial_keywords() {
    let src = Path::new("/usr/share/doc/openfoam-examples/examples/lagrangian/MPPICFoam/column");
    if !src.is_dir() {
        if std::env::var_os("CI").is_some() {
            panic!("CI is set but Debian's MPPICFoam tutorials are missing");
        }
        eprintln!("skipping: no MPPICFoam tutorials");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let c = dir.path().join("constant");
    std::fs::create_dir_all(&c).unwrap();
    let text = std::fs::read_to_string(src.join("constant/kinematicCloudProperties")).unwrap();
    std::fs::write(c.join("kinematicCloudProperties"), &text).unwrap();
    let mut raw = Vec::new();
    use std::io::Read;
    flate2::read::GzDecoder::new(
        std::fs::File::open(src.join("constant/kinematicCloudPositions.gz")).unwrap(),
    )
    .read_to_end(&mut raw)
    .unwrap();
    std::fs::write(c.join("kinematicCloudPositions"), raw).unwrap();
    std::fs::copy(src.join("constant/g"), c.join("g")).unwrap();
    // The column: 18.4 mm square, 300 mm tall; patches named as the tutorial's.
    let mut m = rarefoam::mesh::generate::hex_box(
        [1, 1, 40],
        [-0.0092, -0.0092, 0.0].into(),
        [0.0092, 0.0092, 0.3].into(),
    );
    // xMin..yMax -> sides, zMin -> bottom, zMax -> top (renamed, same faces).
    let names = ["sides", "sides2", "sides3", "sides4", "bottom", "top"];
    for (p, n) in m.patches.iter_mut().zip(names) {
        p.name = n.into();
        p.patch_type = "wall".into();
    }
    let mesh = std::sync::Arc::new(rarefoam::mesh::track::TrackMesh::new(m).unwrap());
    // As shipped: ErgunWenYuDrag is refused, saying why.
    let e = read_config(dir.path(), &mesh).unwrap_err().to_string();
    assert!(
        e.contains("ErgunWenYuDrag")
            && e.contains("DSMC")
            && e.contains("kinematicCloudProperties:"),
        "{e}"
    );
    // Without the continuum drag, and with a regex for the four side patches, it reads.
    let text = text
        .replace(
            "ErgunWenYuDrag\n        {\n            alphac alpha.air;\n        }",
            "",
        )
        .replace("            sides\n", "            \"sides.*\"\n");
    std::fs::write(c.join("kinematicCloudProperties"), &text).unwrap();
    let cfg = read_config(dir.path(), &mesh).unwrap();
    assert_eq!(cfg.rho0, 2526.0);
    assert_eq!(cfg.injections.len(), 1);
    match &cfg.injections[0].kind {
        rarefoam::config::cloud::InjectionKind::Manual { positions, .. } => {
            assert!(positions.len() > 1000)
        }
        _ => panic!("manual"),
    }
    assert_eq!(cfg.injections[0].n_particle, 750.0);
    assert!(cfg.walls.iter().all(|w| w.is_some()));
}

#[test]
fn debian_foam_to_vtk_reads_the_cloud_and_the_cell_fields() {
    if !Path::new("/usr/bin/foamToVTK").exists() {
        if std::env::var_os("CI").is_some() {
            panic!("CI is set but Debian's foamToVTK is missing");
        }
        eprintln!("skipping: /usr/bin/foamToVTK is not installed");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let mut m = rarefoam::mesh::generate::hex_box(
        [3, 3, 3],
        [0.0, 0.0, 0.0].into(),
        [0.01, 0.01, 0.01].into(),
    );
    for p in &mut m.patches {
        p.patch_type = "wall".into();
    }
    m.write(
        &dir.path().join("constant/polyMesh"),
        &rarefoam::foam::mesh_io::WriteOptions::ascii(),
    )
    .unwrap();
    let mesh = std::sync::Arc::new(rarefoam::mesh::track::TrackMesh::new(m).unwrap());
    let body = format!(
        "injectionModels {{ fill {{ type regionFill; parcelBasisType fixed; nParticle 50; SOI 0; \
         U0 (0.3 0.1 0); numberDensity 2e9; region {{ type box; min (0 0 0); max (0.01 0.01 \
         0.01); }} sizeDistribution {{ type fixedValue; fixedValueDistribution {{ value 1e-4; }} \
         }} }} }} {}",
        rebound_all(0.9, 0.1)
    );
    write_constant(
        dir.path(),
        &[(
            "kinematicCloudProperties",
            &cloud_text("rho0 3100; T0 200; Cp0 2180;", &body),
        )],
    );
    let rt = control(dir.path(), 1e-3);
    // foamToVTK reads fvSchemes and fvSolution: the minimal ones.
    std::fs::write(
        dir.path().join("system/fvSchemes"),
        format!(
            "{HEADER}ddtSchemes {{ default Euler; }} gradSchemes {{ default Gauss linear; }} \
             divSchemes {{ default none; }} laplacianSchemes {{ default Gauss linear corrected; }} \
             interpolationSchemes {{ default linear; }} snGradSchemes {{ default corrected; }}\n"
        ),
    )
    .unwrap();
    std::fs::write(dir.path().join("system/fvSolution"), format!("{HEADER}\n")).unwrap();
    let mut c = cloud(dir.path(), &mesh);
    run(&mut c, 1, 3, 1e-3);
    let w = TimeWriter::begin(dir.path(), "0.003").unwrap();
    c.write(
        CouplingCells::default(),
        &WriteContext {
            writer: &w,
            options: Default::default(),
            run_time: &rt,
        },
    )
    .unwrap();
    w.commit().unwrap();
    let out = std::process::Command::new("foamToVTK")
        .args(["-time", "0.003", "-case"])
        .arg(dir.path())
        .env("WM_PROJECT_DIR", "/usr/share/openfoam")
        .output()
        .unwrap();
    let log =
        String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{log}");
    assert!(
        log.contains("alpha.kinematicCloud") && log.contains("U.kinematicCloud"),
        "{log}"
    );
    assert!(
        log.contains("Lagrangian") && log.contains("nParticle") && log.contains("origId"),
        "{log}"
    );
    // The parcel count in the VTK file is ours.
    let vtp = std::fs::read_dir(dir.path().join("VTK/lagrangian/kinematicCloud"))
        .unwrap()
        .filter_map(|e| e.ok())
        .find(|e| e.file_name().to_string_lossy().ends_with(".vtp"))
        .expect("vtp written");
    let text = std::fs::read_to_string(vtp.path()).unwrap_or_default();
    assert!(
        text.contains(&format!("NumberOfPoints='{}'", c.parcels.len()))
            || text.contains(&format!("NumberOfPoints=\"{}\"", c.parcels.len())),
        "parcel count {} not in the VTK file",
        c.parcels.len()
    );
}
