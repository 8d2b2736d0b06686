//! Boundary patch semantics shared by the gas and the solid phase.
//!
//! Every boundary patch of a polyMesh gets one [`PatchKind`], built once from the `boundary` file's
//! patch types (the only string match). The tracker ([`super::track`]) acts on it when a particle
//! reaches a boundary face:
//!
//! * `wall`: the move stops on the face and the hit (patch, face, position, fraction of the step
//!   left) is handed back to the phase's wall model, which sets the new velocity and resumes.
//! * `patch`: outflow; the particle leaves the domain and the phase removes it.
//! * `symmetry`, `symmetryPlane`: specular reflection about the plane of the face triangle that was
//!   hit (exactly the face plane for a planar face); the velocity is reflected too and the move goes
//!   on with the rest of the displacement.
//! * `wedge`: specular reflection about the wedge plane, as for symmetry (we do not rotate the
//!   particle onto the other wedge side: for an axisymmetric flow the two are equivalent in
//!   distribution, and the reflection keeps the particle inside the mesh exactly).
//! * `empty`: the mesh is 2-D; the displacement component normal to the empty patches is zeroed
//!   before the move (OpenFOAM constrains the motion to the solution directions the same way).
//!   The velocity keeps all three components. Should a particle still reach an empty face through
//!   round-off, it is reflected specularly.
//! * `cyclic`: a particle crossing a face of the patch re-enters through the matching face of the
//!   `neighbourPatch` (same index in the patch), translated by the separation between the two
//!   patches' face centres. Translational cyclics only: a rotational pair (face normals not
//!   opposite) or a pair whose separation varies from face to face is refused with an error naming
//!   the patches.
//!
//! Other types (`processor`, `cyclicAMI`, `mappedWall`, ...) are refused with the list of the
//! supported ones.

use super::geometry::{dot, mag, MeshGeometry};
use crate::foam::mesh_io::{PolyMesh, Vec3};

/// The patch types the tracker understands.
pub const SUPPORTED_TYPES: &[&str] = &[
    "wall",
    "patch",
    "symmetry",
    "symmetryPlane",
    "empty",
    "wedge",
    "cyclic",
];

/// What a boundary patch does to a particle that reaches it.
#[derive(Clone, Debug, PartialEq)]
pub enum PatchKind {
    Wall,
    Outflow,
    Symmetry,
    Empty,
    Wedge,
    Cyclic {
        /// Index of the `neighbourPatch` in the mesh's patch list.
        neighbour: usize,
        /// Added to a position leaving through this patch to give its position on the neighbour.
        translation: Vec3,
    },
}

/// A boundary setup error: names the patch and what is wrong.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum BoundaryError {
    #[error(
        "patch '{patch}': type '{patch_type}' is not supported by the particle tracker; valid \
         types: {}",
        SUPPORTED_TYPES.join(", ")
    )]
    UnsupportedType { patch: String, patch_type: String },
    #[error("cyclic patch '{patch}': {message}")]
    Cyclic { patch: String, message: String },
}

/// The patch kind of every patch and the patch of every boundary face.
#[derive(Clone, Debug)]
pub struct Boundary {
    pub kinds: Vec<PatchKind>,
    pub names: Vec<String>,
    /// Patch index of boundary face `f` at `face_patch[f - n_internal_faces]`.
    pub face_patch: Vec<u32>,
    pub n_internal_faces: usize,
    /// Start face of every patch.
    pub starts: Vec<usize>,
    /// Unit normals of the empty directions (at most two for a 1-D case; one for 2-D).
    pub empty_directions: Vec<Vec3>,
}

impl Boundary {
    pub fn new(mesh: &PolyMesh, geom: &MeshGeometry) -> Result<Self, BoundaryError> {
        let n_int = mesh.n_internal_faces();
        let mut face_patch = vec![u32::MAX; mesh.n_faces().saturating_sub(n_int)];
        let mut kinds = Vec::with_capacity(mesh.patches.len());
        for (pi, p) in mesh.patches.iter().enumerate() {
            for f in p.start_face..p.start_face + p.n_faces {
                if f >= n_int && f - n_int < face_patch.len() {
                    face_patch[f - n_int] = pi as u32;
                }
            }
            let kind = match p.patch_type.as_str() {
                "wall" => PatchKind::Wall,
                "patch" => PatchKind::Outflow,
                "symmetry" | "symmetryPlane" => PatchKind::Symmetry,
                "empty" => PatchKind::Empty,
                "wedge" => PatchKind::Wedge,
                "cyclic" => cyclic_kind(mesh, geom, pi)?,
                other => {
                    return Err(BoundaryError::UnsupportedType {
                        patch: p.name.clone(),
                        patch_type: other.to_string(),
                    })
                }
            };
            kinds.push(kind);
        }
        // Empty directions: the area-weighted mean normal of the empty patches, clustered.
        let mut empty_directions: Vec<Vec3> = Vec::new();
        for (pi, p) in mesh.patches.iter().enumerate() {
            if kinds[pi] != PatchKind::Empty {
                continue;
            }
            for f in p.start_face..p.start_face + p.n_faces {
                let a = geom.face_areas[f];
                let m = mag(&a);
                if m == 0.0 {
                    continue;
                }
                let n = a / m;
                if !empty_directions
                    .iter()
                    .any(|d| dot(d, &n).abs() > 1.0 - 1e-6)
                {
                    // Orthogonalise against directions already found.
                    let mut v = n;
                    for d in &empty_directions {
                        v -= *d * dot(d, &v);
                    }
                    let mv = mag(&v);
                    if mv > 1e-6 && empty_directions.len() < 2 {
                        empty_directions.push(v / mv);
                    }
                }
            }
        }
        Ok(Boundary {
            kinds,
            names: mesh.patches.iter().map(|p| p.name.clone()).collect(),
            face_patch,
            n_internal_faces: n_int,
            starts: mesh.patches.iter().map(|p| p.start_face).collect(),
            empty_directions,
        })
    }

    /// The patch of boundary face `face` (None for an internal face or an unpatched face).
    #[inline]
    pub fn patch_of(&self, face: usize) -> Option<usize> {
        if face < self.n_internal_faces {
            return None;
        }
        match self.face_patch.get(face - self.n_internal_faces) {
            Some(&p) if p != u32::MAX => Some(p as usize),
            _ => None,
        }
    }

    /// Remove the components of `d` along the empty directions.
    #[inline]
    pub fn constrain(&self, d: &mut Vec3) {
        for e in &self.empty_directions {
            let c = dot(e, d);
            *d -= *e * c;
        }
    }
}

fn cyclic_kind(
    mesh: &PolyMesh,
    geom: &MeshGeometry,
    pi: usize,
) -> Result<PatchKind, BoundaryError> {
    let p = &mesh.patches[pi];
    let err = |message: String| BoundaryError::Cyclic {
        patch: p.name.clone(),
        message,
    };
    let nb_name = p
        .neighbour_patch
        .as_deref()
        .ok_or_else(|| err("no 'neighbourPatch' entry".to_string()))?;
    let nb = mesh
        .patches
        .iter()
        .position(|q| q.name == nb_name)
        .ok_or_else(|| {
            err(format!(
                "neighbourPatch '{nb_name}' is not a patch of the mesh"
            ))
        })?;
    let q = &mesh.patches[nb];
    if q.n_faces != p.n_faces {
        return Err(err(format!(
            "has {} faces but its neighbourPatch '{}' has {}",
            p.n_faces, q.name, q.n_faces
        )));
    }
    if p.n_faces == 0 {
        return Ok(PatchKind::Cyclic {
            neighbour: nb,
            translation: Vec3::zeros(),
        });
    }
    let mut t_sum = Vec3::zeros();
    for i in 0..p.n_faces {
        t_sum += geom.face_centres[q.start_face + i] - geom.face_centres[p.start_face + i];
    }
    let t = t_sum / p.n_faces as f64;
    for i in 0..p.n_faces {
        let (fa, fb) = (p.start_face + i, q.start_face + i);
        let (aa, ab) = (geom.face_areas[fa], geom.face_areas[fb]);
        let scale = mag(&aa).sqrt().max(1e-300);
        let ti = geom.face_centres[fb] - geom.face_centres[fa];
        if mag(&(ti - t)) > 1e-6 * scale.max(mag(&t) * 1e-3) {
            return Err(err(format!(
                "face {fa} and its partner face {fb} on '{}' are separated by ({} {} {}), not by \
                 the patch translation ({} {} {}): only translational cyclics are supported \
                 (rotational cyclics are refused)",
                q.name, ti.x, ti.y, ti.z, t.x, t.y, t.z
            )));
        }
        let na = aa / mag(&aa).max(1e-300);
        let nbv = ab / mag(&ab).max(1e-300);
        if dot(&na, &nbv) > -1.0 + 1e-6 {
            return Err(err(format!(
                "face {fa} and its partner face {fb} on '{}' are not parallel and opposite: \
                 rotational cyclics are not supported",
                q.name
            )));
        }
    }
    Ok(PatchKind::Cyclic {
        neighbour: nb,
        translation: t,
    })
}
