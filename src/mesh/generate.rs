//! Simple meshes built in code (for tests and benchmarks): a graded-free hexahedral box.

use crate::foam::mesh_io::{Faces, Patch, PolyMesh, Vec3};

/// A box of `n[0] x n[1] x n[2]` hexahedra from `lo` to `hi`, in OpenFOAM's ordering (cells with
/// x fastest, internal faces in upper-triangular order, then the patches `xMin`, `xMax`, `yMin`,
/// `yMax`, `zMin`, `zMax`, all of type `patch`). Face normals point out of the owner cell.
pub fn hex_box(n: [usize; 3], lo: Vec3, hi: Vec3) -> PolyMesh {
    let [nx, ny, nz] = n;
    assert!(
        nx > 0 && ny > 0 && nz > 0,
        "hex_box needs at least one cell per direction"
    );
    let (px, py) = (nx + 1, ny + 1);
    let pid = |i: usize, j: usize, k: usize| (i + px * (j + py * k)) as u32;
    let cid = |i: usize, j: usize, k: usize| (i + nx * (j + ny * k)) as u32;
    let mut points = Vec::with_capacity(px * py * (nz + 1));
    for k in 0..=nz {
        for j in 0..=ny {
            for i in 0..=nx {
                let t = |a: usize, m: usize, d: usize| {
                    if a == m {
                        hi[d]
                    } else {
                        lo[d] + (hi[d] - lo[d]) * (a as f64 / m as f64)
                    }
                };
                points.push(Vec3::new(t(i, nx, 0), t(j, ny, 1), t(k, nz, 2)));
            }
        }
    }
    // Faces with normal +x, +y, +z at the low corner (i, j, k).
    let fx = |i, j, k| {
        [
            pid(i, j, k),
            pid(i, j + 1, k),
            pid(i, j + 1, k + 1),
            pid(i, j, k + 1),
        ]
    };
    let fy = |i, j, k| {
        [
            pid(i, j, k),
            pid(i, j, k + 1),
            pid(i + 1, j, k + 1),
            pid(i + 1, j, k),
        ]
    };
    let fz = |i, j, k| {
        [
            pid(i, j, k),
            pid(i + 1, j, k),
            pid(i + 1, j + 1, k),
            pid(i, j + 1, k),
        ]
    };
    let rev = |f: [u32; 4]| [f[0], f[3], f[2], f[1]];

    let n_cells = nx * ny * nz;
    let n_int = (nx - 1) * ny * nz + nx * (ny - 1) * nz + nx * ny * (nz - 1);
    let n_bnd = 2 * (ny * nz + nx * nz + nx * ny);
    let mut faces = Faces {
        offsets: Vec::with_capacity(n_int + n_bnd + 1),
        labels: Vec::with_capacity(4 * (n_int + n_bnd)),
    };
    faces.offsets.push(0);
    let mut owner = Vec::with_capacity(n_int + n_bnd);
    let mut neighbour = Vec::with_capacity(n_int);
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let c = cid(i, j, k);
                if i + 1 < nx {
                    faces.push(&fx(i + 1, j, k));
                    owner.push(c);
                    neighbour.push(cid(i + 1, j, k));
                }
                if j + 1 < ny {
                    faces.push(&fy(i, j + 1, k));
                    owner.push(c);
                    neighbour.push(cid(i, j + 1, k));
                }
                if k + 1 < nz {
                    faces.push(&fz(i, j, k + 1));
                    owner.push(c);
                    neighbour.push(cid(i, j, k + 1));
                }
            }
        }
    }
    let mut patches = Vec::new();
    let mut add_patch =
        |name: &str, faces: &mut Faces, owner: &mut Vec<u32>, list: Vec<([u32; 4], u32)>| {
            let start = faces.len();
            for (f, c) in &list {
                faces.push(f);
                owner.push(*c);
            }
            patches.push(Patch {
                name: name.to_string(),
                patch_type: "patch".to_string(),
                n_faces: list.len(),
                start_face: start,
                in_groups: Vec::new(),
                physical_type: None,
                neighbour_patch: None,
                extra: Vec::new(),
            });
        };
    let mut l = Vec::new();
    for k in 0..nz {
        for j in 0..ny {
            l.push((rev(fx(0, j, k)), cid(0, j, k)));
        }
    }
    add_patch("xMin", &mut faces, &mut owner, std::mem::take(&mut l));
    for k in 0..nz {
        for j in 0..ny {
            l.push((fx(nx, j, k), cid(nx - 1, j, k)));
        }
    }
    add_patch("xMax", &mut faces, &mut owner, std::mem::take(&mut l));
    for k in 0..nz {
        for i in 0..nx {
            l.push((rev(fy(i, 0, k)), cid(i, 0, k)));
        }
    }
    add_patch("yMin", &mut faces, &mut owner, std::mem::take(&mut l));
    for k in 0..nz {
        for i in 0..nx {
            l.push((fy(i, ny, k), cid(i, ny - 1, k)));
        }
    }
    add_patch("yMax", &mut faces, &mut owner, std::mem::take(&mut l));
    for j in 0..ny {
        for i in 0..nx {
            l.push((rev(fz(i, j, 0)), cid(i, j, 0)));
        }
    }
    add_patch("zMin", &mut faces, &mut owner, std::mem::take(&mut l));
    for j in 0..ny {
        for i in 0..nx {
            l.push((fz(i, j, nz), cid(i, j, nz - 1)));
        }
    }
    add_patch("zMax", &mut faces, &mut owner, std::mem::take(&mut l));
    debug_assert_eq!(owner.len(), n_int + n_bnd);
    debug_assert_eq!(n_cells, (*owner.iter().max().unwrap_or(&0) + 1) as usize);
    PolyMesh {
        points,
        faces,
        owner,
        neighbour,
        patches,
        ..Default::default()
    }
}
