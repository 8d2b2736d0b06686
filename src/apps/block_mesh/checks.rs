//! The patch checks Debian's blockMesh makes when it builds the polyMesh, which stop it with a
//! fatal error: a `symmetryPlane` must be planar (`symmetryPlanePolyPatch::calcGeometry`), and
//! the two halves of a `cyclic` must have the same number of faces, the same transform, and
//! face areas that match face by face (`cyclicPolyPatch::calcTransforms`).

use super::spec::face_centre_area;
use crate::foam::error::{FoamError, Loc, Result};
use crate::foam::mesh_io::{PolyMesh, Vec3};

const SMALL: f64 = 1.0e-15;
const ROOTVSMALL: f64 = 1.0e-150;

fn extra<'a>(p: &'a crate::foam::mesh_io::Patch, key: &str) -> Option<&'a str> {
    p.extra
        .iter()
        .find(|(k, _)| k == key)
        .map(|(_, v)| v.as_str())
}

/// `locs[p]`: where patch `p` is defined (for the error message).
pub fn check_patches(mesh: &PolyMesh, locs: &[Loc]) -> Result<()> {
    let area = |f: usize| -> Vec3 {
        let pts: Vec<Vec3> = mesh
            .faces
            .get(f)
            .iter()
            .map(|&l| mesh.points[l as usize])
            .collect();
        face_centre_area(&pts).1
    };
    for (pi, p) in mesh.patches.iter().enumerate() {
        if p.patch_type == "symmetryPlane" && p.n_faces > 0 {
            let nf: Vec<Vec3> = (p.start_face..p.start_face + p.n_faces)
                .map(|f| {
                    let a = area(f);
                    a / (a.norm() + 1e-300)
                })
                .collect();
            let avg = nf.iter().fold(Vec3::zeros(), |s, x| s + x) / nf.len() as f64;
            for (i, n) in nf.iter().enumerate() {
                let d = (avg - n).norm_squared();
                if d > SMALL {
                    return Err(FoamError::at(
                        &locs[pi],
                        format!(
                            "symmetry plane '{}' is not planar: the normal ({} {} {}) of its face {i} differs from the average normal by {d:e}; split the patch into planar parts or make it a 'symmetry' patch",
                            p.name, n.x, n.y, n.z
                        ),
                    ));
                }
            }
        }
        if p.patch_type == "cyclic" {
            let nbr = match &p.neighbour_patch {
                Some(n) => n,
                None => continue,
            };
            let Some(ni) = mesh.patches.iter().position(|q| &q.name == nbr) else {
                return Err(FoamError::at_key(
                    &locs[pi],
                    "neighbourPatch",
                    format!(
                        "cyclic patch '{}': neighbourPatch '{nbr}' does not exist",
                        p.name
                    ),
                ));
            };
            if pi > ni {
                continue;
            }
            let q = &mesh.patches[ni];
            if q.patch_type != "cyclic" || q.neighbour_patch.as_deref() != Some(p.name.as_str()) {
                return Err(FoamError::at_key(
                    &locs[pi],
                    "neighbourPatch",
                    format!(
                        "cyclic patch '{}': its neighbour '{}' must be a cyclic patch with neighbourPatch {}",
                        p.name, q.name, p.name
                    ),
                ));
            }
            if p.n_faces != q.n_faces {
                return Err(FoamError::at(
                    &locs[pi],
                    format!(
                        "cyclic patch '{}' has {} faces whereas its neighbour '{}' has {}",
                        p.name, p.n_faces, q.name, q.n_faces
                    ),
                ));
            }
            if extra(p, "transform") != extra(q, "transform") {
                return Err(FoamError::at_key(
                    &locs[pi],
                    "transform",
                    format!(
                        "cyclic patches '{}' and '{}' have different transforms",
                        p.name, q.name
                    ),
                ));
            }
            let tol: f64 = extra(p, "matchTolerance")
                .and_then(|s| s.parse().ok())
                .unwrap_or(1e-4);
            for i in 0..p.n_faces {
                let a = area(p.start_face + i).norm();
                let b = area(q.start_face + i).norm();
                if a < ROOTVSMALL && b < ROOTVSMALL {
                    continue;
                }
                let diff = (a - b).abs() / ((a + b) / 2.0);
                if diff > tol {
                    return Err(FoamError::at(
                        &locs[pi],
                        format!(
                            "cyclic patch '{}': face {i} area {a} does not match the area {b} of face {i} of '{}' (by {}%, matchTolerance {tol}); list the faces of the two patches in corresponding order",
                            p.name,
                            q.name,
                            100.0 * diff
                        ),
                    ));
                }
            }
        }
    }
    Ok(())
}
