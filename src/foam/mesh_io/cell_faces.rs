//! Mesh addressing derived from owner/neighbour: the faces of every cell (OpenFOAM's
//! `primitiveMesh::cells()`), from the polyMesh files alone.

use super::PolyMesh;

/// The faces of each cell, compactly: cell `c` has faces `faces[offsets[c]..offsets[c+1]]`, in
/// OpenFOAM's `primitiveMesh::cells()` order: the faces it owns (ascending), then the faces it is
/// the neighbour of (ascending).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CellFaces {
    pub offsets: Vec<usize>,
    pub faces: Vec<u32>,
}

impl CellFaces {
    pub fn new(mesh: &PolyMesh) -> Self {
        Self::from_owner_neighbour(&mesh.owner, &mesh.neighbour, mesh.n_cells())
    }

    pub fn from_owner_neighbour(owner: &[u32], neighbour: &[u32], n_cells: usize) -> Self {
        let mut n_own = vec![0usize; n_cells];
        let mut n_nei = vec![0usize; n_cells];
        for &o in owner {
            n_own[o as usize] += 1;
        }
        for &n in neighbour {
            n_nei[n as usize] += 1;
        }
        let mut offsets = Vec::with_capacity(n_cells + 1);
        offsets.push(0);
        for c in 0..n_cells {
            offsets.push(offsets[c] + n_own[c] + n_nei[c]);
        }
        let mut faces = vec![0u32; offsets[n_cells]];
        let mut cursor: Vec<usize> = offsets[..n_cells].to_vec();
        for (f, &o) in owner.iter().enumerate() {
            let c = o as usize;
            faces[cursor[c]] = f as u32;
            cursor[c] += 1;
        }
        for (f, &n) in neighbour.iter().enumerate() {
            let c = n as usize;
            faces[cursor[c]] = f as u32;
            cursor[c] += 1;
        }
        CellFaces { offsets, faces }
    }

    pub fn len(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn get(&self, c: usize) -> &[u32] {
        &self.faces[self.offsets[c]..self.offsets[c + 1]]
    }
}
