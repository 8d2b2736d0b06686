//! `volScalarField`, `volVectorField`, `volSymmTensorField`, `volTensorField`: reading and writing
//! in OpenFOAM v1912's layout, ascii and binary, `.gz`.
//!
//! The writer produces the bytes OpenFOAM's `GeometricField::writeData` produces for the same data
//! and the same `writeFormat`/`writePrecision`: `dimensions`, two blank lines, `internalField`
//! (`uniform X` when all values are equal, as `Field::writeEntry` decides; otherwise `nonuniform
//! List<T>` with the list inline when it has at most 10 elements, one element a line otherwise,
//! raw little-endian doubles between `(` `)` in binary), `boundaryField` with one sub-dictionary
//! per patch whose entries are kept in order.

use super::case::{keyword_line, TimeWriter, WriteOptions};
use super::dict::{Dict, EntryKind, Value, ValueKind};
use super::error::{FoamError, Loc, Result};
use super::format::{fmt_scalar, foam_header, FOOTER};
use super::mesh_io::PolyMesh;

use std::path::{Path, PathBuf};

/// The element type of a field.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FieldKind {
    Scalar,
    Vector,
    SymmTensor,
    Tensor,
}

impl FieldKind {
    /// Number of components of one element.
    pub fn n_comp(self) -> usize {
        match self {
            FieldKind::Scalar => 1,
            FieldKind::Vector => 3,
            FieldKind::SymmTensor => 6,
            FieldKind::Tensor => 9,
        }
    }
    /// OpenFOAM's `pTraits<T>::typeName`.
    pub fn type_name(self) -> &'static str {
        match self {
            FieldKind::Scalar => "scalar",
            FieldKind::Vector => "vector",
            FieldKind::SymmTensor => "symmTensor",
            FieldKind::Tensor => "tensor",
        }
    }
    /// The class of the volume field (`volVectorField`).
    pub fn vol_class(self) -> &'static str {
        match self {
            FieldKind::Scalar => "volScalarField",
            FieldKind::Vector => "volVectorField",
            FieldKind::SymmTensor => "volSymmTensorField",
            FieldKind::Tensor => "volTensorField",
        }
    }
    /// The class of a plain field (`vectorField`), as cloud fields are written.
    pub fn field_class(self) -> &'static str {
        match self {
            FieldKind::Scalar => "scalarField",
            FieldKind::Vector => "vectorField",
            FieldKind::SymmTensor => "symmTensorField",
            FieldKind::Tensor => "tensorField",
        }
    }
    pub fn from_vol_class(class: &str) -> Option<FieldKind> {
        Self::all().into_iter().find(|k| k.vol_class() == class)
    }
    pub fn from_type_name(t: &str) -> Option<FieldKind> {
        Self::all().into_iter().find(|k| k.type_name() == t)
    }
    pub fn from_n_comp(n: usize) -> Option<FieldKind> {
        Self::all().into_iter().find(|k| k.n_comp() == n)
    }
    fn all() -> [FieldKind; 4] {
        [
            FieldKind::Scalar,
            FieldKind::Vector,
            FieldKind::SymmTensor,
            FieldKind::Tensor,
        ]
    }
}

/// Values of a field, components flattened (`[x0 y0 z0 x1 y1 z1 ...]` for vectors).
#[derive(Clone, Debug, PartialEq)]
pub enum FieldValues {
    /// One element for every cell or face.
    Uniform(Vec<f64>),
    /// `n * n_comp` numbers.
    Nonuniform(Vec<f64>),
}

/// A typed field value: `uniform X` or `nonuniform List<T> ...`.
#[derive(Clone, Debug, PartialEq)]
pub struct FieldData {
    pub kind: FieldKind,
    pub values: FieldValues,
}

impl FieldData {
    pub fn uniform_scalar(x: f64) -> Self {
        FieldData {
            kind: FieldKind::Scalar,
            values: FieldValues::Uniform(vec![x]),
        }
    }
    pub fn uniform_vector(v: [f64; 3]) -> Self {
        FieldData {
            kind: FieldKind::Vector,
            values: FieldValues::Uniform(v.to_vec()),
        }
    }
    pub fn scalars(v: Vec<f64>) -> Self {
        FieldData {
            kind: FieldKind::Scalar,
            values: FieldValues::Nonuniform(v),
        }
    }
    pub fn vectors(v: &[[f64; 3]]) -> Self {
        FieldData {
            kind: FieldKind::Vector,
            values: FieldValues::Nonuniform(v.iter().flatten().copied().collect()),
        }
    }
    /// Number of elements of a nonuniform field (None for uniform).
    pub fn n_elements(&self) -> Option<usize> {
        match &self.values {
            FieldValues::Uniform(_) => None,
            FieldValues::Nonuniform(v) => Some(v.len() / self.kind.n_comp()),
        }
    }
    /// Element `i` (any `i` for a uniform field).
    pub fn element(&self, i: usize) -> &[f64] {
        let n = self.kind.n_comp();
        match &self.values {
            FieldValues::Uniform(v) => v,
            FieldValues::Nonuniform(v) => &v[i * n..(i + 1) * n],
        }
    }
    /// All `n` elements, flattened (a uniform value repeated).
    pub fn expand(&self, n: usize) -> Vec<f64> {
        match &self.values {
            FieldValues::Uniform(v) => v.repeat(n),
            FieldValues::Nonuniform(v) => v.clone(),
        }
    }
}

/// An entry of a patch's dictionary in `boundaryField`.
#[derive(Clone, Debug, PartialEq)]
pub enum PatchEntry {
    /// `uniform X` / `nonuniform List<T> ...` (`value`, `refValue`, `gradient`, `inletValue` ...).
    Field(FieldData),
    /// Anything else, as the text to write between the keyword and the `;`.
    Text(String),
    /// A sub-dictionary.
    Dict(Vec<(String, PatchEntry)>),
}

/// One patch of `boundaryField`: its name (or pattern/group) and its entries in order, `type`
/// first.
#[derive(Clone, Debug, PartialEq)]
pub struct PatchField {
    pub name: String,
    pub entries: Vec<(String, PatchEntry)>,
}

impl PatchField {
    /// A patch field of `patch_type` with no other entries (`empty`, `zeroGradient`, `cyclic`).
    pub fn new(name: &str, patch_type: &str) -> Self {
        PatchField {
            name: name.to_string(),
            entries: vec![("type".into(), PatchEntry::Text(patch_type.to_string()))],
        }
    }
    /// A patch field with a `value` entry (`calculated`, `fixedValue`).
    pub fn with_value(name: &str, patch_type: &str, value: FieldData) -> Self {
        let mut p = Self::new(name, patch_type);
        p.entries.push(("value".into(), PatchEntry::Field(value)));
        p
    }
    /// Add or replace an entry (replaced in place, added at the end).
    pub fn set(&mut self, key: &str, e: PatchEntry) {
        if let Some(slot) = self.entries.iter_mut().find(|(k, _)| k == key) {
            slot.1 = e;
        } else {
            self.entries.push((key.to_string(), e));
        }
    }
    pub fn get(&self, key: &str) -> Option<&PatchEntry> {
        self.entries.iter().find(|(k, _)| k == key).map(|(_, e)| e)
    }
    pub fn patch_type(&self) -> Option<&str> {
        match self.get("type") {
            Some(PatchEntry::Text(t)) => Some(t.as_str()),
            _ => None,
        }
    }
    pub fn value(&self) -> Option<&FieldData> {
        match self.get("value") {
            Some(PatchEntry::Field(f)) => Some(f),
            _ => None,
        }
    }
}

/// A volume field (`vol*Field`).
#[derive(Clone, Debug, PartialEq)]
pub struct VolField {
    /// The object name (file name).
    pub name: String,
    pub kind: FieldKind,
    /// Exponents of kg m s K mol A cd.
    pub dimensions: [f64; 7],
    /// `internalField`; its kind is `kind`.
    pub internal: FieldValues,
    pub boundary: Vec<PatchField>,
}

impl VolField {
    /// A scalar field with per-cell values.
    pub fn scalar(name: &str, dimensions: [f64; 7], cells: Vec<f64>) -> Self {
        VolField {
            name: name.into(),
            kind: FieldKind::Scalar,
            dimensions,
            internal: FieldValues::Nonuniform(cells),
            boundary: Vec::new(),
        }
    }
    /// A vector field with per-cell values.
    pub fn vector(name: &str, dimensions: [f64; 7], cells: &[[f64; 3]]) -> Self {
        VolField {
            name: name.into(),
            kind: FieldKind::Vector,
            dimensions,
            internal: FieldValues::Nonuniform(cells.iter().flatten().copied().collect()),
            boundary: Vec::new(),
        }
    }

    pub fn internal_data(&self) -> FieldData {
        FieldData {
            kind: self.kind,
            values: self.internal.clone(),
        }
    }

    /// The patch field for mesh patch `patch` (in groups `groups`), as OpenFOAM picks it: the
    /// exact name first, then a group name, then the last matching pattern (`".*"`,
    /// `"(inlet|outlet)"`, `"wall.*"`).
    pub fn patch_for(&self, patch: &str, groups: &[String]) -> Option<&PatchField> {
        if let Some(p) = self.boundary.iter().find(|p| p.name == patch) {
            return Some(p);
        }
        for g in groups {
            if let Some(p) = self.boundary.iter().find(|p| &p.name == g) {
                return Some(p);
            }
        }
        self.boundary
            .iter()
            .rev()
            .find(|p| is_pattern(&p.name) && pattern_matches(&p.name, patch))
    }

    /// Check the field against the mesh it belongs to, as OpenFOAM does when it reads a field:
    /// one value per cell, a patch field for every patch (by name, group or pattern), one value
    /// per face for nonuniform patch values. `path` names the file in the error.
    pub fn check_against(&self, mesh: &PolyMesh, path: &Path) -> Result<()> {
        let n_cells = mesh.n_cells();
        if let FieldValues::Nonuniform(v) = &self.internal {
            let n = v.len() / self.kind.n_comp();
            if n != n_cells || v.len() % self.kind.n_comp() != 0 {
                return Err(FoamError::file(
                    path,
                    format!("internalField has {n} values; the mesh has {n_cells} cells"),
                ));
            }
        }
        for patch in &mesh.patches {
            let pf = self
                .patch_for(&patch.name, &patch.in_groups)
                .ok_or_else(|| {
                    FoamError::file(
                        path,
                        format!(
                            "boundaryField has no entry for patch '{}' (type {}); patches of the \
                         mesh: {}",
                            patch.name,
                            patch.patch_type,
                            mesh.patches
                                .iter()
                                .map(|p| p.name.as_str())
                                .collect::<Vec<_>>()
                                .join(", ")
                        ),
                    )
                })?;
            for (key, e) in &pf.entries {
                if let PatchEntry::Field(f) = e {
                    if let Some(n) = f.n_elements() {
                        let empty_ok = n == 0 && patch.patch_type == "empty";
                        if n != patch.n_faces && !empty_ok {
                            return Err(FoamError::file(
                                path,
                                format!(
                                    "boundaryField/{}/{key} has {n} values; patch '{}' has {} \
                                     faces",
                                    pf.name, patch.name, patch.n_faces
                                ),
                            ));
                        }
                    }
                }
            }
        }
        Ok(())
    }

    /// The file's bytes as OpenFOAM writes them; `time_name` is the header's `location`.
    pub fn to_bytes(&self, time_name: &str, opts: &WriteOptions) -> Vec<u8> {
        let mut out = foam_header(
            self.kind.vol_class(),
            Some(time_name),
            &self.name,
            opts.binary(),
            None,
        )
        .into_bytes();
        let p = opts.precision;
        out.extend_from_slice(
            keyword_line("dimensions", &fmt_dimensions(&self.dimensions, p), 0).as_bytes(),
        );
        out.extend_from_slice(b"\n\n");
        write_field_entry(&mut out, "internalField", &self.internal_data(), 0, opts);
        out.extend_from_slice(b"\nboundaryField\n{\n");
        for patch in &self.boundary {
            write_dict_body(&mut out, &patch.name, &patch.entries, 1, opts);
        }
        out.extend_from_slice(b"}\n");
        out.extend_from_slice(FOOTER.as_bytes());
        out
    }

    /// Write `<time>/<name>` (`.gz` when `opts.compress`) into a time directory being written.
    pub fn write(&self, w: &TimeWriter, opts: &WriteOptions) -> Result<PathBuf> {
        w.write_file(&self.name, &self.to_bytes(w.name(), opts), opts.compress)
    }

    /// Write to an explicit path (`location` in the header is `time_name`).
    pub fn write_to(&self, path: &Path, time_name: &str, opts: &WriteOptions) -> Result<PathBuf> {
        super::case::write_file_maybe_gz(path, &self.to_bytes(time_name, opts), opts.compress)
    }

    /// Read a volume field file (ascii or binary, `.gz` transparently).
    pub fn read(path: &Path) -> Result<VolField> {
        let d = Dict::read(path)?;
        Self::from_dict(&d, path)
    }

    /// Build from a parsed field file.
    pub fn from_dict(d: &Dict, path: &Path) -> Result<VolField> {
        let header = d.sub_dict("FoamFile")?;
        let class_v = header.value("class")?;
        let class = class_v.as_text()?;
        let kind = FieldKind::from_vol_class(class).ok_or_else(|| {
            FoamError::at_key(
                &class_v.loc,
                "class",
                format!(
                    "'{class}' is not a volume field class handled here; valid classes: \
                     volScalarField, volVectorField, volSymmTensorField, volTensorField"
                ),
            )
        })?;
        let name = match header.lookup_opt::<String>("object")? {
            Some(o) => o,
            None => file_stem(path),
        };
        let dv = d.value("dimensions")?;
        let dimensions = parse_dimensions(dv)?;
        let internal_values = d.values("internalField")?;
        let internal_loc = &d.entry("internalField")?.key_loc;
        let internal = parse_field_values(internal_values, Some(kind), internal_loc)
            .map_err(|e| e.with_key("internalField"))?;
        let bf = d.sub_dict("boundaryField")?;
        let mut boundary = Vec::new();
        for e in &bf.entries {
            match &e.kind {
                EntryKind::Dict(pd) => boundary.push(PatchField {
                    name: e.key.clone(),
                    entries: patch_entries(pd)?,
                }),
                // A plain entry (e.g. brought in by `#include` of shared settings) is not a
                // patch; OpenFOAM looks patches up by name and ignores it, so do we.
                EntryKind::Value(_) => {}
            }
        }
        for p in &boundary {
            if p.patch_type().is_none() {
                let e = bf.entry(&p.name)?;
                return Err(FoamError::at_key(
                    &e.key_loc,
                    &p.name,
                    "patch field without a 'type' entry",
                ));
            }
        }
        Ok(VolField {
            name,
            kind,
            dimensions,
            internal: internal.values,
            boundary,
        })
    }
}

fn file_stem(path: &Path) -> String {
    let n = path
        .file_name()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_default();
    n.strip_suffix(".gz").unwrap_or(&n).to_string()
}

fn is_pattern(name: &str) -> bool {
    name.chars().any(|c| ".*+?|()[]{}^$\\".contains(c))
}

/// Whole-string match of an OpenFOAM (POSIX extended) regular expression as used for patch names.
pub fn pattern_matches(pattern: &str, name: &str) -> bool {
    match regex::Regex::new(&format!("^(?:{pattern})$")) {
        Ok(re) => re.is_match(name),
        Err(_) => false,
    }
}

/// `[0 1 -1 0 0 0 0]` (exponents written like scalars).
pub fn fmt_dimensions(d: &[f64; 7], precision: usize) -> String {
    let parts: Vec<String> = d.iter().map(|x| fmt_scalar(*x, precision)).collect();
    format!("[{}]", parts.join(" "))
}

fn parse_dimensions(v: &Value) -> Result<[f64; 7]> {
    match &v.kind {
        ValueKind::Dimensions(d) if d.len() == 7 || d.len() == 5 => {
            let mut out = [0.0; 7];
            out[..d.len()].copy_from_slice(d);
            Ok(out)
        }
        _ => Err(FoamError::at_key(
            &v.loc,
            "dimensions",
            format!(
                "expected a dimension set [kg m s K mol A cd], found {}",
                v.describe()
            ),
        )),
    }
}

/// Append `x` as `%.{precision}g` writes it (the same text as [`fmt_scalar`], without its
/// allocations: this is the hot loop of ascii output).
pub fn push_scalar(out: &mut String, x: f64, precision: usize) {
    use std::fmt::Write as _;
    let p = precision.max(1);
    if !x.is_finite() || x == 0.0 {
        out.push_str(&fmt_scalar(x, p));
        return;
    }
    if push_scalar_fast(out, x, p) {
        return;
    }
    let start = out.len();
    let _ = write!(out, "{:.*e}", p - 1, x);
    let epos = start + out[start..].find('e').expect("exponent in {:e} output");
    let exp: i32 = out[epos + 1..].parse().expect("integer exponent");
    if exp < -4 || exp >= p as i32 {
        // Scientific: strip trailing zeros of the mantissa, exponent with sign and 2 digits.
        out.truncate(epos);
        if out[start..].contains('.') {
            let t = out.trim_end_matches('0').len();
            out.truncate(t);
            if out.ends_with('.') {
                out.pop();
            }
        }
        out.push('e');
        out.push(if exp < 0 { '-' } else { '+' });
        let a = exp.unsigned_abs();
        if a < 10 {
            out.push('0');
        }
        let _ = write!(out, "{a}");
    } else {
        // Fixed: the same p significant digits (`{:.*e}` and `{:.*}` with p - 1 - exp decimals
        // round the value at the same decimal place), with the point moved, instead of
        // formatting the number a second time (half of the writes' float formatting).
        let mut digits = [0u8; 40];
        let mut n = 0;
        for &b in &out.as_bytes()[start..epos] {
            if b.is_ascii_digit() && n < digits.len() {
                digits[n] = b;
                n += 1;
            }
        }
        out.truncate(start);
        if x < 0.0 {
            out.push('-');
        }
        let digits = std::str::from_utf8(&digits[..n]).expect("ascii digits");
        if exp >= 0 {
            let int = (exp as usize + 1).min(n);
            out.push_str(&digits[..int]);
            out.push('.');
            out.push_str(&digits[int..]);
        } else {
            out.push_str("0.");
            for _ in 0..(-exp - 1) {
                out.push('0');
            }
            out.push_str(digits);
        }
        let t = out.trim_end_matches('0').len();
        out.truncate(t);
        if out.ends_with('.') {
            out.pop();
        }
    }
}

/// `push_scalar` by floating-point scaling: z = |x| 10^k with k = p - 1 - E (E the decimal
/// exponent of `x`) lies in [10^(p-1), 10^p) and its nearest integer holds the p significant
/// digits. y = fl(|x| 10^k) is formed with n multiplications or divisions by exact powers of ten
/// (10^j, j <= 22), each correctly rounded, so |y - z| <= 1.01 n 2^-53 z. Where the fraction of
/// y is farther than that from one half, round(y) = round(z): the digits are exactly those of the
/// correctly rounded `{:.*e}`. Near a tie, near a decade boundary, for subnormals and for p > 15
/// this returns false (nothing appended) and the caller formats exactly.
fn push_scalar_fast(out: &mut String, x: f64, p: usize) -> bool {
    if p > 15 || !x.is_normal() {
        return false;
    }
    let a = x.abs();
    let lo = POW10F[p - 1];
    let hi = POW10F[p];
    // Binary exponent times log10(2): E or E - 1.
    let bexp = ((x.to_bits() >> 52) & 0x7ff) as i32 - 1023;
    let mut e = floor_log10_pow2(bexp);
    // E is e or e + 1: one division by ten more (one more rounding) in the second case.
    let (mut y, mut n) = scale10(a, p as i32 - 1 - e);
    if y >= hi {
        y /= 10.0;
        n += 1;
        e += 1;
    }
    let err = (f64::from(n) + 0.5) * 1.12e-16 * hi;
    // Near either decade boundary the decade itself is uncertain.
    if y < lo + err || y >= hi - err || err > 0.25 {
        return false;
    }
    // 0 < y < 10^15: truncation is the floor, and y - floor(y) is exact.
    let fl = y as u64;
    let frac = y - fl as f64;
    if (frac - 0.5).abs() <= err {
        return false;
    }
    let mut q = fl + u64::from(frac > 0.5);
    if q == POW10[p] {
        // 99..9 rounded up: one decade higher.
        q = POW10[p - 1];
        e += 1;
    }
    let mut n = p;
    while q.is_multiple_of(10) {
        q /= 10;
        n -= 1;
    }
    // The significant digits, most significant first, then '0's. The copies below are all of
    // fixed size (16 bytes) with the length advanced by the digits used: variable-length
    // copies are memcpy calls, as costly as the rest of the formatting.
    let mut digits = [b'0'; 32];
    write_digits_before(&mut digits, n, q);
    let mut b = [b'0'; 48];
    let mut len = usize::from(x < 0.0);
    b[0] = b'-';
    if e < -4 || e >= p as i32 {
        b[len] = digits[0];
        len += 1;
        if n > 1 {
            b[len] = b'.';
            b[len + 1..len + 17].copy_from_slice(&digits[1..17]);
            len += n;
        }
        b[len] = b'e';
        b[len + 1] = if e < 0 { b'-' } else { b'+' };
        len += 2;
        let a = e.unsigned_abs();
        if a >= 100 {
            b[len] = b'0' + (a / 100) as u8;
            len += 1;
        }
        b[len] = b'0' + (a / 10 % 10) as u8;
        b[len + 1] = b'0' + (a % 10) as u8;
        len += 2;
    } else if e >= 0 {
        // int <= p <= 15 digits before the point.
        let int = e as usize + 1;
        b[len..len + 16].copy_from_slice(&digits[..16]);
        if n <= int {
            // digits[n..] are '0': the integer's trailing zeros.
            len += int;
        } else {
            b[len + int] = b'.';
            b[len + int + 1..len + int + 17].copy_from_slice(&digits[int..int + 16]);
            len += n + 1;
        }
    } else {
        // "0." then -e - 1 zeros (b is pre-filled with '0'), then the digits.
        b[len] = b'0';
        b[len + 1] = b'.';
        len += 2 + (-e - 1) as usize;
        b[len..len + 16].copy_from_slice(&digits[..16]);
        len += n;
    }
    append_ascii(out, &b, len);
    true
}

/// Append the first `len` bytes of `b` (ASCII) with one fixed-size copy of all of `b`.
fn append_ascii<const N: usize>(out: &mut String, b: &[u8; N], len: usize) {
    assert!(len <= N);
    debug_assert!(b.is_ascii());
    // SAFETY: the reserve makes room for all N bytes past the current length; `b` holds only
    // ASCII (valid UTF-8, so the String stays valid), and `len` <= N of them become part of it.
    unsafe {
        let v = out.as_mut_vec();
        v.reserve(N);
        let at = v.len();
        std::ptr::copy_nonoverlapping(b.as_ptr(), v.as_mut_ptr().add(at), N);
        v.set_len(at + len);
    }
}

/// Append the decimal form of a label (the same text as `x.to_string()`, without its
/// allocation).
pub(crate) fn push_label(out: &mut String, x: i64) {
    let mut b = [b'0'; 20];
    let mut j = write_digits_before(&mut b, 20, x.unsigned_abs());
    if x < 0 {
        j -= 1;
        b[j] = b'-';
    }
    // Right-aligned in `b`: moved to the front for the fixed-size append.
    b.copy_within(j.., 0);
    append_ascii(out, &b, 20 - j);
}

/// Write the decimal digits of `v` into `b` so that they end just before `end`, two at a time;
/// returns where they start.
#[inline(always)]
fn write_digits_before(b: &mut [u8], end: usize, mut v: u64) -> usize {
    let mut j = end;
    while v >= 100 {
        let r = (v % 100) as usize * 2;
        v /= 100;
        j -= 2;
        b[j..j + 2].copy_from_slice(&DIGIT_PAIRS[r..r + 2]);
    }
    if v >= 10 {
        let r = v as usize * 2;
        j -= 2;
        b[j..j + 2].copy_from_slice(&DIGIT_PAIRS[r..r + 2]);
    } else {
        j -= 1;
        b[j] = b'0' + v as u8;
    }
    j
}

/// floor(b log10(2)) for |b| <= 1650 (the integer form of Ryu's log10Pow2).
fn floor_log10_pow2(b: i32) -> i32 {
    (b * 78913) >> 18
}

/// "00" .. "99".
const DIGIT_PAIRS: [u8; 200] = {
    let mut t = [0u8; 200];
    let mut i = 0;
    while i < 100 {
        t[2 * i] = b'0' + (i / 10) as u8;
        t[2 * i + 1] = b'0' + (i % 10) as u8;
        i += 1;
    }
    t
};

/// fl(a 10^k) by steps of exact powers of ten, and the number of (correctly rounded) steps.
fn scale10(mut y: f64, mut k: i32) -> (f64, u32) {
    let mut n = 1;
    while k > 22 {
        y *= 1e22;
        k -= 22;
        n += 1;
    }
    while k < -22 {
        y /= 1e22;
        k += 22;
        n += 1;
    }
    if k >= 0 {
        y *= POW10F[k as usize];
    } else {
        y /= POW10F[(-k) as usize];
    }
    (y, n)
}

/// 10^j, exact in f64 for j <= 22.
const POW10F: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

const POW10: [u64; 20] = {
    let mut t = [1u64; 20];
    let mut i = 1;
    while i < 20 {
        t[i] = t[i - 1] * 10;
        i += 1;
    }
    t
};

/// Append one element (`x` or `(x y z)`) in ascii.
fn push_element(out: &mut String, e: &[f64], precision: usize) {
    if e.len() == 1 {
        push_scalar(out, e[0], precision);
    } else {
        out.push('(');
        for (i, x) in e.iter().enumerate() {
            if i > 0 {
                out.push(' ');
            }
            push_scalar(out, *x, precision);
        }
        out.push(')');
    }
}

/// Whether all elements of a flattened list are equal (OpenFOAM's `Field::writeEntry` test).
fn all_equal(v: &[f64], n: usize) -> bool {
    if v.len() < n {
        return false;
    }
    let first = &v[..n];
    v.chunks(n).all(|c| c == first)
}

/// A list as `UList::writeList(os, 10)` writes it (after the `List<T> ` tag): ascii uniform
/// `N{x}`, short `N(a b c)`, long `\nN\n(\na\nb\n)\n`; binary `\nN\n(<raw>)`.
pub(crate) fn write_list(out: &mut Vec<u8>, v: &[f64], n_comp: usize, opts: &WriteOptions) {
    let len = v.len() / n_comp;
    let p = opts.precision;
    if opts.binary() {
        out.extend_from_slice(format!("\n{len}\n").as_bytes());
        if len > 0 {
            out.push(b'(');
            for x in v {
                out.extend_from_slice(&x.to_le_bytes());
            }
            out.push(b')');
        }
        return;
    }
    let mut s = String::new();
    if len > 1 && all_equal(v, n_comp) {
        s.push_str(&format!("{len}{{"));
        push_element(&mut s, &v[..n_comp], p);
        s.push('}');
    } else if len <= 10 {
        s.push_str(&format!("{len}("));
        for (i, e) in v.chunks(n_comp).enumerate() {
            if i > 0 {
                s.push(' ');
            }
            push_element(&mut s, e, p);
        }
        s.push(')');
    } else {
        use rayon::prelude::*;
        s.push_str(&format!("\n{len}\n(\n"));
        out.extend_from_slice(s.as_bytes());
        // Formatting dominates: chunks in parallel, joined in order (same bytes for any number
        // of threads).
        const CHUNK: usize = 8192;
        let parts: Vec<String> = v
            .par_chunks(CHUNK * n_comp)
            .map(|chunk| {
                let mut t = String::with_capacity(chunk.len() * (p + 8));
                for e in chunk.chunks(n_comp) {
                    push_element(&mut t, e, p);
                    t.push('\n');
                }
                t
            })
            .collect();
        for part in parts {
            out.extend_from_slice(part.as_bytes());
        }
        out.extend_from_slice(b")\n");
        return;
    }
    out.extend_from_slice(s.as_bytes());
}

/// `keyword  uniform X;` or `keyword  nonuniform List<T> ...;` as `Field::writeEntry` writes it.
fn write_field_entry(
    out: &mut Vec<u8>,
    key: &str,
    f: &FieldData,
    indent: usize,
    opts: &WriteOptions,
) {
    let n = f.kind.n_comp();
    let pad = 16usize.saturating_sub(key.len()).max(1);
    out.extend_from_slice(format!("{}{key}{}", "    ".repeat(indent), " ".repeat(pad)).as_bytes());
    let uniform_value: Option<&[f64]> = match &f.values {
        FieldValues::Uniform(v) => Some(v),
        FieldValues::Nonuniform(v) if all_equal(v, n) => Some(&v[..n]),
        FieldValues::Nonuniform(_) => None,
    };
    match (uniform_value, &f.values) {
        (Some(u), _) => {
            let mut s = String::from("uniform ");
            push_element(&mut s, u, opts.precision);
            out.extend_from_slice(s.as_bytes());
        }
        (None, FieldValues::Nonuniform(v)) => {
            out.extend_from_slice(b"nonuniform ");
            if v.is_empty() {
                out.extend_from_slice(if opts.binary() { b"0" } else { b"0()" });
            } else {
                out.extend_from_slice(format!("List<{}> ", f.kind.type_name()).as_bytes());
                write_list(out, v, n, opts);
            }
        }
        (None, FieldValues::Uniform(_)) => unreachable!("uniform values are always uniform"),
    }
    out.extend_from_slice(b";\n");
}

fn write_dict_body(
    out: &mut Vec<u8>,
    name: &str,
    entries: &[(String, PatchEntry)],
    indent: usize,
    opts: &WriteOptions,
) {
    let ind = "    ".repeat(indent);
    out.extend_from_slice(format!("{ind}{name}\n{ind}{{\n").as_bytes());
    for (k, e) in entries {
        match e {
            PatchEntry::Field(f) => write_field_entry(out, k, f, indent + 1, opts),
            PatchEntry::Text(t) => {
                out.extend_from_slice(keyword_line(k, t, indent + 1).as_bytes());
            }
            PatchEntry::Dict(sub) => write_dict_body(out, k, sub, indent + 1, opts),
        }
    }
    out.extend_from_slice(format!("{ind}}}\n").as_bytes());
}

fn patch_entries(d: &Dict) -> Result<Vec<(String, PatchEntry)>> {
    let mut out = Vec::new();
    for e in &d.entries {
        let pe = match &e.kind {
            EntryKind::Dict(sub) => PatchEntry::Dict(patch_entries(sub)?),
            EntryKind::Value(vals) => {
                let is_field = matches!(
                    vals.first().map(|v| &v.kind),
                    Some(ValueKind::Word(w)) if w == "uniform" || w == "nonuniform"
                );
                if is_field {
                    PatchEntry::Field(
                        parse_field_values(vals, None, &e.key_loc)
                            .map_err(|x| x.with_key(&e.key))?,
                    )
                } else {
                    PatchEntry::Text(render_values(vals))
                }
            }
        };
        // A repeated keyword replaces the earlier one (dictionary semantics).
        if let Some(slot) = out
            .iter_mut()
            .find(|(k, _): &&mut (String, PatchEntry)| *k == e.key)
        {
            slot.1 = pe;
        } else {
            out.push((e.key.clone(), pe));
        }
    }
    Ok(out)
}

/// Parse `uniform X` / `nonuniform List<T> N(...)` / `nonuniform 0()`; `expect` fixes the element
/// kind (the internal field), otherwise it is taken from the `List<T>` tag or the uniform value.
pub fn parse_field_values(
    vals: &[Value],
    expect: Option<FieldKind>,
    loc: &Loc,
) -> Result<FieldData> {
    let first = vals
        .first()
        .ok_or_else(|| FoamError::at(loc, "expected 'uniform' or 'nonuniform' before ';'"))?;
    let word = first.as_word().ok();
    match word {
        Some("uniform") => {
            let v = vals
                .get(1)
                .ok_or_else(|| FoamError::at(&first.loc, "expected a value after 'uniform'"))?;
            if let Some(extra) = vals.get(2) {
                return Err(FoamError::at(
                    &extra.loc,
                    format!("unexpected {} after the uniform value", extra.describe()),
                ));
            }
            let comps: Vec<f64> = match &v.kind {
                ValueKind::Int(_) | ValueKind::Float(_) => vec![v.as_f64()?],
                _ => v.as_scalar_list()?,
            };
            let kind = match expect {
                Some(k) => k,
                None => FieldKind::from_n_comp(comps.len()).ok_or_else(|| {
                    FoamError::at(
                        &v.loc,
                        format!(
                            "a uniform value has 1, 3, 6 or 9 components, found {}",
                            comps.len()
                        ),
                    )
                })?,
            };
            if comps.len() != kind.n_comp() {
                return Err(FoamError::at(
                    &v.loc,
                    format!(
                        "expected a {} ({} component{}), found {}",
                        kind.type_name(),
                        kind.n_comp(),
                        if kind.n_comp() == 1 { "" } else { "s" },
                        v.describe()
                    ),
                ));
            }
            Ok(FieldData {
                kind,
                values: FieldValues::Uniform(comps),
            })
        }
        Some("nonuniform") => {
            let mut i = 1;
            let mut kind = expect;
            if let Some(Ok(tag)) = vals.get(1).map(|v| v.as_word()) {
                let inner = tag
                    .strip_prefix("List<")
                    .and_then(|t| t.strip_suffix('>'))
                    .and_then(FieldKind::from_type_name);
                let k = inner.ok_or_else(|| {
                    FoamError::at(
                        &vals[1].loc,
                        format!(
                            "unknown list type '{tag}'; valid: List<scalar>, List<vector>, \
                             List<symmTensor>, List<tensor>"
                        ),
                    )
                })?;
                if let Some(e) = expect {
                    if e != k {
                        return Err(FoamError::at(
                            &vals[1].loc,
                            format!("expected List<{}>, found {tag}", e.type_name()),
                        ));
                    }
                }
                kind = Some(k);
                i = 2;
            }
            let lv = vals
                .get(i)
                .ok_or_else(|| FoamError::at(&first.loc, "expected a list after 'nonuniform'"))?;
            if let Some(extra) = vals.get(i + 1) {
                return Err(FoamError::at(
                    &extra.loc,
                    format!("unexpected {} after the list", extra.describe()),
                ));
            }
            // Binary empty list: `nonuniform 0`.
            if matches!(lv.kind, ValueKind::Int(0)) {
                return Ok(FieldData {
                    kind: kind.unwrap_or(FieldKind::Scalar),
                    values: FieldValues::Nonuniform(Vec::new()),
                });
            }
            let flat = flatten_list(lv, kind)?;
            let kind = match kind {
                Some(k) => k,
                None => flat.1,
            };
            Ok(FieldData {
                kind,
                values: FieldValues::Nonuniform(flat.0),
            })
        }
        _ => Err(FoamError::at(
            &first.loc,
            format!(
                "expected 'uniform' or 'nonuniform', found {}",
                first.describe()
            ),
        )),
    }
}

/// Flatten a list value into components; returns the components and the element kind found.
fn flatten_list(v: &Value, kind: Option<FieldKind>) -> Result<(Vec<f64>, FieldKind)> {
    match (&v.kind, kind) {
        (ValueKind::Scalars(s), Some(k)) if k != FieldKind::Scalar => {
            if s.len() % k.n_comp() != 0 {
                return Err(FoamError::at(
                    &v.loc,
                    format!(
                        "{} numbers do not make whole {} elements",
                        s.len(),
                        k.type_name()
                    ),
                ));
            }
            Ok((s.clone(), k))
        }
        (ValueKind::Scalars(_) | ValueKind::Labels(_), _) => {
            Ok((v.as_scalar_list()?, FieldKind::Scalar))
        }
        (ValueKind::Vectors(s), None | Some(FieldKind::Vector)) => {
            Ok((s.iter().flatten().copied().collect(), FieldKind::Vector))
        }
        _ => {
            let items = v.as_list()?;
            let mut out = Vec::new();
            let mut found: Option<FieldKind> = kind;
            for it in items.iter() {
                let comps = match &it.kind {
                    ValueKind::Int(_) | ValueKind::Float(_) => vec![it.as_f64()?],
                    _ => it.as_scalar_list()?,
                };
                let k = match found {
                    Some(k) => k,
                    None => {
                        let k = FieldKind::from_n_comp(comps.len()).ok_or_else(|| {
                            FoamError::at(&it.loc, "an element has 1, 3, 6 or 9 components")
                        })?;
                        found = Some(k);
                        k
                    }
                };
                if comps.len() != k.n_comp() {
                    return Err(FoamError::at(
                        &it.loc,
                        format!("expected a {}, found {}", k.type_name(), it.describe()),
                    ));
                }
                out.extend(comps);
            }
            Ok((out, found.unwrap_or(FieldKind::Scalar)))
        }
    }
}

/// Render value tokens back to text (for patch entries that are kept as they are).
pub fn render_values(vals: &[Value]) -> String {
    let parts: Vec<String> = vals.iter().map(render_value).collect();
    parts.join(" ")
}

fn render_value(v: &Value) -> String {
    match &v.kind {
        ValueKind::Word(w) => w.clone(),
        ValueKind::Str(s) => format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\"")),
        ValueKind::Int(i) => i.to_string(),
        ValueKind::Float(x) => fmt_scalar(*x, 17).to_string(),
        ValueKind::Dimensions(d) => {
            let parts: Vec<String> = d.iter().map(|x| fmt_scalar(*x, 17)).collect();
            format!("[{}]", parts.join(" "))
        }
        ValueKind::Dict(_) => "{ }".to_string(),
        _ => match v.as_list() {
            Ok(items) => {
                let parts: Vec<String> = items.iter().map(render_value).collect();
                format!("({})", parts.join(" "))
            }
            Err(_) => String::new(),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::foam::case::WriteFormat;

    fn ascii(p: usize) -> WriteOptions {
        WriteOptions {
            format: WriteFormat::Ascii,
            precision: p,
            compress: false,
        }
    }

    fn body(b: &[u8]) -> String {
        let s = String::from_utf8_lossy(b).to_string();
        let sep =
            "// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //\n";
        s.split_once(sep).unwrap().1.to_string()
    }

    #[test]
    fn ascii_layout_like_openfoam() {
        // As Debian's icoFoam v1912 writes 0.01/U of the cavity (values shortened to 12 cells).
        let cells: Vec<[f64; 3]> = (0..12).map(|i| [i as f64 * 0.5, -0.25, 0.0]).collect();
        let mut f = VolField::vector("U", [0., 1., -1., 0., 0., 0., 0.], &cells);
        f.boundary = vec![
            PatchField::with_value(
                "movingWall",
                "fixedValue",
                FieldData::uniform_vector([1., 0., 0.]),
            ),
            PatchField::new("fixedWalls", "noSlip"),
            PatchField::new("frontAndBack", "empty"),
        ];
        let b = f.to_bytes("0.01", &ascii(6));
        let mut want = String::from(
            "\ndimensions      [0 1 -1 0 0 0 0];\n\n\ninternalField   nonuniform List<vector> \n12\n(\n",
        );
        for c in &cells {
            want.push_str(&format!("({} -0.25 0)\n", fmt_scalar(c[0], 6)));
        }
        want.push_str(
            ")\n;\n\nboundaryField\n{\n    movingWall\n    {\n        type            fixedValue;\n        \
             value           uniform (1 0 0);\n    }\n    fixedWalls\n    {\n        type            \
             noSlip;\n    }\n    frontAndBack\n    {\n        type            empty;\n    }\n}\n\n\n\
             // ************************************************************************* //\n",
        );
        assert_eq!(body(&b), want);
        let s = String::from_utf8(b).unwrap();
        assert!(s.contains(
            "    class       volVectorField;\n    location    \"0.01\";\n    object      U;\n"
        ));
    }

    #[test]
    fn uniform_short_and_empty_lists() {
        let mut f = VolField::scalar("V", [0., 3., 0., 0., 0., 0., 0.], vec![1e-4]);
        f.boundary = vec![
            PatchField::with_value("a", "calculated", FieldData::scalars(vec![1.0, 2.0, 3.5])),
            PatchField::with_value("b", "calculated", FieldData::scalars(vec![])),
        ];
        let s = body(&f.to_bytes("0", &ascii(6)));
        // One cell: written uniform (Field::writeEntry), as postProcess -func writeCellVolumes does.
        assert!(
            s.contains("\ninternalField   uniform 0.0001;\n\nboundaryField\n"),
            "{s}"
        );
        assert!(
            s.contains("value           nonuniform List<scalar> 3(1 2 3.5);\n"),
            "{s}"
        );
        assert!(s.contains("value           nonuniform 0();\n"), "{s}");
        let bin = WriteOptions {
            format: WriteFormat::Binary,
            ..ascii(6)
        };
        let s = String::from_utf8_lossy(&f.to_bytes("0", &bin)).to_string();
        assert!(s.contains("value           nonuniform 0;\n"), "{s}");
        assert!(s.contains("arch        \"LSB;label=32;scalar=64\""));
    }

    #[test]
    fn binary_list_bytes() {
        let f = VolField::scalar("p", [0.; 7], vec![1.0, 2.0]);
        let bin = WriteOptions {
            format: WriteFormat::Binary,
            ..ascii(6)
        };
        let b = f.to_bytes("0", &bin);
        let mut want = b"internalField   nonuniform List<scalar> \n2\n(".to_vec();
        want.extend_from_slice(&1.0f64.to_le_bytes());
        want.extend_from_slice(&2.0f64.to_le_bytes());
        want.extend_from_slice(b");\n\nboundaryField\n{\n}\n");
        assert!(b.windows(want.len()).any(|w| w == want.as_slice()));
    }

    #[test]
    fn patterns() {
        let mut f = VolField::scalar("p", [0.; 7], vec![1.0, 2.0]);
        f.boundary = vec![
            PatchField::new(".*", "zeroGradient"),
            PatchField::new("wall", "fixedValue"),
            PatchField::new("inlet", "fixedValue"),
            PatchField::new("(outlet|side[12])", "inletOutlet"),
        ];
        let t = |n: &str, g: &[&str]| {
            let g: Vec<String> = g.iter().map(|s| s.to_string()).collect();
            f.patch_for(n, &g).map(|p| p.name.clone())
        };
        assert_eq!(t("inlet", &[]).as_deref(), Some("inlet"));
        assert_eq!(t("lowerWall", &["wall"]).as_deref(), Some("wall"));
        assert_eq!(t("side2", &[]).as_deref(), Some("(outlet|side[12])"));
        assert_eq!(t("top", &[]).as_deref(), Some(".*"));
    }

    #[test]
    fn check_against_mesh() {
        use crate::foam::mesh_io::{Patch, PolyMesh};
        let patch = |name: &str, t: &str, n: usize, start: usize, groups: &[&str]| Patch {
            name: name.into(),
            patch_type: t.into(),
            n_faces: n,
            start_face: start,
            in_groups: groups.iter().map(|g| g.to_string()).collect(),
            physical_type: None,
            neighbour_patch: None,
            extra: vec![],
        };
        let mesh = PolyMesh {
            owner: vec![0, 1, 1, 2],
            patches: vec![
                patch("lowerWall", "wall", 2, 0, &["wall"]),
                patch("front", "empty", 2, 2, &["empty"]),
            ],
            ..Default::default()
        };
        let p = Path::new("0/T");
        let mut f = VolField::scalar("T", [0.; 7], vec![1.0, 2.0, 3.0]);
        f.boundary = vec![
            PatchField::with_value("wall", "calculated", FieldData::scalars(vec![4.0, 5.0])),
            PatchField::with_value("front", "empty", FieldData::scalars(vec![])),
        ];
        f.check_against(&mesh, p).unwrap();
        let mut bad = f.clone();
        bad.internal = FieldValues::Nonuniform(vec![1.0, 2.0]);
        let e = bad.check_against(&mesh, p).unwrap_err().to_string();
        assert!(
            e.contains("0/T") && e.contains("2 values") && e.contains("3 cells"),
            "{e}"
        );
        let mut bad = f.clone();
        bad.boundary[0].set(
            "value",
            PatchEntry::Field(FieldData::scalars(vec![1.0, 2.0, 3.0])),
        );
        let e = bad.check_against(&mesh, p).unwrap_err().to_string();
        assert!(
            e.contains("boundaryField/wall/value") && e.contains("'lowerWall' has 2"),
            "{e}"
        );
        let mut bad = f.clone();
        bad.boundary.remove(1);
        let e = bad.check_against(&mesh, p).unwrap_err().to_string();
        assert!(
            e.contains("no entry for patch 'front'") && e.contains("lowerWall, front"),
            "{e}"
        );
    }

    #[test]
    fn push_label_is_to_string() {
        let mut vals = vec![0i64, 1, -1, 9, 10, 99, 100, 101, i64::MAX, i64::MIN, -1000];
        let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
        for _ in 0..10000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            vals.push(x as i64);
            vals.push((x % 100_000) as i64 - 50_000);
        }
        for v in vals {
            let mut s = String::from("x");
            push_label(&mut s, v);
            assert_eq!(&s[1..], v.to_string());
        }
    }

    #[test]
    fn floor_log10_pow2_is_exact() {
        for b in -1100..=1100 {
            let f = (f64::from(b) * std::f64::consts::LOG10_2).floor() as i32;
            assert_eq!(floor_log10_pow2(b), f, "2^{b}");
        }
    }

    #[test]
    fn push_scalar_fast_path_at_rounding_midpoints() {
        // Decimal midpoints of every precision (p + 1 digits ending in 5) and their neighbouring
        // doubles: the shortest-digit fast path must hand these over or round them exactly.
        let mut x: u64 = 0x2545_F491_4F6C_DD1D;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        let mut fast = 0usize;
        let mut total = 0usize;
        for _ in 0..20000 {
            for p in 1..=16usize {
                let r = next();
                let mant = (r % 10u64.pow(p as u32)).max(1) * 10 + 5;
                let e = (next() % 60) as i32 - 30;
                let v: f64 = format!("{mant}e{e}").parse().unwrap();
                let ulp = f64::from_bits(v.to_bits() + 1) - v;
                for w in [
                    v,
                    f64::from_bits(v.to_bits() + 1),
                    f64::from_bits(v.to_bits() - 1),
                    -v,
                    v + 3.0 * ulp,
                ] {
                    for q in [p, p.saturating_sub(1).max(1), (p + 1).min(15)] {
                        let mut s = String::new();
                        total += 1;
                        if push_scalar_fast(&mut s, w, q) {
                            fast += 1;
                            assert_eq!(s, fmt_scalar(w, q), "{w:e} at precision {q}");
                        }
                        let mut t = String::new();
                        push_scalar(&mut t, w, q);
                        assert_eq!(t, fmt_scalar(w, q), "{w:e} at precision {q}");
                    }
                }
            }
        }
        assert!(fast > total / 4, "fast path taken {fast} of {total}");
        // Random bit patterns and decimal-looking values: the fast path is taken and exact.
        let (mut fast10, mut slow10) = (0usize, 0usize);
        for _ in 0..200000 {
            let r = next();
            let v = f64::from_bits(r);
            let d = (r % 100_000_000) as f64 * 1e-9 - 0.05;
            for w in [v, d, d * 1e5, 1.0 / (1.0 + (r >> 11) as f64)] {
                if !w.is_finite() {
                    continue;
                }
                for q in [1, 2, 6, 10, 15] {
                    let mut s = String::new();
                    if push_scalar_fast(&mut s, w, q) {
                        assert_eq!(s, fmt_scalar(w, q), "{w:e} at precision {q}");
                        if q == 10 && w.is_normal() {
                            fast10 += 1;
                        }
                    } else if q == 10 && w.is_normal() {
                        slow10 += 1;
                    }
                }
            }
        }
        // writePrecision 10 (the tutorials'): nearly every value takes the fast path.
        assert!(
            slow10 * 1000 < fast10,
            "slow path {slow10} of {}",
            fast10 + slow10
        );
    }

    #[test]
    fn push_scalar_is_fmt_scalar() {
        let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut vals = vec![
            0.0, -0.0, 1.0, 0.1, 1e-5, 9.99999e-5, 0.0001, 999999.5, 1e21, -3.5e-300,
        ];
        for _ in 0..20000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let v = f64::from_bits(x);
            if v.is_finite() {
                vals.push(v);
            }
            vals.push((x % 1_000_000) as f64 / 1000.0 - 500.0);
            vals.push(((x % 2000) as f64 - 1000.0) * 1e-7);
            // Every decade of the fixed notation, with full mantissas, and values just below a
            // power of ten (the rounding carries into the next decade).
            let k = (x % 17) as i32 - 5;
            let m = 1.0 + (x >> 20) as f64 / (1u64 << 44) as f64 * 9.0;
            let sign = if x & 1 == 0 { 1.0 } else { -1.0 };
            vals.push(sign * m * 10f64.powi(k));
            vals.push(sign * 10f64.powi(k) * (1.0 - 1e-12 * (x % 7) as f64));
        }
        for v in vals {
            for p in [1, 3, 6, 10, 17] {
                let mut s = String::from("x");
                push_scalar(&mut s, v, p);
                assert_eq!(&s[1..], fmt_scalar(v, p), "{v:e} at precision {p}");
            }
        }
    }
}
