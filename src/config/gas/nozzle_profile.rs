//! The rows of a `NozzleInflow` table profile (`NozzleInflowCoeffs/table`, `tables`, or the text
//! files of `file`, `files`, e.g. `constant/nozzleExitProfile`): per row the coordinate (radius
//! or face index), a number density per column species, one or three temperatures and three
//! velocity components, checked as they are read. A profile file holds numbers separated by
//! blanks or commas (brackets ignored, so the rows of a dictionary list can be pasted), `#` and
//! `//` start comments, blank lines are skipped.

use crate::foam::dict::{Value, ValueKind};
use crate::foam::error::{FoamError, Loc, Result, SourceFile};
use crate::foam::mesh_io::Vec3;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// One table row.
#[derive(Clone, Debug)]
pub struct Row {
    pub x: f64,
    /// Number density of each column species, m^-3.
    pub n: Vec<f64>,
    /// Translational, rotational, vibrational temperature, K.
    pub t: [f64; 3],
    /// Velocity, m/s (axial, radial, swirl for a radius coordinate; Cartesian by face index).
    pub u: Vec3,
    pub loc: Loc,
}

fn err(loc: &Loc, key: &str, msg: impl Into<String>) -> FoamError {
    FoamError::at_key(loc, key, msg)
}

/// All numbers of a (possibly nested) value, in order.
pub fn flatten(v: &Value, key: &str, out: &mut Vec<f64>) -> Result<()> {
    match &v.kind {
        ValueKind::Int(i) => out.push(*i as f64),
        ValueKind::Float(x) => out.push(*x),
        ValueKind::List(_)
        | ValueKind::Scalars(_)
        | ValueKind::Labels(_)
        | ValueKind::Vectors(_)
        | ValueKind::LabelLists(_) => {
            for e in v.as_list()?.iter() {
                flatten(e, key, out)?;
            }
        }
        _ => {
            return Err(err(
                &v.loc,
                key,
                format!("expected a number, found {}", v.describe()),
            ))
        }
    }
    Ok(())
}

/// The column layout of the rows, and the keyword that gives them (for messages).
pub struct Layout<'a> {
    /// The column species' names.
    pub names: &'a [String],
    /// 1 (`equilibrium`) or 3 (`nonEquilibrium`) temperature columns.
    pub n_t: usize,
    /// The coordinate is a radius (else a face index).
    pub radius: bool,
    pub key: &'a str,
}

impl Layout<'_> {
    fn width(&self) -> usize {
        1 + self.names.len() + self.n_t + 3
    }

    /// The layout, for messages.
    fn describe(&self) -> String {
        let n: Vec<String> = self.names.iter().map(|s| format!("n_{s}")).collect();
        let t = if self.n_t == 1 { "T" } else { "Ttr Trot Tvib" };
        let u = if self.radius {
            "Uaxial Uradial Uswirl"
        } else {
            "Ux Uy Uz"
        };
        format!("x {} {t} {u}", n.join(" "))
    }

    /// One row from its numbers, checked.
    fn row(&self, v: &[f64], loc: &Loc, index: usize) -> Result<Row> {
        let key = self.key;
        let coord = if self.radius { "radius" } else { "face index" };
        if v.len() != self.width() {
            return Err(err(
                loc,
                key,
                format!(
                    "row {index} has {} numbers; a row is `{}` ({} numbers: the {coord}, a number \
                     density per species, {} temperature(s), 3 velocity components)",
                    v.len(),
                    self.describe(),
                    self.width(),
                    self.n_t
                ),
            ));
        }
        if v.iter().any(|x| !x.is_finite()) {
            return Err(err(
                loc,
                key,
                format!("row {index}: a number is not finite"),
            ));
        }
        let ns = self.names.len();
        let n = v[1..1 + ns].to_vec();
        self.check_densities(&n, loc, index)?;
        let mut t = [0.0; 3];
        for (k, slot) in t.iter_mut().enumerate() {
            let x = v[1 + ns + k.min(self.n_t - 1)];
            if x <= 0.0 {
                return Err(err(
                    loc,
                    key,
                    format!("row {index}: the temperature must be positive, not {x} K"),
                ));
            }
            *slot = x;
        }
        let o = 1 + ns + self.n_t;
        Ok(Row {
            x: v[0],
            n,
            t,
            u: Vec3::new(v[o], v[o + 1], v[o + 2]),
            loc: loc.clone(),
        })
    }

    /// No negative number density, and some gas.
    fn check_densities(&self, n: &[f64], loc: &Loc, index: usize) -> Result<()> {
        for (s, &x) in n.iter().enumerate() {
            if x < 0.0 {
                return Err(err(
                    loc,
                    self.key,
                    format!(
                        "row {index}: the number density of {} is negative ({x}); it must be >= 0",
                        self.names[s]
                    ),
                ));
            }
        }
        if n.iter().sum::<f64>() <= 0.0 {
            return Err(err(
                loc,
                self.key,
                format!(
                    "row {index}: zero number density on the inflow patch (every species is 0): \
                     an inflow face must carry gas; leave the face out of the nozzle patch instead"
                ),
            ));
        }
        Ok(())
    }

    /// The rows of a table, checked: strictly increasing coordinates (radius >= 0; face
    /// indices 0, 1, 2 ... in order).
    fn check(&self, rows: &[Row], at: &Loc) -> Result<()> {
        let key = self.key;
        if rows.is_empty() {
            return Err(err(at, key, "the profile table has no rows"));
        }
        for (i, r) in rows.iter().enumerate() {
            if self.radius {
                if r.x < 0.0 {
                    return Err(err(
                        &r.loc,
                        key,
                        format!("row {i}: the radius must be >= 0, not {}", r.x),
                    ));
                }
                if i > 0 && r.x <= rows[i - 1].x {
                    return Err(err(
                        &r.loc,
                        key,
                        format!(
                            "row {i}: the radii must increase strictly from row to row ({} after {})",
                            r.x,
                            rows[i - 1].x
                        ),
                    ));
                }
            } else if r.x != i as f64 {
                return Err(err(
                    &r.loc,
                    key,
                    format!(
                        "row {i}: face index {} where {i} is expected (one row per face of the \
                         patch, in order, starting at 0)",
                        r.x
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// A path of the dictionary, relative to the case directory (`$FOAM_CASE/` and `<case>/`
/// prefixes accepted).
pub fn case_path(root: &Path, s: &str) -> PathBuf {
    let s = s
        .strip_prefix("$FOAM_CASE/")
        .or_else(|| s.strip_prefix("<case>/"))
        .unwrap_or(s);
    let p = Path::new(s);
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        root.join(p)
    }
}

/// The numbers of one line of a profile file (`ln` 0-based), comments removed.
fn line_numbers(src: &Arc<SourceFile>, ln: usize, line: &str, key: &str) -> Result<Vec<f64>> {
    let body = line.split('#').next().unwrap_or("");
    let body = body.split("//").next().unwrap_or("");
    let mut v = Vec::new();
    for tok in body
        .split(|c: char| c.is_whitespace() || c == ',' || c == '(' || c == ')')
        .filter(|t| !t.is_empty())
    {
        match tok.parse::<f64>() {
            Ok(x) => v.push(x),
            Err(_) => {
                let col = body.find(tok).unwrap_or(0) as u32 + 1;
                return Err(err(
                    &Loc::new(src.clone(), ln as u32 + 1, col),
                    key,
                    format!("'{tok}' is not a number"),
                ));
            }
        }
    }
    Ok(v)
}

/// The rows of a profile file (`at`: where the file is named, for an unreadable file).
pub fn read_file(path: &Path, lay: &Layout, at: &Loc) -> Result<Vec<Row>> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        err(
            at,
            lay.key,
            format!("cannot read the profile file {}: {e}", path.display()),
        )
    })?;
    let src = SourceFile::new(path, text.clone());
    let mut rows = Vec::new();
    for (ln, line) in text.lines().enumerate() {
        let v = line_numbers(&src, ln, line, lay.key)?;
        if v.is_empty() {
            continue;
        }
        let loc = Loc::new(src.clone(), ln as u32 + 1, 1);
        let i = rows.len();
        rows.push(lay.row(&v, &loc, i)?);
    }
    lay.check(&rows, &Loc::new(src, 1, 1))?;
    Ok(rows)
}

/// The rows of an inline list `( (x n.. T.. (u v w)) ... )`.
pub fn inline(v: &Value, lay: &Layout) -> Result<Vec<Row>> {
    let list = v.as_list().map_err(|e| e.with_key(lay.key))?;
    let mut rows = Vec::new();
    for (i, r) in list.iter().enumerate() {
        let mut nums = Vec::new();
        flatten(r, lay.key, &mut nums)?;
        rows.push(lay.row(&nums, &r.loc, i)?);
    }
    lay.check(&rows, &v.loc)?;
    Ok(rows)
}
