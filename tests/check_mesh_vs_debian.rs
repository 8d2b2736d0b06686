//! `rarefoam checkMesh` against Debian's `checkMesh` on tutorial meshes made by Debian's blockMesh
//! (and polyDualMesh for polyhedral meshes); and the cell geometry against Debian's `postProcess
//! -funcs '(writeCellCentres writeCellVolumes)'`.
//!
//! Counts must agree exactly. A number Debian prints with P significant digits (P = the case's
//! writePrecision) is a rounding of its value, so our value (printed with 17 digits) must lie
//! within half a unit of Debian's last digit. Values that are rounding noise (cell and boundary
//! openness, tiny skewness: below 1e-9) must be noise for both.

#[path = "common/meshio.rs"]
mod meshio;
use meshio::*;
use rarefoam::apps::check_mesh as check;
use rarefoam::foam::mesh_io::PolyMesh;
use rarefoam::mesh::geometry::MeshGeometry;
use std::path::Path;

/// Below this, openness and skewness are rounding noise of the geometry.
const NOISE: f64 = 1e-9;

/// Replace the numbers of a line with '#', keeping the words (for layout comparison).
fn shape(line: &str) -> String {
    line.split_whitespace()
        .map(|w| {
            let core = w.trim_matches(|c: char| "().,:".contains(c));
            if !core.is_empty() && core.parse::<f64>().is_ok() {
                w.replace(core, "#")
            } else {
                w.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

fn report_lines(text: &str) -> Vec<String> {
    let start = text.find("Mesh stats").unwrap();
    let end = text[start..]
        .find("Mesh OK.")
        .or_else(|| text[start..].find("Failed "))
        .map(|e| start + e)
        .unwrap_or(text.len());
    text[start..end]
        .lines()
        .filter(|l| !l.trim().is_empty())
        .filter(|l| !l.trim_start().starts_with("<<Writing"))
        .filter(|l| !l.trim_start().starts_with("Note:"))
        .map(shape)
        .collect()
}

/// Compare our checkMesh on `case` with Debian's; returns the mismatches.
fn compare_case(case: &Path, name: &str) -> Vec<String> {
    let mut errs = Vec::new();
    let debian_text = run_tool(case, "checkMesh", &[]);
    let deb = parse_check_mesh(&debian_text);
    let p = case_write_precision(case);
    let ours_text = check::command(case).unwrap_or_else(|e| panic!("{name}: {e}"));
    let ours = parse_check_mesh(&ours_text);
    let mesh = PolyMesh::read(&case.join("constant/polyMesh")).unwrap();
    let full = parse_check_mesh(&check::report(&mesh, 17));
    // The comparison must not pass vacuously: Debian's report parsed into all its figures.
    assert!(
        deb.counts.len() >= 16 && deb.numbers.len() >= 17 && !deb.patches.is_empty(),
        "{name}: Debian's checkMesh output was not parsed: {deb:?}"
    );

    if ours.counts != deb.counts {
        errs.push(format!(
            "{name}: counts differ:\n ours   {:?}\n Debian {:?}",
            ours.counts, deb.counts
        ));
    }
    if ours.patches != deb.patches {
        errs.push(format!(
            "{name}: patch topology differs:\n ours   {:?}\n Debian {:?}",
            ours.patches, deb.patches
        ));
    }
    if ours.polyhedra != deb.polyhedra {
        errs.push(format!(
            "{name}: polyhedra breakdown differs: ours {:?} Debian {:?}",
            ours.polyhedra, deb.polyhedra
        ));
    }
    if ours.directions != deb.directions {
        errs.push(format!(
            "{name}: directions differ: ours {:?} Debian {:?}",
            ours.directions, deb.directions
        ));
    }
    if ours.mesh_ok != deb.mesh_ok {
        errs.push(format!(
            "{name}: Mesh OK: ours {} Debian {}",
            ours.mesh_ok, deb.mesh_ok
        ));
    }
    let (lo, ld) = (report_lines(&ours_text), report_lines(&debian_text));
    if lo != ld {
        let at = lo
            .iter()
            .zip(&ld)
            .position(|(a, b)| a != b)
            .unwrap_or(lo.len().min(ld.len()));
        errs.push(format!(
            "{name}: report layout differs at line {at}:\n ours   {:?}\n Debian {:?}",
            lo.get(at),
            ld.get(at)
        ));
    }
    for (key, d) in &deb.numbers {
        let Some(o) = full.number(key) else {
            errs.push(format!("{name}: '{key}' missing from our report"));
            continue;
        };
        let noisy = key.contains("openness") || key == "max skewness";
        let ok = if noisy && d.abs() < NOISE {
            o.abs() < NOISE
        } else {
            (o - d).abs() <= half_unit(*d, p) * (1.0 + 1e-9) + 1e-300
        };
        if !ok {
            errs.push(format!(
                "{name}: '{key}': ours {o:e}, Debian printed {d:e} at {p} digits (allowed ±{:e})",
                half_unit(*d, p)
            ));
        }
        // Our own printout at the case's precision must agree too.
        if let Some(op) = ours.number(key) {
            if !(noisy && d.abs() < NOISE) && (op - d).abs() > 2.0 * half_unit(*d, p) * (1.0 + 1e-9)
            {
                errs.push(format!("{name}: '{key}': printed ours {op} Debian {d}"));
            }
        }
    }
    for (key, _) in &full.numbers {
        if deb.number(key).is_none() {
            errs.push(format!("{name}: '{key}' in our report but not in Debian's"));
        }
    }
    errs
}

/// Mesh tutorials with Debian's blockMesh (and polyDualMesh where `dual`), compare each.
fn run_cases(cases: &[(&str, &str, bool)]) {
    run_cases_then(
        &cases
            .iter()
            .map(|&(rel, name, dual)| (rel, name, if dual { Post::Dual } else { Post::None }))
            .collect::<Vec<_>>(),
    );
}

/// What to run on a case after blockMesh.
#[derive(Clone, Copy)]
enum Post {
    None,
    /// `polyDualMesh 60 -overwrite` (polyhedral cells).
    Dual,
    /// `extrudeMesh` with the tutorial's extrudeMeshDict.
    Extrude,
}

fn run_cases_then(cases: &[(&str, &str, Post)]) {
    if !openfoam_available("checkMesh") || !openfoam_available("blockMesh") {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let mut errs = Vec::new();
    let mut summary = Vec::new();
    for &(rel, name, post) in cases {
        let t0 = std::time::Instant::now();
        let case = tutorial_with_mesh(tmp.path(), rel, name);
        match post {
            Post::None => {}
            Post::Dual => {
                run_tool(&case, "polyDualMesh", &["60", "-overwrite"]);
            }
            Post::Extrude => {
                run_tool(&case, "extrudeMesh", &[]);
            }
        }
        let e = compare_case(&case, name);
        summary.push(format!(
            "{name}: {} ({:.1} s)",
            if e.is_empty() { "agrees" } else { "DIFFERS" },
            t0.elapsed().as_secs_f64()
        ));
        errs.extend(e);
    }
    eprintln!("{}", summary.join("\n"));
    assert!(errs.is_empty(), "{}", errs.join("\n"));
}

#[test]
fn two_dimensional_and_graded_tutorials() {
    run_cases(&[
        ("incompressible/icoFoam/cavity/cavity", "cavity", false),
        (
            "incompressible/icoFoam/cavity/cavityGrade",
            "cavityGrade",
            false,
        ),
        ("incompressible/simpleFoam/pitzDaily", "pitzDaily", false),
        (
            "compressible/rhoCentralFoam/forwardStep",
            "forwardStep",
            false,
        ),
        (
            "compressible/rhoCentralFoam/obliqueShock",
            "obliqueShock",
            false,
        ),
        (
            "multiphase/interFoam/laminar/damBreak/damBreak",
            "damBreak",
            false,
        ),
        (
            "electromagnetics/electrostaticFoam/chargedWire",
            "chargedWire",
            false,
        ),
    ]);
}

#[test]
fn wedge_and_dsmc_tutorials() {
    run_cases(&[
        (
            "incompressible/pimpleFoam/laminar/movingCone",
            "movingCone",
            false,
        ),
        (
            "compressible/rhoCentralFoam/wedge15Ma5",
            "rhoCentralWedge15Ma5",
            false,
        ),
        (
            "compressible/rhoCentralFoam/LadenburgJet60psi",
            "LadenburgJet60psi",
            false,
        ),
        (
            "discreteMethods/dsmcFoam/wedge15Ma5",
            "dsmcWedge15Ma5",
            false,
        ),
        (
            "discreteMethods/dsmcFoam/supersonicCorner",
            "supersonicCorner",
            false,
        ),
        (
            "discreteMethods/dsmcFoam/freeSpacePeriodic",
            "freeSpacePeriodic",
            false,
        ),
        (
            "incompressible/pimpleFoam/LES/channel395",
            "channel395",
            false,
        ),
        ("incompressible/simpleFoam/pipeCyclic", "pipeCyclic", false),
    ]);
}

#[test]
fn curved_three_dimensional_and_polyhedral_meshes() {
    run_cases(&[
        (
            "stressAnalysis/solidDisplacementFoam/plateHole",
            "plateHole",
            false,
        ),
        ("lagrangian/reactingParcelFoam/cylinder", "cylinder", false),
        ("mesh/blockMesh/sphere", "sphere", false),
        ("mesh/blockMesh/sphere7", "sphere7", false),
        ("mesh/blockMesh/pipe", "pipe", false),
        ("incompressible/icoFoam/cavity/cavity", "cavityDual", true),
        ("mesh/blockMesh/pipe", "pipeDual", true),
        ("mesh/blockMesh/sphere", "sphereDual", true),
    ]);
}

/// Values of a field (scalars in the first component).
type Values = Vec<[f64; 3]>;

/// Zones made by Debian's topoSet: the faceZone topology and cellZone addressing sections.
#[test]
fn cell_face_and_point_zones() {
    if !openfoam_available("topoSet") || !openfoam_available("checkMesh") {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let case = cavity_with_zones(tmp.path(), "cavityZones");
    let errs = compare_case(&case, "cavityZones");
    assert!(errs.is_empty(), "{}", errs.join("\n"));
    let ours = check::command(&case).unwrap();
    assert!(
        ours.contains("    fz                  327      198      multiply connected (shared edge)"),
        "{ours}"
    );
    assert!(
        ours.contains("CellZone            Cells        Points       Volume       BoundingBox"),
        "{ours}"
    );
}

#[test]
fn an_extruded_wedge_mesh() {
    if !openfoam_available("extrudeMesh") {
        return;
    }
    run_cases_then(&[(
        "multiphase/compressibleInterFoam/laminar/climbingRod",
        "climbingRodExtruded",
        Post::Extrude,
    )]);
}

/// Read a `nonuniform List<...>` field's values: the internal field and each patch's `value`.
fn field_values(path: &Path) -> (Values, Vec<(String, Values)>) {
    use rarefoam::foam::dict::{Dict, EntryKind, ValueKind};
    let d = Dict::read(path).unwrap();
    let list = |vals: &[rarefoam::foam::dict::Value]| -> Values {
        for v in vals {
            match &v.kind {
                ValueKind::Scalars(s) => return s.iter().map(|x| [*x, 0.0, 0.0]).collect(),
                ValueKind::Vectors(s) => return s.clone(),
                ValueKind::List(_) => {
                    if let Ok(s) = v.as_vector_list() {
                        return s;
                    }
                    return v
                        .as_scalar_list()
                        .unwrap()
                        .iter()
                        .map(|x| [*x, 0.0, 0.0])
                        .collect();
                }
                _ => {}
            }
        }
        panic!(
            "{}: no list in the values: {:?}",
            path.display(),
            vals.iter().map(|v| v.describe()).collect::<Vec<_>>()
        )
    };
    let internal = list(d.values("internalField").unwrap());
    let mut patches = Vec::new();
    if let Ok(bf) = d.sub_dict("boundaryField") {
        for e in &bf.entries {
            if let EntryKind::Dict(pd) = &e.kind {
                if let Ok(v) = pd.values("value") {
                    // `uniform 0` (V's boundary values) carries no geometry.
                    if v.first().and_then(|w| w.as_word().ok()) == Some("nonuniform") {
                        patches.push((e.key.clone(), list(v)));
                    }
                }
            }
        }
    }
    (internal, patches)
}

/// Compare our geometry of the mesh in `case` with Debian's postProcess output there; returns the
/// largest relative difference (cell volumes relative to themselves, centres to the domain size).
fn compare_geometry(case: &Path, name: &str, tolerance: f64) -> f64 {
    set_control(case, "writePrecision", "17"); // Debian's values are written exactly
    set_control(case, "startFrom", "startTime");
    set_control(case, "startTime", "0");
    std::fs::create_dir_all(case.join("0")).unwrap();
    run_tool(
        case,
        "postProcess",
        &["-funcs", "(writeCellCentres writeCellVolumes)"],
    );
    let mesh = PolyMesh::read(&case.join("constant/polyMesh")).unwrap();
    let geo = MeshGeometry::new(&mesh);
    let (vols, _) = field_values(&case.join("0/V"));
    let (ctrs, patch_ctrs) = field_values(&case.join("0/C"));
    assert_eq!(vols.len(), mesh.n_cells(), "{name}: V");
    assert_eq!(ctrs.len(), mesh.n_cells(), "{name}: C");
    assert!(!patch_ctrs.is_empty(), "{name}: no patch face centres in C");
    let rel_err = |a: f64, b: f64, scale: f64| (a - b).abs() / scale.max(1e-300);
    let bb = mesh.points.iter().fold(0.0f64, |m, p| {
        m.max(p.x.abs()).max(p.y.abs()).max(p.z.abs())
    });
    let mut worst = 0.0f64;
    for c in 0..mesh.n_cells() {
        let e = rel_err(geo.cell_volumes[c], vols[c][0], vols[c][0].abs());
        worst = worst.max(e);
        assert!(
            e <= tolerance,
            "{name}: cell {c} volume ours {:e} Debian {:e}",
            geo.cell_volumes[c],
            vols[c][0]
        );
        for k in 0..3 {
            let e = rel_err(geo.cell_centres[c][k], ctrs[c][k], bb);
            worst = worst.max(e);
            assert!(
                e <= tolerance,
                "{name}: cell {c} centre ours {:?} Debian {:?}",
                geo.cell_centres[c],
                ctrs[c]
            );
        }
    }
    for (pname, vals) in patch_ctrs {
        let p = mesh.patches.iter().find(|p| p.name == pname).unwrap();
        assert_eq!(vals.len(), p.n_faces, "{name}: patch {pname}");
        for (i, v) in vals.iter().enumerate() {
            let f = p.start_face + i;
            for k in 0..3 {
                let e = rel_err(geo.face_centres[f][k], v[k], bb);
                worst = worst.max(e);
                assert!(
                    e <= tolerance,
                    "{name}: face {f} centre ours {:?} Debian {v:?}",
                    geo.face_centres[f]
                );
            }
        }
    }
    worst
}

/// Cell volumes and centres, and patch face centres, against Debian's postProcess.
///
/// On the ascii meshes Debian's blockMesh writes they agree to 1e-10 relative (in practice
/// ~6e-15): Debian reads ascii numbers through long double, and rounding twice makes a few
/// near-halfway decimals (2 of 75036 coordinates in pitzDaily) one ulp away from the nearest
/// double, which our reader returns. Given the same doubles (the mesh written in binary by our
/// writer), the geometry is bit-identical.
#[test]
fn geometry_matches_debian_postprocess() {
    if !openfoam_available("postProcess") || !openfoam_available("blockMesh") {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let mut worst = 0.0f64;
    for (rel, name, dual) in [
        ("incompressible/simpleFoam/pitzDaily", "pitzDaily", false),
        ("lagrangian/reactingParcelFoam/cylinder", "cylinder", false),
        ("mesh/blockMesh/sphere7", "sphere7", false),
        (
            "incompressible/pimpleFoam/laminar/movingCone",
            "movingCone",
            false,
        ),
        ("mesh/blockMesh/pipe", "pipeDual", true),
    ] {
        let case = tutorial_with_mesh(tmp.path(), rel, name);
        if dual {
            run_tool(&case, "polyDualMesh", &["60", "-overwrite"]);
        }
        // The same mesh in binary, written by us: Debian reads exactly our doubles.
        let bin = tmp.path().join(format!("{name}-binary"));
        copy_case(&case.join("system"), &bin.join("system"));
        PolyMesh::read(&case.join("constant/polyMesh"))
            .unwrap()
            .write(
                &bin.join("constant/polyMesh"),
                &rarefoam::foam::mesh_io::WriteOptions::binary(),
            )
            .unwrap();
        worst = worst.max(compare_geometry(&case, name, 1e-10));
        let exact = compare_geometry(&bin, &format!("{name} (binary)"), 0.0);
        assert_eq!(exact, 0.0);
    }
    eprintln!("largest relative difference from Debian's postProcess on ascii meshes: {worst:e}");
}

/// Meshes written by our writer (ascii, binary, gzipped) are read by Debian's checkMesh, which
/// reports the same figures as ours.
#[test]
fn meshes_we_write_are_read_and_checked_alike_by_debian() {
    use rarefoam::foam::mesh_io::{Vec3, WriteOptions, Zone};
    if !openfoam_available("checkMesh") {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let mut mesh = rarefoam::mesh::generate::hex_box(
        [9, 7, 5],
        Vec3::new(-0.5, 0.0, 1.0),
        Vec3::new(0.5, 0.7, 1.25),
    );
    mesh.cell_zones.push(Zone {
        name: "core".into(),
        labels: (20..60).collect(),
        flip_map: None,
    });
    for (name, opts) in [
        ("oursAscii", WriteOptions::ascii()),
        ("oursBinary", WriteOptions::binary()),
        (
            "oursGz",
            WriteOptions {
                compress: true,
                ..WriteOptions::ascii()
            },
        ),
    ] {
        let case = tmp.path().join(name);
        copy_case(
            &Path::new(TUTORIALS).join("incompressible/icoFoam/cavity/cavity/system"),
            &case.join("system"),
        );
        mesh.write(&case.join("constant/polyMesh"), &opts).unwrap();
        let errs = compare_case(&case, name);
        assert!(errs.is_empty(), "{}", errs.join("\n"));
    }
}

/// The project's own tutorial, meshed by Debian's blockMesh.
#[test]
fn the_lunar_plume_tutorial_mesh() {
    if !openfoam_available("checkMesh") || !openfoam_available("blockMesh") {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let case = tmp.path().join("axisymmetricPlume");
    copy_case(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("tutorials/lunarPSI/axisymmetricPlume"),
        &case,
    );
    run_tool(&case, "blockMesh", &[]);
    let errs = compare_case(&case, "axisymmetricPlume");
    assert!(errs.is_empty(), "{}", errs.join("\n"));
}

/// Given the same doubles (the tutorial mesh written in binary by our writer) and 17 printed
/// digits, our report is Debian's, line for line: the figures are computed bit for bit alike.
/// (`<<Writing ... to set` lines are Debian's only; on cyclic meshes the coupled-point mismatch
/// and skewness noise are left out, see the module notes of `rarefoam::apps::check_mesh`.)
#[test]
fn reports_are_identical_to_17_digits_on_binary_meshes() {
    if !openfoam_available("checkMesh") || !openfoam_available("blockMesh") {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let mut errs = Vec::new();
    for (rel, name, post) in [
        (
            "incompressible/simpleFoam/pitzDaily",
            "pitzDaily",
            Post::None,
        ),
        (
            "lagrangian/reactingParcelFoam/cylinder",
            "cylinder",
            Post::None,
        ),
        (
            "incompressible/pimpleFoam/laminar/movingCone",
            "movingCone",
            Post::None,
        ),
        ("mesh/blockMesh/sphere", "sphere", Post::None),
        ("mesh/blockMesh/pipe", "pipeDual", Post::Dual),
        (
            "incompressible/icoFoam/cavity/cavity",
            "cavityDual",
            Post::Dual,
        ),
        (
            "discreteMethods/dsmcFoam/freeSpacePeriodic",
            "freeSpacePeriodic",
            Post::None,
        ),
    ] {
        let case = tutorial_with_mesh(tmp.path(), rel, name);
        if let Post::Dual = post {
            run_tool(&case, "polyDualMesh", &["60", "-overwrite"]);
        }
        let bin = tmp.path().join(format!("{name}-binary"));
        copy_case(&case.join("system"), &bin.join("system"));
        set_control(&bin, "writePrecision", "17");
        PolyMesh::read(&case.join("constant/polyMesh"))
            .unwrap()
            .write(
                &bin.join("constant/polyMesh"),
                &rarefoam::foam::mesh_io::WriteOptions::binary(),
            )
            .unwrap();
        let keep = |l: &&str| {
            let t = l.trim_start();
            !t.starts_with("<<Writing")
                && !t.starts_with("Note:")
                && !(name == "freeSpacePeriodic"
                    && (t.starts_with("Max skewness")
                        || t.starts_with("Coupled point location match")))
        };
        let section = |text: &str| -> Vec<String> {
            let s = text.find("Mesh stats").unwrap();
            text[s..]
                .lines()
                .take_while(|l| !l.starts_with("End"))
                .filter(keep)
                .map(str::to_string)
                .collect::<Vec<_>>()
                .join("\n")
                .trim_end()
                .lines()
                .map(str::to_string)
                .collect()
        };
        let deb = section(&run_tool(&bin, "checkMesh", &[]));
        let ours = section(&check::command(&bin).unwrap());
        if deb != ours {
            let at = deb
                .iter()
                .zip(&ours)
                .position(|(a, b)| a != b)
                .unwrap_or(deb.len().min(ours.len()));
            errs.push(format!(
                "{name}: line {at}:\n Debian {:?}\n ours   {:?}",
                deb.get(at),
                ours.get(at)
            ));
        }
    }
    assert!(errs.is_empty(), "{}", errs.join("\n"));
}
