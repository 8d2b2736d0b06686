//! The function objects `probes` and `wallLoads` (src/function_objects/), end to end through
//! `rarefoam run`:
//! - a gas at rest at 300 K in a closed box of diffuse 300 K walls pushes on the x-min wall with
//!   the kinetic-theory pressure force `-n k T A` (x), and gives it no net heat;
//! - grains bouncing elastically on the floor under gravity: the impulse they gave the floor over
//!   the run is `M g T - P(T)` exactly (the momentum balance of the cloud, P from the written
//!   velocities);
//! - a probe row at a write time repeats the value the written field has in the probe's cell;
//! - bad input (an unknown field, a point outside the mesh, an unknown patch) is a located error.
#[path = "common/dsmc.rs"]
mod dsmc_common;
use dsmc_common::{header, rarefoam, rarefoam_fails};
use std::fs;
use std::path::Path;

const KB: f64 = 1.380649e-23;
const L: f64 = 0.1;
const N_CELLS: usize = 4;

/// A cube of side L, N_CELLS per side, with the x-min face its own wall patch `floor` and the
/// other five the patch `walls`.
fn write_mesh_and_control(dir: &Path, end: f64, dt: f64, functions: &str, extra: &str) {
    fs::create_dir_all(dir.join("system")).unwrap();
    fs::create_dir_all(dir.join("constant")).unwrap();
    let n = N_CELLS;
    fs::write(
        dir.join("system/blockMeshDict"),
        format!(
            "{}scale 1;\nvertices ( (0 0 0) ({L} 0 0) ({L} {L} 0) (0 {L} 0) (0 0 {L}) ({L} 0 {L}) ({L} {L} {L}) (0 {L} {L}) );\n\
             blocks ( hex (0 1 2 3 4 5 6 7) ({n} {n} {n}) simpleGrading (1 1 1) );\n\
             boundary (\n  floor {{ type wall; faces ( (0 4 7 3) ); }}\n  walls {{ type wall; faces ( (1 2 6 5) (0 1 5 4) (3 7 6 2) (0 3 2 1) (4 5 6 7) ); }}\n);\n",
            header("dictionary", "system", "blockMeshDict")
        ),
    )
    .unwrap();
    fs::write(
        dir.join("system/controlDict"),
        format!(
            "{}application dsmcFoam;\nstartFrom latestTime;\nstartTime 0;\nstopAt endTime;\nendTime {end};\ndeltaT {dt};\n\
             writeControl runTime;\nwriteInterval {end};\npurgeWrite 0;\nwriteFormat ascii;\nwritePrecision 10;\n\
             writeCompression off;\ntimeFormat general;\ntimePrecision 6;\nrunTimeModifiable false;\n{extra}\n\
             functions\n{{\n{functions}\n}}\n",
            header("dictionary", "system", "controlDict"),
        ),
    )
    .unwrap();
}

/// Argon at rest, n = 1e20 m^-3, 300 K, 1e5 simulators, diffuse walls at 300 K.
fn write_gas(dir: &Path) {
    fs::write(
        dir.join("constant/dsmcProperties"),
        format!(
            "{}nEquivalentParticles 1e12;\nWallInteractionModel MaxwellianThermal;\n\
             BinaryCollisionModel VariableHardSphere;\nVariableHardSphereCoeffs {{ Tref 273; }}\n\
             InflowBoundaryModel none;\ntypeIdList (Ar);\n\
             moleculeProperties {{ Ar {{ mass 66.3e-27; diameter 4.17e-10; internalDegreesOfFreedom 0; omega 0.81; }} }}\n",
            header("dictionary", "constant", "dsmcProperties")
        ),
    )
    .unwrap();
    fs::write(
        dir.join("system/dsmcInitialiseDict"),
        format!(
            "{}numberDensities {{ Ar 1e20; }}\ntemperature 300;\nvelocity (0 0 0);\n",
            header("dictionary", "system", "dsmcInitialiseDict")
        ),
    )
    .unwrap();
    fs::create_dir_all(dir.join("0")).unwrap();
    for (name, class, dims, value, wall) in [
        (
            "boundaryT",
            "volScalarField",
            "[0 0 0 1 0 0 0]",
            "0",
            "type fixedValue; value uniform 300;",
        ),
        (
            "boundaryU",
            "volVectorField",
            "[0 1 -1 0 0 0 0]",
            "(0 0 0)",
            "type noSlip;",
        ),
    ] {
        fs::write(
            dir.join("0").join(name),
            format!(
                "{}dimensions {dims};\ninternalField uniform {value};\nboundaryField {{\n  floor {{ {wall} }}\n  walls {{ {wall} }}\n}}\n",
                header(class, "0", name)
            ),
        )
        .unwrap();
    }
}

/// The rows of a function-object file: the time and the numbers of each row (parentheses
/// dropped).
fn rows(path: &Path) -> Vec<Vec<f64>> {
    let text = fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| {
            l.replace(['(', ')'], " ")
                .split_whitespace()
                .map(|w| {
                    w.parse()
                        .unwrap_or_else(|_| panic!("{}: `{l}`", path.display()))
                })
                .collect()
        })
        .collect()
}

fn mean_se(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let v = x.iter().map(|a| (a - m) * (a - m)).sum::<f64>() / (n - 1.0);
    (m, (v / n).sqrt())
}

/// The token of cell `c` in an ascii volScalarField's internalField.
fn field_token(path: &Path, c: usize) -> String {
    let text = fs::read_to_string(path).unwrap();
    let body = text.split("internalField").nth(1).unwrap();
    let list = body.split_once('(').unwrap().1;
    list.split_whitespace().nth(c).unwrap().to_string()
}

#[test]
fn gas_pressure_force_on_a_wall_and_probes_repeat_the_written_fields() {
    let d = tempfile::tempdir().unwrap();
    let c = d.path();
    let (dt, steps) = (2e-6, 200);
    // The probe point lies in cell (1, 2, 3) of the 4^3 lattice: index 1 + 4 (2 + 4 3) = 57.
    let h = L / N_CELLS as f64;
    let (px, py, pz) = (1.5 * h, 2.5 * h, 3.5 * h);
    write_mesh_and_control(
        c,
        dt * steps as f64,
        dt,
        &format!(
            "loads {{ type wallLoads; patches (floor); }}\n\
             probe {{ type probes; writeControl writeTime; fields (rhoNMean UMean translationalT p rhoN); \
             probeLocations (({px} {py} {pz})); }}\n"
        ),
        "",
    );
    write_gas(c);
    rarefoam(c, &["blockMesh"]);
    rarefoam(c, &["dsmcInitialise"]);
    let log = rarefoam(c, &["run", "--threads", "2"]);
    assert!(
        log.contains("function object loads: force and power"),
        "{log}"
    );

    // Every step's row: the floor's gas force (x y z) and grains (x y z); power gas, grains.
    let dir = c.join("postProcessing/loads/0");
    let force = rows(&dir.join("force.dat"));
    let power = rows(&dir.join("power.dat"));
    assert_eq!(force.len(), steps, "one row per step");
    assert!(force
        .iter()
        .all(|r| r.len() == 7 && r[4..].iter().all(|&g| g == 0.0)));
    let fx: Vec<f64> = force.iter().map(|r| r[1]).collect();
    let (f, se) = mean_se(&fx);
    // The closed box keeps n = 1e20 exactly and the walls keep T at 300 K: p A = n k T L^2,
    // pushing the x-min wall towards -x. Tolerance: 4 standard errors of the per-step rows
    // (hits of different molecules in each step: independent), about 1 % here.
    let expected = -1e20 * KB * 300.0 * L * L;
    assert!(
        (f - expected).abs() < 4.0 * se,
        "floor force {f:.5e} N vs -n k T A = {expected:.5e} N (standard error {se:.2e})"
    );
    assert!(se < 0.02 * expected.abs(), "too noisy to test: {se:e}");
    // The tangential components and the net heat vanish at equilibrium (4 standard errors).
    for k in [2, 3] {
        let (m, s) = mean_se(&force.iter().map(|r| r[k]).collect::<Vec<_>>());
        assert!(m.abs() < 4.0 * s, "tangential force {k}: {m:e} +- {s:e}");
    }
    let (q, sq) = mean_se(&power.iter().map(|r| r[1]).collect::<Vec<_>>());
    assert!(
        q.abs() < 4.0 * sq,
        "net heat to a wall at the gas temperature: {q:e} +- {sq:e}"
    );

    // The probe's row at the write time repeats the written values of cell 57, digit for digit.
    let end = fs::read_dir(c)
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n != "0" && n.parse::<f64>().is_ok())
        .max_by(|a, b| a.parse::<f64>().unwrap().total_cmp(&b.parse().unwrap()))
        .unwrap();
    for field in ["rhoNMean", "translationalT", "p", "rhoN"] {
        let probe = fs::read_to_string(c.join("postProcessing/probe/0").join(field)).unwrap();
        let row: Vec<&str> = probe
            .lines()
            .filter(|l| !l.starts_with('#'))
            .collect::<Vec<_>>()
            .last()
            .unwrap()
            .split_whitespace()
            .collect();
        assert_eq!(row.len(), 2, "{probe}");
        let written = field_token(&c.join(&end).join(field), 57);
        assert_eq!(row[1], written, "{field} at the probe vs the written field");
    }
    let u = fs::read_to_string(c.join("postProcessing/probe/0/UMean")).unwrap();
    assert!(u.contains("# Probe 0 ("), "{u}");
}

#[test]
fn grains_bouncing_on_the_floor_give_it_their_weight_less_their_final_momentum() {
    let d = tempfile::tempdir().unwrap();
    let c = d.path();
    let (dt, steps) = (1e-4, 2000);
    let end = dt * steps as f64;
    write_mesh_and_control(
        c,
        end,
        dt,
        &format!("loads {{ type wallLoads; patches (floor walls); writeInterval {steps}; }}"),
        "",
    );
    let (g, rho, dp, n_particle): (f64, f64, f64, f64) = (9.81, 2500.0, 1e-4, 10.0);
    fs::write(
        c.join("constant/g"),
        format!(
            "{}dimensions [0 1 -2 0 0 0 0];\nvalue (-{g} 0 0);\n",
            header("uniformDimensionedVectorField", "constant", "g")
        ),
    )
    .unwrap();
    // 27 parcels at rest at heights 0.002-0.080 m: each reaches the floor within the run's
    // 0.2 s (the highest falls in sqrt(2 h / g) = 0.128 s), rebounds elastically and never
    // reaches the top at 0.1 m (its energy is conserved).
    let mut pts = String::new();
    for i in 0..3 {
        for j in 0..3 {
            for k in 0..3 {
                let x = 0.002 + 0.003 * (i * 9 + j * 3 + k) as f64;
                pts.push_str(&format!(
                    "({x} {} {})\n",
                    0.02 + 0.03 * j as f64,
                    0.02 + 0.03 * k as f64
                ));
            }
        }
    }
    fs::write(
        c.join("constant/parcelPositions"),
        format!(
            "{}27\n(\n{pts})\n",
            header("vectorField", "constant", "parcelPositions")
        ),
    )
    .unwrap();
    fs::write(
        c.join("constant/kinematicCloudProperties"),
        format!(
            "{}solution {{ active true; coupled false; transient yes; }}\n\
             constantProperties {{ rho0 {rho}; }}\n\
             subModels {{ particleForces {{ gravity; }}\n\
             injectionModels {{ m {{ type manualInjection; parcelBasisType fixed; nParticle {n_particle}; \
             SOI 0; positionsFile \"parcelPositions\"; U0 (0 0 0); sizeDistribution {{ type \
             fixedValue; fixedValueDistribution {{ value {dp}; }} }} }} }}\n\
             dispersionModel none; patchInteractionModel standardWallInteraction; \
             standardWallInteractionCoeffs {{ type rebound; e 1; mu 0; }}\n\
             heatTransferModel none; surfaceFilmModel none; stochasticCollisionModel none; }}\n",
            header("dictionary", "constant", "kinematicCloudProperties")
        ),
    )
    .unwrap();
    rarefoam(c, &["blockMesh"]);
    rarefoam(c, &["run", "--threads", "2"]);
    let force = rows(&c.join("postProcessing/loads/0/force.dat"));
    assert_eq!(force.len(), 1, "one row: the mean over the run");
    // Columns: time, floor gas (3), floor grains (3), walls gas (3), walls grains (3).
    let r = &force[0];
    assert_eq!(r.len(), 13);
    assert!(
        r[1..4].iter().chain(&r[7..10]).all(|&x| x == 0.0),
        "no gas: {r:?}"
    );
    // Momentum balance of the cloud over the run: sum of wall impulses = M g T - P(T), with
    // P(T) from the written parcel velocities. Exact up to round-off and the 10 digits the
    // files carry: 1e-7 of M g T.
    let mass = 27.0 * n_particle * rho * std::f64::consts::PI * dp.powi(3) / 6.0;
    let u_text = fs::read_to_string(c.join(format!("{end}/lagrangian/kinematicCloud/U")))
        .unwrap_or_else(|e| panic!("{e}: {:?}", fs::read_dir(c).unwrap().collect::<Vec<_>>()));
    let px: f64 = u_text
        .lines()
        .filter(|l| l.starts_with('(') && l.len() > 1)
        .map(|l| {
            l.trim_matches(['(', ')'])
                .split_whitespace()
                .next()
                .unwrap()
                .parse::<f64>()
                .unwrap()
        })
        .sum::<f64>()
        * mass
        / 27.0;
    let impulse_x = (r[4] + r[10]) * end;
    let expected = -mass * g * end - px;
    assert!(
        (impulse_x - expected).abs() < 1e-7 * mass * g * end,
        "impulse on the walls {impulse_x:e} N s vs -M g T - P(T) = {expected:e}"
    );
    // Some grains have hit the floor: the balance is not the trivial 0 = 0.
    assert!(r[4] < -0.1 * mass * g, "floor force {}", r[4]);
    // The energy the floor took from elastic bounces is zero up to the rebound arithmetic.
    let power = rows(&c.join("postProcessing/loads/0/power.dat"));
    assert!(power[0][2].abs() < 1e-9 * mass * g, "{:?}", power[0]);
}

#[test]
fn bad_function_objects_are_located_errors() {
    let d = tempfile::tempdir().unwrap();
    let c = d.path();
    for (functions, expect) in [
        (
            "p { type probes; fields (rhoNMean velocity); probeLocations ((0.05 0.05 0.05)); }",
            "'velocity' is not a field probes can sample; valid fields: rhoN",
        ),
        (
            "p { type probes; fields (rhoNMean); probeLocations ((0.05 0.05 0.5)); }",
            "probe location 0 (0.05 0.05 0.5) lies outside the mesh",
        ),
        (
            "w { type wallLoads; patches (ground); }",
            "the mesh has no patch 'ground'; its wall patches: floor, walls",
        ),
        (
            "w { type wallLoads; patches (floor); writeInterval 0; }",
            "must be at least 1, not 0",
        ),
        (
            "w { type wallLoads; patches (floor); writeControl often; }",
            "valid choices: timeStep, writeTime",
        ),
    ] {
        write_mesh_and_control(c, 2e-6, 2e-6, functions, "");
        write_gas(c);
        if !c.join("constant/polyMesh").exists() {
            rarefoam(c, &["blockMesh"]);
            rarefoam(c, &["dsmcInitialise"]);
        }
        let err = rarefoam_fails(c, &["run"]);
        assert!(err.contains(expect), "{functions}: {err}");
        assert!(err.contains("controlDict"), "{functions}: {err}");
    }
    // A type rarefoam does not run is a warning, not a silent skip.
    write_mesh_and_control(c, 2e-6, 2e-6, "f { type forces; patches (floor); }", "");
    let log = rarefoam(c, &["run"]);
    assert!(
        log.contains("function object 'f' of type 'forces' is not run by rarefoam"),
        "{log}"
    );
}
