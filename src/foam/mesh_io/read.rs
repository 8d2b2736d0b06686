//! Reading a polyMesh directory through the dictionary parser, with consistency checks.

use super::{Faces, Patch, PolyMesh, Vec3, Zone};
use crate::foam::dict::{Dict, EntryKind, LabelLists, Value, ValueKind};
use crate::foam::error::{FoamError, Result};
use crate::foam::format::fmt_scalar;
use std::path::{Path, PathBuf};

/// The path of a mesh file: `name`, or `name.gz` when only that exists.
fn mesh_file(dir: &Path, name: &str) -> Option<PathBuf> {
    let p = dir.join(name);
    if p.is_file() {
        return Some(p);
    }
    let gz = dir.join(format!("{name}.gz"));
    gz.is_file().then_some(gz)
}

fn required_file(dir: &Path, name: &str) -> Result<PathBuf> {
    mesh_file(dir, name).ok_or_else(|| {
        FoamError::file(
            dir.join(name),
            format!(
                "the polyMesh file '{name}' (or '{name}.gz') is missing from {}",
                dir.display()
            ),
        )
    })
}

/// The values of the file's bare top-level list(s): entries with the empty keyword, in order.
fn top_level_values(d: &Dict) -> Vec<&Value> {
    let mut out = Vec::new();
    for e in d.entries.iter().filter(|e| e.key.is_empty()) {
        if let EntryKind::Value(v) = &e.kind {
            out.extend(v.iter());
        }
    }
    out
}

fn single_list<'a>(d: &'a Dict, path: &Path, what: &str) -> Result<&'a Value> {
    let v = top_level_values(d);
    match v.as_slice() {
        [one] => Ok(one),
        [] => Err(FoamError::file(
            path,
            format!("expected {what} after the FoamFile header, found none"),
        )),
        [_, second, ..] => Err(FoamError::at(
            &second.loc,
            format!("expected a single {what}; found more after it"),
        )),
    }
}

fn to_label(v: i64, path: &Path, what: &str, index: usize) -> Result<u32> {
    u32::try_from(v).map_err(|_| {
        FoamError::file(
            path,
            format!("{what} {index} is {v}: a label must be between 0 and 2^32-1"),
        )
    })
}

fn to_labels(v: &[i64], path: &Path, what: &str) -> Result<Vec<u32>> {
    v.iter()
        .enumerate()
        .map(|(i, &x)| to_label(x, path, what, i))
        .collect()
}

fn read_label_list(path: &Path, what: &str) -> Result<Vec<u32>> {
    let d = Dict::read(path)?;
    let v = single_list(&d, path, "a list of labels")?;
    let l = v.as_label_list()?;
    to_labels(&l, path, what)
}

fn read_points(path: &Path) -> Result<Vec<Vec3>> {
    let d = Dict::read(path)?;
    let v = single_list(&d, path, "a list of points")?;
    Ok(v.as_vector_list()?
        .into_iter()
        .map(|p| Vec3::new(p[0], p[1], p[2]))
        .collect())
}

/// `faces`: a faceList (list of label lists) or a faceCompactList (an offsets list then a labels
/// list), in ascii or binary.
fn read_faces(path: &Path) -> Result<Faces> {
    let d = Dict::read(path)?;
    let vals = top_level_values(&d);
    let lists: LabelLists =
        match vals.as_slice() {
            [one] => one.as_label_lists()?,
            [offsets, labels] => {
                let offsets = offsets.as_label_list()?;
                let labels = labels.as_label_list()?;
                compact_to_lists(&offsets, labels, path)?
            }
            [] => {
                return Err(FoamError::file(
                    path,
                    "expected a list of faces after the FoamFile header, found none",
                ))
            }
            [_, _, third, ..] => return Err(FoamError::at(
                &third.loc,
                "expected a faceList or a faceCompactList (offsets and labels); found a third list",
            )),
        };
    let mut faces = Faces {
        offsets: Vec::with_capacity(lists.offsets.len()),
        labels: Vec::with_capacity(lists.labels.len()),
    };
    for &o in &lists.offsets {
        faces.offsets.push(u32::try_from(o).map_err(|_| {
            FoamError::file(path, "too many face vertices: more than 2^32-1 labels")
        })?);
    }
    faces.labels = to_labels(&lists.labels, path, "face vertex label")?;
    Ok(faces)
}

fn compact_to_lists(offsets: &[i64], labels: Vec<i64>, path: &Path) -> Result<LabelLists> {
    if offsets.first().is_some_and(|&o| o != 0) {
        return Err(FoamError::file(
            path,
            format!(
                "faceCompactList: the first offset must be 0, found {}",
                offsets[0]
            ),
        ));
    }
    let mut out = Vec::with_capacity(offsets.len());
    for (i, w) in offsets.windows(2).enumerate() {
        if w[1] < w[0] {
            return Err(FoamError::file(
                path,
                format!(
                    "faceCompactList: offsets decrease at face {i} ({} then {})",
                    w[0], w[1]
                ),
            ));
        }
    }
    if let Some(&last) = offsets.last() {
        if last as usize != labels.len() {
            return Err(FoamError::file(
                path,
                format!(
                    "faceCompactList: the last offset is {last} but there are {} vertex labels",
                    labels.len()
                ),
            ));
        }
    }
    for &o in offsets {
        out.push(o as usize);
    }
    if out.is_empty() {
        out.push(0);
    }
    Ok(LabelLists {
        offsets: out,
        labels,
    })
}

/// The text of values as they would be written back (for patch entries we keep verbatim).
pub(crate) fn values_text(values: &[Value]) -> String {
    let parts: Vec<String> = values.iter().map(value_text).collect();
    parts.join(" ")
}

/// Shortest `%g` form (6 to 17 digits) that reads back as the same number.
fn scalar_text(x: f64) -> String {
    for p in 6..=17 {
        let s = fmt_scalar(x, p);
        if s.parse::<f64>().ok() == Some(x) {
            return s;
        }
    }
    fmt_scalar(x, 17)
}

fn value_text(v: &Value) -> String {
    match &v.kind {
        ValueKind::Word(w) => w.clone(),
        ValueKind::Str(s) => format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\"")),
        ValueKind::Int(i) => i.to_string(),
        ValueKind::Float(x) => scalar_text(*x),
        ValueKind::Dimensions(d) => {
            let p: Vec<String> = d.iter().map(|x| scalar_text(*x)).collect();
            format!("[{}]", p.join(" "))
        }
        ValueKind::Dict(d) => dict_text(d),
        _ => match v.as_list() {
            Ok(items) => {
                let p: Vec<String> = items.iter().map(value_text).collect();
                let numeric = items
                    .iter()
                    .all(|x| matches!(x.kind, ValueKind::Int(_) | ValueKind::Float(_)));
                if numeric && matches!(items.len(), 3 | 6 | 9) {
                    // A vector or tensor: OpenFOAM writes VectorSpace types without a count.
                    format!("({})", p.join(" "))
                } else {
                    format!("{}({})", p.len(), p.join(" "))
                }
            }
            Err(_) => String::new(),
        },
    }
}

/// A sub-dictionary as `{\n    key value;\n}` (indentation relative to the keyword).
fn dict_text(d: &Dict) -> String {
    let mut s = String::from("{\n");
    for e in &d.entries {
        match &e.kind {
            EntryKind::Value(v) => {
                let pad = 16usize.saturating_sub(e.key.len()).max(1);
                s.push_str(&format!(
                    "    {}{}{};\n",
                    e.key,
                    " ".repeat(pad),
                    values_text(v)
                ));
            }
            EntryKind::Dict(sub) => {
                s.push_str(&format!("    {}\n", e.key));
                for line in dict_text(sub).lines() {
                    s.push_str("    ");
                    s.push_str(line);
                    s.push('\n');
                }
            }
        }
    }
    s.push('}');
    s
}

/// Name/dictionary pairs of a `boundary` or zones file: `N ( name { ... } ... )`.
fn named_dicts<'a>(d: &'a Dict, path: &Path, what: &str) -> Result<Vec<(String, &'a Dict)>> {
    let v = single_list(d, path, what)?;
    let items = match &v.kind {
        ValueKind::List(items) => items,
        _ => {
            return Err(FoamError::at(
                &v.loc,
                format!("expected {what}, found {}", v.describe()),
            ))
        }
    };
    let mut out = Vec::new();
    let mut it = items.iter();
    while let Some(name) = it.next() {
        let n = name.as_text().map_err(|_| {
            FoamError::at(
                &name.loc,
                format!(
                    "expected a name then {{ ... }} in {what}, found {}",
                    name.describe()
                ),
            )
        })?;
        match it.next() {
            Some(Value {
                kind: ValueKind::Dict(pd),
                ..
            }) => out.push((n.to_string(), pd)),
            Some(other) => {
                return Err(FoamError::at(
                    &other.loc,
                    format!("expected {{ ... }} after '{n}', found {}", other.describe()),
                ))
            }
            None => {
                return Err(FoamError::at(
                    &name.loc,
                    format!("expected {{ ... }} after '{n}', found the end of the list"),
                ))
            }
        }
    }
    Ok(out)
}

const PATCH_KEYS: [&str; 6] = [
    "type",
    "nFaces",
    "startFace",
    "inGroups",
    "physicalType",
    "neighbourPatch",
];

fn read_boundary(path: &Path) -> Result<Vec<Patch>> {
    let d = Dict::read(path)?;
    let mut patches = Vec::new();
    for (name, pd) in named_dicts(&d, path, "a list of patches")? {
        let patch_type: String = pd.lookup("type")?;
        let n_faces: usize = pd.lookup("nFaces")?;
        let start_face: usize = pd.lookup("startFace")?;
        let in_groups = match pd.get("inGroups") {
            None => Vec::new(),
            Some(_) => {
                // `inGroups 1(wall);` (v1912) or `inGroups List<word> 1(wall);` (newer versions).
                let v = typed_list(pd, "inGroups")?;
                v.as_list()
                    .map_err(|e| e.with_key("inGroups"))?
                    .iter()
                    .map(|w| {
                        w.as_text()
                            .map(str::to_string)
                            .map_err(|e| e.with_key("inGroups"))
                    })
                    .collect::<Result<Vec<_>>>()?
            }
        };
        let physical_type: Option<String> = pd.lookup_opt("physicalType")?;
        let neighbour_patch: Option<String> = pd.lookup_opt("neighbourPatch")?;
        let mut extra = Vec::new();
        for e in &pd.entries {
            if PATCH_KEYS.contains(&e.key.as_str()) || extra.iter().any(|(k, _)| k == &e.key) {
                continue;
            }
            // The last definition of a keyword wins, as in OpenFOAM.
            let e = pd.get(&e.key).expect("key exists");
            let text = match &e.kind {
                EntryKind::Value(v) => values_text(v),
                EntryKind::Dict(sub) => dict_text(sub),
            };
            extra.push((e.key.clone(), text));
        }
        patches.push(Patch {
            name,
            patch_type,
            n_faces,
            start_face,
            in_groups,
            physical_type,
            neighbour_patch,
            extra,
        });
    }
    Ok(patches)
}

/// The list value of an entry written `key List<label> N(...)` or `key N(...)`.
fn typed_list<'a>(d: &'a Dict, key: &str) -> Result<&'a Value> {
    let vals = d.values(key)?;
    let e = d.entry(key)?;
    let rest: &[Value] = match vals.first() {
        Some(Value {
            kind: ValueKind::Word(w),
            ..
        }) if w.starts_with("List<") => &vals[1..],
        _ => vals,
    };
    match rest {
        [one] => Ok(one),
        // `1 ( wall )` as OpenFOAM's foamFormatConvert writes it: a count, then the list.
        [Value {
            kind: ValueKind::Int(n),
            ..
        }, list]
            if list.as_list().is_ok() =>
        {
            let len = list.as_list()?.len();
            if *n as usize != len || *n < 0 {
                return Err(FoamError::at_key(
                    &list.loc,
                    key,
                    format!("the count says {n} elements but the list holds {len}"),
                ));
            }
            Ok(list)
        }
        [] => Err(FoamError::at_key(
            &e.key_loc,
            key,
            "expected a list before ';'",
        )),
        [_, second, ..] => Err(FoamError::at_key(
            &second.loc,
            key,
            "expected a single list; found more tokens before ';'",
        )),
    }
}

fn read_zones(dir: &Path, object: &str, labels_key: &str) -> Result<Vec<Zone>> {
    let Some(path) = mesh_file(dir, object) else {
        return Ok(Vec::new());
    };
    let d = Dict::read(&path)?;
    let mut zones = Vec::new();
    for (name, zd) in named_dicts(&d, &path, &format!("a list of {object}"))? {
        let v = typed_list(zd, labels_key)?;
        let l = v.as_label_list().map_err(|e| e.with_key(labels_key))?;
        let labels = to_labels(&l, &path, &format!("zone '{name}' label"))?;
        let flip_map = if labels_key == "faceLabels" {
            match zd.get("flipMap") {
                None => None,
                Some(_) => {
                    let v = typed_list(zd, "flipMap")?;
                    let fl = v.as_list().map_err(|e| e.with_key("flipMap"))?;
                    let mut flips = Vec::with_capacity(fl.len());
                    for f in fl.iter() {
                        flips.push(match &f.kind {
                            ValueKind::Int(0) => false,
                            ValueKind::Int(1) => true,
                            _ => f
                                .as_text()
                                .map_err(|e| e.with_key("flipMap"))
                                .and_then(|w| match w {
                                    "true" | "on" | "yes" => Ok(true),
                                    "false" | "off" | "no" => Ok(false),
                                    _ => Err(FoamError::at_key(
                                        &f.loc,
                                        "flipMap",
                                        format!("expected 0/1 or true/false, found '{w}'"),
                                    )),
                                })?,
                        });
                    }
                    if flips.len() != labels.len() {
                        return Err(FoamError::at_key(
                            &v.loc,
                            "flipMap",
                            format!(
                                "zone '{name}' has {} faces but {} flipMap entries",
                                labels.len(),
                                flips.len()
                            ),
                        ));
                    }
                    Some(flips)
                }
            }
        } else {
            None
        };
        zones.push(Zone {
            name,
            labels,
            flip_map,
        });
    }
    Ok(zones)
}

impl PolyMesh {
    /// Read `poly_mesh_dir` (e.g. `case/constant/polyMesh`): `points`, `faces`, `owner`,
    /// `neighbour`, `boundary` and the zone files when present; each file may be `.gz`. The files
    /// are checked against each other; an error names the file and what is wrong.
    pub fn read(poly_mesh_dir: &Path) -> Result<PolyMesh> {
        let dir = poly_mesh_dir;
        if !dir.is_dir() {
            return Err(FoamError::file(
                dir,
                "no polyMesh directory here (run blockMesh first?)",
            ));
        }
        let points_path = required_file(dir, "points")?;
        let faces_path = required_file(dir, "faces")?;
        let owner_path = required_file(dir, "owner")?;
        let neighbour_path = required_file(dir, "neighbour")?;
        let boundary_path = required_file(dir, "boundary")?;

        let (points, (faces, (owner, neighbour))) = rayon::join(
            || read_points(&points_path),
            || {
                rayon::join(
                    || read_faces(&faces_path),
                    || {
                        rayon::join(
                            || read_label_list(&owner_path, "owner label"),
                            || read_label_list(&neighbour_path, "neighbour label"),
                        )
                    },
                )
            },
        );
        let mesh = PolyMesh {
            points: points?,
            faces: faces?,
            owner: owner?,
            neighbour: neighbour?,
            patches: read_boundary(&boundary_path)?,
            cell_zones: read_zones(dir, "cellZones", "cellLabels")?,
            face_zones: read_zones(dir, "faceZones", "faceLabels")?,
            point_zones: read_zones(dir, "pointZones", "pointLabels")?,
        };
        mesh.check_files(
            &faces_path,
            &owner_path,
            &neighbour_path,
            &boundary_path,
            dir,
        )?;
        Ok(mesh)
    }

    fn check_files(
        &self,
        faces_path: &Path,
        owner_path: &Path,
        neighbour_path: &Path,
        boundary_path: &Path,
        dir: &Path,
    ) -> Result<()> {
        use super::MeshProblem as P;
        match self.find_problem() {
            None => Ok(()),
            Some(p) => {
                let path: PathBuf = match &p {
                    P::FaceTooSmall { .. } | P::PointLabel { .. } => faces_path.into(),
                    P::OwnerLength { .. } => owner_path.into(),
                    P::NeighbourLength { .. } | P::SameCell { .. } => neighbour_path.into(),
                    P::CellLabel { in_owner: true, .. } => owner_path.into(),
                    P::CellLabel { .. } => neighbour_path.into(),
                    // A gap in the cell numbering: owner holds most of the labels.
                    P::UnusedCell { .. } => owner_path.into(),
                    P::Patches(_) => boundary_path.into(),
                    P::Zone { object, .. } => {
                        mesh_file(dir, object).unwrap_or_else(|| dir.join(object))
                    }
                };
                Err(FoamError::file(path, p.to_string()))
            }
        }
    }
}
