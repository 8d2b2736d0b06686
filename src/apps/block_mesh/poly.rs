//! polyMesh faces, owner and neighbour from cell shapes and boundary patches: OpenFOAM's
//! `polyMesh(cellShapeList ...)` constructor (`polyMesh::setTopology`), same face order.

use super::shapes::{face_compare, same_vertices, CellShape, SmallFace};
use crate::foam::mesh_io::Faces;

/// Why a boundary face could not be placed.
#[derive(Debug)]
pub enum ShapeMeshError {
    /// The patch face is not a face of any cell.
    NotOnCell { patch: usize, face: usize },
    /// The patch face is an internal face or already in another patch.
    AlreadyUsed {
        patch: usize,
        face: usize,
        cell: usize,
    },
}

pub struct ShapeMesh {
    pub faces: Faces,
    pub owner: Vec<u32>,
    pub neighbour: Vec<u32>,
    /// For every cell, the mesh face of each of its shape's faces (`cell_face_offsets`).
    pub cell_faces: Vec<u32>,
    pub cell_face_offsets: Vec<u32>,
    pub patch_starts: Vec<usize>,
    pub patch_sizes: Vec<usize>,
    /// Faces from here on belong to no patch (the default patch).
    pub default_start: usize,
}

impl ShapeMesh {
    pub fn n_faces(&self) -> usize {
        self.faces.len()
    }
}

const UNSET: u32 = u32::MAX;

/// Build the face addressing. `patches[p]` lists the faces of patch `p`.
pub fn from_shapes(
    n_points: usize,
    cells: &[CellShape],
    patches: &[Vec<SmallFace>],
) -> Result<ShapeMesh, ShapeMeshError> {
    // cell -> faces addressing
    let mut cell_face_offsets = Vec::with_capacity(cells.len() + 1);
    cell_face_offsets.push(0u32);
    let mut total = 0u32;
    for c in cells {
        total += c.n_faces() as u32;
        cell_face_offsets.push(total);
    }
    let mut cell_faces = vec![UNSET; total as usize];

    // point -> cells (ascending, with repeats as OpenFOAM's cellShapePointCells)
    let mut pc_off = vec![0u32; n_points + 1];
    for c in cells {
        for &l in c.labels() {
            pc_off[l as usize + 1] += 1;
        }
    }
    for i in 0..n_points {
        pc_off[i + 1] += pc_off[i];
    }
    let mut fill = pc_off.clone();
    let mut pc = vec![0u32; pc_off[n_points] as usize];
    for (ci, c) in cells.iter().enumerate() {
        for &l in c.labels() {
            pc[fill[l as usize] as usize] = ci as u32;
            fill[l as usize] += 1;
        }
    }
    drop(fill);
    let point_cells = |p: u32| &pc[pc_off[p as usize] as usize..pc_off[p as usize + 1] as usize];

    let n_boundary: usize = patches.iter().map(|p| p.len()).sum();
    let mut faces = Faces {
        offsets: Vec::with_capacity(total as usize / 2 + n_boundary + 1),
        labels: Vec::with_capacity(2 * total as usize + 4 * n_boundary),
    };
    faces.offsets.push(0);
    let mut owner = Vec::with_capacity(total as usize / 2 + n_boundary);
    let mut neighbour = Vec::with_capacity(total as usize / 2);
    let mut n_faces = 0u32;

    let mut nei_cells = [u32::MAX; 8];
    let mut face_of_nei = [0usize; 8];
    for (celli, c) in cells.iter().enumerate() {
        let nf = c.n_faces();
        let base = cell_face_offsets[celli] as usize;
        let mut n_nei = 0;
        for facei in 0..nf {
            nei_cells[facei] = u32::MAX;
            if cell_faces[base + facei] != UNSET {
                continue;
            }
            let cur = c.face(facei);
            let cur_s = cur.as_slice();
            'search: for &p in cur_s {
                for &nei in point_cells(p) {
                    if (nei as usize) > celli {
                        let nc = &cells[nei as usize];
                        for nfi in 0..nc.n_faces() {
                            if face_compare(nc.face(nfi).as_slice(), cur_s) != 0 {
                                nei_cells[facei] = nei;
                                face_of_nei[facei] = nfi;
                                n_nei += 1;
                                break 'search;
                            }
                        }
                    }
                }
            }
        }
        for _ in 0..n_nei {
            let mut next = usize::MAX;
            let mut min_nei = u32::MAX;
            for (k, &nc) in nei_cells.iter().enumerate().take(nf) {
                if nc != u32::MAX && nc < min_nei {
                    next = k;
                    min_nei = nc;
                }
            }
            let f = c.face(next);
            faces.labels.extend_from_slice(f.as_slice());
            faces.offsets.push(faces.labels.len() as u32);
            owner.push(celli as u32);
            neighbour.push(min_nei);
            cell_faces[base + next] = n_faces;
            let nb = cell_face_offsets[min_nei as usize] as usize;
            cell_faces[nb + face_of_nei[next]] = n_faces;
            nei_cells[next] = u32::MAX;
            n_faces += 1;
        }
    }

    // boundary faces, patch by patch
    let mut patch_starts = Vec::with_capacity(patches.len());
    let mut patch_sizes = Vec::with_capacity(patches.len());
    for (pi, pf) in patches.iter().enumerate() {
        let start = n_faces as usize;
        for (fi, f) in pf.iter().enumerate() {
            let fs = f.as_slice();
            let mut inside = None;
            'find: for &p in fs {
                for &ci in point_cells(p) {
                    let cc = &cells[ci as usize];
                    for k in 0..cc.n_faces() {
                        if same_vertices(cc.face(k).as_slice(), fs) {
                            inside = Some(ci as usize);
                            break 'find;
                        }
                    }
                }
            }
            let ci = inside.ok_or(ShapeMeshError::NotOnCell {
                patch: pi,
                face: fi,
            })?;
            let cc = &cells[ci];
            let base = cell_face_offsets[ci] as usize;
            let mut done = false;
            for k in 0..cc.n_faces() {
                let cf = cc.face(k);
                if same_vertices(cf.as_slice(), fs) {
                    if cell_faces[base + k] != UNSET {
                        return Err(ShapeMeshError::AlreadyUsed {
                            patch: pi,
                            face: fi,
                            cell: ci,
                        });
                    }
                    faces.labels.extend_from_slice(cf.as_slice());
                    faces.offsets.push(faces.labels.len() as u32);
                    owner.push(ci as u32);
                    cell_faces[base + k] = n_faces;
                    n_faces += 1;
                    done = true;
                    break;
                }
            }
            if !done {
                return Err(ShapeMeshError::NotOnCell {
                    patch: pi,
                    face: fi,
                });
            }
        }
        patch_starts.push(start);
        patch_sizes.push(n_faces as usize - start);
    }

    // the remaining faces go to the default patch
    let default_start = n_faces as usize;
    for (celli, c) in cells.iter().enumerate() {
        let base = cell_face_offsets[celli] as usize;
        for k in 0..c.n_faces() {
            if cell_faces[base + k] == UNSET {
                let f = c.face(k);
                faces.labels.extend_from_slice(f.as_slice());
                faces.offsets.push(faces.labels.len() as u32);
                owner.push(celli as u32);
                cell_faces[base + k] = n_faces;
                n_faces += 1;
            }
        }
    }

    Ok(ShapeMesh {
        faces,
        owner,
        neighbour,
        cell_faces,
        cell_face_offsets,
        patch_starts,
        patch_sizes,
        default_start,
    })
}
