//! polyMesh: points, faces, owner, neighbour, boundary, zones; ascii and binary, `.gz`.
//!
//! [`PolyMesh::read`] reads a `polyMesh` directory as OpenFOAM writes it (ascii or binary, each
//! file optionally gzipped), through the crate's dictionary parser, and checks that the files agree
//! with each other (errors name the file and what is wrong). [`PolyMesh::write`] writes the files in
//! OpenFOAM v1912's layout: the ascii output is byte-identical to what Debian's `blockMesh` writes
//! for the same mesh. A write goes into a temporary directory beside the target, which replaces the
//! old `polyMesh` only once it is complete.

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

mod cell_faces;
mod read;
mod write;

pub use cell_faces::CellFaces;
pub use write::{Format, WriteOptions, ZoneFiles};

/// An inconsistency between the files of a mesh (found on read, or before a write).
#[derive(Clone, Debug, PartialEq)]
pub enum MeshProblem {
    OwnerLength {
        owner: usize,
        faces: usize,
    },
    NeighbourLength {
        neighbour: usize,
        owner: usize,
    },
    FaceTooSmall {
        face: usize,
        n: usize,
    },
    PointLabel {
        face: usize,
        label: u32,
        n_points: usize,
    },
    SameCell {
        face: usize,
        cell: u32,
    },
    /// A cell label beyond what the faces can make (cells are numbered 0 to nCells-1, each with
    /// at least one face): `in_owner` tells which file holds it.
    CellLabel {
        in_owner: bool,
        face: usize,
        label: u32,
        limit: usize,
    },
    /// A cell number no face refers to.
    UnusedCell {
        cell: usize,
        n_cells: usize,
    },
    Patches(String),
    Zone {
        object: &'static str,
        name: String,
        label: u32,
        limit: usize,
    },
}

impl std::fmt::Display for MeshProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MeshProblem::OwnerLength { owner, faces } => write!(
                f,
                "owner has {owner} entries but faces has {faces} faces: owner must give one cell \
                 per face ({})",
                if owner < faces {
                    "owner is shorter than faces"
                } else {
                    "owner is longer than faces"
                }
            ),
            MeshProblem::NeighbourLength { neighbour, owner } => write!(
                f,
                "neighbour has {neighbour} entries, more than the {owner} faces in owner: \
                 neighbour lists the internal faces, which come first"
            ),
            MeshProblem::FaceTooSmall { face, n } => {
                write!(f, "face {face} has {n} vertices; a face needs at least 3")
            }
            MeshProblem::PointLabel {
                face,
                label,
                n_points,
            } => write!(
                f,
                "face {face} uses point {label}, out of range: points has {n_points} points \
                 (valid labels 0 to {})",
                *n_points as i64 - 1
            ),
            MeshProblem::SameCell { face, cell } => write!(
                f,
                "internal face {face} has cell {cell} as both owner and neighbour"
            ),
            MeshProblem::CellLabel {
                in_owner,
                face,
                label,
                limit,
            } => write!(
                f,
                "{} of face {face} is cell {label}, but {limit} face sides can make at most \
                 {limit} cells (cells are numbered from 0 without gaps)",
                if *in_owner {
                    "the owner"
                } else {
                    "the neighbour"
                }
            ),
            MeshProblem::UnusedCell { cell, n_cells } => write!(
                f,
                "cell {cell} has no faces: cells must be numbered 0 to {} without gaps (no \
                 owner or neighbour entry names cell {cell})",
                n_cells - 1
            ),
            MeshProblem::Patches(m) => f.write_str(m),
            MeshProblem::Zone {
                object,
                name,
                label,
                limit,
            } => write!(
                f,
                "{object}: zone '{name}' holds label {label}, out of range (the mesh has {limit})"
            ),
        }
    }
}

impl PolyMesh {
    /// The first inconsistency between points, faces, owner, neighbour, patches and zones.
    pub fn find_problem(&self) -> Option<MeshProblem> {
        let n_faces = self.n_faces();
        let n_points = self.n_points();
        if self.owner.len() != n_faces {
            return Some(MeshProblem::OwnerLength {
                owner: self.owner.len(),
                faces: n_faces,
            });
        }
        if self.neighbour.len() > self.owner.len() {
            return Some(MeshProblem::NeighbourLength {
                neighbour: self.neighbour.len(),
                owner: self.owner.len(),
            });
        }
        for (i, f) in self.faces.iter().enumerate() {
            if f.len() < 3 {
                return Some(MeshProblem::FaceTooSmall {
                    face: i,
                    n: f.len(),
                });
            }
            if let Some(&l) = f.iter().find(|&&l| l as usize >= n_points) {
                return Some(MeshProblem::PointLabel {
                    face: i,
                    label: l,
                    n_points,
                });
            }
        }
        for (i, (&o, &n)) in self.owner.iter().zip(&self.neighbour).enumerate() {
            if o == n {
                return Some(MeshProblem::SameCell { face: i, cell: o });
            }
        }
        // Bound the cell labels before anything allocates per cell.
        let limit = self.owner.len() + self.neighbour.len();
        for (in_owner, list) in [(true, &self.owner), (false, &self.neighbour)] {
            if let Some((face, &label)) =
                list.iter().enumerate().find(|(_, &c)| c as usize >= limit)
            {
                return Some(MeshProblem::CellLabel {
                    in_owner,
                    face,
                    label,
                    limit,
                });
            }
        }
        let n_cells = self.n_cells();
        let mut used = vec![false; n_cells];
        for &c in self.owner.iter().chain(&self.neighbour) {
            used[c as usize] = true;
        }
        if let Some(cell) = used.iter().position(|u| !u) {
            return Some(MeshProblem::UnusedCell { cell, n_cells });
        }
        if let Some(m) = self.patch_problem() {
            return Some(MeshProblem::Patches(m));
        }
        for (zones, object, limit) in [
            (&self.cell_zones, "cellZones", n_cells),
            (&self.face_zones, "faceZones", n_faces),
            (&self.point_zones, "pointZones", n_points),
        ] {
            for z in zones {
                if let Some(&l) = z.labels.iter().find(|&&l| l as usize >= limit) {
                    return Some(MeshProblem::Zone {
                        object,
                        name: z.name.clone(),
                        label: l,
                        limit,
                    });
                }
            }
        }
        None
    }

    fn patch_problem(&self) -> Option<String> {
        let n_internal = self.n_internal_faces();
        let n_faces = self.n_faces();
        let mut next = n_internal;
        for (i, p) in self.patches.iter().enumerate() {
            if p.start_face != next {
                return Some(if i == 0 {
                    format!(
                        "patch '{}' starts at face {} but the boundary faces start at face {} \
                         (the number of internal faces, from neighbour)",
                        p.name, p.start_face, n_internal
                    )
                } else {
                    let prev = &self.patches[i - 1];
                    format!(
                        "patch '{}' starts at face {} but the previous patch '{}' ends at face {} \
                         (startFace {} + nFaces {}): patches must cover the boundary faces \
                         contiguously",
                        p.name, p.start_face, prev.name, next, prev.start_face, prev.n_faces
                    )
                });
            }
            next += p.n_faces;
        }
        if next != n_faces {
            return Some(match self.patches.last() {
                Some(last) => format!(
                    "the patches cover faces {n_internal} to {} but the mesh has {n_faces} faces \
                     ({} boundary faces): the last patch '{}' should end at face {n_faces}",
                    next as i64 - 1,
                    n_faces - n_internal.min(n_faces),
                    last.name
                ),
                None => format!(
                    "the mesh has {} boundary faces but no patches",
                    n_faces - n_internal.min(n_faces)
                ),
            });
        }
        None
    }

    /// Consistency check before a write: `Err` holds the problem's description.
    pub fn validate(&self) -> std::result::Result<(), String> {
        match self.find_problem() {
            None => Ok(()),
            Some(p) => Err(p.to_string()),
        }
    }
}
