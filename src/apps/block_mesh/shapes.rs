//! Cell shapes as OpenFOAM's `cellShape`: the models (hex, prism, wedge, pyr, tet), collapsing of
//! degenerate hexes (`degenerateMatcher`), and face comparison (`face::compare`,
//! `face::sameVertices`).

/// The cell models a (collapsed) block cell can become.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Model {
    Hex,
    Wedge,
    Prism,
    Pyr,
    Tet,
}

const HEX: &[&[u8]] = &[
    &[0, 4, 7, 3],
    &[1, 2, 6, 5],
    &[0, 1, 5, 4],
    &[3, 7, 6, 2],
    &[0, 3, 2, 1],
    &[4, 5, 6, 7],
];
const WEDGE: &[&[u8]] = &[
    &[0, 2, 1],
    &[3, 4, 5, 6],
    &[0, 3, 6],
    &[1, 2, 5, 4],
    &[0, 1, 4, 3],
    &[0, 6, 5, 2],
];
const PRISM: &[&[u8]] = &[
    &[0, 2, 1],
    &[3, 4, 5],
    &[0, 3, 5, 2],
    &[1, 2, 5, 4],
    &[0, 1, 4, 3],
];
const PYR: &[&[u8]] = &[
    &[0, 3, 2, 1],
    &[0, 4, 3],
    &[3, 4, 2],
    &[1, 2, 4],
    &[0, 1, 4],
];
const TET: &[&[u8]] = &[&[1, 2, 3], &[0, 3, 2], &[0, 1, 3], &[0, 2, 1]];

impl Model {
    pub fn faces(self) -> &'static [&'static [u8]] {
        match self {
            Model::Hex => HEX,
            Model::Wedge => WEDGE,
            Model::Prism => PRISM,
            Model::Pyr => PYR,
            Model::Tet => TET,
        }
    }
    pub fn n_points(self) -> usize {
        match self {
            Model::Hex => 8,
            Model::Wedge => 7,
            Model::Prism => 6,
            Model::Pyr => 5,
            Model::Tet => 4,
        }
    }
    pub fn n_faces(self) -> usize {
        self.faces().len()
    }
}

/// A cell: a model and its point labels (the first `model.n_points()` of `v`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CellShape {
    pub model: Model,
    pub v: [u32; 8],
}

/// A small face (at most 4 points) without allocation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SmallFace {
    pub n: u8,
    pub p: [u32; 4],
}

impl SmallFace {
    #[inline]
    pub fn as_slice(&self) -> &[u32] {
        &self.p[..self.n as usize]
    }
}

impl CellShape {
    pub fn hex(v: [u32; 8]) -> Self {
        CellShape {
            model: Model::Hex,
            v,
        }
    }

    #[inline]
    pub fn n_faces(&self) -> usize {
        self.model.n_faces()
    }

    #[inline]
    pub fn labels(&self) -> &[u32] {
        &self.v[..self.model.n_points()]
    }

    #[inline]
    pub fn face(&self, k: usize) -> SmallFace {
        let f = self.model.faces()[k];
        let mut p = [0u32; 4];
        for (i, &l) in f.iter().enumerate() {
            p[i] = self.v[l as usize];
        }
        SmallFace {
            n: f.len() as u8,
            p,
        }
    }

    /// `cellShape::collapsedFaces`: faces with repeated consecutive points removed, faces with
    /// fewer than 3 points dropped.
    fn collapsed_faces(&self) -> Vec<SmallFace> {
        let mut out = Vec::with_capacity(self.n_faces());
        for k in 0..self.n_faces() {
            let f = self.face(k);
            let mut nf = SmallFace { n: 0, p: [0; 4] };
            let mut prev: Option<u32> = None;
            for &v in f.as_slice() {
                if Some(v) != prev {
                    nf.p[nf.n as usize] = v;
                    nf.n += 1;
                    prev = Some(v);
                }
            }
            if nf.n > 1 && nf.p[nf.n as usize - 1] == nf.p[0] {
                nf.n -= 1;
            }
            if nf.n > 2 {
                out.push(nf);
            }
        }
        out
    }

    /// `cellShape(hex, labels, true)`: collapse a hex with repeated labels into the cell model it
    /// degenerates to, with OpenFOAM's vertex order. `None` if it matches no model.
    pub fn collapse_hex(v: [u32; 8]) -> Option<CellShape> {
        // fast path: a proper hex; the matcher starts from face 0 (0 4 7 3) walked backwards
        let distinct = (0..8).all(|i| (i + 1..8).all(|j| v[i] != v[j]));
        if distinct {
            return Some(CellShape {
                model: Model::Hex,
                v: [v[0], v[3], v[7], v[4], v[1], v[2], v[6], v[5]],
            });
        }
        let faces = CellShape::hex(v).collapsed_faces();
        let n_tri = faces.iter().filter(|f| f.n == 3).count();
        let n_quad = faces.iter().filter(|f| f.n == 4).count();
        let mut verts: Vec<u32> = Vec::with_capacity(8);
        for f in &faces {
            for &p in f.as_slice() {
                if !verts.contains(&p) {
                    verts.push(p);
                }
            }
        }
        let nv = verts.len();
        let model = match (faces.len(), n_tri, n_quad, nv) {
            (6, 0, 6, 8) => Model::Hex,
            (4, 4, 0, 4) => Model::Tet,
            (5, 2, 3, 6) => Model::Prism,
            (5, 4, 1, 5) => Model::Pyr,
            (6, 2, 4, 7) => Model::Wedge,
            _ => return None,
        };
        // adjacency from the face edges
        let idx = |p: u32| verts.iter().position(|&q| q == p).unwrap_or(0);
        let mut adj = vec![Vec::<u32>::new(); nv];
        for f in &faces {
            let s = f.as_slice();
            for i in 0..s.len() {
                let a = s[i];
                let b = s[(i + 1) % s.len()];
                if !adj[idx(a)].contains(&b) {
                    adj[idx(a)].push(b);
                }
                if !adj[idx(b)].contains(&a) {
                    adj[idx(b)].push(a);
                }
            }
        }
        let off_face = |p: u32, f: &SmallFace| -> Option<u32> {
            adj[idx(p)]
                .iter()
                .copied()
                .find(|q| !f.as_slice().contains(q))
        };
        let mut out = [0u32; 8];
        match model {
            Model::Hex => {
                let f = faces[0];
                let base = [f.p[0], f.p[3], f.p[2], f.p[1]];
                for i in 0..4 {
                    out[i] = base[i];
                    out[i + 4] = off_face(base[i], &f)?;
                }
            }
            Model::Prism => {
                let f = *faces.iter().find(|f| f.n == 3)?;
                let base = [f.p[0], f.p[2], f.p[1]];
                for i in 0..3 {
                    out[i] = base[i];
                    out[i + 3] = off_face(base[i], &f)?;
                }
            }
            Model::Tet => {
                let f = faces[0];
                out[0] = f.p[0];
                out[1] = f.p[2];
                out[2] = f.p[1];
                out[3] = *verts.iter().find(|p| !f.as_slice().contains(p))?;
            }
            Model::Pyr => {
                let f = *faces.iter().find(|f| f.n == 4)?;
                out[0] = f.p[0];
                out[1] = f.p[3];
                out[2] = f.p[2];
                out[3] = f.p[1];
                out[4] = *verts.iter().find(|p| !f.as_slice().contains(p))?;
            }
            Model::Wedge => {
                // v0: the point shared by the two triangles (the collapsed edge)
                let tris: Vec<&SmallFace> = faces.iter().filter(|f| f.n == 3).collect();
                let f = *tris[0];
                let r = (0..3).find(|&r| tris[1].as_slice().contains(&f.p[r]))?;
                let v0 = f.p[r];
                let v1 = f.p[(r + 2) % 3];
                let v2 = f.p[(r + 1) % 3];
                let v4 = off_face(v1, &f)?;
                let v5 = off_face(v2, &f)?;
                let nb0 = &adj[idx(v0)];
                let v3 = nb0
                    .iter()
                    .copied()
                    .find(|&q| q != v1 && q != v2 && adj[idx(q)].contains(&v4))?;
                let v6 = nb0
                    .iter()
                    .copied()
                    .find(|&q| q != v1 && q != v2 && q != v3 && adj[idx(q)].contains(&v5))?;
                out[..7].copy_from_slice(&[v0, v1, v2, v3, v4, v5, v6]);
            }
        }
        Some(CellShape { model, v: out })
    }
}

/// `face::compare`: 1 if `b` is `a` rotated, -1 if reversed (and rotated), 0 otherwise. Aligns
/// on the first occurrence of `a[0]` in `b`, as OpenFOAM does.
pub fn face_compare(a: &[u32], b: &[u32]) -> i32 {
    let n = a.len();
    if n != b.len() || n == 0 {
        return 0;
    }
    if n == 1 {
        return i32::from(a[0] == b[0]);
    }
    let j = match b.iter().position(|&x| x == a[0]) {
        Some(j) => j,
        None => return 0,
    };
    if (1..n).all(|k| a[k] == b[(j + k) % n]) {
        return 1;
    }
    if (1..n).all(|k| a[k] == b[(j + n - k) % n]) {
        return -1;
    }
    0
}

/// `face::sameVertices`: same points with the same multiplicities.
pub fn same_vertices(a: &[u32], b: &[u32]) -> bool {
    if a.len() != b.len() {
        return false;
    }
    if a.len() == 1 {
        return a[0] == b[0];
    }
    a.iter()
        .all(|x| a.iter().filter(|y| *y == x).count() == b.iter().filter(|y| *y == x).count())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hex_relabelled_like_openfoam() {
        let c = CellShape::collapse_hex([0, 1, 2, 3, 4, 5, 6, 7]).unwrap();
        assert_eq!(c.model, Model::Hex);
        assert_eq!(&c.v, &[0, 3, 7, 4, 1, 2, 6, 5]);
    }

    #[test]
    fn fast_path_agrees_with_matcher() {
        let v = [10, 11, 12, 13, 14, 15, 16, 17];
        let faces = CellShape::hex(v).collapsed_faces();
        let f = faces[0];
        assert_eq!(&f.p, &[10, 14, 17, 13]);
        let c = CellShape::collapse_hex(v).unwrap();
        assert_eq!(&c.v[..4], &[f.p[0], f.p[3], f.p[2], f.p[1]]);
    }

    #[test]
    fn wedge_block_cell_is_prism() {
        // edge 0-4 and 1-5 collapsed onto the axis
        let c = CellShape::collapse_hex([0, 1, 2, 3, 0, 1, 6, 7]).unwrap();
        assert_eq!(c.model, Model::Prism);
        let c = CellShape::collapse_hex([0, 1, 2, 3, 0, 5, 6, 7]).unwrap();
        assert_eq!(c.model, Model::Wedge);
        assert_eq!(c.v[0], 0);
    }

    #[test]
    fn compare_faces() {
        assert_eq!(face_compare(&[1, 2, 3, 4], &[3, 4, 1, 2]), 1);
        assert_eq!(face_compare(&[1, 2, 3, 4], &[1, 4, 3, 2]), -1);
        assert_eq!(face_compare(&[1, 2, 3, 4], &[1, 3, 2, 4]), 0);
        assert!(same_vertices(&[1, 2, 3, 4], &[4, 2, 1, 3]));
        assert!(!same_vertices(&[1, 1, 3, 4], &[1, 3, 3, 4]));
    }
}
