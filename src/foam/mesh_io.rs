//! polyMesh: points, faces, owner, neighbour, boundary, zones; ascii and binary, `.gz`.

use nalgebra::Vector3;

pub type Vec3 = Vector3<f64>;

/// Faces stored compactly: face `i` is `labels[offsets[i]..offsets[i+1]]` (point labels).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Faces {
    pub offsets: Vec<u32>,
    pub labels: Vec<u32>,
}

impl Faces {
    pub fn new() -> Self {
        Faces {
            offsets: vec![0],
            labels: Vec::new(),
        }
    }
    pub fn len(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    pub fn get(&self, i: usize) -> &[u32] {
        &self.labels[self.offsets[i] as usize..self.offsets[i + 1] as usize]
    }
    pub fn push(&mut self, face: &[u32]) {
        if self.offsets.is_empty() {
            self.offsets.push(0);
        }
        self.labels.extend_from_slice(face);
        self.offsets.push(self.labels.len() as u32);
    }
    pub fn iter(&self) -> impl Iterator<Item = &[u32]> + '_ {
        (0..self.len()).map(move |i| self.get(i))
    }
}

/// One boundary patch as written in `constant/polyMesh/boundary`.
#[derive(Clone, Debug, PartialEq)]
pub struct Patch {
    pub name: String,
    /// `patch`, `wall`, `empty`, `symmetry`, `symmetryPlane`, `wedge`, `cyclic`, `processor`, ...
    pub patch_type: String,
    pub n_faces: usize,
    pub start_face: usize,
    pub in_groups: Vec<String>,
    pub physical_type: Option<String>,
    /// For `cyclic`: the partner patch.
    pub neighbour_patch: Option<String>,
    /// Any other entries of the patch dictionary (e.g. `transform`, `matchTolerance`), keyword and
    /// the value text exactly as it is to be written (without the `;`), in file order.
    pub extra: Vec<(String, String)>,
}

/// A zone (cellZones, faceZones, pointZones): a name and the labels it holds.
#[derive(Clone, Debug, PartialEq)]
pub struct Zone {
    pub name: String,
    pub labels: Vec<u32>,
    /// faceZones only: per-face flip map.
    pub flip_map: Option<Vec<bool>>,
}

/// A polyMesh in OpenFOAM's ordering: internal faces first (upper-triangular order), then the
/// boundary faces patch by patch.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PolyMesh {
    pub points: Vec<Vec3>,
    pub faces: Faces,
    /// Owner cell of every face.
    pub owner: Vec<u32>,
    /// Neighbour cell of every internal face (`neighbour.len()` = number of internal faces).
    pub neighbour: Vec<u32>,
    pub patches: Vec<Patch>,
    pub cell_zones: Vec<Zone>,
    pub face_zones: Vec<Zone>,
    pub point_zones: Vec<Zone>,
}

impl PolyMesh {
    pub fn n_points(&self) -> usize {
        self.points.len()
    }
    pub fn n_faces(&self) -> usize {
        self.faces.len()
    }
    pub fn n_internal_faces(&self) -> usize {
        self.neighbour.len()
    }
    /// Number of cells: one more than the largest owner or neighbour label.
    pub fn n_cells(&self) -> usize {
        let m = self
            .owner
            .iter()
            .chain(self.neighbour.iter())
            .copied()
            .max();
        m.map_or(0, |m| m as usize + 1)
    }
}
