//! Legacy VTK output (`rarefoam toVTK`): the cells of a polyMesh as an unstructured grid with
//! the volume fields as cell data, and each cloud as poly data (one vertex per parcel) with the
//! parcel properties as point data. ASCII, full double precision, readable by ParaView/VisIt and
//! by the `vtk`/`meshio` Python packages.
//!
//! Cells are written with their VTK shape when they are one (hexahedron, wedge, pyramid,
//! tetrahedron, found from the faces as OpenFOAM's cell models would match them), and as
//! `VTK_POLYHEDRON` (face stream) otherwise.

use crate::foam::case::{list_times, write_file_maybe_gz, Case};
use crate::foam::cloud_io::{Cloud, CloudFieldData};
use crate::foam::dict::Dict;
use crate::foam::error::{FoamError, Result};
use crate::foam::field_io::{FieldKind, VolField};
use crate::foam::mesh_io::PolyMesh;
use std::collections::HashMap;
use std::fmt::Write as _;
use std::fs;
use std::io::Read;
use std::path::{Path, PathBuf};

pub const VTK_TETRA: u8 = 10;
pub const VTK_HEXAHEDRON: u8 = 12;
pub const VTK_WEDGE: u8 = 13;
pub const VTK_PYRAMID: u8 = 14;
pub const VTK_POLYHEDRON: u8 = 42;

/// Round-trip formatting of a double (shortest representation that reads back exactly).
fn num(x: f64) -> String {
    format!("{x:?}")
}

/// The faces of each cell (owner faces and neighbour faces, in face order).
pub fn cell_faces(mesh: &PolyMesh) -> Vec<Vec<usize>> {
    let mut cells = vec![Vec::new(); mesh.n_cells()];
    for (f, &o) in mesh.owner.iter().enumerate() {
        cells[o as usize].push(f);
    }
    for (f, &n) in mesh.neighbour.iter().enumerate() {
        cells[n as usize].push(f);
    }
    for c in &mut cells {
        c.sort_unstable();
    }
    cells
}

/// The face's points ordered so that its normal points into cell `cell`.
fn inward(mesh: &PolyMesh, f: usize, cell: usize) -> Vec<u32> {
    let mut pts = mesh.faces.get(f).to_vec();
    if mesh.owner[f] as usize == cell {
        pts.reverse();
    }
    pts
}

/// For the points of `base`, the point joined to each by an edge of the cell's other faces that
/// is not in `base`.
fn opposite(mesh: &PolyMesh, faces: &[usize], skip: &[usize], base: &[u32]) -> Option<Vec<u32>> {
    let mut across: HashMap<u32, u32> = HashMap::new();
    for &f in faces {
        if skip.contains(&f) {
            continue;
        }
        let pts = mesh.faces.get(f);
        let n = pts.len();
        for i in 0..n {
            let (a, b) = (pts[i], pts[(i + 1) % n]);
            if base.contains(&a) && !base.contains(&b) {
                across.insert(a, b);
            } else if base.contains(&b) && !base.contains(&a) {
                across.insert(b, a);
            }
        }
    }
    base.iter().map(|p| across.get(p).copied()).collect()
}

/// The VTK cell type and point list of a cell; polyhedra get the face stream
/// `[nFaces, n0, p.., n1, p.., ...]` with outward faces.
pub fn vtk_cell(mesh: &PolyMesh, cell: usize, faces: &[usize]) -> (u8, Vec<u32>) {
    let sizes: Vec<usize> = faces.iter().map(|&f| mesh.faces.get(f).len()).collect();
    let n_tri = sizes.iter().filter(|&&s| s == 3).count();
    let n_quad = sizes.iter().filter(|&&s| s == 4).count();
    let shaped = match (faces.len(), n_tri, n_quad) {
        (6, 0, 6) => {
            let base = inward(mesh, faces[0], cell);
            let top_face = faces
                .iter()
                .copied()
                .find(|&f| f != faces[0] && mesh.faces.get(f).iter().all(|p| !base.contains(p)));
            top_face.and_then(|t| {
                opposite(mesh, faces, &[faces[0], t], &base).map(|top| {
                    let mut v = base.clone();
                    v.extend(top);
                    (VTK_HEXAHEDRON, v)
                })
            })
        }
        (5, 2, 3) => {
            let tris: Vec<usize> = faces
                .iter()
                .copied()
                .filter(|&f| mesh.faces.get(f).len() == 3)
                .collect();
            // VTK's wedge: the first triangle's normal points away from the second.
            let mut base = inward(mesh, tris[0], cell);
            base.reverse();
            opposite(mesh, faces, &tris, &base).map(|top| {
                let mut v = base.clone();
                v.extend(top);
                (VTK_WEDGE, v)
            })
        }
        (5, 4, 1) => {
            let q = faces
                .iter()
                .copied()
                .find(|&f| mesh.faces.get(f).len() == 4)
                .expect("one quad");
            let base = inward(mesh, q, cell);
            apex(mesh, faces, &base).map(|a| {
                let mut v = base.clone();
                v.push(a);
                (VTK_PYRAMID, v)
            })
        }
        (4, 4, 0) => {
            let base = inward(mesh, faces[0], cell);
            apex(mesh, faces, &base).map(|a| {
                let mut v = base.clone();
                v.push(a);
                (VTK_TETRA, v)
            })
        }
        _ => None,
    };
    shaped.unwrap_or_else(|| {
        let mut stream = vec![faces.len() as u32];
        for &f in faces {
            let mut pts = inward(mesh, f, cell);
            pts.reverse();
            stream.push(pts.len() as u32);
            stream.extend(pts);
        }
        (VTK_POLYHEDRON, stream)
    })
}

fn apex(mesh: &PolyMesh, faces: &[usize], base: &[u32]) -> Option<u32> {
    faces
        .iter()
        .flat_map(|&f| mesh.faces.get(f).iter().copied())
        .find(|p| !base.contains(p))
}

/// The legacy VTK text of the mesh's cells with cell data (`title` on the second line).
pub fn unstructured_grid(
    mesh: &PolyMesh,
    fields: &[&VolField],
    title: &str,
    time: f64,
) -> Result<String> {
    let n_cells = mesh.n_cells();
    let mut s = String::with_capacity(64 * (mesh.n_points() + n_cells * 4));
    let _ = write!(
        s,
        "# vtk DataFile Version 2.0\n{}\nASCII\nDATASET UNSTRUCTURED_GRID\nFIELD FieldData 1\nTimeValue 1 1 double\n{}\n",
        title.replace('\n', " "),
        num(time)
    );
    let _ = writeln!(s, "POINTS {} double", mesh.n_points());
    for p in &mesh.points {
        let _ = writeln!(s, "{} {} {}", num(p.x), num(p.y), num(p.z));
    }
    let cf = cell_faces(mesh);
    let cells: Vec<(u8, Vec<u32>)> = (0..n_cells).map(|c| vtk_cell(mesh, c, &cf[c])).collect();
    // A polyhedron's CELLS entry is its face stream (VTK >= 5.8 legacy reader).
    let size: usize = cells.iter().map(|(_, v)| v.len() + 1).sum();
    let _ = writeln!(s, "CELLS {n_cells} {size}");
    for (_, v) in &cells {
        s.push_str(&v.len().to_string());
        for p in v {
            s.push(' ');
            s.push_str(&p.to_string());
        }
        s.push('\n');
    }
    let _ = writeln!(s, "CELL_TYPES {n_cells}");
    for (t, _) in &cells {
        let _ = writeln!(s, "{t}");
    }
    if !fields.is_empty() {
        let _ = write!(s, "CELL_DATA {n_cells}\nFIELD FieldData {}\n", fields.len());
        for f in fields {
            let n = f.kind.n_comp();
            let vals = f.internal_data().expand(n_cells);
            if vals.len() != n * n_cells {
                return Err(FoamError::file(
                    Path::new(&f.name),
                    format!("{} values for {n_cells} cells", vals.len() / n),
                ));
            }
            let _ = writeln!(s, "{} {n} {n_cells} double", f.name);
            for c in vals.chunks(n) {
                let parts: Vec<String> = c.iter().map(|x| num(*x)).collect();
                s.push_str(&parts.join(" "));
                s.push('\n');
            }
        }
    }
    Ok(s)
}

/// The legacy VTK text of a cloud: one vertex per parcel, the properties as point data.
pub fn cloud_poly_data(cloud: &Cloud, time: f64) -> String {
    let n = cloud.len();
    let mut s = String::with_capacity(64 * n + 256);
    let _ = write!(
        s,
        "# vtk DataFile Version 2.0\ncloud {}\nASCII\nDATASET POLYDATA\nFIELD FieldData 1\nTimeValue 1 1 double\n{}\nPOINTS {n} double\n",
        cloud.name,
        num(time)
    );
    for p in &cloud.positions {
        let _ = writeln!(s, "{} {} {}", num(p.x), num(p.y), num(p.z));
    }
    let _ = writeln!(s, "VERTICES {n} {}", 2 * n);
    for i in 0..n {
        let _ = writeln!(s, "1 {i}");
    }
    let _ = write!(
        s,
        "POINT_DATA {n}\nFIELD FieldData {}\n",
        cloud.fields.len() + 1
    );
    let _ = writeln!(s, "cell 1 {n} int");
    for c in &cloud.cells {
        let _ = writeln!(s, "{c}");
    }
    for f in &cloud.fields {
        match &f.data {
            CloudFieldData::Scalar(v) => {
                let _ = writeln!(s, "{} 1 {n} double", f.name);
                for x in v {
                    let _ = writeln!(s, "{}", num(*x));
                }
            }
            CloudFieldData::Vector(v) => {
                let _ = writeln!(s, "{} 3 {n} double", f.name);
                for x in v {
                    let _ = writeln!(s, "{} {} {}", num(x[0]), num(x[1]), num(x[2]));
                }
            }
            CloudFieldData::Label(v) => {
                let _ = writeln!(s, "{} 1 {n} int", f.name);
                for x in v {
                    let _ = writeln!(s, "{x}");
                }
            }
        }
    }
    s
}

/// The class in a file's FoamFile header, from its first bytes (no full parse); None when the
/// file has no header.
fn peek_class(path: &Path) -> Option<String> {
    let f = fs::File::open(path).ok()?;
    let mut head = Vec::with_capacity(4096);
    if path.extension().is_some_and(|e| e == "gz") {
        flate2::read::GzDecoder::new(f)
            .take(4096)
            .read_to_end(&mut head)
            .ok()?;
    } else {
        f.take(4096).read_to_end(&mut head).ok()?;
    }
    let text = String::from_utf8_lossy(&head);
    let start = text.find("FoamFile")?;
    let end = start + text[start..].find('}')?;
    let header = &text[start..end];
    let i = header.find("class")? + "class".len();
    let rest = header[i..].trim_start();
    let word: String = rest
        .chars()
        .take_while(|c| !c.is_whitespace() && *c != ';')
        .collect();
    Some(word)
}

/// `rarefoam toVTK -case DIR`: every time directory (and its clouds) to legacy VTK under
/// `DIR/VTK/`, named as Debian's `foamToVTK -legacy` names them: `VTK/<case>_<index>.vtk` and
/// `VTK/lagrangian/<cloud>/<cloud>_<index>.vtk`, the index from `<time>/uniform/time`. Returns
/// the report to print.
pub fn command(case_dir: &Path) -> Result<String> {
    let case = Case::open(case_dir)?;
    // Everything is written into a staging folder first and moved into VTK/ only when every time
    // has converted, so an error leaves the case as it was.
    let final_dir = case_dir.join("VTK");
    let out_dir = case_dir.join(format!(".VTK.tmp-{}", std::process::id()));
    let r = convert_all(&case, case_dir, &out_dir);
    let moved = r.and_then(|report| {
        move_tree(&out_dir, &final_dir)?;
        Ok(report.replace(
            &out_dir.display().to_string(),
            &final_dir.display().to_string(),
        ))
    });
    let _ = fs::remove_dir_all(&out_dir);
    moved
}

/// Move every file under `from` to the same place under `to` (replacing files of the same name).
fn move_tree(from: &Path, to: &Path) -> Result<()> {
    fs::create_dir_all(to).map_err(|e| FoamError::io(to, e))?;
    for e in fs::read_dir(from).map_err(|e| FoamError::io(from, e))? {
        let e = e.map_err(|e| FoamError::io(from, e))?;
        let (src, dst) = (e.path(), to.join(e.file_name()));
        if src.is_dir() {
            move_tree(&src, &dst)?;
        } else {
            fs::rename(&src, &dst).map_err(|e| FoamError::io(&dst, e))?;
        }
    }
    Ok(())
}

fn convert_all(case: &Case, case_dir: &Path, out_dir: &Path) -> Result<String> {
    let mesh = PolyMesh::read(&case.poly_mesh_dir())?;
    let mut shapes = None;
    let case_name = fs::canonicalize(case_dir)
        .ok()
        .and_then(|p| p.file_name().map(|n| n.to_string_lossy().to_string()))
        .unwrap_or_else(|| "case".to_string());
    let mut report = format!(
        "Mesh: {} points, {} cells, {} patches\n",
        mesh.n_points(),
        mesh.n_cells(),
        mesh.patches.len()
    );
    let times = list_times(case_dir)?;
    if times.is_empty() {
        return Err(FoamError::file(case_dir, "no time directories to convert"));
    }
    for (ti, t) in times.iter().enumerate() {
        let tdir = case.time_dir(&t.name);
        let index = read_time_index(&tdir)?.unwrap_or(ti as i64);
        let mut files: Vec<PathBuf> = fs::read_dir(&tdir)
            .map_err(|e| FoamError::io(&tdir, e))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.is_file())
            .collect();
        files.sort();
        let mut fields = Vec::new();
        for p in files {
            let is_vol = peek_class(&p)
                .map(|c| FieldKind::from_vol_class(&c).is_some())
                .unwrap_or(false);
            if !is_vol {
                continue;
            }
            let f = VolField::read(&p)?;
            f.check_against(&mesh, &p)?;
            fields.push(f);
        }
        let refs: Vec<&VolField> = fields.iter().collect();
        let text = unstructured_grid(&mesh, &refs, &case_name, t.value)?;
        fs::create_dir_all(out_dir).map_err(|e| FoamError::io(out_dir, e))?;
        let path = out_dir.join(format!("{case_name}_{index}.vtk"));
        write_file_maybe_gz(&path, text.as_bytes(), false)?;
        let names: Vec<&str> = fields.iter().map(|f| f.name.as_str()).collect();
        let _ = writeln!(
            report,
            "Time {}: {} ({})",
            t.name,
            path.display(),
            if names.is_empty() {
                "no fields".to_string()
            } else {
                names.join(" ")
            }
        );
        let lag = tdir.join("lagrangian");
        if lag.is_dir() {
            let mut clouds: Vec<String> = fs::read_dir(&lag)
                .map_err(|e| FoamError::io(&lag, e))?
                .filter_map(|e| e.ok())
                .filter(|e| e.path().is_dir())
                .map(|e| e.file_name().to_string_lossy().to_string())
                .collect();
            clouds.sort();
            for name in clouds {
                let (geom, cells) = shapes.get_or_insert_with(|| {
                    (
                        crate::mesh::geometry::MeshGeometry::new(&mesh),
                        crate::foam::mesh_io::CellFaces::new(&mesh),
                    )
                });
                let cloud = Cloud::read(&tdir, &name, Some((&mesh, &geom.cell_centres)))?;
                check_parcels_in_cells(&cloud, &tdir, &mesh, cells, geom)?;
                let dir = out_dir.join("lagrangian").join(&name);
                fs::create_dir_all(&dir).map_err(|e| FoamError::io(&dir, e))?;
                let path = dir.join(format!("{name}_{index}.vtk"));
                write_file_maybe_gz(&path, cloud_poly_data(&cloud, t.value).as_bytes(), false)?;
                let _ = writeln!(
                    report,
                    "    cloud {name}: {} parcels -> {}",
                    cloud.len(),
                    path.display()
                );
            }
        }
    }
    Ok(report)
}

/// Every parcel must lie in the cell it records (OpenFOAM's foamToVTK only warns about a parcel
/// outside the mesh and silently moves one recorded in the wrong cell).
fn check_parcels_in_cells(
    cloud: &Cloud,
    tdir: &Path,
    mesh: &PolyMesh,
    cells: &crate::foam::mesh_io::CellFaces,
    geom: &crate::mesh::geometry::MeshGeometry,
) -> Result<()> {
    use crate::mesh::locate::{is_in_cell, Locator};
    let bad = cloud
        .positions
        .iter()
        .zip(&cloud.cells)
        .enumerate()
        .find(|(_, (x, &c))| !is_in_cell(mesh, cells, geom, c as usize, x));
    let Some((i, (x, &c))) = bad else {
        return Ok(());
    };
    let found = Locator::new(mesh, cells).locate(mesh, cells, geom, x);
    let where_ = match found {
        Some(t) => format!("it lies in cell {}", t.cell),
        None => "it lies outside the mesh".to_string(),
    };
    Err(FoamError::file(
        tdir.join("lagrangian").join(&cloud.name).join("positions"),
        format!(
            "parcel {i} (counting from 0) at ({} {} {}) is not inside the cell it records ({c}): \
             {where_}",
            x.x, x.y, x.z
        ),
    ))
}

fn read_time_index(tdir: &Path) -> Result<Option<i64>> {
    let p = tdir.join("uniform").join("time");
    if !p.is_file() && !p.with_extension("gz").is_file() {
        return Ok(None);
    }
    Dict::read(&p)?.lookup_opt::<i64>("index")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::foam::mesh_io::{Faces, Vec3};

    /// Two unit hexes side by side along x, as blockMesh numbers them.
    fn two_hexes() -> PolyMesh {
        let mut points = Vec::new();
        for z in [0.0, 1.0] {
            for y in [0.0, 1.0] {
                for x in [0.0, 1.0, 2.0] {
                    points.push(Vec3::new(x, y, z));
                }
            }
        }
        // point (i, j, k) = i + 3 j + 6 k
        let p = |i: u32, j: u32, k: u32| i + 3 * j + 6 * k;
        let mut faces = Faces::new();
        // internal face x = 1, normal +x (owner 0 -> neighbour 1)
        faces.push(&[p(1, 0, 0), p(1, 1, 0), p(1, 1, 1), p(1, 0, 1)]);
        let mut owner = vec![0];
        // boundary faces with outward normals
        for (c, face) in [
            (0, [p(0, 0, 0), p(0, 0, 1), p(0, 1, 1), p(0, 1, 0)]), // x = 0
            (1, [p(2, 0, 0), p(2, 1, 0), p(2, 1, 1), p(2, 0, 1)]), // x = 2
            (0, [p(0, 0, 0), p(1, 0, 0), p(1, 0, 1), p(0, 0, 1)]), // y = 0
            (1, [p(1, 0, 0), p(2, 0, 0), p(2, 0, 1), p(1, 0, 1)]),
            (0, [p(0, 1, 0), p(0, 1, 1), p(1, 1, 1), p(1, 1, 0)]), // y = 1
            (1, [p(1, 1, 0), p(1, 1, 1), p(2, 1, 1), p(2, 1, 0)]),
            (0, [p(0, 0, 0), p(0, 1, 0), p(1, 1, 0), p(1, 0, 0)]), // z = 0
            (1, [p(1, 0, 0), p(1, 1, 0), p(2, 1, 0), p(2, 0, 0)]),
            (0, [p(0, 0, 1), p(1, 0, 1), p(1, 1, 1), p(0, 1, 1)]), // z = 1
            (1, [p(1, 0, 1), p(2, 0, 1), p(2, 1, 1), p(1, 1, 1)]),
        ] {
            faces.push(&face);
            owner.push(c);
        }
        PolyMesh {
            points,
            faces,
            owner,
            neighbour: vec![1],
            ..Default::default()
        }
    }

    /// Signed volume of a VTK hexahedron from its point order (positive when VTK-valid).
    fn hex_volume(m: &PolyMesh, v: &[u32]) -> f64 {
        let p = |i: usize| m.points[v[i] as usize];
        // bottom face normal (right hand) must point to the top face
        let n = (p(1) - p(0)).cross(&(p(3) - p(0)));
        n.dot(&(p(4) - p(0)))
    }

    #[test]
    fn hexes_have_vtk_order() {
        let m = two_hexes();
        let cf = cell_faces(&m);
        for (c, faces) in cf.iter().enumerate() {
            let (t, v) = vtk_cell(&m, c, faces);
            assert_eq!(t, VTK_HEXAHEDRON);
            assert_eq!(v.len(), 8);
            assert!(hex_volume(&m, &v) > 0.0, "cell {c}: {v:?}");
            // Each top point is above its bottom point along an edge of length 1.
            for i in 0..4 {
                let d = m.points[v[i + 4] as usize] - m.points[v[i] as usize];
                assert!((d.norm() - 1.0).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn grid_text_has_cells_and_data() {
        let m = two_hexes();
        let t = VolField::scalar("T", [0.; 7], vec![300.0, 301.5]);
        let s = unstructured_grid(&m, &[&t], "box", 0.5).unwrap();
        assert!(
            s.starts_with("# vtk DataFile Version 2.0\nbox\nASCII\nDATASET UNSTRUCTURED_GRID\n")
        );
        assert!(s.contains("POINTS 12 double\n"));
        assert!(s.contains("CELLS 2 18\n"));
        assert!(s.contains("CELL_TYPES 2\n12\n12\n"));
        assert!(s.contains("CELL_DATA 2\nFIELD FieldData 1\nT 1 2 double\n300.0\n301.5\n"));
    }

    #[test]
    fn numbers_read_back_exactly() {
        for x in [0.1, 1.0 / 3.0, -2.5e-7, 300.0, 1e300, 123456789.0] {
            assert_eq!(num(x).parse::<f64>().unwrap(), x, "{}", num(x));
        }
    }

    #[test]
    fn other_shapes() {
        // A unit cube whose x = 1 face is split in two quads: 7 faces, a polyhedron.
        let pts = [
            [0., 0., 0.],
            [1., 0., 0.],
            [1., 1., 0.],
            [0., 1., 0.],
            [0., 0., 1.],
            [1., 0., 1.],
            [1., 1., 1.],
            [0., 1., 1.],
            [1., 0.5, 0.],
            [1., 0.5, 1.],
        ];
        let mut faces = Faces::new();
        for f in [
            [0u32, 4, 7, 3].as_slice(), // x = 0, outward
            &[1, 8, 9, 5],              // x = 1 lower half
            &[8, 2, 6, 9],              // x = 1 upper half
            &[0, 1, 5, 4],              // y = 0
            &[3, 7, 6, 2],              // y = 1
            &[0, 3, 2, 8, 1],           // z = 0 (pentagon: 8 lies on its edge)
            &[4, 5, 9, 6, 7],           // z = 1
        ] {
            faces.push(f);
        }
        let m = PolyMesh {
            points: pts.iter().map(|p| Vec3::new(p[0], p[1], p[2])).collect(),
            faces,
            owner: vec![0; 7],
            ..Default::default()
        };
        let cf = cell_faces(&m);
        let (t, stream) = vtk_cell(&m, 0, &cf[0]);
        assert_eq!(t, VTK_POLYHEDRON);
        assert_eq!(stream[0], 7);
        assert_eq!(stream.len(), 1 + 7 + 4 * 5 + 5 * 2);
        // Faces in the stream are the mesh faces, outward (as the owner's are).
        assert_eq!(&stream[1..6], &[4, 0, 4, 7, 3]);

        // A pyramid: square base z = 0 and apex above; its faces point out of the cell.
        let mut faces = Faces::new();
        for f in [
            [0u32, 3, 2, 1].as_slice(),
            &[0, 1, 4],
            &[1, 2, 4],
            &[2, 3, 4],
            &[3, 0, 4],
        ] {
            faces.push(f);
        }
        let m = PolyMesh {
            points: vec![
                Vec3::new(0., 0., 0.),
                Vec3::new(1., 0., 0.),
                Vec3::new(1., 1., 0.),
                Vec3::new(0., 1., 0.),
                Vec3::new(0.5, 0.5, 1.),
            ],
            faces,
            owner: vec![0; 5],
            ..Default::default()
        };
        let cf = cell_faces(&m);
        let (t, v) = vtk_cell(&m, 0, &cf[0]);
        assert_eq!(t, VTK_PYRAMID);
        let p = |i: usize| m.points[v[i] as usize];
        let n = (p(1) - p(0)).cross(&(p(3) - p(0)));
        assert!(
            n.dot(&(p(4) - p(0))) > 0.0,
            "base normal points to the apex: {v:?}"
        );
        assert_eq!(v[4], 4);
    }
}
