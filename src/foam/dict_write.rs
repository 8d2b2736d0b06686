//! Writing dictionaries back in OpenFOAM's layout, as OpenFOAM v1912 writes a `dictionary` (and as
//! `foamDictionary` prints one):
//!
//! - a primitive entry is its keyword padded to 16 columns (at least one space), the value tokens
//!   separated by single spaces, and `;`: `nu              1e-05;`;
//! - a sub-dictionary is `name\n{\n ... \n}\n`, entries indented by 4 spaces per level;
//! - entries of a top-level dictionary (indent level 0) are separated by a blank line;
//! - lists are written as token streams, `( a b c )`, and a dictionary inside a list as
//!   `{ key value ; }`; a compact list after a `List<type>` word is written as OpenFOAM writes a
//!   `List<T>`: `N(a b c)` up to 10 elements, `N{v}` when all elements are equal, one element per
//!   line otherwise;
//! - numbers: labels as integers, scalars with [`fmt_scalar`] at the configured precision (6 by
//!   default, OpenFOAM's `writePrecision` default); strings quoted with OpenFOAM's escapes.
//!
//! The `indent` arguments are nesting levels (4 spaces each).

use super::dict::{Dict, Entry, EntryKind, Value, ValueKind};
use super::format::fmt_scalar;
use std::fmt::Write as _;

/// How numbers are written.
#[derive(Clone, Copy, Debug)]
pub struct WriteOptions {
    /// Significant digits of scalars (OpenFOAM's `writePrecision`).
    pub precision: usize,
}

impl Default for WriteOptions {
    fn default() -> Self {
        WriteOptions { precision: 6 }
    }
}

/// OpenFOAM's `entryIndentation_`: keywords are padded to this width.
const KEYWORD_WIDTH: usize = 16;

/// Lists up to this length are written on one line (OpenFOAM's `shortListLen`).
const SHORT_LIST_LEN: usize = 10;

fn indent_str(level: usize) -> String {
    " ".repeat(4 * level)
}

/// The entries of a dictionary at nesting level `indent`, precision 6.
pub fn write_entries(d: &Dict, indent: usize) -> String {
    write_entries_with(d, indent, &WriteOptions::default())
}

/// The entries of a dictionary at nesting level `indent`.
pub fn write_entries_with(d: &Dict, indent: usize, opts: &WriteOptions) -> String {
    let mut s = String::new();
    for (i, e) in d.entries.iter().enumerate() {
        if indent == 0 && i > 0 {
            s.push('\n');
        }
        s.push_str(&write_entry_with(e, indent, opts));
    }
    s
}

/// One entry (keyword and value or sub-dictionary) at nesting level `indent`, precision 6.
pub fn write_entry(e: &Entry, indent: usize) -> String {
    write_entry_with(e, indent, &WriteOptions::default())
}

/// One entry at nesting level `indent`. The keyword-less entry of a polyMesh-style file (the bare
/// top-level list, keyword `""`) is written in OpenFOAM's file layout: `N\n(\n` one element per
/// line `)\n` (faces as `4(0 1 2 3)`, points as `(x y z)`, boundary patches as sub-dictionaries).
pub fn write_entry_with(e: &Entry, indent: usize, opts: &WriteOptions) -> String {
    let ind = indent_str(indent);
    if let (true, EntryKind::Value(v)) = (e.key.is_empty(), &e.kind) {
        let mut s = String::new();
        for x in v {
            write_bare_list(&mut s, x, opts);
        }
        return s;
    }
    match &e.kind {
        EntryKind::Dict(d) => {
            format!(
                "{ind}{}\n{ind}{{\n{}{ind}}}\n",
                e.key,
                write_entries_with(d, indent + 1, opts)
            )
        }
        EntryKind::Value(v) => {
            let mut s = format!("{ind}{}", e.key);
            let pad = KEYWORD_WIDTH.saturating_sub(e.key.len()).max(1);
            s.push_str(&" ".repeat(pad));
            s.push_str(&write_values_with(v, opts));
            s.push_str(";\n");
            s
        }
    }
}

/// A dictionary as `-value` prints it: `\n{\n    entries\n}\n`.
pub fn write_dict_block(d: &Dict, indent: usize, opts: &WriteOptions) -> String {
    let ind = indent_str(indent);
    format!(
        "\n{ind}{{\n{}{ind}}}\n",
        write_entries_with(d, indent + 1, opts)
    )
}

/// The value tokens of a primitive entry, separated by spaces, precision 6.
pub fn write_values(v: &[Value]) -> String {
    write_values_with(v, &WriteOptions::default())
}

/// The value tokens of a primitive entry, separated by spaces.
pub fn write_values_with(v: &[Value], opts: &WriteOptions) -> String {
    let mut s = String::new();
    let mut compound = false;
    for (i, x) in v.iter().enumerate() {
        if i > 0 {
            s.push(' ');
        }
        if compound && is_compact(&x.kind) {
            write_compound(&mut s, &x.kind, opts);
        } else {
            write_value_into(&mut s, x, opts);
        }
        compound = matches!(&x.kind, ValueKind::Word(w) if w.starts_with("List<"));
    }
    s
}

/// One value as a token stream, precision 6.
pub fn write_value(v: &Value) -> String {
    let mut s = String::new();
    write_value_into(&mut s, v, &WriteOptions::default());
    s
}

fn is_compact(k: &ValueKind) -> bool {
    matches!(
        k,
        ValueKind::Scalars(_) | ValueKind::Labels(_) | ValueKind::Vectors(_) | ValueKind::List(_)
    )
}

fn push_scalar(s: &mut String, x: f64, opts: &WriteOptions) {
    s.push_str(&fmt_scalar(x, opts.precision));
}

fn push_vector(s: &mut String, v: &[f64; 3], opts: &WriteOptions) {
    s.push('(');
    for (i, x) in v.iter().enumerate() {
        if i > 0 {
            s.push(' ');
        }
        push_scalar(s, *x, opts);
    }
    s.push(')');
}

/// A `List<T>` after its type word: `N(a b)`, `N{v}`, or one element per line.
fn write_compound(s: &mut String, k: &ValueKind, opts: &WriteOptions) {
    // Elements as strings (compact forms).
    let elems: Vec<String> = match k {
        ValueKind::Scalars(v) => v.iter().map(|x| fmt_scalar(*x, opts.precision)).collect(),
        ValueKind::Labels(v) => v.iter().map(|x| x.to_string()).collect(),
        ValueKind::Vectors(v) => v
            .iter()
            .map(|x| {
                let mut t = String::new();
                push_vector(&mut t, x, opts);
                t
            })
            .collect(),
        ValueKind::List(v) => v
            .iter()
            .map(|x| {
                let mut t = String::new();
                write_value_into(&mut t, x, opts);
                t
            })
            .collect(),
        _ => unreachable!("write_compound on a non-list"),
    };
    let n = elems.len();
    if n > 1 && elems.iter().all(|e| *e == elems[0]) {
        let _ = write!(s, "{n}{{{}}}", elems[0]);
    } else if n <= SHORT_LIST_LEN {
        let _ = write!(s, "{n}({})", elems.join(" "));
    } else {
        let _ = write!(s, "\n{n}\n(\n");
        for e in &elems {
            s.push_str(e);
            s.push('\n');
        }
        s.push_str(")\n");
    }
}

/// OpenFOAM's `writeQuoted`: `"` and newlines are escaped with a backslash; other backslashes are
/// written as they are.
pub fn quote(text: &str) -> String {
    let mut s = String::with_capacity(text.len() + 2);
    s.push('"');
    let mut backslash = 0usize;
    for c in text.chars() {
        if c == '\\' {
            backslash += 1;
            continue;
        }
        if c == '\n' {
            backslash += 1;
        } else if c == '"' {
            backslash = 2 * backslash + 1;
        }
        for _ in 0..backslash {
            s.push('\\');
        }
        backslash = 0;
        s.push(c);
    }
    s.push('"');
    s
}

fn write_value_into(s: &mut String, v: &Value, opts: &WriteOptions) {
    match &v.kind {
        ValueKind::Word(w) => s.push_str(w),
        ValueKind::Str(t) => s.push_str(&quote(t)),
        ValueKind::Int(i) => {
            let _ = write!(s, "{i}");
        }
        ValueKind::Float(x) => push_scalar(s, *x, opts),
        ValueKind::List(l) => {
            s.push('(');
            for x in l {
                s.push(' ');
                write_value_into(s, x, opts);
            }
            s.push_str(" )");
        }
        ValueKind::Dict(d) => {
            s.push('{');
            for e in &d.entries {
                s.push(' ');
                write_inline_entry(s, e, opts);
            }
            s.push_str(" }");
        }
        ValueKind::Dimensions(d) => {
            s.push('[');
            for x in d {
                s.push(' ');
                push_scalar(s, *x, opts);
            }
            s.push_str(" ]");
        }
        ValueKind::Scalars(l) => {
            s.push('(');
            for x in l {
                s.push(' ');
                push_scalar(s, *x, opts);
            }
            s.push_str(" )");
        }
        ValueKind::Labels(l) => {
            s.push('(');
            for x in l {
                let _ = write!(s, " {x}");
            }
            s.push_str(" )");
        }
        ValueKind::Vectors(l) => {
            s.push('(');
            for x in l {
                s.push_str(" (");
                for c in x {
                    s.push(' ');
                    push_scalar(s, *c, opts);
                }
                s.push_str(" )");
            }
            s.push_str(" )");
        }
        ValueKind::LabelLists(l) => {
            s.push('(');
            for i in 0..l.len() {
                s.push_str(" (");
                for x in l.get(i) {
                    let _ = write!(s, " {x}");
                }
                s.push_str(" )");
            }
            s.push_str(" )");
        }
    }
}

/// An entry inside a dictionary written inline in a list: `key value ;` or `key { ... }`.
fn write_inline_entry(s: &mut String, e: &Entry, opts: &WriteOptions) {
    s.push_str(&e.key);
    match &e.kind {
        EntryKind::Dict(d) => {
            s.push_str(" {");
            for x in &d.entries {
                s.push(' ');
                write_inline_entry(s, x, opts);
            }
            s.push_str(" }");
        }
        EntryKind::Value(v) => {
            if !v.is_empty() {
                s.push(' ');
                s.push_str(&write_values_with(v, opts));
            }
            s.push_str(" ;");
        }
    }
}

/// A list in OpenFOAM's file layout (see [`write_entry_with`]); other values as tokens.
pub fn write_bare_list(s: &mut String, v: &Value, opts: &WriteOptions) {
    let mut lines: Vec<String> = Vec::new();
    match &v.kind {
        ValueKind::Labels(l) => lines.extend(l.iter().map(|x| x.to_string())),
        ValueKind::Scalars(l) => lines.extend(l.iter().map(|x| fmt_scalar(*x, opts.precision))),
        ValueKind::Vectors(l) => lines.extend(l.iter().map(|x| {
            let mut t = String::new();
            push_vector(&mut t, x, opts);
            t
        })),
        ValueKind::LabelLists(l) => lines.extend((0..l.len()).map(|i| {
            let f = l.get(i);
            let items: Vec<String> = f.iter().map(|x| x.to_string()).collect();
            format!("{}({})", f.len(), items.join(" "))
        })),
        ValueKind::List(l) => {
            let mut i = 0;
            let mut n = 0;
            while i < l.len() {
                n += 1;
                if let (ValueKind::Word(name), Some(ValueKind::Dict(d))) =
                    (&l[i].kind, l.get(i + 1).map(|x| &x.kind))
                {
                    lines.push(format!(
                        "    {name}\n    {{\n{}    }}",
                        write_entries_with(d, 2, opts)
                    ));
                    i += 2;
                } else {
                    let mut t = String::new();
                    write_value_into(&mut t, &l[i], opts);
                    lines.push(t);
                    i += 1;
                }
            }
            let _ = write!(s, "{n}\n(\n");
            for l in &lines {
                s.push_str(l);
                s.push('\n');
            }
            s.push_str(")\n");
            return;
        }
        _ => {
            write_value_into(s, v, opts);
            s.push('\n');
            return;
        }
    }
    let _ = write!(s, "{}\n(\n", lines.len());
    for l in &lines {
        s.push_str(l);
        s.push('\n');
    }
    s.push_str(")\n");
}
