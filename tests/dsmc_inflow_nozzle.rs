//! NozzleInflow: per-face number flux and velocity distribution against the drifting Maxwellian,
//! profiles (radius tables, time-varying tables, field files), outflow-only FreeStream patches
//! and the input errors.
//!
//! Tolerances: see src/verification/dsmc/nozzle_inflow.rs. The count of entering molecules is
//! kept within 2 of its expectation by the remainder carried from step to step (so 2/E), the
//! sample means of the velocity components and of the rotational energy have standard errors
//! sd/sqrt(N) from the sample itself, and the tolerance is 4 of those (24 such comparisons: a
//! false alarm about once in 700 runs; the seed is fixed, so a run either passes or fails
//! reproducibly).
use rarefoam::dsmc::inflow::{self, InflowFaces};
use rarefoam::dsmc::models::KB;
use rarefoam::verification::case_files::header_unlocated as header;
use rarefoam::verification::dsmc::nozzle_inflow::{
    half_moments, nozzle_flux_run, FACES, M_AR, M_N2,
};
use std::fs;
use std::path::Path;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_rarefoam");

#[test]
fn nozzle_faces_inject_the_maxwellian_flux_of_their_own_state() {
    let d = tempfile::tempdir().unwrap();
    let t = nozzle_flux_run(&d.path().join("c"), 2.5e11, 1e-6, 400).unwrap();
    let mut worst = 0.0f64;
    for (k, &(_, _, tt, trot, u)) in FACES.iter().enumerate() {
        for (s, m) in [M_AR, M_N2].into_iter().enumerate() {
            let j = k * 2 + s;
            let (n, e) = (t.count[j], t.expected[j]);
            // The closed form the code uses (erf/exp) against the quadrature.
            let sigma = (KB * tt / m).sqrt();
            let (m1, _) = half_moments(u[0], sigma);
            let closed = inflow::number_flux(
                1.0,
                (2.0 * KB * tt / m).sqrt(),
                u[0] / (2.0f64.sqrt() * sigma),
            );
            assert!(
                (closed / m1 - 1.0).abs() < 1e-6,
                "closed form {closed} vs quadrature {m1}"
            );
            assert!(
                (n - e).abs() < 2.0,
                "face {k} species {s}: {n} molecules, expected {e}"
            );
            // Normal velocity: mean <c^2>/<c> of the flux-weighted distribution.
            let mean = t.sum_cn[j] / n;
            let sd = (t.sum_cn2[j] / n - mean * mean).sqrt();
            let z = (mean - t.expected_cn[j]) / (sd / n.sqrt());
            // Tangential: Maxwellian about the tangential drift, variance kT/m.
            let mut zt = [0.0; 2];
            let mut zv = [0.0; 2];
            for c in 0..2 {
                let mu = t.sum_ut[j][c] / n;
                let var = t.sum_ut2[j][c] / n - mu * mu;
                zt[c] = (mu - u[c + 1]) / (sigma / n.sqrt());
                // var of the sample variance of a normal: 2 sigma^4 / N.
                zv[c] = (var - sigma * sigma) / (sigma * sigma * (2.0 / n).sqrt());
            }
            // Rotational energy of N2 (2 dof): exponential with mean k T_rot.
            let zr = if s == 1 {
                let mean_e = t.sum_erot[j] / n;
                (mean_e - KB * trot) / (KB * trot / n.sqrt())
            } else {
                assert_eq!(t.sum_erot[j], 0.0);
                0.0
            };
            eprintln!(
                "face {k} species {s}: N {n} E {e:.1}; c_n {mean:.2} vs {:.2} (z {z:.2}); tangential z {zt:.2?}, var z {zv:.2?}; erot z {zr:.2}",
                t.expected_cn[j]
            );
            for x in [z, zt[0], zt[1], zv[0], zv[1], zr] {
                worst = worst.max(x.abs());
                assert!(
                    x.abs() < 4.0,
                    "face {k} species {s}: a deviation of {x} sigma"
                );
            }
        }
    }
    eprintln!("worst deviation {worst:.2} sigma");
}

/// A box 0.1 m with patches `nozzle` (x-min, 4 x 4 faces), `side` (x-max, patch), `walls`.
fn nozzle_case(dir: &Path, coeffs: &str) {
    fs::create_dir_all(dir.join("system")).unwrap();
    fs::create_dir_all(dir.join("constant")).unwrap();
    fs::create_dir_all(dir.join("0")).unwrap();
    fs::write(
        dir.join("system/blockMeshDict"),
        format!(
            "{}scale 0.1;\nvertices ( (0 0 0) (1 0 0) (1 1 0) (0 1 0) (0 0 1) (1 0 1) (1 1 1) (0 1 1) );\n\
             blocks ( hex (0 1 2 3 4 5 6 7) (2 4 4) simpleGrading (1 1 1) );\n\
             boundary ( nozzle {{ type patch; faces ( (0 4 7 3) ); }}\n side {{ type patch; faces ( (1 2 6 5) ); }}\n\
             walls {{ type wall; faces ( (0 1 5 4) (3 7 6 2) (0 3 2 1) (4 5 6 7) ); }} );\n",
            header("dictionary", "blockMeshDict")
        ),
    )
    .unwrap();
    fs::write(
        dir.join("system/controlDict"),
        format!(
            "{}application dsmcFoam;\nstartFrom latestTime;\nstartTime 0;\nstopAt endTime;\nendTime 2e-5;\ndeltaT 1e-6;\n\
             writeControl timeStep;\nwriteInterval 20;\npurgeWrite 0;\nwriteFormat ascii;\nwritePrecision 10;\n\
             writeCompression off;\ntimeFormat general;\ntimePrecision 6;\nrunTimeModifiable false;\n",
            header("dictionary", "controlDict")
        ),
    )
    .unwrap();
    fs::write(
        dir.join("constant/dsmcProperties"),
        format!(
            "{}nEquivalentParticles 1e12;\nWallInteractionModel MaxwellianThermal;\nBinaryCollisionModel none;\n{coeffs}\n\
             typeIdList (Ar);\nmoleculeProperties {{ Ar {{ mass 66.3e-27; diameter 4.17e-10; internalDegreesOfFreedom 0; omega 0.81; }} }}\n",
            header("dictionary", "dsmcProperties")
        ),
    )
    .unwrap();
    fs::write(
        dir.join("system/dsmcInitialiseDict"),
        format!(
            "{}numberDensities {{ Ar 0; }}\ntemperature 300;\nvelocity (0 0 0);\n",
            header("dictionary", "dsmcInitialiseDict")
        ),
    )
    .unwrap();
    fs::write(
        dir.join("0/boundaryT"),
        format!(
            "{}dimensions [0 0 0 1 0 0 0];\ninternalField uniform 0;\nboundaryField {{ nozzle {{ type fixedValue; value uniform 300; }} side {{ type fixedValue; value uniform 300; }} walls {{ type fixedValue; value uniform 300; }} }}\n",
            header("volScalarField", "boundaryT")
        ),
    )
    .unwrap();
    fs::write(
        dir.join("0/boundaryU"),
        format!(
            "{}dimensions [0 1 -1 0 0 0 0];\ninternalField uniform (0 0 0);\nboundaryField {{ nozzle {{ type fixedValue; value uniform (0 0 0); }} side {{ type fixedValue; value uniform (0 0 0); }} walls {{ type noSlip; }} }}\n",
            header("volVectorField", "boundaryU")
        ),
    )
    .unwrap();
}

fn run(dir: &Path, args: &[&str]) -> (bool, String) {
    let out = Command::new(BIN)
        .args(args)
        .arg("-case")
        .arg(dir)
        .output()
        .unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(!text.contains("panicked"), "{text}");
    (out.status.success(), text)
}

/// The resolved inflow of a case (mesh + dsmcProperties + 0/boundary*).
fn resolve(dir: &Path) -> Result<(InflowFaces, rarefoam::mesh::track::TrackMesh), String> {
    let (ok, t) = run(dir, &["blockMesh"]);
    assert!(ok, "{t}");
    let case = rarefoam::foam::case::Case::open(dir).unwrap();
    let mesh = rarefoam::scene::read_mesh(&case).unwrap();
    let props = rarefoam::config::gas::DsmcProperties::read_case(dir)
        .map_err(|e| e.to_string())?
        .unwrap();
    let b = rarefoam::dsmc::boundary::BoundaryData::read(&dir.join("0"), &mesh).unwrap();
    let b = b.with_inflow(&props, &mesh).map_err(|e| e.to_string())?;
    Ok((b.inflow, mesh))
}

const RADIAL: &str = "InflowBoundaryModel NozzleInflow;\nNozzleInflowCoeffs {\n  patch nozzle;\n  species (Ar);\n  temperatureModel equilibrium;\n  profile table;\n  coordinate radius;\n  origin (0 0 0);\n  axis (1 0 0);\n  table (\n    (0     2e20 300 (3000 0 0))\n    (0.1   1e20 500 (2000 100 0))\n    (0.15  5e19 800 (1000 200 50))\n  );\n}\n";

#[test]
fn a_radial_table_is_interpolated_at_the_face_centres_in_the_axial_radial_swirl_frame() {
    let d = tempfile::tempdir().unwrap();
    let c = d.path().join("c");
    nozzle_case(&c, RADIAL);
    let (inf, mesh) = resolve(&c).unwrap();
    assert_eq!(inf.faces.len(), 16);
    let rows = [
        (0.0, 2e20, 300.0, [3000.0, 0.0, 0.0]),
        (0.1, 1e20, 500.0, [2000.0, 100.0, 0.0]),
        (0.15, 5e19, 800.0, [1000.0, 200.0, 50.0]),
    ];
    for (k, &f) in inf.faces.iter().enumerate() {
        let fc = mesh.geom.face_centres[f as usize];
        let r = (fc.y * fc.y + fc.z * fc.z).sqrt();
        let i = if r < 0.1 { 0 } else { 1 };
        let w = (r - rows[i].0) / (rows[i + 1].0 - rows[i].0);
        let lin = |a: f64, b: f64| a + w * (b - a);
        let n = lin(rows[i].1, rows[i + 1].1);
        let t = lin(rows[i].2, rows[i + 1].2);
        let ua = lin(rows[i].3[0], rows[i + 1].3[0]);
        let ur = lin(rows[i].3[1], rows[i + 1].3[1]);
        let us = lin(rows[i].3[2], rows[i + 1].3[2]);
        let (ey, ez) = (fc.y / r, fc.z / r);
        // e_swirl = x cross e_r = (0, -ez, ey).
        let u = [ua, ur * ey - us * ez, ur * ez + us * ey];
        assert!(
            (inf.now.n[k] / n - 1.0).abs() < 1e-12,
            "face {k} r {r}: n {} vs {n}",
            inf.now.n[k]
        );
        assert!(
            (inf.now.t[k][0] / t - 1.0).abs() < 1e-12
                && inf.now.t[k][1] == inf.now.t[k][0]
                && inf.now.t[k][2] == inf.now.t[k][0]
        );
        for c in 0..3 {
            assert!(
                (inf.now.u[k][c] - u[c]).abs() < 1e-9,
                "face {k}: U {:?} vs {u:?}",
                inf.now.u[k]
            );
        }
    }
    // And the case runs: molecules enter through the nozzle only.
    let (ok, t) = run(&c, &["dsmcInitialise"]);
    assert!(ok, "{t}");
    let (ok, t) = run(&c, &["run"]);
    assert!(ok, "{t}");
    assert!(t.contains("NozzleInflow on patch nozzle (16 faces"), "{t}");
    let typ = fs::read_to_string(c.join("2e-05/lagrangian/dsmc/typeId")).unwrap();
    assert!(typ.len() > 100, "no particles entered:\n{typ}");
}

#[test]
fn a_time_varying_profile_is_linear_in_time_and_clamped_or_refused_outside() {
    let d = tempfile::tempdir().unwrap();
    let c = d.path().join("c");
    let tv = |oob: &str| {
        format!(
            "InflowBoundaryModel NozzleInflow;\nNozzleInflowCoeffs {{\n  patch nozzle;\n  species (Ar);\n  temperatureModel nonEquilibrium;\n  profile table;\n  coordinate radius;\n  origin (0 0 0);\n  axis (1 0 0);\n  times (1e-6 5e-6);\n  outOfBounds {oob};\n  files (\"constant/p0\" \"constant/p1\");\n}}\n"
        )
    };
    nozzle_case(&c, &tv("clamp"));
    fs::write(
        c.join("constant/p0"),
        "# r n T Trot Tvib Ua Ur Us\n0 1e20 300 300 300 1000 0 0\n0.2 1e20 300 300 300 1000 0 0\n",
    )
    .unwrap();
    fs::write(
        c.join("constant/p1"),
        "0, 3e20, 600, 500, 400, 3000, 0, 0\n0.2, 3e20, 600, 500, 400, 3000, 0, 0 // comment\n",
    )
    .unwrap();
    let (mut inf, _) = resolve(&c).unwrap();
    // Middle of the step [2e-6, 3e-6]: t = 2.5e-6, w = 1.5/4.
    inf.update(2e-6, 1e-6).unwrap();
    let w = 1.5 / 4.0;
    assert!((inf.now.n[0] / (1e20 + w * 2e20) - 1.0).abs() < 1e-12);
    assert!((inf.now.t[0][0] - (300.0 + w * 300.0)).abs() < 1e-9);
    assert!((inf.now.t[0][1] - (300.0 + w * 200.0)).abs() < 1e-9);
    assert!((inf.now.t[0][2] - (300.0 + w * 100.0)).abs() < 1e-9);
    assert!((inf.now.u[0].x - (1000.0 + w * 2000.0)).abs() < 1e-9);
    inf.update(0.0, 1e-6).unwrap();
    assert_eq!(inf.now, inf.profiles[0]);
    inf.update(1e-3, 1e-6).unwrap();
    assert_eq!(inf.now, inf.profiles[1]);
    nozzle_case(&c, &tv("error"));
    let (mut inf, _) = resolve(&c).unwrap();
    inf.update(2e-6, 1e-6).unwrap();
    let e = inf.update(0.0, 1e-6).unwrap_err().to_string();
    assert!(
        e.contains("outOfBounds") && e.contains("dsmcProperties"),
        "{e}"
    );
}

#[test]
fn a_field_profile_reads_the_patch_values_of_a_time_directory() {
    let d = tempfile::tempdir().unwrap();
    let c = d.path().join("c");
    nozzle_case(
        &c,
        "InflowBoundaryModel NozzleInflow;\nNozzleInflowCoeffs {\n  patch nozzle;\n  species (Ar);\n  temperatureModel equilibrium;\n  profile field;\n  time 0;\n  numberDensityFields { Ar nozzleN; }\n  temperatureField nozzleT;\n  velocityField nozzleU;\n}\n",
    );
    let n: Vec<String> = (0..16)
        .map(|i| format!("{:e}", 1e20 * (1.0 + i as f64)))
        .collect();
    fs::write(
        c.join("0/nozzleN"),
        format!(
            "{}dimensions [0 -3 0 0 0 0 0];\ninternalField uniform 0;\nboundaryField {{ nozzle {{ type fixedValue; value nonuniform List<scalar> 16({}); }} \".*\" {{ type zeroGradient; }} }}\n",
            header("volScalarField", "nozzleN"),
            n.join(" ")
        ),
    )
    .unwrap();
    fs::write(
        c.join("0/nozzleT"),
        format!("{}dimensions [0 0 0 1 0 0 0];\ninternalField uniform 0;\nboundaryField {{ nozzle {{ type fixedValue; value uniform 400; }} }}\n", header("volScalarField", "nozzleT")),
    )
    .unwrap();
    let u: Vec<String> = (0..16).map(|i| format!("({} 0 0)", 100 * i)).collect();
    fs::write(
        c.join("0/nozzleU"),
        format!(
            "{}dimensions [0 1 -1 0 0 0 0];\ninternalField uniform (0 0 0);\nboundaryField {{ nozzle {{ type fixedValue; value nonuniform List<vector> 16({}); }} }}\n",
            header("volVectorField", "nozzleU"),
            u.join(" ")
        ),
    )
    .unwrap();
    let (inf, _) = resolve(&c).unwrap();
    for k in 0..16 {
        assert_eq!(inf.now.n[k], 1e20 * (1.0 + k as f64));
        assert_eq!(inf.now.t[k], [400.0; 3]);
        assert_eq!(inf.now.u[k].x, 100.0 * k as f64);
    }
    // A list of the wrong length names the file, the patch and the counts.
    fs::write(
        c.join("0/nozzleT"),
        format!("{}dimensions [0 0 0 1 0 0 0];\ninternalField uniform 0;\nboundaryField {{ nozzle {{ type fixedValue; value nonuniform List<scalar> 3(300 300 300); }} }}\n", header("volScalarField", "nozzleT")),
    )
    .unwrap();
    let e = resolve(&c).unwrap_err();
    assert!(
        e.contains("0/nozzleT") && e.contains("3 values for the 16 faces"),
        "{e}"
    );
    // A zero number density on a face.
    let mut n0 = n.clone();
    n0[5] = "0".into();
    fs::write(
        c.join("0/nozzleN"),
        format!(
            "{}dimensions [0 -3 0 0 0 0 0];\ninternalField uniform 0;\nboundaryField {{ nozzle {{ type fixedValue; value nonuniform List<scalar> 16({}); }} }}\n",
            header("volScalarField", "nozzleN"),
            n0.join(" ")
        ),
    )
    .unwrap();
    let e = resolve(&c).unwrap_err();
    assert!(
        e.contains("0/nozzleN") && e.contains("face 5") && e.contains("zero number density"),
        "{e}"
    );
}

#[test]
fn free_stream_patches_selects_the_inflow_patches_and_the_others_are_outflow_only() {
    let d = tempfile::tempdir().unwrap();
    let c = d.path().join("c");
    // Default (dsmcFoam): every `patch` patch injects.
    nozzle_case(
        &c,
        "InflowBoundaryModel FreeStream;\nFreeStreamCoeffs { numberDensities { Ar 1e20; } }\n",
    );
    let (inf, mesh) = resolve(&c).unwrap();
    let patch_of = |f: u32| {
        mesh.mesh
            .patches
            .iter()
            .find(|p| (p.start_face..p.start_face + p.n_faces).contains(&(f as usize)))
            .unwrap()
            .name
            .clone()
    };
    let mut names: Vec<String> = inf.faces.iter().map(|&f| patch_of(f)).collect();
    names.dedup();
    assert_eq!(names, ["nozzle", "side"]);
    // `patches (nozzle)`: only the nozzle injects.
    nozzle_case(&c, "InflowBoundaryModel FreeStream;\nFreeStreamCoeffs { numberDensities { Ar 1e20; } patches (nozzle); }\n");
    let (inf, _) = resolve(&c).unwrap();
    assert_eq!(inf.faces.len(), 16);
    assert!(inf.faces.iter().all(|&f| patch_of(f) == "nozzle"));
    // And a run: every molecule is from the nozzle side and travels +x (nothing enters at
    // x-max, the `side` patch, which only removes molecules).
    let (ok, t) = run(&c, &["dsmcInitialise"]);
    assert!(ok, "{t}");
    let (ok, t) = run(&c, &["run"]);
    assert!(ok, "{t}");
    let u = fs::read_to_string(c.join("2e-05/lagrangian/dsmc/U")).unwrap();
    let n_neg = u.lines().filter(|l| l.starts_with("(-")).count();
    let n_all = u.lines().filter(|l| l.starts_with('(')).count();
    // Walls are diffuse, so a few come back after hitting a side wall; none comes from x-max
    // (a molecule entering there would move -x at once: in 20 steps the count would be ~ half).
    assert!(n_all > 1000, "{n_all}");
    assert!(
        (n_neg as f64) < 0.25 * n_all as f64,
        "{n_neg} of {n_all} move -x"
    );
    // A patch that does not exist, or is not a `patch`.
    nozzle_case(&c, "InflowBoundaryModel FreeStream;\nFreeStreamCoeffs { numberDensities { Ar 1e20; } patches (inlet); }\n");
    let e = resolve(&c).unwrap_err();
    assert!(
        e.contains("dsmcProperties")
            && e.contains("'inlet'")
            && e.contains("nozzle (patch), side (patch), walls (wall)"),
        "{e}"
    );
    nozzle_case(&c, "InflowBoundaryModel FreeStream;\nFreeStreamCoeffs { numberDensities { Ar 1e20; } patches (walls); }\n");
    let e = resolve(&c).unwrap_err();
    assert!(e.contains("of type wall"), "{e}");
}

/// `rarefoam check` on a nozzle case with `coeffs`: the error text (it must fail).
fn check_fails(coeffs: &str, files: &[(&str, &str)]) -> String {
    let d = tempfile::tempdir().unwrap();
    let c = d.path().join("c");
    nozzle_case(&c, coeffs);
    for (f, t) in files {
        fs::write(c.join(f), t).unwrap();
    }
    let (ok, t) = run(&c, &["blockMesh"]);
    assert!(ok, "{t}");
    let (ok, t) = run(&c, &["check"]);
    assert!(!ok, "check should fail:\n{t}");
    t
}

fn table_coeffs(coord: &str, rows: &str) -> String {
    let axis = if coord == "radius" {
        "origin (0 0 0); axis (1 0 0);"
    } else {
        ""
    };
    format!("InflowBoundaryModel NozzleInflow;\nNozzleInflowCoeffs {{\n  patch nozzle;\n  species (Ar);\n  temperatureModel equilibrium;\n  profile table;\n  coordinate {coord}; {axis}\n  table (\n{rows}\n  );\n}}\n")
}

#[test]
fn bad_nozzle_input_names_the_file_line_and_key() {
    // A patch that does not exist: the patches are listed.
    let e = check_fails(&RADIAL.replace("patch nozzle;", "patch nozzleExit;"), &[]);
    assert!(
        e.contains("dsmcProperties:")
            && e.contains("'nozzleExit'")
            && e.contains("nozzle (patch), side (patch), walls (wall)"),
        "{e}"
    );
    // Rows not monotone (line 13 of the file: the third row).
    let e = check_fails(
        &table_coeffs(
            "radius",
            "    (0 1e20 300 (1 0 0))\n    (0.2 1e20 300 (1 0 0))\n    (0.1 1e20 300 (1 0 0))",
        ),
        &[],
    );
    assert!(
        e.contains("dsmcProperties:21") && e.contains("increase strictly"),
        "{e}"
    );
    // Negative n, zero n, negative T.
    let e = check_fails(
        &table_coeffs(
            "radius",
            "    (0 -1e20 300 (1 0 0))\n    (0.2 1e20 300 (1 0 0))",
        ),
        &[],
    );
    assert!(
        e.contains("dsmcProperties:19") && e.contains("negative"),
        "{e}"
    );
    let e = check_fails(
        &table_coeffs(
            "radius",
            "    (0 1e20 300 (1 0 0))\n    (0.2 0 300 (1 0 0))",
        ),
        &[],
    );
    assert!(
        e.contains("dsmcProperties:20") && e.contains("zero number density"),
        "{e}"
    );
    let e = check_fails(
        &table_coeffs(
            "radius",
            "    (0 1e20 -300 (1 0 0))\n    (0.2 1e20 300 (1 0 0))",
        ),
        &[],
    );
    assert!(
        e.contains("dsmcProperties:19") && e.contains("temperature must be positive"),
        "{e}"
    );
    // A row of the wrong width shows the layout.
    let e = check_fails(&table_coeffs("radius", "    (0 1e20 300 (1 0))"), &[]);
    assert!(e.contains("x n_Ar T Uaxial Uradial Uswirl"), "{e}");
    // A table that does not reach the outer faces.
    let e = check_fails(
        &table_coeffs(
            "radius",
            "    (0 1e20 300 (1 0 0))\n    (0.05 1e20 300 (1 0 0))",
        ),
        &[],
    );
    assert!(e.contains("outside the table's radii"), "{e}");
    // faceIndex: one row per face.
    let e = check_fails(
        &table_coeffs(
            "faceIndex",
            "    (0 1e20 300 (1 0 0))\n    (1 1e20 300 (1 0 0))",
        ),
        &[],
    );
    assert!(
        e.contains("2 rows for the 16 faces of patch 'nozzle'"),
        "{e}"
    );
    // A profile file: errors name the file and its line.
    let coeffs = RADIAL.replace("table (\n    (0     2e20 300 (3000 0 0))\n    (0.1   1e20 500 (2000 100 0))\n    (0.15  5e19 800 (1000 200 50))\n  );", "file \"constant/profile.dat\";");
    let e = check_fails(
        &coeffs,
        &[(
            "constant/profile.dat",
            "# r n T U\n0 1e20 300 1 0 0\n\n0.2 1e20 0 1 0 0\n",
        )],
    );
    assert!(
        e.contains("profile.dat:4") && e.contains("temperature must be positive"),
        "{e}"
    );
    let e = check_fails(&coeffs, &[("constant/profile.dat", "0 1e20 300 1 0 x\n")]);
    assert!(
        e.contains("profile.dat:1:") && e.contains("'x' is not a number"),
        "{e}"
    );
    let e = check_fails(&coeffs, &[]);
    assert!(e.contains("cannot read the profile file"), "{e}");
    // Unknown choices list the valid ones.
    let e = check_fails(
        &RADIAL.replace("coordinate radius;", "coordinate polar;"),
        &[],
    );
    assert!(e.contains("radius") && e.contains("faceIndex"), "{e}");
    // Species not in typeIdList.
    let e = check_fails(&RADIAL.replace("species (Ar);", "species (H2O);"), &[]);
    assert!(e.contains("'H2O' is not in typeIdList (Ar)"), "{e}");
    // The nozzle must be a `patch`.
    let e = check_fails(&RADIAL.replace("patch nozzle;", "patch walls;"), &[]);
    assert!(e.contains("of type wall"), "{e}");
}

#[test]
fn axisymmetric_nozzle_faces_inject_through_their_surface_of_revolution() {
    // A 2-D axisymmetric mesh (x axis, y radius, one cell thick in z), radial weighting 1 + 10 r/R:
    // face k of the nozzle (x = 0, y in [y0, y1]) stands for the annulus pi (y1^2 - y0^2), and a
    // simulator in its owner cell for w = 1 + 10 r_cell / R molecules per nEquivalentParticles.
    let d = tempfile::tempdir().unwrap();
    let c = d.path().join("c");
    fs::create_dir_all(c.join("system")).unwrap();
    fs::create_dir_all(c.join("constant")).unwrap();
    fs::create_dir_all(c.join("0")).unwrap();
    fs::write(
        c.join("system/blockMeshDict"),
        format!(
            "{}scale 0.01;\nvertices ( (0 0 -0.05) (2 0 -0.05) (2 2 -0.05) (0 2 -0.05) (0 0 0.05) (2 0 0.05) (2 2 0.05) (0 2 0.05) );\n\
             blocks ( hex (0 1 2 3 4 5 6 7) (2 4 1) simpleGrading (1 1 1) );\n\
             boundary ( nozzle {{ type patch; faces ( (0 4 7 3) ); }}\n outer {{ type patch; faces ( (1 2 6 5) (3 7 6 2) ); }}\n\
             axis {{ type symmetryPlane; faces ( (0 1 5 4) ); }}\n frontAndBack {{ type empty; faces ( (0 3 2 1) (4 5 6 7) ); }} );\n",
            header("dictionary", "blockMeshDict")
        ),
    )
    .unwrap();
    fs::write(
        c.join("constant/axisymmetricProperties"),
        format!(
            "{}radialExtent 0.02;\nmaxRadialWeightingFactor 10;\n",
            header("dictionary", "axisymmetricProperties")
        ),
    )
    .unwrap();
    nozzle_case(&c.join("tmp"), "");
    for f in ["system/controlDict", "system/dsmcInitialiseDict"] {
        fs::copy(c.join("tmp").join(f), c.join(f)).unwrap();
    }
    let props = fs::read_to_string(c.join("tmp/constant/dsmcProperties")).unwrap().replace(
        "BinaryCollisionModel none;\n",
        "BinaryCollisionModel none;\nInflowBoundaryModel NozzleInflow;\nNozzleInflowCoeffs { patch nozzle; species (Ar); temperatureModel equilibrium; profile table; coordinate radius; origin (0 0 0); axis (1 0 0); table ( (0 1e20 300 (1000 0 0)) (0.02 1e20 300 (1000 0 0)) ); }\n",
    );
    fs::write(c.join("constant/dsmcProperties"), props).unwrap();
    fs::write(
        c.join("0/boundaryT"),
        format!("{}dimensions [0 0 0 1 0 0 0];\ninternalField uniform 0;\nboundaryField {{ nozzle {{ type fixedValue; value uniform 300; }} outer {{ type fixedValue; value uniform 300; }} axis {{ type symmetryPlane; }} frontAndBack {{ type empty; }} }}\n", header("volScalarField", "boundaryT")),
    )
    .unwrap();
    fs::write(
        c.join("0/boundaryU"),
        format!("{}dimensions [0 1 -1 0 0 0 0];\ninternalField uniform (0 0 0);\nboundaryField {{ nozzle {{ type fixedValue; value uniform (0 0 0); }} outer {{ type fixedValue; value uniform (0 0 0); }} axis {{ type symmetryPlane; }} frontAndBack {{ type empty; }} }}\n", header("volVectorField", "boundaryU")),
    )
    .unwrap();
    fs::remove_dir_all(c.join("tmp")).unwrap();
    let (mut inf, mesh) = resolve(&c).unwrap();
    assert!(mesh.axi.is_some());
    assert_eq!(inf.faces.len(), 4);
    let (n_eq, dt, steps) = (1e11, 1e-6, 2000u64);
    let ns = 1;
    let mut acc = vec![0.0; inf.faces.len() * ns];
    let species = rarefoam::config::gas::DsmcProperties::read_case(&c)
        .unwrap()
        .unwrap()
        .species;
    let mut out = rarefoam::dsmc::particles::Particles::new(species.vib_stride);
    let mut frac = Vec::new();
    let nf = inf.faces.len();
    let (mut count, mut sum_y, mut sum_y2) = (vec![0.0; nf], vec![0.0; nf], vec![0.0; nf]);
    for step in 1..=steps {
        out.clear();
        frac.clear();
        let ctx = rarefoam::scene::StepContext {
            seed: 9,
            step,
            time: (step - 1) as f64 * dt,
            dt,
        };
        let gas = inflow::InflowGas {
            mesh: &mesh,
            species: &species,
            n_equivalent: n_eq,
        };
        let mut entering = inflow::Entering {
            particles: &mut out,
            fraction: &mut frac,
            limit: usize::MAX,
        };
        inflow::inject(&gas, &mut inf, &mut acc, &ctx, &mut entering).unwrap();
        for i in 0..out.len() {
            let k = inf
                .faces
                .iter()
                .position(|&f| f == out.tet[i].face)
                .unwrap();
            count[k] += 1.0;
            sum_y[k] += out.position[i].y;
            sum_y2[k] += out.position[i].y * out.position[i].y;
        }
    }
    let m: f64 = 66.3e-27;
    let sigma = (KB * 300.0 / m).sqrt();
    let (m1, _) = half_moments(1000.0, sigma);
    for (k, &f) in inf.faces.iter().enumerate() {
        let f = f as usize;
        let (mut y0, mut y1) = (f64::INFINITY, 0.0f64);
        for &p in mesh.mesh.faces.get(f) {
            y0 = y0.min(mesh.mesh.points[p as usize].y);
            y1 = y1.max(mesh.mesh.points[p as usize].y);
        }
        let owner = mesh.mesh.owner[f] as usize;
        let w = 1.0 + 10.0 * mesh.geom.cell_centres[owner].y / 0.02;
        let annulus = std::f64::consts::PI * (y1 * y1 - y0 * y0);
        let e = 1e20 * m1 * annulus * dt * steps as f64 / (n_eq * w);
        let n = count[k];
        assert!(
            (n - e).abs() < 2.0,
            "face {k}: {n} molecules, expected {e} (annulus {annulus:e}, w {w})"
        );
        // Entry radius: density ~ y on [y0, y1].
        let mean_y = 2.0 / 3.0 * (y1.powi(3) - y0.powi(3)) / (y1 * y1 - y0 * y0);
        let my = sum_y[k] / n;
        let sd = (sum_y2[k] / n - my * my).sqrt();
        let z = (my - mean_y) / (sd / n.sqrt());
        eprintln!(
            "face {k}: N {n} E {e:.1}; mean entry radius {my:.6e} vs {mean_y:.6e} (z {z:.2})"
        );
        assert!(z.abs() < 4.0, "face {k}: entry radius z {z}");
    }
}

#[test]
fn the_nozzle_slot_tutorial_starts_and_its_exit_cells_carry_the_table() {
    // tutorials/dsmc/nozzleSlot for 60 steps (the jet front is 9 mm from the exit): the exit
    // cells' density is the table's within the statistics of one window.
    let d = tempfile::tempdir().unwrap();
    let c = d.path().join("nozzleSlot");
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("tutorials/dsmc/nozzleSlot");
    fs::create_dir_all(c.join("0")).unwrap();
    for sub in ["system", "constant", "0"] {
        fs::create_dir_all(c.join(sub)).unwrap();
        for e in fs::read_dir(src.join(sub)).unwrap() {
            let e = e.unwrap();
            if e.file_type().unwrap().is_file() {
                fs::copy(e.path(), c.join(sub).join(e.file_name())).unwrap();
            }
        }
    }
    let cd = fs::read_to_string(c.join("system/controlDict")).unwrap();
    let cd = cd
        .replace("endTime         1e-4;", "endTime         3e-6;")
        .replace("writeInterval   2e-5;", "writeInterval   3e-6;")
        .replace("restartTime     8e-5;", "restartTime     1.5e-6;")
        .replace("writeFormat     binary;", "writeFormat     ascii;");
    fs::write(c.join("system/controlDict"), cd).unwrap();
    for args in [
        &["blockMesh"][..],
        &["check"],
        &["dsmcInitialise"],
        &["run"],
    ] {
        let (ok, t) = run(&c, args);
        assert!(ok, "{args:?}: {t}");
        if args[0] == "check" {
            assert!(
                t.contains("NozzleInflow on patch nozzle (16 faces, 1 profile time(s))"),
                "{t}"
            );
        }
    }
    let t = fs::read_to_string(c.join("3e-06/rhoNMean")).unwrap();
    let i = t.find("internalField").unwrap();
    let body = &t[i..];
    let open = body.find("(\n").unwrap();
    let vals: Vec<f64> = body[open + 2..]
        .lines()
        .take(2400)
        .map(|l| l.trim().parse().unwrap())
        .collect();
    // Cells of block A are numbered x fastest (40 per row); the exit column is i = 39, rows
    // j = 0..8 (r < 4.5 mm, where the table says 2e21 within 0.5 %).
    let exit: Vec<f64> = (0..9).map(|j| vals[j * 40 + 39]).collect();
    let mean = exit.iter().sum::<f64>() / exit.len() as f64;
    // In vacuum the exit cells hold only molecules that entered: at the exit's s = U/c_mp = 7.4
    // practically every molecule of the drifting Maxwellian moves inwards (erfc(7.4) ~ 1e-25),
    // so their density is the table's n. Statistics: N = 25 simulators per cell, 9 cells; a
    // molecule crosses a 0.5 mm cell in 3.3 steps, so the 30 averaged steps hold about 9
    // independent fillings: sigma = 1/sqrt(9 x 9 x N) (Poisson, an upper bound: the inflow count
    // itself is kept within 1 of its expectation); the tolerance is 4 sigma (8.9 %).
    let per_cell: f64 = 2e21 * 0.5e-3 * 0.5e-3 * 0.5e-3 / 1e10;
    let tol = 4.0 / (81.0 * per_cell).sqrt();
    eprintln!(
        "exit density {mean:e}: {:.2} % off, tolerance {:.2} % ({per_cell:.0} per cell)",
        (mean / 2e21 - 1.0) * 100.0,
        tol * 100.0
    );
    assert!(
        (mean / 2e21 - 1.0).abs() < tol,
        "exit density {mean:e} ({exit:?})"
    );
}

#[test]
fn a_time_varying_nozzle_restarts_bit_exactly_and_does_not_depend_on_the_threads() {
    // 20 steps in one run (2 threads) = 10 steps + restart + 10 steps (1 thread), byte for byte:
    // the remainders are in uniform/dsmcState and the profile time comes from the step's time.
    let d = tempfile::tempdir().unwrap();
    let coeffs = "InflowBoundaryModel NozzleInflow;\nNozzleInflowCoeffs {\n  patch nozzle;\n  species (Ar);\n  temperatureModel equilibrium;\n  profile table;\n  coordinate radius;\n  origin (0 0 0);\n  axis (1 0 0);\n  times (0 1.5e-5);\n  outOfBounds clamp;\n  tables ( ( (0 1e20 300 (800 0 0)) (0.2 1e20 300 (800 0 0)) ) ( (0 3e20 600 (1500 50 0)) (0.2 2e20 500 (1000 50 0)) ) );\n}\n";
    let (a, b) = (d.path().join("a"), d.path().join("b"));
    for c in [&a, &b] {
        nozzle_case(c, coeffs);
        for args in [&["blockMesh"][..], &["dsmcInitialise"]] {
            let (ok, t) = run(c, args);
            assert!(ok, "{t}");
        }
    }
    let (ok, t) = run(&a, &["run", "--threads", "2"]);
    assert!(ok, "{t}");
    let cd = fs::read_to_string(b.join("system/controlDict")).unwrap();
    fs::write(
        b.join("system/controlDict"),
        cd.replace("endTime 2e-5;", "endTime 1e-5;")
            .replace("writeInterval 20;", "writeInterval 10;"),
    )
    .unwrap();
    let (ok, t) = run(&b, &["run", "--threads", "1"]);
    assert!(ok, "{t}");
    fs::write(
        b.join("system/controlDict"),
        cd.replace("writeInterval 20;", "writeInterval 10;"),
    )
    .unwrap();
    let (ok, t) = run(&b, &["run", "--threads", "1"]);
    assert!(ok, "{t}");
    for f in [
        "uniform/dsmcState",
        "lagrangian/dsmc/positions",
        "lagrangian/dsmc/U",
        "rhoN",
    ] {
        let x = fs::read(a.join("2e-05").join(f)).unwrap();
        let y = fs::read(b.join("2e-05").join(f)).unwrap();
        assert!(x == y, "{f} differs");
    }
    let u = fs::read_to_string(a.join("2e-05/lagrangian/dsmc/U")).unwrap();
    assert!(
        u.lines().filter(|l| l.starts_with('(')).count() > 1000,
        "too few particles entered"
    );
}
