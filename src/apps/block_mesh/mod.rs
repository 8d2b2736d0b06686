//! Built-in blockMesh: blockMeshDict -> polyMesh, identical to Debian's OpenFOAM v1912 blockMesh.
//!
//! The steps are OpenFOAM's, with the same arithmetic and the same orderings:
//! 1. `spec.rs`: the dictionary becomes a typed [`BlockMeshSpec`] (`scale`/`convertToMeters`,
//!    `vertices` (also `name v (x y z)`), `edges` (`arc` through a point, `polyLine`, `line`),
//!    `blocks` (`hex`, optional zone name, `simpleGrading`/`edgeGrading` with multi-section
//!    grading), `boundary` or old-style `patches`, `defaultPatch`); every error names the file,
//!    line and keyword.
//! 2. `topology.rs`: the blocks form a topology mesh (one cell per block, the patches as given,
//!    the undefined block faces in the default patch, `defaultFaces`/`empty` unless set).
//! 3. `block.rs`: each block creates its points (transfinite interpolation of the 12 graded
//!    edges with the curved-edge correction, `block::createPoints`).
//! 4. Points on faces shared by two blocks are merged geometrically
//!    (`blockMesh::calcMergeInfo`, the default; the same result as the fast topological merge
//!    where both apply); points are numbered by block, later blocks overwriting merged points.
//! 5. `shapes.rs`: each cell is collapsed to the shape it degenerates to (`degenerateMatcher`:
//!    an axis-collapsed wedge cell becomes a prism, with OpenFOAM's vertex order).
//! 6. `poly.rs`: the polyMesh is built from the cell shapes and the patch faces as
//!    `polyMesh(cellShapeList ...)` does (internal faces in upper-triangular order, boundary faces
//!    patch by patch, each face as its cell model gives it).
//! 7. `checks.rs`: the checks Debian makes while building (planar `symmetryPlane`, matching
//!    `cyclic` halves); `cyclic.rs`: cyclic faces ordered and rotated as `polyTopoChange` does.
//! 8. Zoned blocks become cellZones (in order of first appearance); `patches.rs`: the boundary
//!    entries each patch type writes (`inGroups`, coupled and mapped settings, generic types
//!    written back as given).
//!
//! Not supported (clear errors): projection (`geometry`, `faces`, `project` vertices and edges),
//! `spline`/`simpleSpline`/`BSpline` edges, non-empty `mergePatchPairs`, patch types Debian's
//! blockMesh knows but this one does not (cyclicSlip, cyclicACMI, processor, mappedWall ...).

mod block;
mod checks;
mod cyclic;
mod edges;
mod grading;
mod patches;
mod poly;
mod shapes;
mod spec;
mod topology;

pub use spec::BlockMeshSpec;

use crate::foam::dict::Dict;
use crate::foam::error::{FoamError, Loc, Result};
use crate::foam::mesh_io::{Faces, Format, Patch, PolyMesh, Vec3, WriteOptions, Zone};
use block::Block;
use poly::{from_shapes, ShapeMeshError};
use rayon::prelude::*;
use shapes::CellShape;
use std::path::Path;

/// Settings that change what is generated (not the mesh itself).
#[derive(Clone, Debug)]
pub struct GenerateOptions {
    /// Significant digits for numbers written into patch entries (`offset`, `rotationAxis` ...),
    /// as Debian's blockMesh writes them: `max(10, writePrecision)`.
    pub precision: usize,
}

impl Default for GenerateOptions {
    fn default() -> Self {
        GenerateOptions { precision: 10 }
    }
}

/// Mesh a blockMeshDict (default options).
pub fn generate(dict: &Dict) -> Result<PolyMesh> {
    generate_with(dict, &GenerateOptions::default())
}

/// Mesh a blockMeshDict.
pub fn generate_with(dict: &Dict, opts: &GenerateOptions) -> Result<PolyMesh> {
    let spec = BlockMeshSpec::from_dict(dict)?;
    generate_spec(&spec, opts)
}

/// Mesh a typed specification.
pub fn generate_spec(spec: &BlockMeshSpec, opts: &GenerateOptions) -> Result<PolyMesh> {
    if spec.blocks.is_empty() {
        return Err(FoamError::at_key(&spec.loc, "blocks", "no blocks defined"));
    }
    let topo = topology::topology(spec)?;
    let blocks: Vec<Block> = spec
        .blocks
        .par_iter()
        .map(|b| Block::create(b, &spec.vertices, &spec.edges))
        .collect();
    let mut offsets = Vec::with_capacity(blocks.len());
    let mut n_total = 0;
    for b in &blocks {
        offsets.push(n_total);
        n_total += b.n_points();
    }
    let (merge, n_points) = topology::merge_points(spec, &topo, &blocks, &offsets)?;
    let merged = Merged {
        blocks: &blocks,
        offsets: &offsets,
        merge: &merge,
    };
    let points = merged.points(spec, n_points);
    let cells = merged.cells(spec)?;
    let patch_faces = topology::patch_faces(spec, &topo, &blocks, &offsets, &merge);
    drop(blocks);
    let sm = from_shapes(n_points, &cells, &patch_faces).map_err(|e| {
        let (ShapeMeshError::NotOnCell { patch, face }
        | ShapeMeshError::AlreadyUsed { patch, face, .. }) = e;
        FoamError::at(
            &spec.loc,
            format!(
                "internal error: face {face} of patch '{}' does not match the cells of the mesh",
                topo.patches[patch].name
            ),
        )
    })?;
    let (patches, locs) = mesh_patches(spec, &topo, &sm, opts)?;

    let n_internal = sm.neighbour.len();
    let mut mesh = PolyMesh {
        points,
        faces: sm.faces,
        owner: sm.owner,
        neighbour: sm.neighbour,
        patches,
        cell_zones: Vec::new(),
        face_zones: Vec::new(),
        point_zones: Vec::new(),
    };
    debug_assert_eq!(mesh.neighbour.len(), n_internal);

    checks::check_patches(&mesh, &locs)?;
    if mesh
        .patches
        .iter()
        .any(|p| patches::is_cyclic(&p.patch_type))
    {
        cyclic::order_cyclic_faces(&mut mesh, spec)?;
    }
    mesh.cell_zones = cell_zones(spec);
    Ok(mesh)
}

/// The blocks' points and how they merge: `merge[offsets[b] + i]` is the final label of point
/// `i` of block `b`.
struct Merged<'a> {
    blocks: &'a [Block],
    offsets: &'a [usize],
    merge: &'a [u32],
}

impl Merged<'_> {
    /// The final points, scaled: later blocks overwrite merged points, as in OpenFOAM.
    fn points(&self, spec: &BlockMeshSpec, n_points: usize) -> Vec<Vec3> {
        let mut points = vec![Vec3::zeros(); n_points];
        for (bi, b) in self.blocks.iter().enumerate() {
            let off = self.offsets[bi];
            for (i, p) in b.points.iter().enumerate() {
                points[self.merge[off + i] as usize] = spec.scale * p;
            }
        }
        points
    }

    /// The cells of all blocks, collapsed to the shape they degenerate to.
    fn cells(&self, spec: &BlockMeshSpec) -> Result<Vec<CellShape>> {
        let blocks = self.blocks;
        let mut cells: Vec<CellShape> =
            Vec::with_capacity(blocks.iter().map(|b| b.n_cells()).sum());
        for (bi, b) in blocks.iter().enumerate() {
            let off = self.offsets[bi];
            let block_cells: Result<Vec<CellShape>> = (0..b.nk)
                .into_par_iter()
                .flat_map_iter(|k| {
                    let merge = self.merge;
                    (0..b.nj).flat_map(move |j| {
                        (0..b.ni).map(move |i| {
                            let c = b.cell(i, j, k).map(|l| merge[off + l]);
                            CellShape::collapse_hex(c).ok_or_else(|| {
                                FoamError::at_key(
                                    &spec.blocks[bi].loc,
                                    "blocks",
                                    format!(
                                        "block {bi}: cell ({i} {j} {k}) collapses to a shape that is neither hex, prism, wedge, pyramid nor tet (points {c:?})"
                                    ),
                                )
                            })
                        })
                    })
                })
                .collect();
            cells.extend(block_cells?);
        }
        Ok(cells)
    }
}

/// The patches of the mesh (the topology's, plus a default patch if faces remain) and where
/// each is defined (for errors).
fn mesh_patches(
    spec: &BlockMeshSpec,
    topo: &topology::Topology,
    sm: &poly::ShapeMesh,
    opts: &GenerateOptions,
) -> Result<(Vec<Patch>, Vec<Loc>)> {
    let mut starts = sm.patch_starts.clone();
    let mut sizes = sm.patch_sizes.clone();
    let mut names: Vec<(String, String, Option<usize>)> = topo
        .patches
        .iter()
        .map(|p| (p.name.clone(), p.patch_type.clone(), p.spec_index))
        .collect();
    let n_default = sm.n_faces() - sm.default_start;
    if n_default > 0 {
        if let Some(pi) = names.iter().position(|p| p.0 == spec.default_patch_name) {
            if pi != names.len() - 1 || sizes[pi] != 0 {
                return Err(FoamError::at_key(
                    &spec.loc,
                    "defaultPatch",
                    format!(
                        "default patch '{}' already has faces in it or is not last in the list of patches",
                        spec.default_patch_name
                    ),
                ));
            }
            names[pi].2 = None;
            starts[pi] = sm.default_start;
            sizes[pi] = n_default;
        } else {
            names.push((
                spec.default_patch_name.clone(),
                spec.default_patch_type.clone(),
                None,
            ));
            starts.push(sm.default_start);
            sizes.push(n_default);
        }
    }
    let mut patches: Vec<Patch> = Vec::new();
    let mut locs = Vec::with_capacity(names.len());
    for (pi, (name, ty, si)) in names.iter().enumerate() {
        let (dict, nbr, loc) = match si {
            Some(i) => {
                let ps = &spec.patches[*i];
                (
                    ps.dict.as_ref(),
                    ps.neighbour_patch.as_deref(),
                    ps.loc.clone(),
                )
            }
            None => (None, None, spec.loc.clone()),
        };
        locs.push(loc.clone());
        let pin = patches::PatchIn {
            name,
            ty,
            dict,
            old_neighbour: nbr,
            loc: &loc,
        };
        patches.push(patches::make_patch(
            &pin,
            sizes[pi],
            starts[pi],
            opts.precision,
        )?);
    }
    Ok((patches, locs))
}

/// cellZones from the zone names of the blocks, in order of first appearance.
fn cell_zones(spec: &BlockMeshSpec) -> Vec<Zone> {
    let mut zones: Vec<Zone> = Vec::new();
    let mut celli = 0u32;
    for b in &spec.blocks {
        let n = (b.density[0] * b.density[1] * b.density[2]) as u32;
        if let Some(z) = &b.zone {
            let zi = match zones.iter().position(|x| &x.name == z) {
                Some(i) => i,
                None => {
                    zones.push(Zone {
                        name: z.clone(),
                        labels: Vec::new(),
                        flip_map: None,
                    });
                    zones.len() - 1
                }
            };
            zones[zi].labels.extend(celli..celli + n);
        }
        celli += n;
    }
    zones
}

/// Compact faces helper for tests and callers that need owned face lists.
pub fn faces_to_vec(f: &Faces) -> Vec<Vec<u32>> {
    f.iter().map(|x| x.to_vec()).collect()
}

/// `rarefoam blockMesh`: read `dict` (default `<case>/system/blockMeshDict`; a relative path is
/// taken relative to the case, as OpenFOAM's `-dict`), write `<case>/constant/polyMesh` with the
/// case's `writeFormat`, `writePrecision` (at least 10 digits, as Debian's blockMesh) and
/// `writeCompression`. Nothing is written if anything fails.
pub fn command(case: &Path, dict: Option<&Path>) -> Result<()> {
    let dict_path = match dict {
        Some(d) if d.is_absolute() => d.to_path_buf(),
        Some(d) => {
            let in_case = case.join(d);
            let gz = in_case.as_os_str().to_string_lossy().into_owned() + ".gz";
            if in_case.exists() || Path::new(&gz).exists() {
                in_case
            } else {
                d.to_path_buf()
            }
        }
        None => case.join("system").join("blockMeshDict"),
    };
    let d = Dict::read(&dict_path)?;
    let (format, precision, compress) = write_settings(case)?;
    let mesh = generate_with(
        &d,
        &GenerateOptions {
            precision: precision.max(10),
        },
    )?;
    let out = case.join("constant").join("polyMesh");
    mesh.write(&out, &WriteOptions::block_mesh(format, precision, compress))?;
    println!(
        "Wrote {}: {} points, {} faces ({} internal), {} cells, {} patches, {} cellZones",
        out.display(),
        mesh.n_points(),
        mesh.n_faces(),
        mesh.n_internal_faces(),
        mesh.n_cells(),
        mesh.patches.len(),
        mesh.cell_zones.len()
    );
    Ok(())
}

/// `writeFormat`, `writePrecision` and `writeCompression` of the case's controlDict (OpenFOAM's
/// defaults ascii, 6, off where absent).
fn write_settings(case: &Path) -> Result<(Format, usize, bool)> {
    let cd = case.join("system").join("controlDict");
    if !cd.exists() && !case.join("system").join("controlDict.gz").exists() {
        return Ok((Format::Ascii, 6, false));
    }
    let d = Dict::read(&cd)?;
    let format = match d.get("writeFormat") {
        None => Format::Ascii,
        Some(_) => match d.lookup_choice("writeFormat", &["ascii", "binary"])? {
            "binary" => Format::Binary,
            _ => Format::Ascii,
        },
    };
    let precision = d.lookup_opt::<usize>("writePrecision")?.unwrap_or(6);
    let compress = match d.get("writeCompression") {
        None => false,
        Some(_) => {
            let v = d.value("writeCompression")?;
            match v.as_text().map_err(|e| e.with_key("writeCompression"))? {
                "compressed" => true,
                "uncompressed" => false,
                _ => d.lookup::<bool>("writeCompression")?,
            }
        }
    };
    // OpenFOAM does not compress binary files
    Ok((format, precision, compress && format == Format::Ascii))
}
