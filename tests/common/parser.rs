//! Shared helpers for the parser tests.
#![allow(dead_code)]

use rarefoam::foam::{Dict, EntryKind, Value, ValueKind};
use std::path::Path;

pub fn parse(text: &str) -> Dict {
    Dict::parse_str(text, Path::new("test/dict")).unwrap_or_else(|e| panic!("parse failed:\n{e}"))
}

pub fn parse_err(text: &str) -> String {
    match Dict::parse_str(text, Path::new("test/dict")) {
        Ok(d) => panic!("expected an error, parsed: {d:?}"),
        Err(e) => e.to_string(),
    }
}

pub fn vals<'a>(d: &'a Dict, key: &str) -> &'a [Value] {
    d.values(key).unwrap_or_else(|e| panic!("{e}"))
}

pub fn kinds(v: &[Value]) -> Vec<&ValueKind> {
    v.iter().map(|x| &x.kind).collect()
}

pub fn is_dict(d: &Dict, key: &str) -> bool {
    matches!(d.get(key).map(|e| &e.kind), Some(EntryKind::Dict(_)))
}

/// A canonical form of dictionary content for semantic comparison: compact lists are expanded,
/// numbers are compared numerically (to the 6 significant digits OpenFOAM prints).
#[derive(Debug, Clone)]
pub enum Canon {
    Num(f64),
    Word(String),
    Str(String),
    List(Vec<Canon>),
    Dict(Vec<(String, CanonEntry)>),
    Dims(Vec<f64>),
}

#[derive(Debug, Clone)]
pub enum CanonEntry {
    Dict(Vec<(String, CanonEntry)>),
    Values(Vec<Canon>),
}

pub fn canon_dict(d: &Dict) -> Vec<(String, CanonEntry)> {
    d.entries
        .iter()
        .map(|e| {
            let c = match &e.kind {
                EntryKind::Dict(s) => CanonEntry::Dict(canon_dict(s)),
                EntryKind::Value(v) => CanonEntry::Values(canon_seq(v)),
            };
            (e.key.clone(), c)
        })
        .collect()
}

/// A token sequence; a count before a list of that length (`2 ( a b )`, as Debian prints
/// `2(a b)`) is folded into the list, as our parser stores `2(a b)`.
pub fn canon_seq(v: &[Value]) -> Vec<Canon> {
    let mut out: Vec<Canon> = Vec::with_capacity(v.len());
    for x in v {
        let c = canon_value(x);
        if let (Some(Canon::Num(n)), Canon::List(l)) = (out.last(), &c) {
            if *n >= 0.0
                && *n == l.len() as f64
                && matches!(
                    x.kind,
                    ValueKind::List(_)
                        | ValueKind::Scalars(_)
                        | ValueKind::Labels(_)
                        | ValueKind::Vectors(_)
                        | ValueKind::LabelLists(_)
                )
            {
                out.pop();
            }
        }
        out.push(c);
    }
    out
}

pub fn canon_value(v: &Value) -> Canon {
    use ValueKind as K;
    match &v.kind {
        K::Word(w) => Canon::Word(w.clone()),
        K::Str(s) => Canon::Str(s.clone()),
        K::Int(i) => Canon::Num(*i as f64),
        K::Float(x) => Canon::Num(*x),
        K::List(l) => Canon::List(canon_seq(l)),
        K::Dict(d) => Canon::Dict(canon_dict(d)),
        K::Dimensions(d) => Canon::Dims(d.clone()),
        K::Scalars(s) => Canon::List(s.iter().map(|x| Canon::Num(*x)).collect()),
        K::Labels(s) => Canon::List(s.iter().map(|x| Canon::Num(*x as f64)).collect()),
        K::Vectors(s) => Canon::List(
            s.iter()
                .map(|x| Canon::List(x.iter().map(|c| Canon::Num(*c)).collect()))
                .collect(),
        ),
        K::LabelLists(l) => Canon::List(
            (0..l.len())
                .map(|i| Canon::List(l.get(i).iter().map(|c| Canon::Num(*c as f64)).collect()))
                .collect(),
        ),
    }
}

/// Numbers agree to OpenFOAM's 6 printed significant digits.
pub fn num_eq(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= 6e-6 * a.abs().max(b.abs()) || (a.is_nan() && b.is_nan())
}

fn short(c: &Canon) -> String {
    let s = format!("{c:?}");
    if s.len() > 160 {
        format!("{}...", &s[..160])
    } else {
        s
    }
}

pub fn cmp_canon(a: &Canon, b: &Canon, path: &str) -> Result<(), String> {
    match (a, b) {
        (Canon::Num(x), Canon::Num(y)) if num_eq(*x, *y) => Ok(()),
        (Canon::Word(x), Canon::Word(y)) | (Canon::Str(x), Canon::Str(y)) if x == y => Ok(()),
        (Canon::Dims(x), Canon::Dims(y))
            if x.len() == y.len() && x.iter().zip(y).all(|(p, q)| num_eq(*p, *q)) =>
        {
            Ok(())
        }
        (Canon::List(x), Canon::List(y)) => cmp_seq(x, y, path),
        (Canon::Dict(x), Canon::Dict(y)) => cmp_dicts(x, y, path),
        _ => Err(format!("{path}: {} != {}", short(a), short(b))),
    }
}

pub fn cmp_seq(x: &[Canon], y: &[Canon], path: &str) -> Result<(), String> {
    if x.len() != y.len() {
        return Err(format!(
            "{path}: {} tokens != {} tokens: {:?} vs {:?}",
            x.len(),
            y.len(),
            x.iter().take(6).map(short).collect::<Vec<_>>(),
            y.iter().take(6).map(short).collect::<Vec<_>>()
        ));
    }
    for (i, (p, q)) in x.iter().zip(y).enumerate() {
        cmp_canon(p, q, &format!("{path}[{i}]"))?;
    }
    Ok(())
}

pub fn cmp_dicts(
    x: &[(String, CanonEntry)],
    y: &[(String, CanonEntry)],
    path: &str,
) -> Result<(), String> {
    let kx: Vec<&str> = x.iter().map(|e| e.0.as_str()).collect();
    let ky: Vec<&str> = y.iter().map(|e| e.0.as_str()).collect();
    if kx != ky {
        return Err(format!(
            "{path}: keywords differ:\n  ours:   {kx:?}\n  debian: {ky:?}"
        ));
    }
    for ((k, a), (_, b)) in x.iter().zip(y) {
        let p = format!("{path}/{k}");
        match (a, b) {
            (CanonEntry::Dict(a), CanonEntry::Dict(b)) => cmp_dicts(a, b, &p)?,
            (CanonEntry::Values(a), CanonEntry::Values(b)) => cmp_seq(a, b, &p)?,
            _ => return Err(format!("{p}: dictionary vs value")),
        }
    }
    Ok(())
}
