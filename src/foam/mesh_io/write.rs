//! Writing a polyMesh directory in OpenFOAM v1912's layout (ascii byte-identical to Debian's
//! `blockMesh`; binary as OpenFOAM writes it with `writeFormat binary`).

use super::{Patch, PolyMesh, Vec3, Zone};
use crate::foam::error::{FoamError, Result};
use crate::foam::format::{fmt_scalar, foam_header, FOOTER};
use rayon::prelude::*;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// `writeFormat` of OpenFOAM's controlDict.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Format {
    #[default]
    Ascii,
    Binary,
}

/// When to write `cellZones`, `faceZones` and `pointZones` files that hold no zone.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ZoneFiles {
    /// As Debian's `blockMesh` does: a zone file is written when it has zones, and all three
    /// (empty `0()` ones included) when the mesh has a `cyclic` patch (blockMesh re-orders such
    /// meshes through polyTopoChange, which writes the zone files).
    #[default]
    LikeBlockMesh,
    /// Write all three files, empty or not.
    Always,
    /// Write a zone file only when it holds zones.
    WhenNotEmpty,
}

/// How to write a mesh (OpenFOAM's controlDict `writeFormat`, `writePrecision`,
/// `writeCompression`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct WriteOptions {
    pub format: Format,
    /// Significant digits of ascii point coordinates. Debian's `blockMesh` writes points with
    /// `max(10, writePrecision)` digits (it raises the stream precision to 10 for the points), so
    /// the default is 10; see [`WriteOptions::block_mesh`].
    pub precision: usize,
    /// gzip the files (`points.gz` ...); `boundary` is never compressed, as in OpenFOAM.
    pub compress: bool,
    /// The `location` written in the headers.
    pub location: String,
    pub zone_files: ZoneFiles,
}

impl Default for WriteOptions {
    fn default() -> Self {
        WriteOptions {
            format: Format::Ascii,
            precision: 10,
            compress: false,
            location: "constant/polyMesh".to_string(),
            zone_files: ZoneFiles::LikeBlockMesh,
        }
    }
}

impl WriteOptions {
    /// The options Debian's `blockMesh` writes with, from the case's controlDict settings
    /// (`writeFormat`, `writePrecision`, `writeCompression`).
    pub fn block_mesh(format: Format, write_precision: usize, compress: bool) -> Self {
        WriteOptions {
            format,
            precision: write_precision.max(10),
            compress,
            ..Self::default()
        }
    }
    pub fn ascii() -> Self {
        Self::default()
    }
    pub fn binary() -> Self {
        WriteOptions {
            format: Format::Binary,
            ..Self::default()
        }
    }
}

/// OpenFOAM's `UList::writeList` short-list length for `operator<<`.
const SHORT_LIST_LEN: usize = 10;

fn push_label(out: &mut Vec<u8>, v: u32) {
    let mut buf = [0u8; 10];
    let mut i = buf.len();
    let mut x = v;
    loop {
        i -= 1;
        buf[i] = b'0' + (x % 10) as u8;
        x /= 10;
        if x == 0 {
            break;
        }
    }
    out.extend_from_slice(&buf[i..]);
}

/// Append `x` formatted as [`fmt_scalar`] formats it (`%.{precision}g`), without allocating.
///
/// Fast path: when the shortest representation that reads back as `x` (Rust's `{:e}`) has at most
/// `precision` digits and `precision <= 15`, it is also the `precision`-digit rounding of `x` (the
/// decimal grid at 15 digits is coarser than the double spacing), so `%g` prints those digits.
/// Otherwise [`fmt_scalar`] does the rounding.
pub(crate) fn push_scalar(out: &mut Vec<u8>, x: f64, precision: usize) {
    use std::io::Write as _;
    let p = precision.max(1);
    // Subnormals have a coarser relative spacing: leave them to fmt_scalar.
    if p > 15 || !x.is_normal() {
        out.extend_from_slice(fmt_scalar(x, p).as_bytes());
        return;
    }
    let mut buf = [0u8; 40];
    let len = {
        let mut cur = std::io::Cursor::new(&mut buf[..]);
        if write!(cur, "{x:e}").is_err() {
            out.extend_from_slice(fmt_scalar(x, p).as_bytes());
            return;
        }
        cur.position() as usize
    };
    let s = &buf[..len];
    let (neg, s) = match s.first() {
        Some(b'-') => (true, &s[1..]),
        _ => (false, s),
    };
    let epos = s.iter().position(|&c| c == b'e').unwrap_or(s.len());
    let (mant, exp) = (&s[..epos], &s[(epos + 1).min(s.len())..]);
    let mut digits = [0u8; 20];
    let mut nd = 0;
    for &c in mant {
        if c.is_ascii_digit() {
            if nd == digits.len() {
                out.extend_from_slice(fmt_scalar(x, p).as_bytes());
                return;
            }
            digits[nd] = c;
            nd += 1;
        }
    }
    let exp: i32 = match std::str::from_utf8(exp).ok().and_then(|e| e.parse().ok()) {
        Some(e) => e,
        None => {
            out.extend_from_slice(fmt_scalar(x, p).as_bytes());
            return;
        }
    };
    if nd > p {
        out.extend_from_slice(fmt_scalar(x, p).as_bytes());
        return;
    }
    let digits = &digits[..nd];
    if neg {
        out.push(b'-');
    }
    if exp < -4 || exp >= p as i32 {
        out.push(digits[0]);
        if nd > 1 {
            out.push(b'.');
            out.extend_from_slice(&digits[1..]);
        }
        out.push(b'e');
        out.push(if exp < 0 { b'-' } else { b'+' });
        let a = exp.unsigned_abs();
        if a < 10 {
            out.push(b'0');
        }
        push_label(out, a);
    } else if exp >= 0 {
        let int_len = exp as usize + 1;
        if nd <= int_len {
            out.extend_from_slice(digits);
            out.extend(std::iter::repeat_n(b'0', int_len - nd));
        } else {
            out.extend_from_slice(&digits[..int_len]);
            out.push(b'.');
            out.extend_from_slice(&digits[int_len..]);
        }
    } else {
        out.extend_from_slice(b"0.");
        out.extend(std::iter::repeat_n(b'0', (-exp - 1) as usize));
        out.extend_from_slice(digits);
    }
}

fn push_vector(out: &mut Vec<u8>, v: &Vec3, precision: usize) {
    out.push(b'(');
    push_scalar(out, v.x, precision);
    out.push(b' ');
    push_scalar(out, v.y, precision);
    out.push(b' ');
    push_scalar(out, v.z, precision);
    out.push(b')');
}

/// Ascii `UList<T>::writeList(os, 10)` for a contiguous element type (labels, scalars, vectors):
/// `N{x}` when all N > 1 entries are equal, `N(a b c)` up to 10 entries, else one per line.
/// `item` appends the text of element `i`; `equal(i, j)` compares two elements.
fn ascii_contiguous_list(
    out: &mut Vec<u8>,
    len: usize,
    equal: impl Fn(usize, usize) -> bool,
    item: impl Fn(&mut Vec<u8>, usize) + Sync,
) {
    if len > 1 && (1..len).all(|i| equal(0, i)) {
        push_label(out, len as u32);
        out.push(b'{');
        item(out, 0);
        out.push(b'}');
    } else if len <= SHORT_LIST_LEN {
        push_label(out, len as u32);
        out.push(b'(');
        for i in 0..len {
            if i > 0 {
                out.push(b' ');
            }
            item(out, i);
        }
        out.push(b')');
    } else {
        long_list(out, len, 8, item);
    }
}

/// The long-list layout `\nN\n(\n` one element per line `)\n`. The lines are formatted in
/// parallel chunks and concatenated in order, so the output does not depend on the thread count;
/// `bytes_per_item` only sizes the chunk buffers.
fn long_list(
    out: &mut Vec<u8>,
    len: usize,
    bytes_per_item: usize,
    item: impl Fn(&mut Vec<u8>, usize) + Sync,
) {
    out.push(b'\n');
    push_label(out, len as u32);
    out.extend_from_slice(b"\n(\n");
    const CHUNK: usize = 1 << 14;
    let chunks: Vec<Vec<u8>> = (0..len.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            let mut buf = Vec::with_capacity(CHUNK * bytes_per_item);
            for i in c * CHUNK..((c + 1) * CHUNK).min(len) {
                item(&mut buf, i);
                buf.push(b'\n');
            }
            buf
        })
        .collect();
    for c in chunks {
        out.extend_from_slice(&c);
    }
    out.extend_from_slice(b")\n");
}

/// Binary `UList<T>::writeList`: `\nN\n(` raw bytes `)`, or `\n0\n` for an empty list.
fn binary_list(out: &mut Vec<u8>, len: usize, bytes: impl FnOnce(&mut Vec<u8>)) {
    out.push(b'\n');
    push_label(out, len as u32);
    out.push(b'\n');
    if len > 0 {
        out.push(b'(');
        bytes(out);
        out.push(b')');
    }
}

fn labels_ascii(out: &mut Vec<u8>, l: &[u32]) {
    ascii_contiguous_list(
        out,
        l.len(),
        |i, j| l[i] == l[j],
        |o, i| push_label(o, l[i]),
    );
}

fn labels_binary(out: &mut Vec<u8>, l: &[u32]) {
    binary_list(out, l.len(), |o| {
        o.reserve(4 * l.len());
        for &x in l {
            o.extend_from_slice(&(x as i32).to_le_bytes());
        }
    });
}

fn vectors_ascii(out: &mut Vec<u8>, v: &[Vec3], precision: usize) {
    ascii_contiguous_list(
        out,
        v.len(),
        |i, j| v[i] == v[j],
        |o, i| push_vector(o, &v[i], precision),
    );
}

fn vectors_binary(out: &mut Vec<u8>, v: &[Vec3]) {
    binary_list(out, v.len(), |o| {
        o.reserve(24 * v.len());
        for p in v {
            for x in [p.x, p.y, p.z] {
                o.extend_from_slice(&x.to_le_bytes());
            }
        }
    });
}

/// One face as `face::operator<<` writes it (a contiguous label list).
fn face_ascii(out: &mut Vec<u8>, f: &[u32]) {
    labels_ascii(out, f);
}

fn faces_ascii(out: &mut Vec<u8>, mesh: &PolyMesh) {
    let faces = &mesh.faces;
    let n = faces.len();
    // faceList: a list of non-contiguous elements: one line only when it has at most one face.
    if n <= 1 {
        push_label(out, n as u32);
        out.push(b'(');
        if n == 1 {
            face_ascii(out, faces.get(0));
        }
        out.push(b')');
        return;
    }
    long_list(out, n, 20, |buf, i| face_ascii(buf, faces.get(i)));
}

/// Binary faceCompactList: the offsets list then the labels list.
fn faces_binary(out: &mut Vec<u8>, mesh: &PolyMesh) {
    labels_binary(out, &mesh.faces.offsets);
    labels_binary(out, &mesh.faces.labels);
}

/// `Ostream::writeKeyword` at the given indentation: the keyword padded to column 16 (at least one
/// space).
fn push_keyword(out: &mut String, indent: usize, key: &str) {
    out.push_str(&" ".repeat(indent));
    out.push_str(key);
    let pad = 16usize.saturating_sub(key.len()).max(1);
    out.push_str(&" ".repeat(pad));
}

fn push_entry(out: &mut String, indent: usize, key: &str, value: &str) {
    if value.starts_with('{') {
        // A sub-dictionary: keyword on its own line, then the braces at the same indentation.
        out.push_str(&" ".repeat(indent));
        out.push_str(key);
        out.push('\n');
        for line in value.lines() {
            out.push_str(&" ".repeat(indent));
            out.push_str(line);
            out.push('\n');
        }
        return;
    }
    push_keyword(out, indent, key);
    out.push_str(value);
    out.push_str(";\n");
}

/// A word list as OpenFOAM writes it in a dictionary: `N(a b c)` up to 10 words.
pub(crate) fn word_list(words: &[String]) -> String {
    if words.len() <= SHORT_LIST_LEN {
        format!("{}({})", words.len(), words.join(" "))
    } else {
        let mut s = format!("\n{}\n(\n", words.len());
        for w in words {
            s.push_str(w);
            s.push('\n');
        }
        s.push(')');
        s
    }
}

/// The keywords OpenFOAM's coupled patches write before `neighbourPatch`.
const BEFORE_NEIGHBOUR_PATCH: [&str; 2] = ["matchTolerance", "transform"];

fn patch_text(out: &mut String, p: &Patch) {
    out.push_str(&format!("    {}\n    {{\n", p.name));
    push_entry(out, 8, "type", &p.patch_type);
    if let Some(pt) = &p.physical_type {
        push_entry(out, 8, "physicalType", pt);
    }
    if !p.in_groups.is_empty() {
        push_entry(out, 8, "inGroups", &word_list(&p.in_groups));
    }
    push_entry(out, 8, "nFaces", &p.n_faces.to_string());
    push_entry(out, 8, "startFace", &p.start_face.to_string());
    // coupledPolyPatch::write (matchTolerance, transform), then cyclicPolyPatch's neighbourPatch,
    // then everything else in the order it was read.
    for (k, v) in p
        .extra
        .iter()
        .filter(|(k, _)| BEFORE_NEIGHBOUR_PATCH.contains(&k.as_str()))
    {
        push_entry(out, 8, k, v);
    }
    if let Some(n) = &p.neighbour_patch {
        push_entry(out, 8, "neighbourPatch", n);
    }
    for (k, v) in p
        .extra
        .iter()
        .filter(|(k, _)| !BEFORE_NEIGHBOUR_PATCH.contains(&k.as_str()))
    {
        push_entry(out, 8, k, v);
    }
    out.push_str("    }\n");
}

fn boundary_body(mesh: &PolyMesh) -> String {
    let mut s = format!("{}\n(\n", mesh.patches.len());
    for p in &mesh.patches {
        patch_text(&mut s, p);
    }
    s.push(')');
    s
}

#[derive(Clone, Copy)]
enum ZoneKind {
    Cell,
    Face,
    Point,
}

impl ZoneKind {
    fn object(self) -> &'static str {
        match self {
            ZoneKind::Cell => "cellZones",
            ZoneKind::Face => "faceZones",
            ZoneKind::Point => "pointZones",
        }
    }
    fn zone_type(self) -> &'static str {
        match self {
            ZoneKind::Cell => "cellZone",
            ZoneKind::Face => "faceZone",
            ZoneKind::Point => "pointZone",
        }
    }
    fn labels_name(self) -> &'static str {
        match self {
            ZoneKind::Cell => "cellLabels",
            ZoneKind::Face => "faceLabels",
            ZoneKind::Point => "pointLabels",
        }
    }
}

/// `ZoneMesh::writeData`: `N(` then each zone's `writeDict`, then `)`.
fn zones_body(out: &mut Vec<u8>, zones: &[Zone], kind: ZoneKind, binary: bool) {
    push_label(out, zones.len() as u32);
    if zones.is_empty() {
        out.extend_from_slice(b"()");
        return;
    }
    out.extend_from_slice(b"\n(");
    for z in zones {
        out.extend_from_slice(
            format!("\n{}\n{{\n    type {};\n", z.name, kind.zone_type()).as_bytes(),
        );
        let mut kw = String::new();
        push_keyword(&mut kw, 0, kind.labels_name());
        out.extend_from_slice(kw.as_bytes());
        out.extend_from_slice(b"List<label> ");
        if binary {
            labels_binary(out, &z.labels);
        } else {
            labels_ascii(out, &z.labels);
        }
        out.extend_from_slice(b";\n");
        if let ZoneKind::Face = kind {
            let flips: Vec<bool> = z
                .flip_map
                .clone()
                .unwrap_or_else(|| vec![false; z.labels.len()]);
            let mut kw = String::new();
            push_keyword(&mut kw, 0, "flipMap");
            out.extend_from_slice(kw.as_bytes());
            out.extend_from_slice(b"List<bool> ");
            if binary {
                binary_list(out, flips.len(), |o| {
                    o.extend(flips.iter().map(|&b| b as u8))
                });
            } else {
                ascii_contiguous_list(
                    out,
                    flips.len(),
                    |i, j| flips[i] == flips[j],
                    |o, i| o.push(if flips[i] { b'1' } else { b'0' }),
                );
            }
            out.extend_from_slice(b";\n");
        }
        out.extend_from_slice(b"}\n");
    }
    out.push(b')');
}

/// The `note` OpenFOAM writes in the owner and neighbour headers.
fn mesh_note(mesh: &PolyMesh) -> String {
    format!(
        "nPoints:{}  nCells:{}  nFaces:{}  nInternalFaces:{}",
        mesh.n_points(),
        mesh.n_cells(),
        mesh.n_faces(),
        mesh.n_internal_faces()
    )
}

/// A file to write: name (without `.gz`), contents, and whether it may be compressed.
struct OutFile {
    name: &'static str,
    bytes: Vec<u8>,
    compressible: bool,
}

impl PolyMesh {
    /// The contents of every file of the mesh, as OpenFOAM would write them (uncompressed).
    fn render(&self, opts: &WriteOptions) -> Vec<OutFile> {
        let binary = opts.format == Format::Binary;
        let loc = opts.location.as_str();
        let p = opts.precision;
        let note = mesh_note(self);
        let finish = |mut b: Vec<u8>| {
            b.extend_from_slice(FOOTER.as_bytes());
            b
        };

        let mut files = Vec::new();

        let mut b = foam_header("vectorField", Some(loc), "points", binary, None).into_bytes();
        if binary {
            vectors_binary(&mut b, &self.points);
        } else {
            vectors_ascii(&mut b, &self.points, p);
        }
        files.push(OutFile {
            name: "points",
            bytes: finish(b),
            compressible: true,
        });

        let class = if binary {
            "faceCompactList"
        } else {
            "faceList"
        };
        let mut b = foam_header(class, Some(loc), "faces", binary, None).into_bytes();
        if binary {
            faces_binary(&mut b, self);
        } else {
            faces_ascii(&mut b, self);
        }
        files.push(OutFile {
            name: "faces",
            bytes: finish(b),
            compressible: true,
        });

        for (name, list) in [("owner", &self.owner), ("neighbour", &self.neighbour)] {
            let mut b = foam_header("labelList", Some(loc), name, binary, Some(&note)).into_bytes();
            if binary {
                labels_binary(&mut b, list);
            } else {
                labels_ascii(&mut b, list);
            }
            files.push(OutFile {
                name,
                bytes: finish(b),
                compressible: true,
            });
        }

        let mut b =
            foam_header("polyBoundaryMesh", Some(loc), "boundary", binary, None).into_bytes();
        b.extend_from_slice(boundary_body(self).as_bytes());
        files.push(OutFile {
            name: "boundary",
            bytes: finish(b),
            compressible: false,
        });

        let all_zone_files = match opts.zone_files {
            ZoneFiles::Always => true,
            ZoneFiles::WhenNotEmpty => false,
            ZoneFiles::LikeBlockMesh => self.patches.iter().any(|p| p.patch_type == "cyclic"),
        };
        for (zones, kind) in [
            (&self.cell_zones, ZoneKind::Cell),
            (&self.face_zones, ZoneKind::Face),
            (&self.point_zones, ZoneKind::Point),
        ] {
            if zones.is_empty() && !all_zone_files {
                continue;
            }
            let mut b =
                foam_header("regIOobject", Some(loc), kind.object(), binary, None).into_bytes();
            zones_body(&mut b, zones, kind, binary);
            files.push(OutFile {
                name: kind.object(),
                bytes: finish(b),
                compressible: true,
            });
        }
        files
    }

    /// The text of one file as it would be written in ascii (for tests and `foamDictionary`-like
    /// use); `name` is `points`, `faces`, `owner`, `neighbour`, `boundary` or a zones file.
    pub fn ascii_file(&self, name: &str, opts: &WriteOptions) -> Option<String> {
        let opts = WriteOptions {
            format: Format::Ascii,
            ..opts.clone()
        };
        self.render(&opts)
            .into_iter()
            .find(|f| f.name == name)
            .map(|f| String::from_utf8_lossy(&f.bytes).into_owned())
    }

    /// Write the mesh into `poly_mesh_dir` (e.g. `case/constant/polyMesh`), atomically: the files
    /// are written into a temporary directory beside it, which then replaces the old directory.
    /// The mesh is checked first ([`PolyMesh::validate`]), so an inconsistent mesh is never written.
    pub fn write(&self, poly_mesh_dir: &Path, opts: &WriteOptions) -> Result<()> {
        self.validate()
            .map_err(|m| FoamError::file(poly_mesh_dir, format!("refusing to write: {m}")))?;
        let files = self.render(opts);
        let parent = match poly_mesh_dir.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let name = poly_mesh_dir
            .file_name()
            .ok_or_else(|| FoamError::file(poly_mesh_dir, "not a directory name"))?
            .to_string_lossy()
            .into_owned();
        fs::create_dir_all(&parent).map_err(|e| FoamError::io(&parent, e))?;
        static COUNTER: AtomicU64 = AtomicU64::new(0);
        let tag = format!(
            "{}-{}",
            std::process::id(),
            COUNTER.fetch_add(1, Ordering::Relaxed)
        );
        let tmp = parent.join(format!(".{name}.tmp-{tag}"));
        let result = write_files(&tmp, &files, opts.compress).and_then(|()| {
            replace_dir(
                &tmp,
                poly_mesh_dir,
                &parent.join(format!(".{name}.old-{tag}")),
            )
        });
        if result.is_err() {
            let _ = fs::remove_dir_all(&tmp);
        }
        result
    }
}

fn write_files(dir: &Path, files: &[OutFile], compress: bool) -> Result<()> {
    if dir.exists() {
        fs::remove_dir_all(dir).map_err(|e| FoamError::io(dir, e))?;
    }
    fs::create_dir(dir).map_err(|e| FoamError::io(dir, e))?;
    files.par_iter().try_for_each(|f| {
        let gz = compress && f.compressible;
        let path = dir.join(if gz {
            format!("{}.gz", f.name)
        } else {
            f.name.to_string()
        });
        let io = |e| FoamError::io(&path, e);
        let file = fs::File::create(&path).map_err(io)?;
        if gz {
            let mut enc = flate2::write::GzEncoder::new(
                std::io::BufWriter::new(file),
                flate2::Compression::default(),
            );
            enc.write_all(&f.bytes).map_err(io)?;
            let w = enc.finish().map_err(io)?;
            let file = w.into_inner().map_err(|e| io(e.into_error()))?;
            file.sync_all().map_err(io)?;
        } else {
            let mut file = file;
            file.write_all(&f.bytes).map_err(io)?;
            file.sync_all().map_err(io)?;
        }
        Ok(())
    })
}

/// Move `new` into place at `target`; an existing `target` is moved aside first and removed once
/// `new` is in place (and moved back if that fails).
fn replace_dir(new: &Path, target: &Path, aside: &Path) -> Result<()> {
    if target.exists() {
        fs::rename(target, aside).map_err(|e| FoamError::io(target, e))?;
        if let Err(e) = fs::rename(new, target) {
            let _ = fs::rename(aside, target);
            return Err(FoamError::io(target, e));
        }
        fs::remove_dir_all(aside).map_err(|e| FoamError::io(aside, e))?;
    } else {
        fs::rename(new, target).map_err(|e| FoamError::io(target, e))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::push_scalar;
    use crate::foam::format::fmt_scalar;
    use rand::{Rng, SeedableRng};

    #[test]
    fn push_scalar_matches_fmt_scalar() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
        let mut specials = vec![
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            0.5,
            1e-5,
            1e-4,
            9.9999e-5,
            123456.0,
            1234567.0,
            999999.5,
            0.005,
            0.3333333333333333,
            2.0 / 3.0,
            1e100,
            -2.5e-7,
            1e21,
            1e-300,
            5e-324,
            f64::MAX,
            f64::MIN_POSITIVE,
            100.0,
            1e15,
            1e16,
            0.01,
            0.08529854567,
        ];
        for _ in 0..200_000 {
            let kind = rng.gen_range(0..4);
            let x = match kind {
                0 => f64::from_bits(rng.gen::<u64>()),
                1 => rng.gen_range(-1.0..1.0) * 10f64.powi(rng.gen_range(-12..12)),
                // Few digits: the fast path.
                2 => (rng.gen_range(-100000..100000) as f64) * 10f64.powi(rng.gen_range(-9..4)),
                _ => (rng.gen_range(0..1000) as f64) / 8.0,
            };
            if x.is_finite() {
                specials.push(x);
            }
        }
        for x in specials {
            for p in [1, 2, 3, 6, 8, 10, 12, 15, 16, 17] {
                let mut out = Vec::new();
                push_scalar(&mut out, x, p);
                assert_eq!(
                    String::from_utf8(out).unwrap(),
                    fmt_scalar(x, p),
                    "{x:e} at precision {p}"
                );
            }
        }
    }
}
