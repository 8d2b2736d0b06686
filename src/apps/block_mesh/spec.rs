//! The typed blockMeshDict: [`BlockMeshSpec`] built once from a [`Dict`], with located errors.

use super::edges::{Arc, EdgeCurve, PolyLine};
use super::grading::{Grading, GradingSection};
use crate::foam::dict::{Dict, EntryKind, Value, ValueKind};
use crate::foam::error::{FoamError, Loc, Result};
use crate::foam::mesh_io::Vec3;

/// A curved (or explicitly straight) block edge.
#[derive(Clone, Debug)]
pub struct EdgeSpec {
    pub start: usize,
    pub end: usize,
    pub curve: EdgeCurve,
    pub loc: Loc,
}

impl EdgeSpec {
    /// OpenFOAM's `blockEdge::compare`: 1 same direction, -1 reversed, 0 other edge.
    pub fn compare(&self, start: usize, end: usize) -> i32 {
        if self.start == start && self.end == end {
            1
        } else if self.start == end && self.end == start {
            -1
        } else {
            0
        }
    }
}

/// One `hex` block.
#[derive(Clone, Debug)]
pub struct BlockSpec {
    pub verts: [usize; 8],
    pub zone: Option<String>,
    pub density: [usize; 3],
    /// Grading of the 12 block edges in OpenFOAM's edge order (x: 0-3, y: 4-7, z: 8-11).
    pub grading: Vec<Grading>,
    pub loc: Loc,
}

/// One patch of `boundary` (or old-style `patches`).
#[derive(Clone, Debug)]
pub struct PatchSpec {
    pub name: String,
    pub patch_type: String,
    pub faces: Vec<[usize; 4]>,
    pub face_locs: Vec<Loc>,
    /// The patch dictionary of the `boundary` syntax (absent for old-style `patches`).
    pub dict: Option<Dict>,
    /// Old-style `patches ( cyclic name nbrName (...) )` neighbour.
    pub neighbour_patch: Option<String>,
    pub loc: Loc,
}

#[derive(Clone, Debug)]
pub struct BlockMeshSpec {
    pub scale: f64,
    pub vertices: Vec<Vec3>,
    pub edges: Vec<EdgeSpec>,
    pub blocks: Vec<BlockSpec>,
    pub patches: Vec<PatchSpec>,
    pub default_patch_name: String,
    pub default_patch_type: String,
    pub fast_merge: bool,
    pub check_face_correspondence: bool,
    /// The dictionary's location (for errors about the whole mesh).
    pub loc: Loc,
}

const EDGE_TYPES: &str = "arc, polyLine, line";

fn err(loc: &Loc, key: &str, msg: impl Into<String>) -> FoamError {
    FoamError::at_key(loc, key, msg)
}

/// Named vertices (`name v0 (0 0 0)`), looked up where a vertex label is expected.
struct Names(Vec<(String, usize)>);

impl Names {
    fn label(&self, v: &Value, n_vertices: usize, key: &str) -> Result<usize> {
        match &v.kind {
            ValueKind::Int(i) => {
                if *i < 0 || *i as usize >= n_vertices {
                    Err(err(
                        &v.loc,
                        key,
                        format!(
                            "vertex label {i} out of range: there are {n_vertices} vertices (valid labels 0..{})",
                            n_vertices as i64 - 1
                        ),
                    ))
                } else {
                    Ok(*i as usize)
                }
            }
            ValueKind::Word(w) => self
                .0
                .iter()
                .find(|(n, _)| n == w)
                .map(|(_, i)| *i)
                .ok_or_else(|| {
                    err(
                        &v.loc,
                        key,
                        format!("'{w}' is neither a vertex label nor a named vertex"),
                    )
                }),
            _ => Err(err(
                &v.loc,
                key,
                format!("expected a vertex label, found {}", v.describe()),
            )),
        }
    }

    fn labels(&self, v: &Value, n_vertices: usize, key: &str) -> Result<Vec<usize>> {
        let l = v.as_list().map_err(|e| e.with_key(key))?;
        l.iter().map(|x| self.label(x, n_vertices, key)).collect()
    }
}

fn vector(v: &Value, key: &str) -> Result<Vec3> {
    let a = v.as_vector().map_err(|e| e.with_key(key))?;
    Ok(Vec3::new(a[0], a[1], a[2]))
}

/// The list value of `key`. Like OpenFOAM (which reads one list from the entry's token stream),
/// tokens after the list are ignored (e.g. a `)` without `;` followed by `mergePatchPairs (...)`).
fn list_of<'a>(d: &'a Dict, key: &str) -> Result<std::borrow::Cow<'a, [Value]>> {
    let e = d.entry(key)?;
    match &e.kind {
        EntryKind::Value(v) => match v.as_slice() {
            [first, ..] => first.as_list().map_err(|e| e.with_key(key)),
            [] => Err(err(&e.key_loc, key, "expected a list ( ... )")),
        },
        EntryKind::Dict(_) => Err(err(
            &e.key_loc,
            key,
            "expected a list ( ... ), found a sub-dictionary",
        )),
    }
}

/// Was this list written with a count in front (`3 (a b c)`)? The dictionary parser reads `N (`
/// with N elements as a counted list, but in a blockMeshDict token stream such as
/// `arc 2 3 (x y z)` the `3` is a vertex label: returns it so that it can be put back.
fn absorbed_count(v: &Value) -> Option<i64> {
    if !v.counted {
        return None;
    }
    Some(v.as_list().ok()?.len() as i64)
}

/// A token sequence with counted lists split back into the count (a label) and the list.
fn tokens(list: &[Value]) -> Vec<Value> {
    let mut out = Vec::with_capacity(list.len());
    for v in list {
        if let Some(n) = absorbed_count(v) {
            out.push(Value::new(ValueKind::Int(n), v.loc.clone()));
        }
        out.push(v.clone());
    }
    out
}

impl BlockMeshSpec {
    pub fn from_dict(dict: &Dict) -> Result<BlockMeshSpec> {
        check_no_projection(dict)?;
        let scale = read_scale(dict)?;
        let fast_merge = dict.lookup_opt::<bool>("fastMerge")?.unwrap_or(false);
        let check_face_correspondence = dict
            .lookup_opt::<bool>("checkFaceCorrespondence")?
            .unwrap_or(true);
        let (vertices, names) = read_vertices(dict)?;
        let edges = read_edges(dict, &vertices, &names)?;
        let blocks = read_blocks(dict, &vertices, &names)?;
        let (default_patch_name, default_patch_type) = read_default_patch(dict)?;
        let patches = read_patches(dict, &names, vertices.len())?;
        check_merge_patch_pairs(dict)?;
        Ok(BlockMeshSpec {
            scale,
            vertices,
            edges,
            blocks,
            patches,
            default_patch_name,
            default_patch_type,
            fast_merge,
            check_face_correspondence,
            loc: dict.loc.clone(),
        })
    }
}

/// `geometry` and `faces` (projection) must be absent or empty.
fn check_no_projection(dict: &Dict) -> Result<()> {
    for unsupported in ["geometry", "faces"] {
        if let Some(e) = dict.get(unsupported) {
            let empty = matches!(&e.kind, EntryKind::Value(v) if v.len() == 1
                && v[0].as_list().map(|l| l.is_empty()).unwrap_or(false))
                || matches!(&e.kind, EntryKind::Dict(d) if d.entries.is_empty());
            if !empty {
                return Err(err(
                    &e.key_loc,
                    unsupported,
                    "projection onto geometry (geometry/faces/project) is not supported by rarefoam blockMesh; use Debian's blockMesh for this case",
                ));
            }
        }
    }
    Ok(())
}

/// `convertToMeters` wins over `scale` as in v1912; neither given means 1 (OpenFOAM's default).
fn read_scale(dict: &Dict) -> Result<f64> {
    let scale_key = ["convertToMeters", "scale"]
        .into_iter()
        .find(|k| dict.contains(k));
    let Some(key) = scale_key else {
        return Ok(1.0);
    };
    let s = dict.lookup::<f64>(key)?;
    // A negative factor mirrors the mesh and turns every block inside out; zero collapses it:
    // neither is what a user means.
    if !(s.is_finite() && s > 0.0) {
        return Err(err(
            &dict.value(key)?.loc,
            key,
            format!("the scale factor must be positive, found {s}"),
        ));
    }
    Ok(s)
}

/// `vertices`: points `(x y z)`, each optionally `name <name>` or `point` before it.
fn read_vertices(dict: &Dict) -> Result<(Vec<Vec3>, Names)> {
    let key = "vertices";
    let mut names = Names(Vec::new());
    let mut vertices = Vec::new();
    let list = tokens(&list_of(dict, key)?);
    let mut it = list.iter();
    while let Some(v) = it.next() {
        let (name, v) = vertex_prefix(v, &mut it, key)?;
        let p = vector(v, key)?;
        if let Some(n) = name {
            names.0.push((n, vertices.len()));
        }
        vertices.push(p);
    }
    Ok((vertices, names))
}

/// The words before a vertex (`name <name>`, `point`): the name, if any, and the vertex value.
fn vertex_prefix<'a>(
    first: &'a Value,
    it: &mut std::slice::Iter<'a, Value>,
    key: &str,
) -> Result<(Option<String>, &'a Value)> {
    let mut v = first;
    let mut name = None;
    loop {
        match &v.kind {
            ValueKind::Word(w) if w == "name" => {
                let n = it
                    .next()
                    .ok_or_else(|| err(&v.loc, key, "expected a vertex name after 'name'"))?;
                name = Some(n.as_word().map_err(|e| e.with_key(key))?.to_string());
                v = it
                    .next()
                    .ok_or_else(|| err(&n.loc, key, "expected a vertex (x y z) after the name"))?;
            }
            ValueKind::Word(w) if w == "point" => {
                v = it
                    .next()
                    .ok_or_else(|| err(&v.loc, key, "expected a vertex (x y z) after 'point'"))?;
            }
            ValueKind::Word(w) if w == "project" => {
                return Err(err(
                    &v.loc,
                    key,
                    "projected vertices ('project') are not supported by rarefoam blockMesh",
                ))
            }
            ValueKind::Word(w) => {
                return Err(err(
                    &v.loc,
                    key,
                    format!("unknown vertex type '{w}'; valid: (x y z), name <name> (x y z)"),
                ))
            }
            _ => return Ok((name, v)),
        }
    }
}

/// `edges` (optional): `arc`, `polyLine` and `line` edges, no edge defined twice.
fn read_edges(dict: &Dict, vertices: &[Vec3], names: &Names) -> Result<Vec<EdgeSpec>> {
    let key = "edges";
    let mut edges = Vec::new();
    if !dict.contains(key) {
        return Ok(edges);
    }
    let list = tokens(&list_of(dict, key)?);
    let mut it = list.iter();
    while let Some(v) = it.next() {
        edges.push(read_edge(v, &mut it, vertices, names)?);
    }
    check_duplicate_edges(&edges)?;
    Ok(edges)
}

/// One edge: its type `v`, then the start and end vertices and what the type needs from `it`.
fn read_edge<'a>(
    v: &'a Value,
    it: &mut std::slice::Iter<'a, Value>,
    vertices: &[Vec3],
    names: &Names,
) -> Result<EdgeSpec> {
    let key = "edges";
    let nv = vertices.len();
    let ty = v.as_word().map_err(|_| {
        err(
            &v.loc,
            key,
            format!(
                "expected an edge type ({EDGE_TYPES}), found {}",
                v.describe()
            ),
        )
    })?;
    let mut next = |what: &str| {
        it.next()
            .ok_or_else(|| err(&v.loc, key, format!("{ty} edge: expected {what}")))
    };
    check_edge_type(ty, v)?;
    let s = names.label(next("a start vertex")?, nv, key)?;
    let e = names.label(next("an end vertex")?, nv, key)?;
    let curve = match ty {
        "arc" => {
            let m = next("a point (x y z) on the arc")?;
            if let ValueKind::Word(w) = &m.kind {
                return Err(err(
                    &m.loc,
                    key,
                    format!("arc edge: expected a point (x y z) on the arc, found word '{w}' (the 'origin' form of arc is not in OpenFOAM v1912)"),
                ));
            }
            let mid = vector(m, key)?;
            let a = Arc::through(vertices[s], mid, vertices[e]).ok_or_else(|| {
                err(&v.loc, key, format!("arc {s} {e}: the three points are collinear or coincident; no circle passes through them"))
            })?;
            EdgeCurve::Arc(a)
        }
        "polyLine" => {
            let l = next("a list of points")?;
            let mut pts = vec![vertices[s]];
            for p in l.as_vector_list().map_err(|e| e.with_key(key))? {
                pts.push(Vec3::new(p[0], p[1], p[2]));
            }
            pts.push(vertices[e]);
            EdgeCurve::PolyLine(PolyLine::new(pts))
        }
        _ => EdgeCurve::Line {
            p0: vertices[s],
            p1: vertices[e],
        },
    };
    Ok(EdgeSpec {
        start: s,
        end: e,
        curve,
        loc: v.loc.clone(),
    })
}

/// The edge types this blockMesh makes (`arc`, `polyLine`, `line`); the others of OpenFOAM are
/// named as unsupported.
fn check_edge_type(ty: &str, v: &Value) -> Result<()> {
    let key = "edges";
    match ty {
        "arc" | "polyLine" | "line" => Ok(()),
        "spline" | "simpleSpline" | "BSpline" => Err(err(
            &v.loc,
            key,
            format!("edge type '{ty}' is not supported by rarefoam blockMesh; supported edge types: {EDGE_TYPES}"),
        )),
        "project" | "projectCurve" => Err(err(
            &v.loc,
            key,
            format!("projected edges ('{ty}') are not supported by rarefoam blockMesh; supported edge types: {EDGE_TYPES}"),
        )),
        _ => Err(err(
            &v.loc,
            key,
            format!("unknown edge type '{ty}'; valid edge types: arc, BSpline, line, polyLine, projectCurve, project, simpleSpline, spline (rarefoam supports {EDGE_TYPES})"),
        )),
    }
}

/// Duplicate definitions of an edge (`blockMesh::check`).
fn check_duplicate_edges(edges: &[EdgeSpec]) -> Result<()> {
    for i in 0..edges.len() {
        for j in i + 1..edges.len() {
            if edges[i].compare(edges[j].start, edges[j].end) != 0 {
                return Err(err(
                    &edges[j].loc,
                    "edges",
                    format!(
                        "curved edge {} {} is a duplicate of the edge defined at line {}",
                        edges[j].start, edges[j].end, edges[i].loc.line
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// `blocks`: `hex (8 labels) [zone] (nx ny nz) [simpleGrading|edgeGrading] (...)`, each checked.
fn read_blocks(dict: &Dict, vertices: &[Vec3], names: &Names) -> Result<Vec<BlockSpec>> {
    let key = "blocks";
    let list = tokens(&list_of(dict, key)?);
    let mut blocks = Vec::new();
    let mut i = 0;
    while i < list.len() {
        blocks.push(read_block(&list, &mut i, vertices, names)?);
    }
    Ok(blocks)
}

/// The block starting at `list[*i]`; `*i` is left after it.
fn read_block(
    list: &[Value],
    i: &mut usize,
    vertices: &[Vec3],
    names: &Names,
) -> Result<BlockSpec> {
    let key = "blocks";
    let v = &list[*i];
    let loc = v.loc.clone();
    let shape = v.as_word().map_err(|e| e.with_key(key))?;
    if shape != "hex" {
        return Err(err(
            &v.loc,
            key,
            format!("unknown block shape '{shape}'; valid: hex"),
        ));
    }
    *i += 1;
    let lv = list
        .get(*i)
        .ok_or_else(|| err(&loc, key, "hex: expected 8 vertex labels ( ... )"))?;
    let labels = names.labels(lv, vertices.len(), key)?;
    // OpenFOAM reads any number of labels and uses the first 8 (one tutorial has 9)
    if labels.len() < 8 {
        return Err(err(
            &lv.loc,
            key,
            format!("hex: expected 8 vertex labels, found {}", labels.len()),
        ));
    }
    *i += 1;
    let mut zone = None;
    if let Some(ValueKind::Word(w)) = list.get(*i).map(|x| &x.kind) {
        zone = Some(w.clone());
        *i += 1;
    }
    let density = read_density(list, i, &loc)?;
    let grading = read_block_grading(list, i, &loc)?;
    let verts: [usize; 8] = [
        labels[0], labels[1], labels[2], labels[3], labels[4], labels[5], labels[6], labels[7],
    ];
    check_block(vertices, &verts, &loc, key)?;
    Ok(BlockSpec {
        verts,
        zone,
        density,
        grading,
        loc,
    })
}

/// The numbers of cells of a block, `nx ny nz` or `(nx ny nz)`, at `list[*i]`.
fn read_density(list: &[Value], i: &mut usize, loc: &Loc) -> Result<[usize; 3]> {
    let key = "blocks";
    let dv = list
        .get(*i)
        .ok_or_else(|| err(loc, key, "block: expected the numbers of cells (nx ny nz)"))?;
    let mut density = [0usize; 3];
    if let ValueKind::Int(_) = dv.kind {
        for d in density.iter_mut() {
            let x = list
                .get(*i)
                .ok_or_else(|| err(loc, key, "block: expected the numbers of cells (nx ny nz)"))?;
            *d = positive(x, key)?;
            *i += 1;
        }
    } else {
        let l = dv.as_list().map_err(|e| e.with_key(key))?;
        if l.len() != 3 {
            return Err(err(
                &dv.loc,
                key,
                format!(
                    "block: expected 3 numbers of cells (nx ny nz), found {}",
                    l.len()
                ),
            ));
        }
        for (d, x) in density.iter_mut().zip(l.iter()) {
            *d = positive(x, key)?;
        }
        *i += 1;
    }
    Ok(density)
}

/// The grading of a block's 12 edges from `[simpleGrading|edgeGrading] (1, 3 or 12 gradings)`
/// at `list[*i]`.
fn read_block_grading(list: &[Value], i: &mut usize, loc: &Loc) -> Result<Vec<Grading>> {
    let key = "blocks";
    let mut grading_word = None;
    if let Some(ValueKind::Word(w)) = list.get(*i).map(|x| &x.kind) {
        grading_word = Some(w.clone());
        *i += 1;
    }
    let gv = list.get(*i).ok_or_else(|| {
        err(
            loc,
            key,
            "block: expected the grading, e.g. simpleGrading (1 1 1)",
        )
    })?;
    if let Some(w) = &grading_word {
        if w != "simpleGrading" && w != "edgeGrading" {
            return Err(err(
                &list[*i - 1].loc,
                key,
                format!("unknown grading '{w}'; valid: simpleGrading, edgeGrading"),
            ));
        }
    }
    let gl = gv.as_list().map_err(|e| e.with_key(key))?;
    let per: Vec<Grading> = gl.iter().map(|g| grading(g, key)).collect::<Result<_>>()?;
    let grading = match per.len() {
        1 => vec![per[0].clone(); 12],
        3 => (0..12).map(|k| per[k / 4].clone()).collect(),
        12 => per,
        n => {
            return Err(err(
                &gv.loc,
                key,
                format!(
                    "expected 1, 3 (simpleGrading) or 12 (edgeGrading) expansion ratios, found {n}"
                ),
            ))
        }
    };
    *i += 1;
    Ok(grading)
}

/// `defaultPatch { name ...; type ...; }`: the name and type of the patch of the undefined block
/// faces (`defaultFaces`, `empty` unless set).
fn read_default_patch(dict: &Dict) -> Result<(String, String)> {
    let mut default_patch_name = "defaultFaces".to_string();
    let mut default_patch_type = "empty".to_string();
    if let Some(d) = dict.opt_sub_dict("defaultPatch")? {
        if let Some(n) = d.lookup_opt::<String>("name")? {
            default_patch_name = n;
        }
        if let Some(t) = d.lookup_opt::<String>("type")? {
            default_patch_type = t;
        }
    }
    Ok((default_patch_name, default_patch_type))
}

/// The patches: old-style `patches` when given, else `boundary`.
fn read_patches(dict: &Dict, names: &Names, nv: usize) -> Result<Vec<PatchSpec>> {
    if dict.contains("patches") {
        old_style_patches(dict, names, nv)
    } else if dict.contains("boundary") {
        boundary_patches(dict, names, nv)
    } else {
        Err(err(
            &dict.loc,
            "boundary",
            "the blockMeshDict has neither 'boundary' nor 'patches'",
        ))
    }
}

/// `patches ( type name [nbrName] ( faces ) ... )`.
fn old_style_patches(dict: &Dict, names: &Names, nv: usize) -> Result<Vec<PatchSpec>> {
    let key = "patches";
    let list = tokens(&list_of(dict, key)?);
    let mut patches = Vec::new();
    let mut i = 0;
    while i < list.len() {
        let tv = &list[i];
        let ty = tv.as_word().map_err(|e| e.with_key(key))?.to_string();
        let nvv = list
            .get(i + 1)
            .ok_or_else(|| err(&tv.loc, key, "expected a patch name after the type"))?;
        let name = nvv.as_word().map_err(|e| e.with_key(key))?.to_string();
        i += 2;
        let mut nbr = None;
        if ty == "cyclic" {
            if let Some(ValueKind::Word(w)) = list.get(i).map(|x| &x.kind) {
                nbr = Some(w.clone());
                i += 1;
            }
        }
        let fv = list.get(i).ok_or_else(|| {
            err(
                &tv.loc,
                key,
                format!("patch '{name}': expected the faces ( ... )"),
            )
        })?;
        i += 1;
        let (faces, face_locs) = patch_faces(fv, names, nv, key)?;
        if ty == "cyclic" && nbr.is_none() {
            return Err(err(
                &tv.loc,
                key,
                format!("old-style cyclic patch '{name}' without a neighbour patch name is not supported; use the 'boundary' syntax with neighbourPatch"),
            ));
        }
        patches.push(PatchSpec {
            name,
            patch_type: ty,
            faces,
            face_locs,
            dict: None,
            neighbour_patch: nbr,
            loc: tv.loc.clone(),
        });
    }
    Ok(patches)
}

/// `boundary ( name { type ...; faces (...); ... } ... )`.
fn boundary_patches(dict: &Dict, names: &Names, nv: usize) -> Result<Vec<PatchSpec>> {
    let key = "boundary";
    let list = list_of(dict, key)?;
    let mut patches = Vec::new();
    let mut i = 0;
    while i < list.len() {
        let nvv = &list[i];
        let name = nvv.as_text().map_err(|e| e.with_key(key))?.to_string();
        let dv = list.get(i + 1).ok_or_else(|| {
            err(
                &nvv.loc,
                key,
                format!("patch '{name}': expected a dictionary {{ type ...; faces (...); }}"),
            )
        })?;
        let pd = match &dv.kind {
            ValueKind::Dict(d) => d,
            _ => {
                return Err(err(
                    &dv.loc,
                    key,
                    format!(
                    "patch '{name}': expected a dictionary {{ type ...; faces (...); }}, found {}",
                    dv.describe()
                ),
                ))
            }
        };
        i += 2;
        let ty = pd.lookup::<String>("type")?;
        let (faces, face_locs) = if pd.contains("faces") {
            let fv = pd.value("faces").map_err(|x| x.with_key("faces"))?;
            patch_faces(fv, names, nv, "faces")?
        } else {
            (Vec::new(), Vec::new())
        };
        patches.push(PatchSpec {
            name,
            patch_type: ty,
            faces,
            face_locs,
            dict: Some(pd.clone()),
            neighbour_patch: None,
            loc: nvv.loc.clone(),
        });
    }
    Ok(patches)
}

/// `mergePatchPairs` must be absent or empty.
fn check_merge_patch_pairs(dict: &Dict) -> Result<()> {
    let key = "mergePatchPairs";
    if let Some(e) = dict.get(key) {
        let l = list_of(dict, key)?;
        if !l.is_empty() {
            return Err(err(
                &e.key_loc,
                key,
                "mergePatchPairs is not supported by rarefoam blockMesh (only an empty list); use Debian's blockMesh for this case",
            ));
        }
    }
    Ok(())
}

fn positive(v: &Value, key: &str) -> Result<usize> {
    let n = v.as_i64().map_err(|e| e.with_key(key))?;
    if n < 1 {
        return Err(err(
            &v.loc,
            key,
            format!("the number of cells must be at least 1, found {n}"),
        ));
    }
    Ok(n as usize)
}

fn grading(v: &Value, key: &str) -> Result<Grading> {
    match &v.kind {
        ValueKind::Int(_) | ValueKind::Float(_) => {
            let r = v.as_f64()?;
            check_ratio(r, v, key)?;
            Ok(Grading::uniform_ratio(r))
        }
        _ => {
            let l = v.as_list().map_err(|e| e.with_key(key))?;
            if l.is_empty() {
                return Err(err(&v.loc, key, "empty grading list"));
            }
            let mut secs = Vec::new();
            for s in l.iter() {
                match &s.kind {
                    ValueKind::Int(_) | ValueKind::Float(_) => {
                        let r = s.as_f64()?;
                        check_ratio(r, s, key)?;
                        secs.push(GradingSection {
                            block_fraction: 1.0,
                            n_div_fraction: 1.0,
                            expansion_ratio: r,
                        });
                    }
                    _ => {
                        let t = s.as_scalar_list().map_err(|e| e.with_key(key))?;
                        if t.len() != 3 {
                            return Err(err(
                                &s.loc,
                                key,
                                format!("a grading section is (blockFraction nCellsFraction expansionRatio); found {} numbers", t.len()),
                            ));
                        }
                        if !(t[0] > 0.0 && t[1] >= 0.0) {
                            return Err(err(
                                &s.loc,
                                key,
                                "grading section fractions must be positive",
                            ));
                        }
                        check_ratio(t[2], s, key)?;
                        secs.push(GradingSection {
                            block_fraction: t[0],
                            n_div_fraction: t[1],
                            expansion_ratio: t[2],
                        });
                    }
                }
            }
            Ok(Grading::from_sections(secs))
        }
    }
}

fn check_ratio(r: f64, v: &Value, key: &str) -> Result<()> {
    if r > 0.0 && r.is_finite() {
        Ok(())
    } else {
        Err(err(
            &v.loc,
            key,
            format!("expansion ratio must be positive, found {r}"),
        ))
    }
}

fn patch_faces(
    v: &Value,
    names: &Names,
    nv: usize,
    key: &str,
) -> Result<(Vec<[usize; 4]>, Vec<Loc>)> {
    let l = v.as_list().map_err(|e| e.with_key(key))?;
    let mut faces = Vec::new();
    let mut locs = Vec::new();
    for f in l.iter() {
        let labels = names.labels(f, nv, key)?;
        if labels.len() != 4 {
            return Err(err(
                &f.loc,
                key,
                format!("a block face has 4 vertex labels, found {}", labels.len()),
            ));
        }
        faces.push([labels[0], labels[1], labels[2], labels[3]]);
        locs.push(f.loc.clone());
    }
    Ok((faces, locs))
}

/// The 6 faces of a hex (OpenFOAM's hex cell model), outward normals.
pub const HEX_FACES: [[usize; 4]; 6] = [
    [0, 4, 7, 3],
    [1, 2, 6, 5],
    [0, 1, 5, 4],
    [3, 7, 6, 2],
    [0, 3, 2, 1],
    [4, 5, 6, 7],
];

/// Polygon centre and area vector as OpenFOAM's `face::centre` / `face::areaNormal`.
pub fn face_centre_area(pts: &[Vec3]) -> (Vec3, Vec3) {
    let n = pts.len();
    if n == 3 {
        let c = (pts[0] + pts[1] + pts[2]) / 3.0;
        let a = 0.5 * (pts[1] - pts[0]).cross(&(pts[2] - pts[0]));
        return (c, a);
    }
    let mut centre = Vec3::zeros();
    for p in pts {
        centre += p;
    }
    centre /= n as f64;
    let mut sum_n = Vec3::zeros();
    let mut sum_a = 0.0;
    let mut sum_ac = Vec3::zeros();
    for i in 0..n {
        let this = pts[i];
        let next = pts[(i + 1) % n];
        let c = this + next + centre;
        let nv = (next - this).cross(&(centre - this));
        let a = nv.norm();
        sum_n += nv;
        sum_a += a;
        sum_ac += a * c;
    }
    let c = if sum_a > 1e-300 {
        sum_ac / (3.0 * sum_a)
    } else {
        centre
    };
    (c, 0.5 * sum_n)
}

/// `blockDescriptor::check`: every (non-degenerate) face must point away from the block centre.
fn check_block(vertices: &[Vec3], verts: &[usize; 8], loc: &Loc, key: &str) -> Result<()> {
    let mut centre = Vec3::zeros();
    for &v in verts {
        centre += vertices[v];
    }
    centre /= 8.0;
    // zero volume (decomposition into pyramids on the faces)
    let mut vol = 0.0;
    let mut span = 0.0f64;
    for f in HEX_FACES {
        let pts: Vec<Vec3> = f.iter().map(|&k| vertices[verts[k]]).collect();
        let (c, a) = face_centre_area(&pts);
        vol += (c - centre).dot(&a) / 3.0;
    }
    for &a in verts {
        for &b in verts {
            span = span.max((vertices[a] - vertices[b]).norm());
        }
    }
    if vol.is_nan() || vol.abs() <= 1e-12 * span.powi(3) {
        return Err(err(
            loc,
            key,
            format!(
                "block hex ({}) has zero volume",
                verts.map(|v| v.to_string()).join(" ")
            ),
        ));
    }
    let mut bad = Vec::new();
    for f in HEX_FACES {
        let pts: Vec<Vec3> = f.iter().map(|&k| vertices[verts[k]]).collect();
        let (c, a) = face_centre_area(&pts);
        if a.norm() > 1e-15 && (c - centre).dot(&a) <= 0.0 {
            bad.push(format!(
                "({} {} {} {})",
                verts[f[0]], verts[f[1]], verts[f[2]], verts[f[3]]
            ));
        }
    }
    if !bad.is_empty() {
        return Err(err(
            loc,
            key,
            format!(
                "block hex ({}) is inside-out or has inward-pointing faces: {}; list the vertices counter-clockwise seen from outside on the bottom face, then the top face",
                verts.map(|v| v.to_string()).join(" "),
                bad.join(" ")
            ),
        ));
    }
    Ok(())
}
