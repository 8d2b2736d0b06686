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
    let g = Grid { n };
    let n_int = (nx - 1) * ny * nz + nx * (ny - 1) * nz + nx * ny * (nz - 1);
    let n_bnd = 2 * (ny * nz + nx * nz + nx * ny);
    let mut mesh = PolyMesh {
        points: g.points(lo, hi),
        faces: Faces {
            offsets: Vec::with_capacity(n_int + n_bnd + 1),
            labels: Vec::with_capacity(4 * (n_int + n_bnd)),
        },
        owner: Vec::with_capacity(n_int + n_bnd),
        neighbour: Vec::with_capacity(n_int),
        ..Default::default()
    };
    mesh.faces.offsets.push(0);
    g.internal_faces(&mut mesh);
    g.boundary_patches(&mut mesh);
    debug_assert_eq!(mesh.owner.len(), n_int + n_bnd);
    debug_assert_eq!(
        nx * ny * nz,
        (*mesh.owner.iter().max().unwrap_or(&0) + 1) as usize
    );
    mesh
}

/// The point and cell numbering of a box of `n` hexahedra, and its faces.
struct Grid {
    n: [usize; 3],
}

impl Grid {
    fn pid(&self, i: usize, j: usize, k: usize) -> u32 {
        let [nx, ny, _] = self.n;
        (i + (nx + 1) * (j + (ny + 1) * k)) as u32
    }

    fn cid(&self, i: usize, j: usize, k: usize) -> u32 {
        let [nx, ny, _] = self.n;
        (i + nx * (j + ny * k)) as u32
    }

    /// The points, x fastest; the last line of each axis exactly at `hi`.
    fn points(&self, lo: Vec3, hi: Vec3) -> Vec<Vec3> {
        let [nx, ny, nz] = self.n;
        let mut points = Vec::with_capacity((nx + 1) * (ny + 1) * (nz + 1));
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
        points
    }

    /// The face with normal +x at the low corner (i, j, k).
    fn fx(&self, i: usize, j: usize, k: usize) -> [u32; 4] {
        [
            self.pid(i, j, k),
            self.pid(i, j + 1, k),
            self.pid(i, j + 1, k + 1),
            self.pid(i, j, k + 1),
        ]
    }

    /// The face with normal +y at the low corner (i, j, k).
    fn fy(&self, i: usize, j: usize, k: usize) -> [u32; 4] {
        [
            self.pid(i, j, k),
            self.pid(i, j, k + 1),
            self.pid(i + 1, j, k + 1),
            self.pid(i + 1, j, k),
        ]
    }

    /// The face with normal +z at the low corner (i, j, k).
    fn fz(&self, i: usize, j: usize, k: usize) -> [u32; 4] {
        [
            self.pid(i, j, k),
            self.pid(i + 1, j, k),
            self.pid(i + 1, j + 1, k),
            self.pid(i, j + 1, k),
        ]
    }

    /// The internal faces in upper-triangular order (by owner, then neighbour).
    fn internal_faces(&self, mesh: &mut PolyMesh) {
        let [nx, ny, nz] = self.n;
        let mut push = |f: [u32; 4], o: u32, n: u32| {
            mesh.faces.push(&f);
            mesh.owner.push(o);
            mesh.neighbour.push(n);
        };
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let c = self.cid(i, j, k);
                    if i + 1 < nx {
                        push(self.fx(i + 1, j, k), c, self.cid(i + 1, j, k));
                    }
                    if j + 1 < ny {
                        push(self.fy(i, j + 1, k), c, self.cid(i, j + 1, k));
                    }
                    if k + 1 < nz {
                        push(self.fz(i, j, k + 1), c, self.cid(i, j, k + 1));
                    }
                }
            }
        }
    }

    /// The six boundary patches `xMin`, `xMax`, `yMin`, `yMax`, `zMin`, `zMax`, each face pointing
    /// out of the box.
    fn boundary_patches(&self, mesh: &mut PolyMesh) {
        let [nx, ny, nz] = self.n;
        let rev = |f: [u32; 4]| [f[0], f[3], f[2], f[1]];
        let mut l = Vec::new();
        for k in 0..nz {
            for j in 0..ny {
                l.push((rev(self.fx(0, j, k)), self.cid(0, j, k)));
            }
        }
        add_patch(mesh, "xMin", std::mem::take(&mut l));
        for k in 0..nz {
            for j in 0..ny {
                l.push((self.fx(nx, j, k), self.cid(nx - 1, j, k)));
            }
        }
        add_patch(mesh, "xMax", std::mem::take(&mut l));
        for k in 0..nz {
            for i in 0..nx {
                l.push((rev(self.fy(i, 0, k)), self.cid(i, 0, k)));
            }
        }
        add_patch(mesh, "yMin", std::mem::take(&mut l));
        for k in 0..nz {
            for i in 0..nx {
                l.push((self.fy(i, ny, k), self.cid(i, ny - 1, k)));
            }
        }
        add_patch(mesh, "yMax", std::mem::take(&mut l));
        for j in 0..ny {
            for i in 0..nx {
                l.push((rev(self.fz(i, j, 0)), self.cid(i, j, 0)));
            }
        }
        add_patch(mesh, "zMin", std::mem::take(&mut l));
        for j in 0..ny {
            for i in 0..nx {
                l.push((self.fz(i, j, nz), self.cid(i, j, nz - 1)));
            }
        }
        add_patch(mesh, "zMax", l);
    }
}

/// Append the faces `list` (face, owner) as the patch `name` of type `patch`.
fn add_patch(mesh: &mut PolyMesh, name: &str, list: Vec<([u32; 4], u32)>) {
    let start = mesh.faces.len();
    for (f, c) in &list {
        mesh.faces.push(f);
        mesh.owner.push(*c);
    }
    mesh.patches.push(Patch {
        name: name.to_string(),
        patch_type: "patch".to_string(),
        n_faces: list.len(),
        start_face: start,
        in_groups: Vec::new(),
        physical_type: None,
        neighbour_patch: None,
        extra: Vec::new(),
    });
}
