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
    let pc = PointCells::new(n_points, cells);
    let n_boundary: usize = patches.iter().map(|p| p.len()).sum();
    let mut b = Builder::new(cells, n_boundary);
    for (celli, c) in cells.iter().enumerate() {
        b.internal_faces(cells, &pc, celli, c);
    }
    let mut patch_starts = Vec::with_capacity(patches.len());
    let mut patch_sizes = Vec::with_capacity(patches.len());
    for (pi, pf) in patches.iter().enumerate() {
        let start = b.n_faces as usize;
        for (fi, f) in pf.iter().enumerate() {
            b.boundary_face(cells, &pc, f.as_slice())
                .map_err(|e| e.at(pi, fi))?;
        }
        patch_starts.push(start);
        patch_sizes.push(b.n_faces as usize - start);
    }
    // the remaining faces go to the default patch
    let default_start = b.n_faces as usize;
    b.default_faces(cells);
    Ok(ShapeMesh {
        faces: b.faces,
        owner: b.owner,
        neighbour: b.neighbour,
        cell_faces: b.cell_faces,
        cell_face_offsets: b.cell_face_offsets,
        patch_starts,
        patch_sizes,
        default_start,
    })
}

/// The cells of each point, ascending, with repeats (OpenFOAM's `cellShapePointCells`).
struct PointCells {
    offsets: Vec<u32>,
    cells: Vec<u32>,
}

impl PointCells {
    fn new(n_points: usize, cells: &[CellShape]) -> PointCells {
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
        PointCells {
            offsets: pc_off,
            cells: pc,
        }
    }

    fn get(&self, p: u32) -> &[u32] {
        &self.cells[self.offsets[p as usize] as usize..self.offsets[p as usize + 1] as usize]
    }
}

/// Why a boundary face could not be placed, before the patch and face are known.
enum FaceError {
    NotOnCell,
    AlreadyUsed { cell: usize },
}

impl FaceError {
    fn at(self, patch: usize, face: usize) -> ShapeMeshError {
        match self {
            FaceError::NotOnCell => ShapeMeshError::NotOnCell { patch, face },
            FaceError::AlreadyUsed { cell } => ShapeMeshError::AlreadyUsed { patch, face, cell },
        }
    }
}

/// The faces being created, with the cell -> faces addressing filled as they are.
struct Builder {
    faces: Faces,
    owner: Vec<u32>,
    neighbour: Vec<u32>,
    cell_faces: Vec<u32>,
    cell_face_offsets: Vec<u32>,
    n_faces: u32,
}

impl Builder {
    fn new(cells: &[CellShape], n_boundary: usize) -> Builder {
        let mut cell_face_offsets = Vec::with_capacity(cells.len() + 1);
        cell_face_offsets.push(0u32);
        let mut total = 0u32;
        for c in cells {
            total += c.n_faces() as u32;
            cell_face_offsets.push(total);
        }
        let mut faces = Faces {
            offsets: Vec::with_capacity(total as usize / 2 + n_boundary + 1),
            labels: Vec::with_capacity(2 * total as usize + 4 * n_boundary),
        };
        faces.offsets.push(0);
        Builder {
            faces,
            owner: Vec::with_capacity(total as usize / 2 + n_boundary),
            neighbour: Vec::with_capacity(total as usize / 2),
            cell_faces: vec![UNSET; total as usize],
            cell_face_offsets,
            n_faces: 0,
        }
    }

    /// Append face `f` of cell `owner` (its local face `k`); returns the new face's label.
    fn push_face(&mut self, f: &[u32], owner: usize, k: usize) -> u32 {
        self.faces.labels.extend_from_slice(f);
        self.faces.offsets.push(self.faces.labels.len() as u32);
        self.owner.push(owner as u32);
        self.cell_faces[self.cell_face_offsets[owner] as usize + k] = self.n_faces;
        self.n_faces += 1;
        self.n_faces - 1
    }

    /// The internal faces cell `celli` owns: its faces shared with a higher-numbered cell, in
    /// increasing order of that neighbour.
    fn internal_faces(
        &mut self,
        cells: &[CellShape],
        pc: &PointCells,
        celli: usize,
        c: &CellShape,
    ) {
        let mut nei_cells = [u32::MAX; 8];
        let mut face_of_nei = [0usize; 8];
        let nf = c.n_faces();
        let base = self.cell_face_offsets[celli] as usize;
        let mut n_nei = 0;
        for facei in 0..nf {
            nei_cells[facei] = u32::MAX;
            if self.cell_faces[base + facei] != UNSET {
                continue;
            }
            let cur = c.face(facei);
            let cur_s = cur.as_slice();
            'search: for &p in cur_s {
                for &nei in pc.get(p) {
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
            let label = self.push_face(f.as_slice(), celli, next);
            self.neighbour.push(min_nei);
            let nb = self.cell_face_offsets[min_nei as usize] as usize;
            self.cell_faces[nb + face_of_nei[next]] = label;
            nei_cells[next] = u32::MAX;
        }
    }

    /// Place boundary face `fs` on the cell it is a face of, as that cell's model gives it.
    fn boundary_face(
        &mut self,
        cells: &[CellShape],
        pc: &PointCells,
        fs: &[u32],
    ) -> Result<(), FaceError> {
        let mut inside = None;
        'find: for &p in fs {
            for &ci in pc.get(p) {
                let cc = &cells[ci as usize];
                for k in 0..cc.n_faces() {
                    if same_vertices(cc.face(k).as_slice(), fs) {
                        inside = Some(ci as usize);
                        break 'find;
                    }
                }
            }
        }
        let ci = inside.ok_or(FaceError::NotOnCell)?;
        let cc = &cells[ci];
        let base = self.cell_face_offsets[ci] as usize;
        for k in 0..cc.n_faces() {
            let cf = cc.face(k);
            if same_vertices(cf.as_slice(), fs) {
                if self.cell_faces[base + k] != UNSET {
                    return Err(FaceError::AlreadyUsed { cell: ci });
                }
                self.push_face(cf.as_slice(), ci, k);
                return Ok(());
            }
        }
        Err(FaceError::NotOnCell)
    }

    /// Every cell face not placed yet, cell by cell.
    fn default_faces(&mut self, cells: &[CellShape]) {
        for (celli, c) in cells.iter().enumerate() {
            let base = self.cell_face_offsets[celli] as usize;
            for k in 0..c.n_faces() {
                if self.cell_faces[base + k] == UNSET {
                    let f = c.face(k);
                    self.push_face(f.as_slice(), celli, k);
                }
            }
        }
    }
}
