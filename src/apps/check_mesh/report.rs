//! The checkMesh report in Debian's layout: mesh stats, cell types, topology, patch and zone
//! topology, geometry, and the verdict. Each section writes its lines and counts the checks that
//! failed.

use super::coupling::{coupled_point_mismatch, is_master_face};
use super::geometry::Wedge;
use super::geometry::{face_pyramid_errors, misaligned_edges, wedge_geometry, wedge_plane_error};
use super::topology::{edge_key, internal_points, patch_topology, upper_triangular};
use super::{analyse, deg_to_rad, rad_to_deg, Analysis};
use super::{ASPECT_THRESHOLD, CLOSED_THRESHOLD, NON_ORTH_THRESHOLD, SKEW_THRESHOLD, SMALL};
use crate::foam::format::fmt_scalar;
use crate::foam::mesh_io::{Faces, PolyMesh, Vec3};
use crate::mesh::geometry::{dot, VSMALL};
use std::collections::HashSet;
use std::fmt::Write as _;

/// The full checkMesh report for a mesh, numbers printed with `precision` significant digits.
pub fn report(mesh: &PolyMesh, precision: usize) -> String {
    // The checks index points and cells by the labels: an inconsistent mesh (which
    // PolyMesh::read never returns) gets its problem reported instead.
    if let Err(m) = mesh.validate() {
        return format!("Mesh stats\n    the mesh is inconsistent: {m}\n\nFailed 1 mesh checks.\n");
    }
    let a = analyse(mesh);
    let mut r = Report {
        out: String::new(),
        failed: 0,
        p: precision,
        // Debian's Info stream keeps the right alignment the polyhedra breakdown switched on.
        right: a.q.cell_types.polyhedra > 0,
        mesh,
        a: &a,
    };
    r.mesh_stats();
    r.cell_type_counts();
    r.topology();
    r.patch_topology();
    r.face_zone_topology();
    r.cell_zone_addressing();
    r.geometry();
    r.verdict();
    r.out
}

/// The report being written: its text, the checks failed so far, and what every section reads.
struct Report<'a> {
    out: String,
    failed: usize,
    /// Significant digits of the numbers.
    p: usize,
    /// Right-aligned table columns.
    right: bool,
    mesh: &'a PolyMesh,
    a: &'a Analysis,
}

fn fmt_vec(v: &Vec3, p: usize) -> String {
    format!(
        "({} {} {})",
        fmt_scalar(v.x, p),
        fmt_scalar(v.y, p),
        fmt_scalar(v.z, p)
    )
}

/// Columns as C++ `setw` writes them: padded to the width (never cut), left or right aligned.
fn cols(items: &[(&str, usize)], right: bool) -> String {
    let mut s = String::new();
    for (text, w) in items {
        if right {
            let _ = write!(s, "{text:>w$}");
        } else {
            let _ = write!(s, "{text:<w$}");
        }
    }
    s
}

/// The number of valid directions of a direction vector (`1` valid, `-1` not).
fn n_dirs(d: [i32; 3]) -> usize {
    d.iter().filter(|&&x| x == 1).count()
}

impl Report<'_> {
    fn g(&self, x: f64) -> String {
        fmt_scalar(x, self.p)
    }

    fn vec(&self, v: &Vec3) -> String {
        fmt_vec(v, self.p)
    }

    /// A line reporting a failed check.
    fn fail(&mut self, line: &str) {
        let _ = writeln!(self.out, "{line}");
        self.failed += 1;
    }

    fn mesh_stats(&mut self) {
        let mesh = self.mesh;
        let n_int = mesh.n_internal_faces();
        let n_cells = mesh.n_cells();
        let out = &mut self.out;
        let _ = writeln!(out, "Mesh stats");
        let _ = writeln!(out, "    points:           {}", mesh.n_points());
        if let Some(ni) = internal_points(mesh) {
            let _ = writeln!(out, "    internal points:  {ni}");
        }
        let _ = writeln!(out, "    faces:            {}", mesh.n_faces());
        let _ = writeln!(out, "    internal faces:   {n_int}");
        let _ = writeln!(out, "    cells:            {n_cells}");
        let fpc = (mesh.n_faces() as f64 + n_int as f64) / n_cells.max(1) as f64;
        let _ = writeln!(out, "    faces per cell:   {}", fmt_scalar(fpc, self.p));
        let _ = writeln!(out, "    boundary patches: {}", mesh.patches.len());
        let _ = writeln!(out, "    point zones:      {}", mesh.point_zones.len());
        let _ = writeln!(out, "    face zones:       {}", mesh.face_zones.len());
        let _ = writeln!(out, "    cell zones:       {}", mesh.cell_zones.len());
        let _ = writeln!(out);
    }

    fn cell_type_counts(&mut self) {
        let t = &self.a.q.cell_types;
        let out = &mut self.out;
        let _ = writeln!(out, "Overall number of cells of each type:");
        let _ = writeln!(out, "    hexahedra:     {}", t.hexahedra);
        let _ = writeln!(out, "    prisms:        {}", t.prisms);
        let _ = writeln!(out, "    wedges:        {}", t.wedges);
        let _ = writeln!(out, "    pyramids:      {}", t.pyramids);
        let _ = writeln!(out, "    tet wedges:    {}", t.tet_wedges);
        let _ = writeln!(out, "    tetrahedra:    {}", t.tetrahedra);
        let _ = writeln!(out, "    polyhedra:     {}", t.polyhedra);
        if t.polyhedra > 0 {
            let _ = writeln!(out, "    Breakdown of polyhedra by number of faces:");
            let _ = writeln!(out, "        faces   number of cells");
            for (nf, count) in &t.polyhedra_by_faces {
                let _ = writeln!(out, "{nf:>13}   {count}");
            }
        }
        let _ = writeln!(out);
    }

    /// "Checking topology...": boundary definition, cell and point addressing, face order, face
    /// vertices, regions.
    fn topology(&mut self) {
        let _ = writeln!(self.out, "Checking topology...");
        let _ = writeln!(self.out, "    Boundary definition OK.");
        self.empty_patch_faces();
        self.cell_addressing();
        self.point_usage();
        self.upper_triangular_order();
        self.face_vertices();
        self.regions();
        let _ = writeln!(self.out);
    }

    fn empty_patch_faces(&mut self) {
        let mesh = self.mesh;
        let n_cells = mesh.n_cells();
        let n_empty_faces: usize = mesh
            .patches
            .iter()
            .filter(|p| p.patch_type == "empty")
            .map(|p| p.n_faces)
            .sum();
        if n_cells > 0 && !n_empty_faces.is_multiple_of(n_cells) {
            let _ = writeln!(
                self.out,
                " ***Total number of faces on empty patches is not divisible by the number of \
                 cells in the mesh. Hence this mesh is not 1D or 2D."
            );
        }
    }

    fn cell_addressing(&mut self) {
        let cells = &self.a.cells;
        let illegal = (0..cells.len())
            .filter(|&c| cells.get(c).len() <= 3)
            .count();
        if illegal > 0 {
            self.fail(&format!(
                "    Illegal cells (less than 4 faces or out of range faces) found,  number of cells: {illegal}"
            ));
        } else {
            let _ = writeln!(self.out, "    Cell to face addressing OK.");
        }
    }

    fn point_usage(&mut self) {
        let mesh = self.mesh;
        let mut used_by_face = vec![false; mesh.n_points()];
        for &l in &mesh.faces.labels {
            used_by_face[l as usize] = true;
        }
        let unused = used_by_face.iter().filter(|u| !**u).count();
        if unused > 0 {
            // Faces of the mesh all belong to cells, so points unused by faces are unused by cells.
            self.fail(&format!(
                " ***Unused points found in the mesh, number unused by faces: {unused} number unused by cells: {unused}"
            ));
        } else {
            let _ = writeln!(self.out, "    Point usage OK.");
        }
    }

    fn upper_triangular_order(&mut self) {
        let (upper_ok, n_multiple) = upper_triangular(self.mesh, &self.a.cells);
        if n_multiple > 0 {
            let _ = writeln!(
                self.out,
                "  <<Found {n_multiple} neighbouring cells with multiple inbetween faces."
            );
        }
        if upper_ok {
            let _ = writeln!(self.out, "    Upper triangular ordering OK.");
        } else {
            self.fail(" ***Faces not in upper triangular order.");
        }
    }

    fn face_vertices(&mut self) {
        let mut bad = 0usize;
        let mut seen: Vec<u32> = Vec::new();
        for f in self.mesh.faces.iter() {
            seen.clear();
            seen.extend_from_slice(f);
            seen.sort_unstable();
            bad += seen.windows(2).filter(|w| w[0] == w[1]).count();
        }
        if bad > 0 {
            self.fail(&format!(
                "    Faces with invalid vertex labels found,  number of faces: {bad}"
            ));
        } else {
            let _ = writeln!(self.out, "    Face vertices OK.");
        }
    }

    fn regions(&mut self) {
        let regions = self.a.q.n_regions;
        if regions <= 1 {
            let _ = writeln!(self.out, "    Number of regions: {regions} (OK).");
        } else {
            let _ = writeln!(self.out, "   *Number of regions: {regions}");
            let _ = writeln!(
                self.out,
                "    The mesh has multiple regions which are not connected by any face."
            );
        }
    }

    /// The header line of a surface-topology table whose first column is `what`.
    fn surface_table_header(&mut self, what: &str) {
        let header = cols(
            &[
                (what, 20),
                ("Faces", 9),
                ("Points", 9),
                ("Surface topology", 34),
            ],
            self.right,
        );
        let _ = writeln!(self.out, "    {header}");
    }

    /// One row of a surface-topology table: the surface's name, faces, points and topology.
    fn surface_table_row(&mut self, name: &str, n_faces: usize, (np, topo): (usize, &str)) {
        let (nf, np) = (n_faces.to_string(), np.to_string());
        let row = cols(&[(name, 20), (&nf, 9), (&np, 9), (topo, 34)], self.right);
        let _ = writeln!(self.out, "    {row}");
    }

    fn patch_topology(&mut self) {
        let mesh = self.mesh;
        let _ = writeln!(
            self.out,
            "Checking patch topology for multiply connected surfaces..."
        );
        self.surface_table_header("Patch");
        for pa in &mesh.patches {
            if pa.patch_type == "processor" {
                continue;
            }
            let topo = patch_topology(mesh, pa.start_face, pa.n_faces);
            self.surface_table_row(&pa.name, pa.n_faces, topo);
        }
        let _ = writeln!(self.out);
    }

    fn face_zone_topology(&mut self) {
        let mesh = self.mesh;
        let _ = writeln!(
            self.out,
            "Checking faceZone topology for multiply connected surfaces..."
        );
        if mesh.face_zones.is_empty() {
            let _ = writeln!(self.out, "    No faceZones found.");
        } else {
            self.surface_table_header("FaceZone");
            for z in &mesh.face_zones {
                let sub = PolyMesh {
                    points: Vec::new(),
                    faces: {
                        let mut f = Faces::new();
                        for &l in &z.labels {
                            f.push(mesh.faces.get(l as usize));
                        }
                        f
                    },
                    ..Default::default()
                };
                let topo = patch_topology(&sub, 0, sub.faces.len());
                self.surface_table_row(&z.name, z.labels.len(), topo);
            }
        }
        let _ = writeln!(self.out);
    }

    fn cell_zone_addressing(&mut self) {
        let mesh = self.mesh;
        let _ = writeln!(self.out, "Checking basic cellZone addressing...");
        if mesh.cell_zones.is_empty() {
            let _ = writeln!(self.out, "    No cellZones found.");
            return;
        }
        let right = self.right;
        let header = cols(
            &[
                ("CellZone", 20),
                ("Cells", 13),
                ("Points", 13),
                ("Volume", 13),
            ],
            right,
        );
        let _ = writeln!(self.out, "    {header}BoundingBox");
        let mut is_zone_point = vec![false; mesh.n_points()];
        for z in &mesh.cell_zones {
            is_zone_point.iter_mut().for_each(|x| *x = false);
            let mut v = 0.0;
            let mut lo = Vec3::repeat(f64::MAX);
            let mut hi = Vec3::repeat(-f64::MAX);
            let mut npts = 0usize;
            for &c in &z.labels {
                v += self.a.geo.cell_volumes[c as usize];
                for &f in self.a.cells.get(c as usize) {
                    for &pt in mesh.faces.get(f as usize) {
                        if !is_zone_point[pt as usize] {
                            is_zone_point[pt as usize] = true;
                            npts += 1;
                            lo = lo.inf(&mesh.points[pt as usize]);
                            hi = hi.sup(&mesh.points[pt as usize]);
                        }
                    }
                }
            }
            let (nc, np, vol) = (z.labels.len().to_string(), npts.to_string(), self.g(v));
            let (lo, hi) = (self.vec(&lo), self.vec(&hi));
            let _ = writeln!(
                self.out,
                "    {} {} {} {} {lo} {hi}",
                cols(&[(&z.name, 19)], right),
                cols(&[(&nc, 12)], right),
                cols(&[(&np, 12)], right),
                cols(&[(&vol, 12)], right),
            );
        }
    }

    /// "Checking geometry...": bounding box, directions and edge alignment, closedness, areas,
    /// volumes, non-orthogonality, face pyramids, skewness, coupled points.
    fn geometry(&mut self) {
        let q = &self.a.q;
        let (lo, hi) = (self.vec(&q.bounding_box.0), self.vec(&q.bounding_box.1));
        let _ = writeln!(self.out);
        let _ = writeln!(self.out, "Checking geometry...");
        let _ = writeln!(self.out, "    Overall domain bounding box {lo} {hi}");
        self.directions();
        self.boundary_openness();
        self.cell_closedness();
        self.face_areas();
        self.cell_volumes();
        self.non_orthogonality();
        self.face_pyramids();
        self.skewness();
        self.coupled_points();
    }

    /// The valid directions and, for a mesh with fewer than 3, the wedges and the edge alignment.
    fn directions(&mut self) {
        let q = &self.a.q;
        let valid = q.geometric_d.map(|d| (d + 1) / 2);
        let sol = q.solution_d.map(|d| (d + 1) / 2);
        let _ = writeln!(
            self.out,
            "    Mesh has {} geometric (non-empty/wedge) directions ({} {} {})",
            n_dirs(q.geometric_d),
            valid[0],
            valid[1],
            valid[2]
        );
        let _ = writeln!(
            self.out,
            "    Mesh has {} solution (non-empty) directions ({} {} {})",
            n_dirs(q.solution_d),
            sol[0],
            sol[1],
            sol[2]
        );
        if n_dirs(q.geometric_d) >= 3 {
            return;
        }
        let skip = if valid != sol {
            self.wedges()
        } else {
            Ok(HashSet::new())
        };
        let skip = match skip {
            Ok(skip) => skip,
            Err(e) => return self.fail(&e),
        };
        let n_bad = misaligned_edges(self.mesh, valid, &skip);
        if n_bad > 0 {
            self.fail(&format!(
                " ***Number of edges not aligned with or perpendicular to non-empty directions: {n_bad}"
            ));
        } else {
            let _ = writeln!(
                self.out,
                "    All edges aligned with or perpendicular to non-empty directions."
            );
        }
    }

    /// `checkWedges`: each wedge's angle, its opposite wedge and its planarity; returns the edges
    /// of the wedge patches (never misaligned), or the first error.
    fn wedges(&mut self) -> Result<HashSet<(u32, u32)>, String> {
        let mesh = self.mesh;
        let wedges: Vec<(usize, Wedge)> = mesh
            .patches
            .iter()
            .enumerate()
            .filter(|(_, pa)| pa.patch_type == "wedge" && pa.n_faces > 0)
            .filter_map(|(i, pa)| wedge_geometry(pa, &self.a.geo).map(|w| (i, w)))
            .collect();
        let mut skip = HashSet::new();
        for (i, w) in &wedges {
            let pa = &mesh.patches[*i];
            let angle = self.g(rad_to_deg(w.cos_angle.acos()));
            let _ = writeln!(self.out, "    Wedge {} with angle {angle} degrees", pa.name);
            let opposite = wedges.iter().find(|(j, o)| {
                j != i
                    && mesh.patches[*j].n_faces == pa.n_faces
                    && dot(&o.axis, &w.axis).abs() >= 1.0 - 1e-3
                    && (dot(&w.centre_normal, &o.n) - w.cos_angle).abs() >= 1e-3
            });
            if opposite.is_none() {
                return Err(format!(
                    " ***Cannot find opposite wedge for wedge {}",
                    pa.name
                ));
            }
            for f in pa.start_face..pa.start_face + pa.n_faces {
                let fv = mesh.faces.get(f);
                for k in 0..fv.len() {
                    skip.insert(edge_key(fv[k], fv[(k + 1) % fv.len()]));
                }
            }
            if let Some((x, d)) = wedge_plane_error(mesh, pa, w) {
                return Err(format!(
                    " ***Wedge patch {} not planar. Point {} is not in patch plane by {} metre.",
                    pa.name,
                    self.vec(&x),
                    self.g(d)
                ));
            }
        }
        Ok(skip)
    }

    fn boundary_openness(&mut self) {
        let bo = self.a.q.boundary_openness;
        let v = self.vec(&bo);
        if bo.x.abs().max(bo.y.abs()).max(bo.z.abs()) > CLOSED_THRESHOLD {
            self.fail(&format!(
                " ***Boundary openness {v} possible hole in boundary description."
            ));
        } else {
            let _ = writeln!(self.out, "    Boundary openness {v} OK.");
        }
    }

    /// Open cells, else cells of a high aspect ratio, else both figures.
    fn cell_closedness(&mut self) {
        let (a, q) = (self.a, &self.a.q);
        let n_open = a.open.iter().filter(|&&o| o > CLOSED_THRESHOLD).count();
        let n_high = a.aspect.iter().filter(|&&x| x > ASPECT_THRESHOLD).count();
        let (openness, aspect) = (self.g(q.max_cell_openness), self.g(q.max_aspect_ratio));
        if n_open > 0 {
            self.fail(&format!(
                " ***Open cells found, max cell openness: {openness}, number of open cells {n_open}"
            ));
        } else if n_high > 0 {
            self.fail(&format!(
                " ***High aspect ratio cells found, Max aspect ratio: {aspect}, number of cells {n_high}"
            ));
        } else {
            let _ = writeln!(self.out, "    Max cell openness = {openness} OK.");
            let _ = writeln!(self.out, "    Max aspect ratio = {aspect} OK.");
        }
    }

    fn face_areas(&mut self) {
        let q = &self.a.q;
        let (min, max) = (self.g(q.min_face_area), self.g(q.max_face_area));
        if q.min_face_area < VSMALL {
            self.fail(&format!(
                " ***Zero or negative face area detected.  Minimum area: {min}"
            ));
        } else {
            let _ = writeln!(
                self.out,
                "    Minimum face area = {min}. Maximum face area = {max}.  Face area magnitudes OK."
            );
        }
    }

    fn cell_volumes(&mut self) {
        let q = &self.a.q;
        let (min, max, total) = (
            self.g(q.min_volume),
            self.g(q.max_volume),
            self.g(q.total_volume),
        );
        if q.min_volume < VSMALL {
            let n_neg = self
                .a
                .geo
                .cell_volumes
                .iter()
                .filter(|&&v| v < VSMALL)
                .count();
            self.fail(&format!(
                " ***Zero or negative cell volume detected.  Minimum negative volume: {min}, Number of negative volume cells: {n_neg}"
            ));
        } else {
            let _ = writeln!(
                self.out,
                "    Min volume = {min}. Max volume = {max}.  Total volume = {total}.  Cell volumes OK."
            );
        }
    }

    fn non_orthogonality(&mut self) {
        let (a, q) = (self.a, &self.a.q);
        let severe_cos = deg_to_rad(NON_ORTH_THRESHOLD).cos();
        let severe = a
            .ortho
            .iter()
            .filter(|&&o| o < severe_cos && o > SMALL)
            .count();
        let errors = a
            .ortho
            .iter()
            .filter(|&&o| o < severe_cos && o <= SMALL)
            .count();
        if a.n_summed > 0 {
            let (max, avg) = (
                self.g(q.max_non_orthogonality),
                self.g(q.average_non_orthogonality),
            );
            let _ = writeln!(
                self.out,
                "    Mesh non-orthogonality Max: {max} average: {avg}"
            );
        }
        if severe > 0 {
            let threshold = self.g(NON_ORTH_THRESHOLD);
            let _ = writeln!(
                self.out,
                "   *Number of severely non-orthogonal (> {threshold} degrees) faces: {severe}."
            );
        }
        if errors > 0 {
            self.fail(&format!(
                " ***Number of non-orthogonality errors: {errors}."
            ));
        } else {
            let _ = writeln!(self.out, "    Non-orthogonality check OK.");
        }
    }

    fn face_pyramids(&mut self) {
        let wrong_pyramids = face_pyramid_errors(self.mesh, &self.a.geo);
        if wrong_pyramids > 0 {
            self.fail(&format!(
                " ***Error in face pyramids: {wrong_pyramids} faces are incorrectly oriented."
            ));
        } else {
            let _ = writeln!(self.out, "    Face pyramids OK.");
        }
    }

    fn skewness(&mut self) {
        let (mesh, a) = (self.mesh, self.a);
        let n_skew = a
            .skew
            .iter()
            .enumerate()
            .filter(|&(f, &s)| s > SKEW_THRESHOLD && is_master_face(mesh, &a.cpl, f, true))
            .count();
        let max = self.g(a.q.max_skewness);
        if n_skew > 0 {
            self.fail(&format!(
                " ***Max skewness = {max}, {n_skew} highly skew faces detected which may impair the quality of the results"
            ));
        } else {
            let _ = writeln!(self.out, "    Max skewness = {max} OK.");
        }
    }

    /// The coupled point match, and the notes on patches that are not coupled.
    fn coupled_points(&mut self) {
        let mismatch = self.g(coupled_point_mismatch(self.mesh, &self.a.cpl));
        let _ = writeln!(
            self.out,
            "    Coupled point location match (average {mismatch}) OK."
        );
        for n in &self.a.cpl.notes {
            let _ = writeln!(self.out, "    Note: {n}.");
        }
    }

    fn verdict(&mut self) {
        let _ = writeln!(self.out);
        if self.failed > 0 {
            let _ = writeln!(self.out, "Failed {} mesh checks.", self.failed);
        } else {
            let _ = writeln!(self.out, "Mesh OK.");
        }
    }
}
