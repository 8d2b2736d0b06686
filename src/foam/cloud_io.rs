//! Lagrangian clouds: `<time>/lagrangian/<cloud>/` and `<time>/uniform/lagrangian/<cloud>/`.
//!
//! What Debian's OpenFOAM v1912 writes (checked with dsmcFoam's freeSpacePeriodic):
//! - `positions`, class `Cloud<...>`: `N ( (x y z) celli ... )`, one parcel a line; binary: per
//!   parcel `(` + 3 doubles + one int32 (28 bytes) + `)` and a newline.
//! - `coordinates` (same class), the barycentric form: `(a b c d) celli tetFacei tetPti`; binary:
//!   `(` + 4 doubles + 3 int32 (44 bytes) + `)` and a newline. v1912 writes both files and says
//!   `geometry coordinates;` in `cloudProperties`; readers take the file `geometry` names
//!   (`positions` when the entry is missing).
//! - one file per parcel property, class `scalarField`/`vectorField`/`labelField`, the list as
//!   `UList::writeList(os, 10)` writes it (`N{v}` when all equal).
//! - `uniform/lagrangian/<cloud>/cloudProperties`: `geometry` and `processor0 { particleCount N; }`.
//!
//! [`Cloud::write`] writes `positions` with `geometry positions;`: v1912 readers locate each
//! parcel from its position, tracking from the centre of the cell given. [`Cloud::write_with_mesh`]
//! writes as v1912 does by default: `coordinates` too (each parcel located in the tets of its
//! cell) and `geometry coordinates;`, so readers take the parcels exactly where we put them.
//!
//! Converting `coordinates` to Cartesian positions needs the tet decomposition of the mesh, as
//! OpenFOAM's `tetIndices::faceTriIs` and `polyMeshTetDecomposition::findFaceBasePts` define it;
//! it is implemented here ([`TetDecomposition`]).

use super::case::{keyword_line, TimeWriter, WriteOptions};
use super::error::{FoamError, Loc, Result, SourceFile};
use super::field_io::{push_scalar, write_list};
use super::format::foam_header;
use super::format::FOOTER;
use super::mesh_io::{CellFaces, PolyMesh, Vec3};
use std::fs;
use std::io::Read;
use std::path::{Path, PathBuf};

/// The values of one per-parcel property.
#[derive(Clone, Debug, PartialEq)]
pub enum CloudFieldData {
    Scalar(Vec<f64>),
    Vector(Vec<[f64; 3]>),
    Label(Vec<i64>),
}

impl CloudFieldData {
    pub fn len(&self) -> usize {
        match self {
            CloudFieldData::Scalar(v) => v.len(),
            CloudFieldData::Vector(v) => v.len(),
            CloudFieldData::Label(v) => v.len(),
        }
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The header class OpenFOAM writes for it.
    pub fn class(&self) -> &'static str {
        match self {
            CloudFieldData::Scalar(_) => "scalarField",
            CloudFieldData::Vector(_) => "vectorField",
            CloudFieldData::Label(_) => "labelField",
        }
    }
}

/// A named per-parcel property (`U`, `d`, `T`, `nParticle`, `typeId` ...).
#[derive(Clone, Debug, PartialEq)]
pub struct CloudField {
    pub name: String,
    pub data: CloudFieldData,
}

/// How parcel locations are stored (`geometry` in `cloudProperties`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CloudGeometry {
    Positions,
    Coordinates,
}

/// A cloud: parcel positions and cells, and the per-parcel properties.
#[derive(Clone, Debug, PartialEq)]
pub struct Cloud {
    /// The cloud name (`lagrangian/<name>`).
    pub name: String,
    /// The header class of the positions file, e.g. `Cloud<dsmcParcel>`.
    pub class: String,
    pub positions: Vec<Vec3>,
    pub cells: Vec<i64>,
    pub fields: Vec<CloudField>,
    /// `processor0/particleCount` of cloudProperties (the counter for new parcel ids); the
    /// number of parcels when None.
    pub particle_count: Option<i64>,
}

impl Cloud {
    pub fn new(name: &str, class: &str) -> Self {
        Cloud {
            name: name.into(),
            class: class.into(),
            positions: Vec::new(),
            cells: Vec::new(),
            fields: Vec::new(),
            particle_count: None,
        }
    }

    pub fn len(&self) -> usize {
        self.positions.len()
    }
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    pub fn field(&self, name: &str) -> Option<&CloudFieldData> {
        self.fields.iter().find(|f| f.name == name).map(|f| &f.data)
    }

    /// A scalar property read back by a solver: `None` when the cloud has no such file, an error
    /// naming `dir/name` when it holds another kind; with `required`, an error when it is missing
    /// from a cloud with parcels (an empty cloud gives an empty list).
    pub fn scalars(&self, dir: &Path, name: &str, required: bool) -> Result<Option<Vec<f64>>> {
        self.typed(dir, name, required, "scalarField", |d| match d {
            CloudFieldData::Scalar(v) => Some(v),
            _ => None,
        })
    }

    /// A vector property read back by a solver (see [`Cloud::scalars`]).
    pub fn vectors(&self, dir: &Path, name: &str, required: bool) -> Result<Option<Vec<[f64; 3]>>> {
        self.typed(dir, name, required, "vectorField", |d| match d {
            CloudFieldData::Vector(v) => Some(v),
            _ => None,
        })
    }

    /// A label property read back by a solver (see [`Cloud::scalars`]).
    pub fn labels(&self, dir: &Path, name: &str, required: bool) -> Result<Option<Vec<i64>>> {
        self.typed(dir, name, required, "labelField", |d| match d {
            CloudFieldData::Label(v) => Some(v),
            _ => None,
        })
    }

    fn typed<T: Clone>(
        &self,
        dir: &Path,
        name: &str,
        required: bool,
        kind: &str,
        pick: impl Fn(&CloudFieldData) -> Option<&Vec<T>>,
    ) -> Result<Option<Vec<T>>> {
        match self.field(name) {
            Some(d) => match pick(d) {
                Some(v) => Ok(Some(v.clone())),
                None => Err(FoamError::file(
                    dir.join(name),
                    format!("the {} cloud needs {name} as a {kind}", self.name),
                )),
            },
            None if required && !self.is_empty() => Err(FoamError::file(
                dir.join(name),
                format!(
                    "the {} cloud needs the {kind} {name}; it is missing",
                    self.name
                ),
            )),
            None if required => Ok(Some(Vec::new())),
            None => Ok(None),
        }
    }

    /// Add or replace a property; its length must be the number of parcels.
    pub fn set_field(&mut self, name: &str, data: CloudFieldData) -> Result<()> {
        if data.len() != self.len() {
            return Err(FoamError::file(
                PathBuf::from(format!("lagrangian/{}/{name}", self.name)),
                format!("{} values for {} parcels", data.len(), self.len()),
            ));
        }
        if let Some(f) = self.fields.iter_mut().find(|f| f.name == name) {
            f.data = data;
        } else {
            self.fields.push(CloudField {
                name: name.into(),
                data,
            });
        }
        Ok(())
    }

    fn lagrangian_dir(&self) -> String {
        format!("lagrangian/{}", self.name)
    }

    /// The bytes of the `positions` file; `time_name` is the time being written.
    pub fn positions_bytes(&self, time_name: &str, opts: &WriteOptions) -> Vec<u8> {
        let loc = format!("{time_name}/{}", self.lagrangian_dir());
        let mut out =
            foam_header(&self.class, Some(&loc), "positions", opts.binary(), None).into_bytes();
        out.extend_from_slice(format!("{}\n(\n", self.len()).as_bytes());
        let p = opts.precision;
        if opts.binary() {
            for (x, c) in self.positions.iter().zip(&self.cells) {
                out.push(b'(');
                for v in [x.x, x.y, x.z] {
                    out.extend_from_slice(&v.to_le_bytes());
                }
                out.extend_from_slice(&(*c as i32).to_le_bytes());
                out.extend_from_slice(b")\n");
            }
        } else {
            use rayon::prelude::*;
            const CHUNK: usize = 8192;
            let parts: Vec<String> = self
                .positions
                .par_chunks(CHUNK)
                .zip(self.cells.par_chunks(CHUNK))
                .map(|(xs, cs)| {
                    let mut t = String::with_capacity(xs.len() * (3 * p + 30));
                    for (x, c) in xs.iter().zip(cs) {
                        t.push('(');
                        push_scalar(&mut t, x.x, p);
                        t.push(' ');
                        push_scalar(&mut t, x.y, p);
                        t.push(' ');
                        push_scalar(&mut t, x.z, p);
                        t.push_str(") ");
                        super::field_io::push_label(&mut t, *c);
                        t.push('\n');
                    }
                    t
                })
                .collect();
            for part in parts {
                out.extend_from_slice(part.as_bytes());
            }
        }
        out.extend_from_slice(b")\n");
        out.extend_from_slice(FOOTER.as_bytes());
        out
    }

    /// The bytes of the barycentric `coordinates` file (v1912's default geometry): every
    /// parcel located in the tets of its cell.
    pub fn coordinates_bytes(
        &self,
        mesh: &PolyMesh,
        centres: &[Vec3],
        time_name: &str,
        opts: &WriteOptions,
    ) -> Result<Vec<u8>> {
        let here = PathBuf::from(format!("{}/coordinates", self.lagrangian_dir()));
        let tets = TetDecomposition::new(mesh, centres);
        let cells = CellFaces::new(mesh);
        let loc = format!("{time_name}/{}", self.lagrangian_dir());
        let mut out =
            foam_header(&self.class, Some(&loc), "coordinates", opts.binary(), None).into_bytes();
        out.extend_from_slice(format!("{}\n(\n", self.len()).as_bytes());
        let p = opts.precision;
        for (i, (x, &c)) in self.positions.iter().zip(&self.cells).enumerate() {
            if c < 0 || c as usize >= cells.len() {
                return Err(FoamError::file(
                    &here,
                    format!("parcel {i}: cell {c} is not a cell of the mesh"),
                ));
            }
            let r = tets.locate(c as usize, cells.get(c as usize), x);
            if opts.binary() {
                out.push(b'(');
                for v in r.coords {
                    out.extend_from_slice(&v.to_le_bytes());
                }
                for l in [r.celli, r.tet_facei, r.tet_pti] {
                    out.extend_from_slice(&(l as i32).to_le_bytes());
                }
                out.extend_from_slice(b")\n");
            } else {
                let mut t = String::from("(");
                for (k, v) in r.coords.iter().enumerate() {
                    if k > 0 {
                        t.push(' ');
                    }
                    push_scalar(&mut t, *v, p);
                }
                t.push_str(&format!(") {} {} {}\n", r.celli, r.tet_facei, r.tet_pti));
                out.extend_from_slice(t.as_bytes());
            }
        }
        out.extend_from_slice(b")\n");
        out.extend_from_slice(FOOTER.as_bytes());
        Ok(out)
    }

    /// Write the cloud as v1912 does by default: `positions` and the barycentric `coordinates`,
    /// `geometry coordinates;` in cloudProperties, and the property files. `centres` are the
    /// mesh's cell centres as OpenFOAM computes them.
    pub fn write_with_mesh(
        &self,
        w: &TimeWriter,
        opts: &WriteOptions,
        mesh: &PolyMesh,
        centres: &[Vec3],
    ) -> Result<()> {
        self.check()?;
        let t = w.name().to_string();
        let dir = self.lagrangian_dir();
        if !self.is_empty() {
            w.write_file(
                &format!("{dir}/coordinates"),
                &self.coordinates_bytes(mesh, centres, &t, opts)?,
                opts.compress,
            )?;
        }
        self.write(w, opts)?;
        w.write_file(
            &format!("uniform/{dir}/cloudProperties"),
            &self.cloud_properties_bytes_for(&t, CloudGeometry::Coordinates),
            opts.compress,
        )?;
        Ok(())
    }

    /// The bytes of one property file.
    pub fn field_bytes(&self, f: &CloudField, time_name: &str, opts: &WriteOptions) -> Vec<u8> {
        let loc = format!("{time_name}/{}", self.lagrangian_dir());
        let mut out =
            foam_header(f.data.class(), Some(&loc), &f.name, opts.binary(), None).into_bytes();
        match &f.data {
            CloudFieldData::Scalar(v) => write_list(&mut out, v, 1, opts),
            CloudFieldData::Vector(v) => {
                let flat: Vec<f64> = v.iter().flatten().copied().collect();
                write_list(&mut out, &flat, 3, opts)
            }
            CloudFieldData::Label(v) => write_label_list(&mut out, v, opts),
        }
        out.extend_from_slice(FOOTER.as_bytes());
        out
    }

    /// The bytes of `uniform/lagrangian/<cloud>/cloudProperties`.
    pub fn cloud_properties_bytes(&self, time_name: &str) -> Vec<u8> {
        self.cloud_properties_bytes_for(time_name, CloudGeometry::Positions)
    }

    /// `cloudProperties` naming the given geometry.
    pub fn cloud_properties_bytes_for(&self, time_name: &str, geometry: CloudGeometry) -> Vec<u8> {
        let loc = format!("{time_name}/uniform/{}", self.lagrangian_dir());
        let mut s = foam_header("dictionary", Some(&loc), "cloudProperties", false, None);
        let g = match geometry {
            CloudGeometry::Positions => "positions",
            CloudGeometry::Coordinates => "coordinates",
        };
        s.push_str(&keyword_line("geometry", g, 0));
        s.push_str("\nprocessor0\n{\n");
        let count = self.particle_count.unwrap_or(self.len() as i64);
        s.push_str(&keyword_line("particleCount", &count.to_string(), 1));
        s.push_str("}\n");
        s.push_str(FOOTER);
        s.into_bytes()
    }

    /// Check the cloud is consistent (as many cells and property values as parcels).
    pub fn check(&self) -> Result<()> {
        let here = PathBuf::from(self.lagrangian_dir());
        if self.cells.len() != self.positions.len() {
            return Err(FoamError::file(
                here,
                format!(
                    "{} cell labels for {} parcels",
                    self.cells.len(),
                    self.positions.len()
                ),
            ));
        }
        for f in &self.fields {
            if f.data.len() != self.len() {
                return Err(FoamError::file(
                    here.join(&f.name),
                    format!("{} values for {} parcels", f.data.len(), self.len()),
                ));
            }
            if f.name == "positions" || f.name == "coordinates" || f.name.contains('/') {
                return Err(FoamError::file(
                    here.join(&f.name),
                    "a parcel property cannot be named like this",
                ));
            }
        }
        Ok(())
    }

    /// Write the cloud into a time directory being written: `lagrangian/<cloud>/positions`, one
    /// file per property, and `uniform/lagrangian/<cloud>/cloudProperties`. As in OpenFOAM, an
    /// empty cloud writes only cloudProperties.
    pub fn write(&self, w: &TimeWriter, opts: &WriteOptions) -> Result<()> {
        self.check()?;
        let t = w.name().to_string();
        let dir = self.lagrangian_dir();
        if !self.is_empty() {
            w.write_file(
                &format!("{dir}/positions"),
                &self.positions_bytes(&t, opts),
                opts.compress,
            )?;
            for f in &self.fields {
                w.write_file(
                    &format!("{dir}/{}", f.name),
                    &self.field_bytes(f, &t, opts),
                    opts.compress,
                )?;
            }
        }
        w.write_file(
            &format!("uniform/{dir}/cloudProperties"),
            &self.cloud_properties_bytes(&t),
            opts.compress,
        )?;
        Ok(())
    }

    /// Read cloud `name` of the time directory `time_dir`. `mesh` (with its cell centres, as
    /// OpenFOAM computes them) is needed when the cloud is stored as barycentric `coordinates`.
    pub fn read(time_dir: &Path, name: &str, mesh: Option<(&PolyMesh, &[Vec3])>) -> Result<Cloud> {
        Self::read_geometry(time_dir, name, None, mesh)
    }

    /// As [`Cloud::read`], reading the locations from the file `geometry` names instead of the
    /// one `cloudProperties` says (v1912 writes both `positions` and `coordinates`).
    pub fn read_geometry(
        time_dir: &Path,
        name: &str,
        geometry: Option<CloudGeometry>,
        mesh: Option<(&PolyMesh, &[Vec3])>,
    ) -> Result<Cloud> {
        let dir = time_dir.join("lagrangian").join(name);
        let props = time_dir
            .join("uniform")
            .join("lagrangian")
            .join(name)
            .join("cloudProperties");
        let (stored, particle_count) = read_cloud_properties(&props)?;
        let geometry = geometry.unwrap_or(stored);
        let mut cloud = Cloud::new(name, "Cloud<passiveParticle>");
        cloud.particle_count = particle_count;
        let pos_name = match geometry {
            CloudGeometry::Positions => "positions",
            CloudGeometry::Coordinates => "coordinates",
        };
        let pos_path = dir.join(pos_name);
        if !exists_maybe_gz(&pos_path) {
            if dir.is_dir() {
                return Err(FoamError::file(
                    &pos_path,
                    format!("the cloud's {pos_name} file is missing"),
                ));
            }
            // No parcels written: an empty cloud.
            return Ok(cloud);
        }
        let file = FoamFile::read(&pos_path)?;
        cloud.class = file.class.clone();
        match geometry {
            CloudGeometry::Positions => {
                let (p, c) = file.parse_positions()?;
                if let Some((mesh, _)) = mesh {
                    let n_cells = mesh.n_cells();
                    if let Some((i, bad)) = c
                        .iter()
                        .enumerate()
                        .find(|(_, &cell)| cell < 0 || cell as usize >= n_cells)
                    {
                        return Err(FoamError::file(
                            &pos_path,
                            format!(
                                "parcel {i} (counting from 0) is in cell {bad}, but the mesh has \
                                 {n_cells} cells"
                            ),
                        ));
                    }
                }
                cloud.positions = p;
                cloud.cells = c;
            }
            CloudGeometry::Coordinates => {
                let (mesh, centres) = mesh.ok_or_else(|| {
                    FoamError::file(
                        &pos_path,
                        "the cloud is stored as barycentric coordinates: reading it needs the mesh",
                    )
                })?;
                let tets = TetDecomposition::new(mesh, centres);
                let recs = file.parse_coordinates()?;
                for (i, r) in recs.iter().enumerate() {
                    let x = tets
                        .position(r.celli, r.tet_facei, r.tet_pti, &r.coords)
                        .map_err(|m| FoamError::file(&pos_path, format!("parcel {i}: {m}")))?;
                    cloud.positions.push(x);
                    cloud.cells.push(r.celli);
                }
            }
        }
        let mut entries: Vec<PathBuf> = fs::read_dir(&dir)
            .map_err(|e| FoamError::io(&dir, e))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.is_file())
            .collect();
        entries.sort();
        for p in entries {
            let fname = p
                .file_name()
                .unwrap_or_default()
                .to_string_lossy()
                .to_string();
            let base = fname.strip_suffix(".gz").unwrap_or(&fname).to_string();
            if base == "positions" || base == "coordinates" || base.starts_with('.') {
                continue;
            }
            let f = FoamFile::read(&p)?;
            let data = match f.class.as_str() {
                "scalarField" => CloudFieldData::Scalar(f.parse_scalar_list(1)?),
                "vectorField" => {
                    let v = f.parse_scalar_list(3)?;
                    CloudFieldData::Vector(v.chunks(3).map(|c| [c[0], c[1], c[2]]).collect())
                }
                "labelField" => CloudFieldData::Label(f.parse_label_list()?),
                // Other kinds (tensor fields, field fields of dsmc/reacting clouds) are not parcel
                // properties we use; they are skipped, not misread.
                _ => continue,
            };
            if data.len() != cloud.len() {
                return Err(FoamError::file(
                    &p,
                    format!("{} values for {} parcels", data.len(), cloud.len()),
                ));
            }
            cloud.fields.push(CloudField { name: base, data });
        }
        Ok(cloud)
    }
}

fn exists_maybe_gz(p: &Path) -> bool {
    p.is_file() || gz_path(p).is_file()
}

fn gz_path(p: &Path) -> PathBuf {
    let mut s = p.as_os_str().to_owned();
    s.push(".gz");
    PathBuf::from(s)
}

fn write_label_list(out: &mut Vec<u8>, v: &[i64], opts: &WriteOptions) {
    let len = v.len();
    if opts.binary() {
        out.extend_from_slice(format!("\n{len}\n").as_bytes());
        if len > 0 {
            out.push(b'(');
            for x in v {
                out.extend_from_slice(&(*x as i32).to_le_bytes());
            }
            out.push(b')');
        }
        return;
    }
    let mut s = String::new();
    if len > 1 && v.iter().all(|x| *x == v[0]) {
        s.push_str(&format!("{len}{{{}}}", v[0]));
    } else if len <= 10 {
        let parts: Vec<String> = v.iter().map(|x| x.to_string()).collect();
        s.push_str(&format!("{len}({})", parts.join(" ")));
    } else {
        s.push_str(&format!("\n{len}\n(\n"));
        s.reserve(v.len() * 8);
        for x in v {
            super::field_io::push_label(&mut s, *x);
            s.push('\n');
        }
        s.push_str(")\n");
    }
    out.extend_from_slice(s.as_bytes());
}

/// `geometry` (positions when absent or when the file is missing, as OpenFOAM falls back) and
/// `processor0/particleCount`.
fn read_cloud_properties(path: &Path) -> Result<(CloudGeometry, Option<i64>)> {
    if !exists_maybe_gz(path) {
        return Ok((CloudGeometry::Positions, None));
    }
    let d = super::dict::Dict::read(path)?;
    let geometry = match d.get("geometry") {
        None => CloudGeometry::Positions,
        Some(_) => match d.lookup_choice("geometry", &["positions", "coordinates"])? {
            "coordinates" => CloudGeometry::Coordinates,
            _ => CloudGeometry::Positions,
        },
    };
    let count = match d.opt_sub_dict("processor0")? {
        Some(p) => p.lookup_opt::<i64>("particleCount")?,
        None => None,
    };
    Ok((geometry, count))
}

/// One parcel of a `coordinates` file.
#[derive(Clone, Debug, PartialEq)]
pub struct BarycentricRecord {
    pub coords: [f64; 4],
    pub celli: i64,
    pub tet_facei: i64,
    pub tet_pti: i64,
}

/// The tet decomposition OpenFOAM tracks particles in: the tet of cell `c`, face `f`, point
/// `tetPt` has the vertices cell centre, the face's base point, and the face points
/// `base + tetPt` and `base + tetPt + 1` (swapped when `c` is the face's neighbour).
pub struct TetDecomposition<'a> {
    mesh: &'a PolyMesh,
    centres: &'a [Vec3],
    /// `polyMesh::tetBasePtIs()`: the base point of each face (-1: none is good).
    pub base_points: Vec<i32>,
}

/// OpenFOAM's `polyMeshTetDecomposition::minTetQuality`.
pub const MIN_TET_QUALITY: f64 = 1e-15;

impl<'a> TetDecomposition<'a> {
    pub fn new(mesh: &'a PolyMesh, centres: &'a [Vec3]) -> Self {
        let n_int = mesh.n_internal_faces();
        let base_points = (0..mesh.n_faces())
            .map(|f| find_base_point(mesh, centres, f, n_int, MIN_TET_QUALITY))
            .collect();
        TetDecomposition {
            mesh,
            centres,
            base_points,
        }
    }

    /// The four vertices (centre, base, vertex1, vertex2) of a tet (`stationaryTetGeometry`).
    pub fn tet(
        &self,
        celli: i64,
        tet_facei: i64,
        tet_pti: i64,
    ) -> std::result::Result<[Vec3; 4], String> {
        let m = self.mesh;
        if celli < 0 || celli as usize >= self.centres.len() {
            return Err(format!("cell {celli} is not a cell of the mesh"));
        }
        if tet_facei < 0 || tet_facei as usize >= m.n_faces() {
            return Err(format!("tetFace {tet_facei} is not a face of the mesh"));
        }
        let fi = tet_facei as usize;
        let f = m.faces.get(fi);
        let n = f.len();
        if tet_pti < 1 || tet_pti as usize > n.saturating_sub(2) {
            return Err(format!(
                "tetPt {tet_pti} is not a tet of face {tet_facei} ({n} points)"
            ));
        }
        let base = self.base_points[fi].max(0) as usize;
        let mut a = (tet_pti as usize + base) % n;
        let mut b = (a + 1) % n;
        if m.owner[fi] as i64 != celli {
            std::mem::swap(&mut a, &mut b);
        }
        let p = |i: usize| m.points[f[i] as usize];
        Ok([self.centres[celli as usize], p(base), p(a), p(b)])
    }

    /// Locate `x` in cell `celli` (whose faces are `faces`): the tet and the barycentric
    /// coordinates of `x` in it, choosing among the cell's tets the one whose smallest
    /// coordinate is the largest (the tet that contains `x`, or the nearest one when `x` is
    /// slightly outside the cell).
    pub fn locate(&self, celli: usize, faces: &[u32], x: &Vec3) -> BarycentricRecord {
        let mut best: Option<(f64, BarycentricRecord)> = None;
        for &f in faces {
            let n = self.mesh.faces.get(f as usize).len();
            for tet_pt in 1..n.saturating_sub(1) {
                let Ok([a, b, c, d]) = self.tet(celli as i64, f as i64, tet_pt as i64) else {
                    continue;
                };
                let (e1, e2, e3, r) = (b - a, c - a, d - a, x - a);
                let det = e1.dot(&e2.cross(&e3));
                if det.abs() < 1e-300 {
                    continue;
                }
                let l1 = r.dot(&e2.cross(&e3)) / det;
                let l2 = e1.dot(&r.cross(&e3)) / det;
                let l3 = e1.dot(&e2.cross(&r)) / det;
                let coords = [1.0 - l1 - l2 - l3, l1, l2, l3];
                let worst = coords.iter().copied().fold(f64::INFINITY, f64::min);
                if best.as_ref().is_none_or(|(w, _)| worst > *w) {
                    best = Some((
                        worst,
                        BarycentricRecord {
                            coords,
                            celli: celli as i64,
                            tet_facei: f as i64,
                            tet_pti: tet_pt as i64,
                        },
                    ));
                }
            }
        }
        best.map(|(_, r)| r).unwrap_or(BarycentricRecord {
            coords: [1.0, 0.0, 0.0, 0.0],
            celli: celli as i64,
            tet_facei: faces.first().map_or(0, |f| *f as i64),
            tet_pti: 1,
        })
    }

    /// The Cartesian position of barycentric `coords` in a tet.
    pub fn position(
        &self,
        celli: i64,
        tet_facei: i64,
        tet_pti: i64,
        coords: &[f64; 4],
    ) -> std::result::Result<Vec3, String> {
        let t = self.tet(celli, tet_facei, tet_pti)?;
        Ok(t[0] * coords[0] + t[1] * coords[1] + t[2] * coords[2] + t[3] * coords[3])
    }
}

/// `tetrahedron::quality()`: signed volume over the volume of the regular tet of the same
/// circumradius.
pub fn tet_quality(a: &Vec3, b: &Vec3, c: &Vec3, d: &Vec3) -> f64 {
    const GREAT: f64 = 1e15;
    const ROOTVSMALL: f64 = 1e-150;
    let vol = (1.0 / 6.0) * (b - a).cross(&(c - a)).dot(&(d - a));
    let ea = b - a;
    let eb = c - a;
    let ec = d - a;
    let lambda = ec.norm_squared() - ea.dot(&ec);
    let mu = eb.norm_squared() - ea.dot(&eb);
    let ba = eb.cross(&ea);
    let ca = ec.cross(&ea);
    let num = ba * lambda - ca * mu;
    let denom = ec.dot(&ba);
    let r = if denom.abs() < ROOTVSMALL {
        GREAT
    } else {
        (ea * 0.5 + num / (2.0 * denom)).norm()
    };
    vol / (8.0 / (9.0 * 3f64.sqrt()) * r.min(GREAT).powi(3) + ROOTVSMALL)
}

/// `polyMeshTetDecomposition::findBasePoint`: the first face point from which all tets (of the
/// owner, and of the neighbour for an internal face) have quality above `tol`; -1 if none.
fn find_base_point(mesh: &PolyMesh, centres: &[Vec3], fi: usize, n_int: usize, tol: f64) -> i32 {
    let f = mesh.faces.get(fi);
    let n = f.len();
    let p = |i: usize| mesh.points[f[i] as usize];
    let oc = centres[mesh.owner[fi] as usize];
    let nc = (fi < n_int).then(|| centres[mesh.neighbour[fi] as usize]);
    for base in 0..n {
        let bp = p(base);
        let mut min_q = f64::MAX;
        for tet_pt in 1..n.saturating_sub(1) {
            let a = p((tet_pt + base) % n);
            let b = p((tet_pt + base + 1) % n);
            let mut q = tet_quality(&oc, &bp, &a, &b);
            if let Some(nc) = nc {
                q = q.min(tet_quality(&nc, &bp, &b, &a));
            }
            min_q = min_q.min(q);
        }
        if min_q > tol {
            return base as i32;
        }
    }
    -1
}

/// A FoamFile read as bytes: header entries and the body after the header.
struct FoamFile {
    path: PathBuf,
    bytes: Vec<u8>,
    body_start: usize,
    binary: bool,
    class: String,
    label_bytes: usize,
    scalar_bytes: usize,
}

impl FoamFile {
    fn read(path: &Path) -> Result<FoamFile> {
        let (actual, gz) = if path.is_file() {
            (
                path.to_path_buf(),
                path.extension().is_some_and(|e| e == "gz"),
            )
        } else {
            (gz_path(path), true)
        };
        let raw = fs::read(&actual).map_err(|e| FoamError::io(&actual, e))?;
        let bytes = if gz {
            let mut out = Vec::new();
            flate2::read::GzDecoder::new(raw.as_slice())
                .read_to_end(&mut out)
                .map_err(|e| FoamError::io(&actual, e))?;
            out
        } else {
            raw
        };
        let mut f = FoamFile {
            path: actual,
            bytes,
            body_start: 0,
            binary: false,
            class: String::new(),
            label_bytes: 4,
            scalar_bytes: 8,
        };
        f.parse_header()?;
        Ok(f)
    }

    fn err_at(&self, pos: usize, msg: impl Into<String>) -> FoamError {
        let pos = pos.min(self.bytes.len());
        let before = &self.bytes[..pos];
        let line = before.iter().filter(|b| **b == b'\n').count() as u32 + 1;
        let col = (pos
            - before
                .iter()
                .rposition(|b| *b == b'\n')
                .map_or(0, |i| i + 1)) as u32
            + 1;
        // Only the text up to a little after the error (binary data may follow).
        let end = self.bytes[pos..]
            .iter()
            .position(|b| *b == b'\n')
            .map_or(self.bytes.len(), |i| pos + i);
        let text = String::from_utf8_lossy(&self.bytes[..end]).to_string();
        let src = SourceFile::new(&self.path, text);
        FoamError::at(&Loc::new(src, line, col), msg)
    }

    fn parse_header(&mut self) -> Result<()> {
        let mut c = Cursor { f: self, pos: 0 };
        c.skip_ws();
        let start = c.pos;
        let w = c.word();
        if w != "FoamFile" {
            return Err(self.err_at(start, "expected the FoamFile header"));
        }
        let mut c = Cursor {
            f: self,
            pos: c.pos,
        };
        c.skip_ws();
        if c.peek() != Some(b'{') {
            return Err(self.err_at(c.pos, "expected '{' after FoamFile"));
        }
        c.pos += 1;
        let mut entries = Vec::new();
        loop {
            c.skip_ws();
            match c.peek() {
                Some(b'}') => {
                    c.pos += 1;
                    break;
                }
                None => return Err(self.err_at(c.pos, "unterminated FoamFile header")),
                _ => {}
            }
            let k = c.word();
            c.skip_ws();
            let vstart = c.pos;
            while c.peek().is_some_and(|b| b != b';' && b != b'}') {
                c.pos += 1;
            }
            let v = String::from_utf8_lossy(&self.bytes[vstart..c.pos])
                .trim()
                .trim_matches('"')
                .to_string();
            if c.peek() == Some(b';') {
                c.pos += 1;
            }
            if k.is_empty() {
                return Err(self.err_at(vstart, "malformed FoamFile header"));
            }
            entries.push((k, v));
        }
        let body = c.pos;
        for (k, v) in entries {
            match k.as_str() {
                "format" => match v.as_str() {
                    "ascii" => self.binary = false,
                    "binary" => self.binary = true,
                    _ => {
                        return Err(self
                            .err_at(body, format!("unknown format '{v}'; valid: ascii, binary")))
                    }
                },
                "class" => self.class = v,
                "arch" => {
                    if let Some(l) = arch_size(&v, "label=") {
                        self.label_bytes = l / 8;
                    }
                    if let Some(s) = arch_size(&v, "scalar=") {
                        self.scalar_bytes = s / 8;
                    }
                }
                _ => {}
            }
        }
        if self.binary
            && (!matches!(self.label_bytes, 4 | 8) || !matches!(self.scalar_bytes, 4 | 8))
        {
            return Err(self.err_at(
                body,
                "unsupported arch: label and scalar must be 32 or 64 bit",
            ));
        }
        self.body_start = body;
        Ok(())
    }

    fn cursor(&self) -> Cursor<'_> {
        Cursor {
            f: self,
            pos: self.body_start,
        }
    }

    /// `N{v}`, `N(...)`, or `N\n(<raw>)`; `n_comp` numbers per element.
    fn parse_scalar_list(&self, n_comp: usize) -> Result<Vec<f64>> {
        let mut c = self.cursor();
        let n = c.count()?;
        c.skip_ws();
        match c.peek() {
            Some(b'{') => {
                c.pos += 1;
                let e = c.element(n_comp)?;
                c.expect(b'}')?;
                Ok(e.repeat(n))
            }
            Some(b'(') if self.binary => {
                c.pos += 1;
                let v = c.raw_scalars(n * n_comp)?;
                c.expect(b')')?;
                Ok(v)
            }
            Some(b'(') => {
                c.pos += 1;
                let mut out = Vec::with_capacity(n * n_comp);
                for _ in 0..n {
                    out.extend(c.element(n_comp)?);
                }
                c.expect(b')')?;
                Ok(out)
            }
            None if n == 0 && self.binary => Ok(Vec::new()),
            _ => Err(self.err_at(c.pos, "expected '(' or '{' after the list size")),
        }
    }

    fn parse_label_list(&self) -> Result<Vec<i64>> {
        let mut c = self.cursor();
        let n = c.count()?;
        c.skip_ws();
        match c.peek() {
            Some(b'{') => {
                c.pos += 1;
                let e = c.int()?;
                c.expect(b'}')?;
                Ok(vec![e; n])
            }
            Some(b'(') if self.binary => {
                c.pos += 1;
                let v = (0..n).map(|_| c.raw_label()).collect::<Result<Vec<_>>>()?;
                c.expect(b')')?;
                Ok(v)
            }
            Some(b'(') => {
                c.pos += 1;
                let v = (0..n).map(|_| c.int()).collect::<Result<Vec<_>>>()?;
                c.expect(b')')?;
                Ok(v)
            }
            None if n == 0 && self.binary => Ok(Vec::new()),
            _ => Err(self.err_at(c.pos, "expected '(' or '{' after the list size")),
        }
    }

    /// `positions`: `(x y z) celli` per parcel (ascii; extra numbers on the line are skipped) or
    /// 28-byte records in binary.
    fn parse_positions(&self) -> Result<(Vec<Vec3>, Vec<i64>)> {
        let mut c = self.cursor();
        let n = c.count()?;
        c.skip_ws();
        c.expect(b'(')?;
        let mut pos = Vec::with_capacity(n);
        let mut cells = Vec::with_capacity(n);
        for i in 0..n {
            if !self.binary {
                c.skip_ws();
                if c.peek() == Some(b')') {
                    return Err(self.err_at(
                        c.pos,
                        format!("the list's count says {n} parcels but it holds {i}"),
                    ));
                }
            }
            if self.binary {
                c.expect(b'(')?;
                let v = c.raw_scalars(3)?;
                let cell = c.raw_label()?;
                c.expect(b')')?;
                pos.push(Vec3::new(v[0], v[1], v[2]));
                cells.push(cell);
            } else {
                let v = c.element(3)?;
                let cell = c.int()?;
                c.skip_rest_of_line();
                pos.push(Vec3::new(v[0], v[1], v[2]));
                cells.push(cell);
            }
        }
        c.expect(b')')?;
        Ok((pos, cells))
    }

    /// `coordinates`: `(a b c d) celli tetFacei tetPti`, or 44-byte records in binary.
    fn parse_coordinates(&self) -> Result<Vec<BarycentricRecord>> {
        let mut c = self.cursor();
        let n = c.count()?;
        c.skip_ws();
        c.expect(b'(')?;
        let mut out = Vec::with_capacity(n);
        for _ in 0..n {
            let (v, celli, tet_facei, tet_pti) = if self.binary {
                c.expect(b'(')?;
                let v = c.raw_scalars(4)?;
                let a = c.raw_label()?;
                let b = c.raw_label()?;
                let d = c.raw_label()?;
                c.expect(b')')?;
                (v, a, b, d)
            } else {
                let v = c.element(4)?;
                (v, c.int()?, c.int()?, c.int()?)
            };
            out.push(BarycentricRecord {
                coords: [v[0], v[1], v[2], v[3]],
                celli,
                tet_facei,
                tet_pti,
            });
        }
        c.expect(b')')?;
        Ok(out)
    }
}

fn arch_size(arch: &str, key: &str) -> Option<usize> {
    let i = arch.find(key)? + key.len();
    let digits: String = arch[i..]
        .chars()
        .take_while(|c| c.is_ascii_digit())
        .collect();
    digits.parse().ok()
}

struct Cursor<'a> {
    f: &'a FoamFile,
    pos: usize,
}

impl Cursor<'_> {
    fn b(&self) -> &[u8] {
        &self.f.bytes
    }
    fn peek(&self) -> Option<u8> {
        self.b().get(self.pos).copied()
    }
    fn skip_ws(&mut self) {
        loop {
            while self.peek().is_some_and(|b| b.is_ascii_whitespace()) {
                self.pos += 1;
            }
            let rest = &self.b()[self.pos..];
            if rest.starts_with(b"//") {
                while self.peek().is_some_and(|b| b != b'\n') {
                    self.pos += 1;
                }
            } else if rest.starts_with(b"/*") {
                match rest[2..].windows(2).position(|w| w == b"*/") {
                    Some(i) => self.pos += i + 4,
                    None => self.pos = self.b().len(),
                }
            } else {
                return;
            }
        }
    }
    fn skip_rest_of_line(&mut self) {
        while self.peek().is_some_and(|b| b != b'\n' && b != b')') {
            self.pos += 1;
        }
    }
    fn word(&mut self) -> String {
        let s = self.pos;
        while self
            .peek()
            .is_some_and(|b| !b.is_ascii_whitespace() && !b"{}();".contains(&b))
        {
            self.pos += 1;
        }
        String::from_utf8_lossy(&self.b()[s..self.pos]).to_string()
    }
    fn expect(&mut self, ch: u8) -> Result<()> {
        if self.peek() != Some(ch) {
            self.skip_ws();
        }
        if self.peek() == Some(ch) {
            self.pos += 1;
            Ok(())
        } else {
            let found = match self.peek() {
                Some(b) if b.is_ascii_graphic() => format!("'{}'", b as char),
                Some(_) => "binary data or white space".to_string(),
                None => "the end of the file".to_string(),
            };
            Err(self.f.err_at(
                self.pos,
                format!("expected '{}', found {found}", ch as char),
            ))
        }
    }
    fn number_token(&mut self) -> Result<(usize, String)> {
        self.skip_ws();
        let s = self.pos;
        while self
            .peek()
            .is_some_and(|b| b.is_ascii_alphanumeric() || b == b'.' || b == b'-' || b == b'+')
        {
            self.pos += 1;
        }
        if s == self.pos {
            return Err(self.f.err_at(s, "expected a number"));
        }
        Ok((
            s,
            String::from_utf8_lossy(&self.b()[s..self.pos]).to_string(),
        ))
    }
    fn scalar(&mut self) -> Result<f64> {
        let (s, t) = self.number_token()?;
        t.parse::<f64>()
            .map_err(|_| self.f.err_at(s, format!("expected a number, found '{t}'")))
    }
    fn int(&mut self) -> Result<i64> {
        let (s, t) = self.number_token()?;
        t.parse::<i64>().map_err(|_| {
            self.f
                .err_at(s, format!("expected an integer, found '{t}'"))
        })
    }
    fn count(&mut self) -> Result<usize> {
        self.skip_ws();
        let s = self.pos;
        let n = self.int()?;
        usize::try_from(n).map_err(|_| self.f.err_at(s, format!("negative list size {n}")))
    }
    /// A scalar, or `(a b c ...)` with `n` components.
    fn element(&mut self, n: usize) -> Result<Vec<f64>> {
        if n == 1 {
            return Ok(vec![self.scalar()?]);
        }
        self.expect(b'(')?;
        let v = (0..n).map(|_| self.scalar()).collect::<Result<Vec<_>>>()?;
        self.expect(b')')?;
        Ok(v)
    }
    fn take(&mut self, n: usize) -> Result<&[u8]> {
        if self.pos + n > self.b().len() {
            return Err(self
                .f
                .err_at(self.pos, "the binary data ends before the list does"));
        }
        let s = self.pos;
        self.pos += n;
        Ok(&self.f.bytes[s..s + n])
    }
    fn raw_scalars(&mut self, n: usize) -> Result<Vec<f64>> {
        let w = self.f.scalar_bytes;
        let bytes = self.take(n * w)?;
        Ok(bytes
            .chunks(w)
            .map(|c| {
                if w == 8 {
                    f64::from_le_bytes(c.try_into().expect("8 bytes"))
                } else {
                    f32::from_le_bytes(c.try_into().expect("4 bytes")) as f64
                }
            })
            .collect())
    }
    fn raw_label(&mut self) -> Result<i64> {
        let w = self.f.label_bytes;
        let c = self.take(w)?;
        Ok(if w == 4 {
            i32::from_le_bytes(c.try_into().expect("4 bytes")) as i64
        } else {
            i64::from_le_bytes(c.try_into().expect("8 bytes"))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::foam::case::WriteFormat;

    fn opts(binary: bool, compress: bool) -> WriteOptions {
        WriteOptions {
            format: if binary {
                WriteFormat::Binary
            } else {
                WriteFormat::Ascii
            },
            precision: 10,
            compress,
        }
    }

    fn sample(n: usize) -> Cloud {
        let mut c = Cloud::new("solid", "Cloud<basicKinematicMPPICParcel>");
        for i in 0..n {
            let x = i as f64;
            c.positions
                .push(Vec3::new(0.001 * x + 1e-4, -0.5 + 1e-3 * x, 1.0 / 3.0));
            c.cells.push(i as i64 % 7);
        }
        c.set_field(
            "U",
            CloudFieldData::Vector(
                (0..n)
                    .map(|i| [i as f64, -0.125, 1e-9 * i as f64])
                    .collect(),
            ),
        )
        .unwrap();
        c.set_field(
            "d",
            CloudFieldData::Scalar((0..n).map(|i| 1e-4 * (1.0 + i as f64 / 7.0)).collect()),
        )
        .unwrap();
        c.set_field("typeId", CloudFieldData::Label(vec![3; n]))
            .unwrap();
        c
    }

    #[test]
    fn ascii_layout_like_openfoam() {
        let c = sample(12);
        let o = opts(false, false);
        let s = String::from_utf8(c.positions_bytes("0.1", &o)).unwrap();
        assert!(s.contains("    class       Cloud<basicKinematicMPPICParcel>;\n    location    \"0.1/lagrangian/solid\";\n    object      positions;\n"));
        assert!(s.contains(
            "//\n\n12\n(\n(0.0001 -0.5 0.3333333333) 0\n(0.0011 -0.499 0.3333333333) 1\n"
        ));
        assert!(s.ends_with(") 4\n)\n\n\n// ************************************************************************* //\n"));
        let u = String::from_utf8(c.field_bytes(&c.fields[0], "0.1", &o)).unwrap();
        assert!(u.contains("    class       vectorField;\n"));
        assert!(u.contains("//\n\n\n12\n(\n(0 -0.125 0)\n(1 -0.125 1e-09)\n"));
        let t = String::from_utf8(c.field_bytes(&c.fields[2], "0.1", &o)).unwrap();
        assert!(t.contains("//\n\n12{3}\n\n// *****"));
        let p = String::from_utf8(c.cloud_properties_bytes("0.1")).unwrap();
        assert!(p.contains("//\n\ngeometry        positions;\n\nprocessor0\n{\n    particleCount   12;\n}\n\n\n// ***"));
    }

    #[test]
    fn binary_positions_record() {
        let c = sample(2);
        let b = c.positions_bytes("0", &opts(true, false));
        let mut rec = b"2\n(\n(".to_vec();
        for v in [1e-4f64, -0.5, 1.0 / 3.0] {
            rec.extend_from_slice(&v.to_le_bytes());
        }
        rec.extend_from_slice(&0i32.to_le_bytes());
        rec.extend_from_slice(b")\n(");
        assert!(b.windows(rec.len()).any(|w| w == rec.as_slice()));
    }

    #[test]
    fn round_trip_all_formats_without_parser() {
        // Positions and fields are read by this module's own reader (cloudProperties absent:
        // OpenFOAM falls back to positions).
        for (binary, compress) in [(false, false), (true, false), (false, true)] {
            let d = tempfile::tempdir().unwrap();
            let c = sample(23);
            let o = WriteOptions {
                precision: 17,
                ..opts(binary, compress)
            };
            let w = TimeWriter::begin(d.path(), "0.5").unwrap();
            c.write(&w, &o).unwrap();
            w.commit().unwrap();
            let t = d.path().join("0.5");
            let _ = fs::remove_file(t.join("uniform/lagrangian/solid/cloudProperties"));
            let _ = fs::remove_file(t.join("uniform/lagrangian/solid/cloudProperties.gz"));
            let r = Cloud::read(&t, "solid", None).unwrap();
            assert_eq!(r.positions, c.positions, "binary={binary} gz={compress}");
            assert_eq!(r.cells, c.cells);
            assert_eq!(r.field("U"), c.field("U"));
            assert_eq!(r.field("d"), c.field("d"));
            assert_eq!(r.field("typeId"), c.field("typeId"));
            assert_eq!(r.class, c.class);
        }
    }

    #[test]
    fn truncated_binary_is_a_located_error() {
        let d = tempfile::tempdir().unwrap();
        let c = sample(5);
        let b = c.positions_bytes("0", &opts(true, false));
        let cut = &b[..b.len() - 120];
        let dir = d.path().join("lagrangian/solid");
        fs::create_dir_all(&dir).unwrap();
        fs::write(dir.join("positions"), cut).unwrap();
        let e = Cloud::read(d.path(), "solid", None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("positions:"), "{e}");
        assert!(e.contains("expected") || e.contains("ends before"), "{e}");
    }

    #[test]
    fn tet_quality_sign() {
        let o = Vec3::zeros();
        let x = Vec3::new(1., 0., 0.);
        let y = Vec3::new(0., 1., 0.);
        let z = Vec3::new(0., 0., 1.);
        assert!((tet_quality(&o, &x, &y, &z) - 0.5).abs() < 1e-12);
        assert!((tet_quality(&o, &y, &x, &z) + 0.5).abs() < 1e-12);
    }
}
