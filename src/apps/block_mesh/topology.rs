//! The block topology (a polyMesh whose cells are the blocks), point merging between blocks
//! (`blockMesh::calcMergeInfo`), and the final points, cells and patch faces
//! (`blockMesh::createPoints/createCells/createPatches`).

use super::block::Block;
use super::poly::{from_shapes, ShapeMesh, ShapeMeshError};
use super::shapes::{face_compare, CellShape, SmallFace};
use super::spec::{BlockMeshSpec, HEX_FACES};
use crate::foam::error::{FoamError, Result};
use crate::foam::mesh_io::Vec3;
use std::collections::HashMap;

const SMALL: f64 = 1.0e-15;

/// A patch of the topology: name, type, and where its dictionary comes from.
#[derive(Clone, Debug)]
pub struct TopoPatch {
    pub name: String,
    pub patch_type: String,
    /// Index into `spec.patches`, or `None` for a default patch created (or re-created) for the
    /// undefined block faces (then only type and name are known, as in OpenFOAM).
    pub spec_index: Option<usize>,
}

pub struct Topology {
    pub mesh: ShapeMesh,
    pub patches: Vec<TopoPatch>,
}

/// Build the block topology. Errors name the patch face that is not on a block boundary.
pub fn topology(spec: &BlockMeshSpec) -> Result<Topology> {
    let cells: Vec<CellShape> = spec
        .blocks
        .iter()
        .map(|b| CellShape::hex(b.verts.map(|v| v as u32)))
        .collect();
    let pf: Vec<Vec<SmallFace>> = spec
        .patches
        .iter()
        .map(|p| {
            p.faces
                .iter()
                .map(|f| SmallFace {
                    n: 4,
                    p: f.map(|v| v as u32),
                })
                .collect()
        })
        .collect();
    let mesh = from_shapes(spec.vertices.len(), &cells, &pf).map_err(|e| match e {
        ShapeMeshError::NotOnCell { patch, face } => {
            let p = &spec.patches[patch];
            let f = p.faces[face];
            FoamError::at_key(
                &p.face_locs[face],
                "faces",
                format!(
                    "patch '{}': face ({} {} {} {}) is not a face of any block",
                    p.name, f[0], f[1], f[2], f[3]
                ),
            )
        }
        ShapeMeshError::AlreadyUsed { patch, face, cell } => {
            let p = &spec.patches[patch];
            let f = p.faces[face];
            FoamError::at_key(
                &p.face_locs[face],
                "faces",
                format!(
                    "patch '{}': face ({} {} {} {}) of block {cell} is an internal face between two blocks or already belongs to another patch",
                    p.name, f[0], f[1], f[2], f[3]
                ),
            )
        }
    })?;

    let mut patches: Vec<TopoPatch> = spec
        .patches
        .iter()
        .enumerate()
        .map(|(i, p)| TopoPatch {
            name: p.name.clone(),
            patch_type: p.patch_type.clone(),
            spec_index: Some(i),
        })
        .collect();
    let mut mesh = mesh;
    let n_default = mesh.n_faces() - mesh.default_start;
    if n_default > 0 {
        if let Some(pi) = patches
            .iter()
            .position(|p| p.name == spec.default_patch_name)
        {
            if pi != patches.len() - 1 || mesh.patch_sizes[pi] != 0 {
                return Err(FoamError::at_key(
                    &spec.patches[pi].loc,
                    "defaultPatch",
                    format!(
                        "default patch '{}' already has faces in it or is not last in the list of patches",
                        spec.default_patch_name
                    ),
                ));
            }
            patches[pi].spec_index = None;
            mesh.patch_starts[pi] = mesh.default_start;
            mesh.patch_sizes[pi] = n_default;
        } else {
            patches.push(TopoPatch {
                name: spec.default_patch_name.clone(),
                patch_type: spec.default_patch_type.clone(),
                spec_index: None,
            });
            mesh.patch_starts.push(mesh.default_start);
            mesh.patch_sizes.push(n_default);
        }
        mesh.default_start = mesh.n_faces();
    }
    Ok(Topology { mesh, patches })
}

/// Index of the first local hex face of block `b` that equals topology face `f`.
fn local_face(topo: &ShapeMesh, cells: &[CellShape], b: usize, f: usize) -> Option<usize> {
    let tf = topo.faces.get(f);
    (0..6).find(|&k| face_compare(cells[b].face(k).as_slice(), tf) != 0)
}

/// Block point merge: `merge[global block point] = final point label`; returns the number of
/// final points.
pub fn merge_points(
    spec: &BlockMeshSpec,
    topo: &Topology,
    blocks: &[Block],
    offsets: &[usize],
) -> Result<(Vec<u32>, usize)> {
    let n_total: usize = blocks.iter().map(|b| b.n_points()).sum();
    let m = Merger {
        spec,
        tm: &topo.mesh,
        blocks,
        offsets,
        cells: spec
            .blocks
            .iter()
            .map(|b| CellShape::hex(b.verts.map(|v| v as u32)))
            .collect(),
    };
    let n_internal = m.tm.neighbour.len();
    let n_faces = m.tm.n_faces();
    let mut ml = MergeList(vec![-1; n_total]);
    let mut glue: Vec<Vec<[i64; 4]>> = vec![Vec::new(); n_internal];
    let mut p_face_of = vec![0usize; n_faces];
    let mut n_face_of = vec![0usize; n_internal];
    for bf in 0..n_faces {
        let (kp, pfaces, sqr_merge_tol) = m.collapse_face(bf, &mut ml)?;
        p_face_of[bf] = kp;
        if bf < n_internal {
            let (kn, cur) = m.glue_face(bf, &pfaces, sqr_merge_tol, &mut ml)?;
            n_face_of[bf] = kn;
            glue[bf] = cur;
        }
    }
    m.propagate(&glue, &p_face_of, &mut ml)?;
    m.check_merged(&p_face_of, &n_face_of, &ml)?;
    number_points(spec, &ml.0)
}

/// `mergeList`: per global block point, the lowest point it is merged with (-1: none yet).
struct MergeList(Vec<i64>);

impl MergeList {
    /// Merge points `p1` and `p2` (and what each is merged with already).
    fn join(&mut self, p1: usize, p2: usize) {
        let ml = &mut self.0;
        let mut m = p1.min(p2) as i64;
        if ml[p1] != -1 {
            m = m.min(ml[p1]);
        }
        if ml[p2] != -1 {
            m = m.min(ml[p2]);
        }
        ml[p1] = m;
        ml[p2] = m;
    }
}

/// What the merge reads: the blocks, their point offsets, the block topology and its hexes.
struct Merger<'a> {
    spec: &'a BlockMeshSpec,
    tm: &'a ShapeMesh,
    blocks: &'a [Block],
    offsets: &'a [usize],
    cells: Vec<CellShape>,
}

impl Merger<'_> {
    fn cell_face(&self, b: usize, k: usize) -> usize {
        self.tm.cell_faces[self.tm.cell_face_offsets[b] as usize + k] as usize
    }

    /// Topology face `bf` on its owner block: merge the coincident points of the block faces on
    /// it; returns the block's local face, those block faces, and the squared merge tolerance
    /// (a tenth of the smallest squared distance between points not merged).
    fn collapse_face(
        &self,
        bf: usize,
        ml: &mut MergeList,
    ) -> Result<(usize, Vec<[usize; 4]>, f64)> {
        let spec = self.spec;
        let bp = self.tm.owner[bf] as usize;
        let kp = (0..6)
            .find(|&k| self.cell_face(bp, k) == bf)
            .ok_or_else(|| {
                FoamError::at(
                    &spec.blocks[bp].loc,
                    format!("cannot find merge face for block {bp}"),
                )
            })?;
        let blk = &self.blocks[bp];
        let pts = &blk.points;
        let pfaces = blk.boundary_faces(kp);

        // merge tolerance from the block's bounding box; collapse coincident points on the face
        let mut lo = Vec3::repeat(f64::INFINITY);
        let mut hi = Vec3::repeat(f64::NEG_INFINITY);
        for &v in &spec.blocks[bp].verts {
            let x = spec.vertices[v];
            lo = lo.inf(&x);
            hi = hi.sup(&x);
        }
        let merge_sqr_dist = (10.0 * SMALL * (hi - lo)).norm_squared();
        let mut sqr_merge_tol = f64::MAX;
        let op = self.offsets[bp];
        for f in &pfaces {
            for a in 0..4 {
                for b in 0..4 {
                    if a != b {
                        let d = (pts[f[a]] - pts[f[b]]).norm_squared();
                        if d < merge_sqr_dist {
                            ml.join(f[a] + op, f[b] + op);
                        } else {
                            sqr_merge_tol = sqr_merge_tol.min(d);
                        }
                    }
                }
            }
        }
        Ok((kp, pfaces, sqr_merge_tol / 10.0))
    }

    /// Internal topology face `bf`: merge each point of the owner block's faces `pfaces` with
    /// the neighbour block's points within the tolerance; returns the neighbour's local face and,
    /// per owner face, the neighbour point each of its points is glued to.
    fn glue_face(
        &self,
        bf: usize,
        pfaces: &[[usize; 4]],
        sqr_merge_tol: f64,
        ml: &mut MergeList,
    ) -> Result<(usize, Vec<[i64; 4]>)> {
        let spec = self.spec;
        let bp = self.tm.owner[bf] as usize;
        let bn = self.tm.neighbour[bf] as usize;
        let kn = local_face(self.tm, &self.cells, bn, bf).ok_or_else(|| {
            FoamError::at(
                &spec.blocks[bn].loc,
                format!("cannot find merge face for block {bn}"),
            )
        })?;
        let pts = &self.blocks[bp].points;
        let nblk = &self.blocks[bn];
        let npts = &nblk.points;
        let nfaces = nblk.boundary_faces(kn);
        if spec.check_face_correspondence && pfaces.len() != nfaces.len() {
            return Err(FoamError::at(
                &spec.blocks[bn].loc,
                format!(
                    "inconsistent number of faces between block pair {bp} and {bn} ({} and {}): the numbers of cells along their common face differ",
                    pfaces.len(),
                    nfaces.len()
                ),
            ));
        }
        let (op, on) = (self.offsets[bp], self.offsets[bn]);
        let grid = PointGrid::new(&nfaces, npts, sqr_merge_tol);
        let mut cur: Vec<[i64; 4]> = Vec::with_capacity(pfaces.len());
        let mut cand: Vec<u32> = Vec::new();
        for f in pfaces {
            let mut cp = [-1i64; 4];
            for (a, &pl) in f.iter().enumerate() {
                let x = pts[pl];
                grid.candidates(&x, nfaces.len(), &mut cand);
                for &o in &cand {
                    let nl = nfaces[o as usize / 4][o as usize % 4];
                    if (x - npts[nl]).norm_squared() < sqr_merge_tol {
                        cp[a] = nl as i64;
                        ml.join(pl + op, nl + on);
                    }
                }
            }
            if cp.contains(&-1) {
                return Err(FoamError::at(
                    &spec.blocks[bn].loc,
                    format!(
                        "inconsistent point locations between block pair {bp} and {bn}, probably due to inconsistent grading or curved edges on their common face"
                    ),
                ));
            }
            cur.push(cp);
        }
        Ok((kn, cur))
    }

    /// Propagate the merges across the glued faces until stable.
    fn propagate(
        &self,
        glue: &[Vec<[i64; 4]>],
        p_face_of: &[usize],
        ml: &mut MergeList,
    ) -> Result<()> {
        let (tm, offsets) = (self.tm, self.offsets);
        let ml = &mut ml.0;
        let mut passes = 0;
        loop {
            let mut changed = false;
            passes += 1;
            for bf in 0..tm.neighbour.len() {
                let bp = tm.owner[bf] as usize;
                let bn = tm.neighbour[bf] as usize;
                let kp = local_face(tm, &self.cells, bp, bf).unwrap_or(p_face_of[bf]);
                let pfaces = self.blocks[bp].boundary_faces(kp);
                for (fi, f) in pfaces.iter().enumerate() {
                    let cp = glue[bf][fi];
                    for a in 0..4 {
                        let p1 = f[a] + offsets[bp];
                        let p2 = cp[a] as usize + offsets[bn];
                        if ml[p1] != ml[p2] {
                            changed = true;
                            let m = ml[p1].min(ml[p2]);
                            ml[p1] = m;
                            ml[p2] = m;
                        }
                    }
                }
            }
            if !changed {
                return Ok(());
            }
            if passes > 100 {
                return Err(FoamError::at(
                    &self.spec.loc,
                    "point merging failed after 100 passes",
                ));
            }
        }
    }

    /// Every point on an internal topology face must have been merged.
    fn check_merged(&self, p_face_of: &[usize], n_face_of: &[usize], ml: &MergeList) -> Result<()> {
        let tm = self.tm;
        for bf in 0..tm.neighbour.len() {
            for (b, k) in [
                (tm.owner[bf] as usize, p_face_of[bf]),
                (tm.neighbour[bf] as usize, n_face_of[bf]),
            ] {
                for f in self.blocks[b].boundary_faces(k) {
                    for &l in &f {
                        if ml.0[l + self.offsets[b]] == -1 {
                            return Err(FoamError::at(
                                &self.spec.blocks[b].loc,
                                format!("unable to merge point {l} of face {k} of block {b}"),
                            ));
                        }
                    }
                }
            }
        }
        Ok(())
    }
}

/// A spatial hash of the point occurrences of a block's faces (cells of the merge distance), to
/// find the candidates for merging with a point; every occurrence when the distance is zero or
/// not finite.
struct PointGrid {
    h: f64,
    use_grid: bool,
    grid: HashMap<(i64, i64, i64), Vec<u32>>,
}

impl PointGrid {
    fn new(faces: &[[usize; 4]], pts: &[Vec3], sqr_merge_tol: f64) -> PointGrid {
        let h = sqr_merge_tol.sqrt();
        let mut g = PointGrid {
            h,
            use_grid: h.is_finite() && h > 0.0,
            grid: HashMap::new(),
        };
        if g.use_grid {
            for (fi, f) in faces.iter().enumerate() {
                for (pi, &l) in f.iter().enumerate() {
                    let k = g.key(&pts[l]);
                    g.grid.entry(k).or_default().push((fi * 4 + pi) as u32);
                }
            }
        }
        g
    }

    fn key(&self, x: &Vec3) -> (i64, i64, i64) {
        let h = self.h;
        (
            (x.x / h).floor() as i64,
            (x.y / h).floor() as i64,
            (x.z / h).floor() as i64,
        )
    }

    /// The occurrences (`face * 4 + corner`) near `x`, ascending, into `cand`.
    fn candidates(&self, x: &Vec3, n_faces: usize, cand: &mut Vec<u32>) {
        cand.clear();
        if !self.use_grid {
            cand.extend(0..(n_faces * 4) as u32);
            return;
        }
        let (kx, ky, kz) = self.key(x);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(v) = self.grid.get(&(kx + dx, ky + dy, kz + dz)) {
                        cand.extend_from_slice(v);
                    }
                }
            }
        }
        cand.sort_unstable();
    }
}

/// The final labels: merged points take the label of the lowest point of their group, the
/// others new labels in order.
fn number_points(spec: &BlockMeshSpec, ml: &[i64]) -> Result<(Vec<u32>, usize)> {
    let n_total = ml.len();
    let mut out = vec![0u32; n_total];
    let mut new_label = 0u32;
    for p in 0..n_total {
        let m = ml[p];
        if m > p as i64 {
            return Err(FoamError::at(
                &spec.loc,
                "merge list contains a point index out of range",
            ));
        }
        if m == -1 || m == p as i64 {
            out[p] = new_label;
            new_label += 1;
        } else {
            out[p] = out[m as usize];
        }
    }
    Ok((out, new_label as usize))
}

/// The final patch faces: block faces on each topology patch, mapped to merged points, with
/// collapsed points removed (faces collapsed to an edge or a point dropped).
pub fn patch_faces(
    spec: &BlockMeshSpec,
    topo: &Topology,
    blocks: &[Block],
    offsets: &[usize],
    merge: &[u32],
) -> Vec<Vec<SmallFace>> {
    let tm = &topo.mesh;
    let mut out = Vec::with_capacity(topo.patches.len());
    for (pi, _) in topo.patches.iter().enumerate() {
        let mut faces = Vec::new();
        let start = tm.patch_starts[pi];
        for tf in start..start + tm.patch_sizes[pi] {
            let b = tm.owner[tf] as usize;
            let tface = tm.faces.get(tf);
            let verts = &spec.blocks[b].verts;
            for (k, hf) in HEX_FACES.iter().enumerate() {
                let bface = hf.map(|l| verts[l] as u32);
                if face_compare(&bface, tface) == 0 {
                    continue;
                }
                let off = offsets[b];
                for f in blocks[b].boundary_faces(k) {
                    let mut q = [0u32; 4];
                    q[0] = merge[f[0] + off];
                    let mut n = 1;
                    for &l in &f[1..] {
                        q[n] = merge[l + off];
                        if q[n] != q[n - 1] {
                            n += 1;
                        }
                    }
                    if q[n - 1] == q[0] {
                        n -= 1;
                    }
                    if n == 4 || n == 3 {
                        faces.push(SmallFace { n: n as u8, p: q });
                    }
                }
            }
        }
        out.push(faces);
    }
    out
}
