//! `rarefoam checkMesh`: mesh statistics and quality as OpenFOAM's checkMesh reports them.
//!
//! The checks and their thresholds are OpenFOAM v1912's (`primitiveMeshCheck.C`,
//! `polyMeshCheck.C`, `checkTopology.C`, `checkGeometry.C`), computed from the same geometry
//! ([`MeshGeometry`]) in the same order, so the figures agree with Debian's `checkMesh`. The report
//! keeps Debian's layout; numbers are printed with the case's `writePrecision` (6 by default), as
//! OpenFOAM does. Sets are not written (Debian's `<<Writing ... to set` lines have no counterpart).
//! Coupled patches: `cyclic` patches with a translation are coupled as in OpenFOAM (non-orthogonality,
//! skewness and regions across them); `cyclicAMI`, rotational `cyclic` and `processor` patches are
//! treated as plain boundaries (a note in the report says so). Rounding-noise figures on coupled
//! meshes (skewness ~1e-14, coupled point mismatch ~1e-17) can differ from Debian's in their digits.

mod coupling;
mod geometry;
mod report;
mod topology;

pub use report::report;
pub use topology::{cell_types, CellTypes};

use crate::foam::dict::Dict;
use crate::foam::error::{FoamError, Result};
use crate::foam::mesh_io::{CellFaces, PolyMesh, Vec3};
use crate::mesh::geometry::{mag, MeshGeometry, VSMALL};
use coupling::{coupling, is_master_face, Coupling};
use geometry::{closedness, directions, orthogonality, skewness};
use std::path::Path;
use topology::{internal_points, n_regions};

/// OpenFOAM's primitiveMesh thresholds.
const CLOSED_THRESHOLD: f64 = 1.0e-6;
const ASPECT_THRESHOLD: f64 = 1000.0;
const NON_ORTH_THRESHOLD: f64 = 70.0;
const SKEW_THRESHOLD: f64 = 4.0;
const SMALL: f64 = 1.0e-15;
const VGREAT: f64 = 1.0e300;
const GREAT: f64 = 1.0e15;

/// OpenFOAM's `radToDeg`: `rad*180.0/pi`, in that order (Rust's `to_degrees` rounds differently).
fn rad_to_deg(rad: f64) -> f64 {
    rad * 180.0 / std::f64::consts::PI
}

/// OpenFOAM's `degToRad`: `deg*pi/180.0`.
fn deg_to_rad(deg: f64) -> f64 {
    deg * std::f64::consts::PI / 180.0
}

/// Run the command on `<case>/constant/polyMesh`; returns the report to print.
pub fn command(case: &Path) -> Result<String> {
    let dir = case.join("constant").join("polyMesh");
    let mesh = PolyMesh::read(&dir)?;
    let (precision, note) = match write_precision(case) {
        Ok(p) => (p, None),
        // The precision only affects how the numbers are printed: report, do not stop.
        Err(e) => (
            6,
            Some(format!(
                "writePrecision could not be read ({e}); numbers are printed with 6 digits\n\n"
            )),
        ),
    };
    let mut out = note.unwrap_or_default();
    out.push_str(&report(&mesh, precision));
    Ok(out)
}

/// `writePrecision` from the case's controlDict (OpenFOAM prints checkMesh's numbers with it);
/// 6 when there is no controlDict or no such entry.
fn write_precision(case: &Path) -> Result<usize> {
    let p = case.join("system").join("controlDict");
    if !p.is_file() {
        return Ok(6);
    }
    let d = Dict::read(&p)?;
    let prec = d.lookup_opt::<usize>("writePrecision")?.unwrap_or(6);
    if prec == 0 {
        return Err(FoamError::at_key(
            &d.entry("writePrecision")?.key_loc,
            "writePrecision",
            "writePrecision must be at least 1",
        ));
    }
    Ok(prec)
}

/// Numbers checkMesh reports.
#[derive(Clone, Debug, Default)]
pub struct MeshQuality {
    pub n_points: usize,
    pub n_internal_points: Option<usize>,
    pub n_faces: usize,
    pub n_internal_faces: usize,
    pub n_cells: usize,
    pub cell_types: CellTypes,
    pub bounding_box: (Vec3, Vec3),
    pub geometric_d: [i32; 3],
    pub solution_d: [i32; 3],
    pub boundary_openness: Vec3,
    pub max_cell_openness: f64,
    pub max_aspect_ratio: f64,
    pub min_face_area: f64,
    pub max_face_area: f64,
    pub min_volume: f64,
    pub max_volume: f64,
    pub total_volume: f64,
    /// Degrees.
    pub max_non_orthogonality: f64,
    pub average_non_orthogonality: f64,
    pub max_skewness: f64,
    pub n_regions: usize,
}

/// Everything the report needs, computed once.
struct Analysis {
    cells: CellFaces,
    geo: MeshGeometry,
    cpl: Coupling,
    ortho: Vec<f64>,
    skew: Vec<f64>,
    open: Vec<f64>,
    aspect: Vec<f64>,
    n_summed: usize,
    q: MeshQuality,
}

/// The figures checkMesh reports for a mesh (which must be consistent, as [`PolyMesh::read`]
/// returns it; see [`PolyMesh::validate`]).
pub fn quality(mesh: &PolyMesh) -> MeshQuality {
    analyse(mesh).q
}

fn analyse(mesh: &PolyMesh) -> Analysis {
    let cells = CellFaces::new(mesh);
    let geo = MeshGeometry::with_cells(mesh, &cells);
    let cpl = coupling(mesh, &geo);
    let n_int = mesh.n_internal_faces();
    let (solution_d, geometric_d) = directions(mesh, &geo);
    let boundary_openness = boundary_openness(mesh, &geo);
    let (open, aspect) = closedness(mesh, &cells, &geo, geometric_d);
    let max_cell_openness = open.iter().copied().fold(-VGREAT, f64::max);
    let max_aspect_ratio = aspect.iter().copied().fold(-VGREAT, f64::max);

    let mut min_face_area = GREAT;
    let mut max_face_area = -GREAT;
    for a in &geo.face_areas {
        let m = mag(a);
        min_face_area = min_face_area.min(m);
        max_face_area = max_face_area.max(m);
    }
    let mut min_volume = GREAT;
    let mut max_volume = -GREAT;
    let mut total_volume = 0.0;
    for &v in &geo.cell_volumes {
        min_volume = min_volume.min(v);
        max_volume = max_volume.max(v);
        total_volume += v;
    }

    let ortho = orthogonality(mesh, &geo, &cpl);
    let (max_non_orthogonality, average_non_orthogonality, n_summed) =
        non_orthogonality(mesh, &cpl, &ortho);
    let skew = skewness(mesh, &geo, &cpl);
    let max_skewness = skew.iter().copied().fold(-VGREAT, f64::max);

    let q = MeshQuality {
        n_points: mesh.n_points(),
        n_internal_points: internal_points(mesh),
        n_faces: mesh.n_faces(),
        n_internal_faces: n_int,
        n_cells: mesh.n_cells(),
        cell_types: cell_types(mesh, &cells),
        bounding_box: bounding_box(mesh),
        geometric_d,
        solution_d,
        boundary_openness,
        max_cell_openness,
        max_aspect_ratio,
        min_face_area,
        max_face_area,
        min_volume,
        max_volume,
        total_volume,
        max_non_orthogonality,
        average_non_orthogonality,
        max_skewness,
        n_regions: n_regions(mesh, &cpl),
    };
    Analysis {
        cells,
        geo,
        cpl,
        ortho,
        skew,
        open,
        aspect,
        n_summed,
        q,
    }
}

/// The bounding box of the points (zero for a mesh without points).
fn bounding_box(mesh: &PolyMesh) -> (Vec3, Vec3) {
    let mut lo = Vec3::repeat(VGREAT);
    let mut hi = Vec3::repeat(-VGREAT);
    for p in &mesh.points {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    if mesh.points.is_empty() {
        lo = Vec3::zeros();
        hi = Vec3::zeros();
    }
    (lo, hi)
}

/// `checkClosedBoundary`: all boundary faces in face order (Debian's v1912 includes cyclic
/// faces: on freeSpacePeriodic, whose patches are all cyclic, it reports a non-zero openness).
fn boundary_openness(mesh: &PolyMesh, geo: &MeshGeometry) -> Vec3 {
    let mut sum_closed = Vec3::zeros();
    let mut sum_mag = 0.0;
    for f in mesh.n_internal_faces()..mesh.n_faces() {
        sum_closed += geo.face_areas[f];
        sum_mag += mag(&geo.face_areas[f]);
    }
    let m = sum_mag + VSMALL;
    Vec3::new(sum_closed.x / m, sum_closed.y / m, sum_closed.z / m)
}

/// The maximum and average non-orthogonality (degrees) over the faces that count
/// ([`is_master_face`]), and how many count.
fn non_orthogonality(mesh: &PolyMesh, cpl: &Coupling, ortho: &[f64]) -> (f64, f64, usize) {
    let mut min_ddots = GREAT;
    let mut sum_ddots = 0.0;
    let mut n_summed = 0usize;
    for (f, &o) in ortho.iter().enumerate() {
        if is_master_face(mesh, cpl, f, false) {
            min_ddots = min_ddots.min(o);
            sum_ddots += o;
            n_summed += 1;
        }
    }
    let to_deg = |c: f64| rad_to_deg(c.clamp(-1.0, 1.0).acos());
    if n_summed > 0 {
        (
            to_deg(min_ddots),
            to_deg(sum_ddots / n_summed as f64),
            n_summed,
        )
    } else {
        (0.0, 0.0, 0)
    }
}
