//! The topology checks: cell shapes, point order, patch and zone surface topology, regions and
//! the upper-triangular face order.

use super::coupling::Coupling;
use crate::foam::mesh_io::{CellFaces, PolyMesh};
use std::collections::BTreeMap;

/// Cell shapes counted by checkMesh.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CellTypes {
    pub hexahedra: usize,
    pub prisms: usize,
    pub wedges: usize,
    pub pyramids: usize,
    pub tet_wedges: usize,
    pub tetrahedra: usize,
    pub polyhedra: usize,
    /// Polyhedra by number of faces.
    pub polyhedra_by_faces: BTreeMap<usize, usize>,
}

/// Classify cells in checkMesh's order (hex, tet, pyramid, prism, wedge, tetWedge, else
/// polyhedron) by the shape signature OpenFOAM's cell matchers test first: the number of faces,
/// how many are triangles and quads, and the number of vertices. (The matchers then also check the
/// vertex ordering, which a closed cell with that signature satisfies.)
pub fn cell_types(mesh: &PolyMesh, cells: &CellFaces) -> CellTypes {
    let mut t = CellTypes::default();
    let mut verts: Vec<u32> = Vec::new();
    for c in 0..cells.len() {
        let faces = cells.get(c);
        let (mut tris, mut quads) = (0usize, 0usize);
        verts.clear();
        for &f in faces {
            let fv = mesh.faces.get(f as usize);
            match fv.len() {
                3 => tris += 1,
                4 => quads += 1,
                _ => {}
            }
            verts.extend_from_slice(fv);
        }
        verts.sort_unstable();
        verts.dedup();
        let n = faces.len();
        let nv = verts.len();
        let shape = (n, tris, quads, nv);
        match shape {
            (6, 0, 6, 8) => t.hexahedra += 1,
            (4, 4, 0, 4) => t.tetrahedra += 1,
            (5, 4, 1, 5) => t.pyramids += 1,
            (5, 2, 3, 6) => t.prisms += 1,
            (6, 2, 4, 7) => t.wedges += 1,
            (4, 2, 2, 5) => t.tet_wedges += 1,
            _ => {
                t.polyhedra += 1;
                *t.polyhedra_by_faces.entry(n).or_default() += 1;
            }
        }
    }
    t
}

/// `primitiveMesh::calcPointOrder`: the number of internal points when the points are ordered
/// internal first, `None` otherwise.
pub(super) fn internal_points(mesh: &PolyMesh) -> Option<usize> {
    let n_int = mesh.n_internal_faces();
    let mut boundary = vec![false; mesh.n_points()];
    let mut n_boundary = 0usize;
    for f in n_int..mesh.n_faces() {
        for &p in mesh.faces.get(f) {
            if !boundary[p as usize] {
                boundary[p as usize] = true;
                n_boundary += 1;
            }
        }
    }
    let n_internal = mesh.n_points() - n_boundary;
    for f in 0..n_int {
        for &p in mesh.faces.get(f) {
            if !boundary[p as usize] && p as usize >= n_internal {
                return None;
            }
        }
    }
    Some(n_internal)
}

pub(super) fn edge_key(a: u32, b: u32) -> (u32, u32) {
    if a < b {
        (a, b)
    } else {
        (b, a)
    }
}

/// Surface topology of a patch as checkMesh names it, and its number of points.
pub(super) fn patch_topology(mesh: &PolyMesh, start: usize, n: usize) -> (usize, &'static str) {
    if n == 0 {
        return (0, "ok (empty)");
    }
    let mut pts: Vec<u32> = Vec::new();
    let mut edges: Vec<(u32, u32, u32)> = Vec::new();
    for f in start..start + n {
        let fv = mesh.faces.get(f);
        pts.extend_from_slice(fv);
        for i in 0..fv.len() {
            let (a, b) = edge_key(fv[i], fv[(i + 1) % fv.len()]);
            edges.push((a, b, f as u32));
        }
    }
    pts.sort_unstable();
    pts.dedup();
    edges.sort_unstable();
    let mut open = false;
    let mut i = 0;
    while i < edges.len() {
        let mut j = i + 1;
        while j < edges.len() && edges[j].0 == edges[i].0 && edges[j].1 == edges[i].1 {
            j += 1;
        }
        match j - i {
            1 => open = true,
            2 => {}
            _ => return (pts.len(), "multiply connected (shared edge)"),
        }
        i = j;
    }
    if open {
        return (pts.len(), "ok (non-closed singly connected)");
    }
    // Closed: check that the faces around every point are connected through edges at the point.
    if point_manifold(mesh, start, n, &edges) {
        (pts.len(), "ok (closed singly connected)")
    } else {
        (pts.len(), "multiply connected (shared point)")
    }
}

fn point_manifold(mesh: &PolyMesh, start: usize, n: usize, edges: &[(u32, u32, u32)]) -> bool {
    use std::collections::HashMap;
    let mut point_faces: HashMap<u32, Vec<u32>> = HashMap::new();
    for f in start..start + n {
        for &p in mesh.faces.get(f) {
            point_faces.entry(p).or_default().push(f as u32);
        }
    }
    // Edge -> its faces (edges are sorted, so faces of one edge are adjacent).
    let mut edge_faces: HashMap<(u32, u32), Vec<u32>> = HashMap::new();
    for &(a, b, f) in edges {
        edge_faces.entry((a, b)).or_default().push(f);
    }
    for (&p, faces) in &point_faces {
        // Union the faces at p that share an edge through p.
        let mut parent: Vec<usize> = (0..faces.len()).collect();
        fn find(parent: &mut [usize], i: usize) -> usize {
            let mut r = i;
            while parent[r] != r {
                r = parent[r];
            }
            parent[i] = r;
            r
        }
        for (i, &f) in faces.iter().enumerate() {
            let fv = mesh.faces.get(f as usize);
            let k = fv.iter().position(|&x| x == p).unwrap_or(0);
            let m = fv.len();
            for other in [fv[(k + 1) % m], fv[(k + m - 1) % m]] {
                if let Some(ef) = edge_faces.get(&edge_key(p, other)) {
                    for g in ef {
                        if let Some(j) = faces.iter().position(|x| x == g) {
                            let (ri, rj) = (find(&mut parent, i), find(&mut parent, j));
                            parent[ri] = rj;
                        }
                    }
                }
            }
        }
        let r0 = find(&mut parent, 0);
        if (0..faces.len()).any(|i| find(&mut parent, i) != r0) {
            return false;
        }
    }
    true
}

/// Number of face-connected cell regions (`regionSplit`), coupled faces connecting.
pub(super) fn n_regions(mesh: &PolyMesh, cpl: &Coupling) -> usize {
    let n = mesh.n_cells();
    let mut parent: Vec<u32> = (0..n as u32).collect();
    fn find(parent: &mut [u32], i: u32) -> u32 {
        let mut r = i;
        while parent[r as usize] != r {
            parent[r as usize] = parent[parent[r as usize] as usize];
            r = parent[r as usize];
        }
        r
    }
    let unite = |a: u32, b: u32, parent: &mut Vec<u32>| {
        let (ra, rb) = (find(parent, a), find(parent, b));
        if ra != rb {
            parent[ra.max(rb) as usize] = ra.min(rb);
        }
    };
    for (&o, &nb) in mesh.owner.iter().zip(&mesh.neighbour) {
        unite(o, nb, &mut parent);
    }
    let n_int = mesh.n_internal_faces();
    for (b, p) in cpl.partner.iter().enumerate() {
        if let Some(g) = p {
            unite(mesh.owner[n_int + b], mesh.owner[*g as usize], &mut parent);
        }
    }
    (0..n as u32).filter(|&i| find(&mut parent, i) == i).count()
}

/// `checkUpperTriangular`: internal faces ordered by owner, then by neighbour within a cell.
pub(super) fn upper_triangular(mesh: &PolyMesh, cells: &CellFaces) -> (bool, usize) {
    let n_int = mesh.n_internal_faces();
    let mut ok = true;
    for f in 0..n_int {
        if mesh.owner[f] >= mesh.neighbour[f] {
            ok = false;
        }
    }
    let mut n_multiple = 0;
    let mut nbr: Vec<(u32, usize)> = Vec::new();
    for c in 0..cells.len() {
        let faces = cells.get(c);
        nbr.clear();
        for (i, &f) in faces.iter().enumerate() {
            let f = f as usize;
            let key = if f >= n_int {
                u32::MAX
            } else {
                let mut other = mesh.neighbour[f];
                if other as usize == c {
                    other = mesh.owner[f];
                }
                if (c as u32) < other {
                    other
                } else {
                    u32::MAX
                }
            };
            nbr.push((key, i));
        }
        nbr.sort_by_key(|&(k, _)| k); // stable, as OpenFOAM's sortedOrder
        let mut multiple = false;
        if let Some(&(first, i0)) = nbr.first() {
            let (mut prev_cell, mut prev_face) = (first, faces[i0]);
            for &(this_cell, i) in &nbr[1..] {
                let this_face = faces[i];
                if this_cell == u32::MAX {
                    break;
                }
                if this_cell == prev_cell {
                    multiple = true;
                } else if this_face < prev_face {
                    ok = false;
                }
                prev_cell = this_cell;
                prev_face = this_face;
            }
        }
        if multiple {
            n_multiple += 1;
        }
    }
    (ok, n_multiple)
}
