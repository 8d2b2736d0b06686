//! Shared helpers for the tracking and location tests: meshes from Debian's OpenFOAM tools and
//! from the generator, the soak driver, the chi-square quantile.
#![allow(dead_code, clippy::needless_range_loop)]

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use rarefoam::foam::mesh_io::{PolyMesh, Vec3};
/// ln Gamma for the chi-square quantile (the library's).
pub use rarefoam::math::ln_gamma;
use rarefoam::mesh::boundary::PatchKind;
use rarefoam::mesh::generate::hex_box;
use rarefoam::mesh::track::{Outcome, Particles, TrackMesh};
use rayon::prelude::*;
use std::fs;
use std::path::Path;
use std::process::Command;

pub const TUTORIALS: &str = "/usr/share/doc/openfoam-examples/examples";

/// Whether Debian's OpenFOAM tool is installed (with `CI` set, a missing tool is a failure).
pub fn openfoam_available(tool: &str) -> bool {
    let ok = Path::new("/usr/bin").join(tool).exists();
    if !ok {
        if std::env::var_os("CI").is_some() {
            panic!("CI is set but Debian's OpenFOAM (/usr/bin/{tool}) is missing");
        }
        eprintln!("skipping: /usr/bin/{tool} is not installed");
    }
    ok
}

pub fn run_tool(case: &Path, tool: &str, args: &[&str]) {
    let out = Command::new(format!("/usr/bin/{tool}"))
        .args(args)
        .current_dir(case)
        .env("WM_PROJECT_DIR", "/usr/share/openfoam")
        .output()
        .unwrap_or_else(|e| panic!("cannot run {tool}: {e}"));
    assert!(
        out.status.success(),
        "{tool} {args:?} failed in {}:\n{}\n{}",
        case.display(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

const CONTROL_DICT: &str =
    "FoamFile { version 2.0; format ascii; class dictionary; object controlDict; }\n\
application blockMesh; startFrom startTime; startTime 0; stopAt endTime; endTime 1; deltaT 1;\n\
writeControl timeStep; writeInterval 1; purgeWrite 0; writeFormat ascii; writePrecision 12;\n\
writeCompression off; timeFormat general; timePrecision 6; runTimeModifiable false;\n";

const FV_SCHEMES: &str =
    "FoamFile { version 2.0; format ascii; class dictionary; object fvSchemes; }\n\
ddtSchemes { default Euler; } gradSchemes { default Gauss linear; } divSchemes { default none; }\n\
laplacianSchemes { default Gauss linear corrected; } interpolationSchemes { default linear; }\n\
snGradSchemes { default corrected; }\n";

const FV_SOLUTION: &str =
    "FoamFile { version 2.0; format ascii; class dictionary; object fvSolution; }\n";

/// A case directory with `system/blockMeshDict` = `dict`, meshed by Debian's blockMesh.
pub fn block_mesh_case(dict: &str) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    fs::create_dir_all(dir.path().join("system")).unwrap();
    fs::create_dir_all(dir.path().join("constant")).unwrap();
    fs::write(dir.path().join("system/controlDict"), CONTROL_DICT).unwrap();
    fs::write(dir.path().join("system/fvSchemes"), FV_SCHEMES).unwrap();
    fs::write(dir.path().join("system/fvSolution"), FV_SOLUTION).unwrap();
    fs::write(
        dir.path().join("system/blockMeshDict"),
        format!(
            "FoamFile {{ version 2.0; format ascii; class dictionary; object blockMeshDict; }}\n{dict}"
        ),
    )
    .unwrap();
    run_tool(dir.path(), "blockMesh", &[]);
    dir
}

pub fn read_mesh(case: &Path) -> PolyMesh {
    PolyMesh::read(&case.join("constant/polyMesh")).unwrap_or_else(|e| panic!("{e}"))
}

/// Two blocks with different gradings, walls and symmetry planes.
pub const GRADED_TWO_BLOCK: &str = "convertToMeters 1;
vertices ( (0 0 0) (1 0 0) (2.5 0 0) (0 1 0) (1 1.2 0) (2.5 1 0)
           (0 0 1) (1 0 1) (2.5 0 1) (0 1 1) (1 1.2 1) (2.5 1 1) );
blocks ( hex (0 1 4 3 6 7 10 9) (9 10 7) simpleGrading (4 1 0.3)
         hex (1 2 5 4 7 8 11 10) (11 10 7) simpleGrading (0.2 1 0.3) );
edges ();
boundary (
  walls { type wall; faces ( (0 3 9 6) (2 8 11 5) (0 1 4 3) (1 2 5 4) ); }
  sym   { type symmetry; faces ( (0 1 7 6) (1 2 8 7) (3 9 10 4) (4 10 11 5) ); }
  top   { type wall; faces ( (6 7 10 9) (7 8 11 10) ); }
);
mergePatchPairs ();
";

/// A unit box with a cyclic pair in x and symmetry planes elsewhere.
pub const CYCLIC_BOX: &str = "convertToMeters 1;
vertices ( (0 0 0) (2 0 0) (2 1 0) (0 1 0) (0 0 1) (2 0 1) (2 1 1) (0 1 1) );
blocks ( hex (0 1 2 3 4 5 6 7) (16 9 7) simpleGrading (1 2 1) );
edges ();
boundary (
  left  { type cyclic; neighbourPatch right; faces ( (0 4 7 3) ); }
  right { type cyclic; neighbourPatch left; faces ( (1 2 6 5) ); }
  sides { type symmetry; faces ( (0 1 5 4) (3 7 6 2) (0 3 2 1) (4 5 6 7) ); }
);
mergePatchPairs ();
";

/// A box for polyDualMesh.
pub const DUAL_BOX: &str = "convertToMeters 1;
vertices ( (0 0 0) (1 0 0) (1 1 0) (0 1 0) (0 0 1) (1 0 1) (1 1 1) (0 1 1) );
blocks ( hex (0 1 2 3 4 5 6 7) (9 8 7) simpleGrading (1 1.5 1) );
edges ();
boundary (
  walls { type wall; faces ( (0 4 7 3) (1 2 6 5) (0 1 5 4) (3 7 6 2) (0 3 2 1) (4 5 6 7) ); }
);
mergePatchPairs ();
";

/// An axisymmetric 5-degree wedge about the x axis: the first radial layer is prisms (collapsed
/// hexes), the rest hexes.
pub const AXI_WEDGE: &str = "convertToMeters 1;
vertices ( (0 0 0) (1 0 0) (1 0.49809735 -0.04357787) (0 0.49809735 -0.04357787)
           (1 0.49809735 0.04357787) (0 0.49809735 0.04357787) );
blocks ( hex (0 1 2 3 0 1 4 5) (20 12 1) simpleGrading (1 1 1) );
edges ();
boundary (
  front { type wedge; faces ( (0 1 4 5) ); }
  back  { type wedge; faces ( (0 3 2 1) ); }
  outer { type wall; faces ( (3 5 4 2) ); }
  ends  { type wall; faces ( (0 0 5 3) (1 2 4 1) ); }
);
mergePatchPairs ();
";

/// The dsmcFoam wedge15Ma5 tutorial's blockMeshDict (a 2-D mesh with empty front and back).
pub fn wedge15_dict() -> String {
    let path =
        Path::new(TUTORIALS).join("discreteMethods/dsmcFoam/wedge15Ma5/system/blockMeshDict");
    let text = fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    // Drop the FoamFile header (block_mesh_case writes its own).
    let start = text
        .find("scale")
        .expect("wedge15Ma5 blockMeshDict has 'scale'");
    text[start..].to_string()
}

/// A hex box whose internal points are moved randomly by up to `frac` of the cell size (a
/// uniformly random vector in a ball of that radius); boundary points stay, so the box is intact.
pub fn distorted_box(n: [usize; 3], frac: f64, seed: u64) -> PolyMesh {
    let lo = Vec3::zeros();
    let hi = Vec3::new(1.0, 0.8, 0.6);
    let mut mesh = hex_box(n, lo, hi);
    let h = Vec3::new(
        (hi.x - lo.x) / n[0] as f64,
        (hi.y - lo.y) / n[1] as f64,
        (hi.z - lo.z) / n[2] as f64,
    );
    let hmin = h.x.min(h.y).min(h.z);
    let mut rng = Pcg64::seed_from_u64(seed);
    let eps = 1e-12;
    for p in mesh.points.iter_mut() {
        let on_bnd = (0..3).any(|d| (p[d] - lo[d]).abs() < eps || (p[d] - hi[d]).abs() < eps);
        if on_bnd {
            continue;
        }
        let v = loop {
            let v = Vec3::new(
                rng.gen_range(-1.0..1.0),
                rng.gen_range(-1.0..1.0),
                rng.gen_range(-1.0..1.0),
            );
            if v.norm_squared() <= 1.0 {
                break v;
            }
        };
        *p += v * (frac * hmin);
    }
    for patch in mesh.patches.iter_mut() {
        patch.patch_type = "wall".to_string();
    }
    mesh
}

/// Uniform random points inside the mesh (rejection from the bounding box with the locator).
pub fn random_particles(tm: &TrackMesh, n: usize, speed: f64, seed: u64) -> Particles {
    let mut rng = Pcg64::seed_from_u64(seed);
    let mut lo = Vec3::repeat(f64::INFINITY);
    let mut hi = Vec3::repeat(f64::NEG_INFINITY);
    for p in &tm.mesh.points {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    let mut parts = Particles::default();
    let mut pos = Vec::with_capacity(n);
    let mut vel = Vec::with_capacity(n);
    while pos.len() < n {
        let x = Vec3::new(
            rng.gen_range(lo.x..hi.x),
            rng.gen_range(lo.y..hi.y),
            rng.gen_range(lo.z..hi.z),
        );
        if tm.locate(&x).is_err() {
            continue;
        }
        let mut x = x;
        let mut d = Vec3::new(1.0, 1.0, 1.0);
        for e in &tm.boundary.empty_directions {
            d -= e * e.dot(&d);
        }
        // 2-D meshes: particles in the mid plane of the empty direction.
        for e in &tm.boundary.empty_directions {
            let mid = e.dot(&((lo + hi) * 0.5));
            x += e * (mid - e.dot(&x));
        }
        pos.push(x);
        let u = Vec3::new(
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
        );
        vel.push(u * speed);
    }
    tm.place(&mut parts, &pos, &vel).unwrap();
    parts
}

/// A typical cell size: cube root of the mean cell volume, or the square root of the mean cell
/// area for a 2-D mesh.
pub fn typical_cell_size(tm: &TrackMesh) -> f64 {
    let v: f64 = tm.geom.cell_volumes.iter().sum::<f64>() / tm.n_cells() as f64;
    if tm.boundary.empty_directions.len() == 1 {
        // Divide by the thickness.
        let e = tm.boundary.empty_directions[0];
        let (mut a, mut b) = (f64::INFINITY, f64::NEG_INFINITY);
        for p in &tm.mesh.points {
            a = a.min(e.dot(p));
            b = b.max(e.dot(p));
        }
        (v / (b - a)).sqrt()
    } else {
        v.cbrt()
    }
}

#[derive(Debug, Default, Clone, Copy)]
pub struct SoakStats {
    pub moves: u64,
    pub crossings: u64,
    pub wall_hits: u64,
    pub outside: u64,
    pub lost: u64,
}

/// Move the particles `steps` times with specular walls handled here (the wall model): every
/// `Wall` outcome reflects the velocity about the face normal and resumes. Outflow patches are
/// turned into walls first so that the count must be conserved. After every step, every particle
/// must be inside the cell it records by the independent point-in-cell test.
pub fn soak(tm: &mut TrackMesh, parts: &mut Particles, steps: usize, dt: f64) -> SoakStats {
    for k in tm.boundary.kinds.iter_mut() {
        if *k == PatchKind::Outflow {
            *k = PatchKind::Wall;
        }
    }
    let tm = &*tm;
    let n0 = parts.len();
    let mut stats = SoakStats::default();
    let mut outcome = vec![Outcome::Done; parts.len()];
    for step in 0..steps {
        let c = tm
            .move_all(parts, dt, &mut outcome)
            .unwrap_or_else(|e| panic!("step {step}: {e}"));
        stats.crossings += c;
        stats.moves += parts.len() as u64;
        for i in 0..parts.len() {
            let mut o = outcome[i];
            let mut hits = 0;
            while let Outcome::Wall { face, fraction, .. } = o {
                hits += 1;
                assert!(hits < 100, "particle {i}: 100 wall hits in one step");
                let a = tm.geom.face_areas[face as usize];
                let n = a / a.norm();
                let u = &mut parts.velocity[i];
                *u -= n * (2.0 * n.dot(u));
                let (r, cr) = tm
                    .track(
                        &mut parts.position[i],
                        &mut parts.velocity[i],
                        &mut parts.tet[i],
                        dt,
                        fraction,
                        i,
                    )
                    .unwrap_or_else(|e| panic!("step {step}: {e}"));
                stats.crossings += cr as u64;
                o = r;
            }
            stats.wall_hits += hits;
            if let Outcome::Left { .. } = o {
                stats.lost += 1;
            }
        }
        let outside: u64 = (0..parts.len())
            .into_par_iter()
            .map(|i| {
                let t = parts.tet[i];
                if tm.is_in_cell(t.cell as usize, &parts.position[i]) {
                    0
                } else {
                    1
                }
            })
            .sum();
        if outside > 0 {
            let i = (0..parts.len())
                .find(|&i| !tm.is_in_cell(parts.tet[i].cell as usize, &parts.position[i]))
                .unwrap();
            panic!(
                "step {step}: {outside} particles outside their recorded cell, e.g. particle {i} at \
                 {:?} recorded in cell {} (located in {:?})",
                parts.position[i],
                parts.tet[i].cell,
                tm.locate(&parts.position[i]).map(|t| t.cell)
            );
        }
        stats.outside += outside;
    }
    assert_eq!(parts.len(), n0);
    stats
}

/// Regularised upper incomplete gamma function Q(a, x) (series / continued fraction).
pub fn gamma_q(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 1.0;
    }
    let gln = ln_gamma(a);
    if x < a + 1.0 {
        let mut ap = a;
        let mut sum = 1.0 / a;
        let mut del = sum;
        for _ in 0..100_000 {
            ap += 1.0;
            del *= x / ap;
            sum += del;
            if del.abs() < sum.abs() * 1e-15 {
                break;
            }
        }
        1.0 - sum * (-x + a * x.ln() - gln).exp()
    } else {
        let tiny = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..100_000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < tiny {
                d = tiny;
            }
            c = b + an / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let del = d * c;
            h *= del;
            if (del - 1.0).abs() < 1e-15 {
                break;
            }
        }
        (-x + a * x.ln() - gln).exp() * h
    }
}

/// The chi-square value with `dof` degrees of freedom exceeded with probability `p`.
pub fn chi2_quantile_upper(dof: f64, p: f64) -> f64 {
    let q = |x: f64| gamma_q(dof / 2.0, x / 2.0);
    let (mut lo, mut hi) = (0.0, dof.max(1.0));
    while q(hi) > p {
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if q(mid) > p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// A prism mesh: Debian's extrudeMesh of a triangulated unit square (interior vertices moved
/// randomly, so the triangles are irregular), 5 layers with expansion ratio 1.2. Returns the case
/// and the polyMesh directory (`constant/region0/polyMesh`, where v1912's extrudeMesh writes it).
pub fn extruded_prism_case(n: usize, seed: u64) -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let case = dir.path();
    fs::create_dir_all(case.join("system")).unwrap();
    fs::create_dir_all(case.join("constant")).unwrap();
    fs::write(case.join("system/controlDict"), CONTROL_DICT).unwrap();
    fs::write(
        case.join("system/extrudeMeshDict"),
        "FoamFile { version 2.0; format ascii; class dictionary; object extrudeMeshDict; }\n\
         constructFrom surface; surface \"surface.stl\"; flipNormals false;\n\
         extrudeModel linearNormal; nLayers 5; expansionRatio 1.2;\n\
         linearNormalCoeffs { thickness 0.4; } mergeFaces false; mergeTol 0;\n",
    )
    .unwrap();
    let mut rng = Pcg64::seed_from_u64(seed);
    let mut p = vec![[0.0f64; 3]; (n + 1) * (n + 1)];
    for i in 0..=n {
        for j in 0..=n {
            let (mut x, mut y) = (i as f64 / n as f64, j as f64 / n as f64);
            if i > 0 && i < n && j > 0 && j < n {
                x += rng.gen_range(-0.25..0.25) / n as f64;
                y += rng.gen_range(-0.25..0.25) / n as f64;
            }
            p[i * (n + 1) + j] = [x, y, 0.0];
        }
    }
    let id = |i: usize, j: usize| i * (n + 1) + j;
    let mut stl = String::from("solid s\n");
    for i in 0..n {
        for j in 0..n {
            for t in [
                [id(i, j), id(i + 1, j), id(i + 1, j + 1)],
                [id(i, j), id(i + 1, j + 1), id(i, j + 1)],
            ] {
                stl.push_str(" facet normal 0 0 1\n  outer loop\n");
                for v in t {
                    stl.push_str(&format!(
                        "   vertex {:e} {:e} {:e}\n",
                        p[v][0], p[v][1], p[v][2]
                    ));
                }
                stl.push_str("  endloop\n endfacet\n");
            }
        }
    }
    stl.push_str("endsolid s\n");
    fs::write(case.join("surface.stl"), stl).unwrap();
    run_tool(case, "extrudeMesh", &[]);
    let mesh_dir = case.join("constant/region0/polyMesh");
    let mesh_dir = if mesh_dir.is_dir() {
        mesh_dir
    } else {
        case.join("constant/polyMesh")
    };
    (dir, mesh_dir)
}
