//! The FoamFile dictionary format: data model, typed accessors and the (nom) parser.
//!
//! A file parses into a [`Dict`]: an ordered list of [`Entry`]s. An entry is a keyword with either a
//! sub-dictionary or a primitive value, a stream of [`Value`]s (`blocks ( hex (0 1 2 3 4 5 6 7) (10 10
//! 1) simpleGrading (1 1 1) );` is one entry whose value holds one list). Every value keeps its
//! [`Loc`] so that physics configuration errors can name the file, line and key.
//!
//! Directives (`#include`, `#includeEtc`, `#inputMode`, `#remove`) and `$macro` substitution are
//! expanded while parsing, so the resulting tree is the expanded dictionary, as OpenFOAM's
//! `foamDictionary -expand` shows it. `#calc`, `#eval`, `#codeStream` are refused with an error.
//!
//! How the parser represents what it reads (see `dict_parse.rs` for the details):
//! - A list of plain numbers is always compact: `Labels` when all are integers, else `Scalars`
//!   (`(1 0 0)` is `Labels`; [`Value::as_vector`] and friends accept every list form). A list whose
//!   elements are all numeric lists is `LabelLists` when all are integers, else `Vectors` when all
//!   have 3 elements (else a generic `List`). A preceding `List<scalar|label|vector>` word, or the
//!   header `class` of a polyMesh file, fixes the compact type. `()` is an empty `List` (or the
//!   typed empty compact list in those contexts).
//! - A count prefix is part of the list, never a separate token: `3(1 2 3)` and `3\n(1 2 3)` are
//!   one list; in typed contexts a wrong count is an error. `N (` on one line is a number and then
//!   a list (blockMesh's `arc 2 3 (0 1 0)`), unless a `List<T>` word precedes.
//! - `N{v}` is expanded into N elements (compact for numbers and vectors).
//! - A quoted keyword is a pattern; its [`Entry::key`] keeps the quotes (`"(inlet|outlet)"`), see
//!   [`Dict::get_matching`]. A `#{ ... #}` verbatim block is a `Str`.
//! - A bare top-level list (polyMesh `points`, `faces`, `owner`, `boundary`) is the entry with the
//!   empty keyword `""`; a binary `faceCompactList` becomes one `LabelLists`.
//! - Repeated keywords follow `#inputMode` (default merge: a sub-dictionary given twice is merged,
//!   any other repeated keyword replaces the earlier entry in place), so no duplicates remain.

use super::error::{FoamError, Loc, Result};
use std::path::Path;

/// One value token (or a bracketed group) of a primitive entry.
#[derive(Clone, Debug)]
pub struct Value {
    pub kind: ValueKind,
    pub loc: Loc,
    /// A list written with its count in front (`3 (a b c)`, `loc` at the count). blockMesh needs
    /// it: in `arc 2 3 (x y z)` the `3` is a vertex label, not the point's count.
    pub counted: bool,
}

#[derive(Clone, Debug)]
pub enum ValueKind {
    /// An unquoted word: `wall`, `List<scalar>`, `nonuniform`, `uniform`, `-`...
    Word(String),
    /// A double-quoted string, without the quotes (escapes resolved).
    Str(String),
    /// A number written without `.`, `e` or `E` (an OpenFOAM label).
    Int(i64),
    /// Any other number.
    Float(f64),
    /// `( ... )`, `N( ... )`, `N{v}`: the elements in order. A list element may be a `Dict`
    /// (`boundary ( name { ... } )`).
    List(Vec<Value>),
    /// `{ ... }` appearing inside a list (a dictionary entry is an [`EntryKind::Dict`] instead).
    Dict(Dict),
    /// A dimension set `[0 1 -1 0 0 0 0]` (5 or 7 exponents; named forms `[m/s]` as written).
    Dimensions(Vec<f64>),
    /// Compact numeric list (from binary files, or a large ascii list of plain numbers).
    Scalars(Vec<f64>),
    /// Compact integer list.
    Labels(Vec<i64>),
    /// Compact list of 3-vectors (`( (x y z) ... )`, or binary `List<vector>`).
    Vectors(Vec<[f64; 3]>),
    /// Compact list of integer lists (`faceList`, `faceCompactList`, `labelListList`).
    LabelLists(LabelLists),
}

/// A list of integer lists stored compactly (faces of a mesh).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LabelLists {
    /// `offsets.len() == n + 1`, `offsets[0] == 0`; list `i` is `labels[offsets[i]..offsets[i+1]]`.
    pub offsets: Vec<usize>,
    pub labels: Vec<i64>,
}

impl LabelLists {
    pub fn len(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    pub fn get(&self, i: usize) -> &[i64] {
        &self.labels[self.offsets[i]..self.offsets[i + 1]]
    }
}

/// A keyword entry.
#[derive(Clone, Debug)]
pub struct Entry {
    pub key: String,
    pub key_loc: Loc,
    pub kind: EntryKind,
}

#[derive(Clone, Debug)]
pub enum EntryKind {
    Dict(Dict),
    /// The value tokens between the keyword and the `;`.
    Value(Vec<Value>),
}

/// An ordered dictionary. Later entries with the same keyword replace earlier ones (default
/// `#inputMode merge` semantics: a sub-dictionary given twice is merged).
#[derive(Clone, Debug)]
pub struct Dict {
    pub entries: Vec<Entry>,
    /// Where the dictionary starts (the file's start for a top-level dictionary).
    pub loc: Loc,
}

impl Dict {
    pub fn new(loc: Loc) -> Self {
        Dict {
            entries: Vec::new(),
            loc,
        }
    }

    /// Read and parse a file (`.gz` read transparently; if `path` does not exist but `path.gz` does,
    /// that one is read). `#include` paths are relative to the including file's directory.
    pub fn read(path: &Path) -> Result<Dict> {
        super::dict_parse::read_file(path)
    }

    /// Parse text; `name` is used as the file name in locations and for relative `#include`s.
    pub fn parse_str(text: &str, name: &Path) -> Result<Dict> {
        super::dict_parse::parse_text(text.to_string(), name)
    }

    pub fn get(&self, key: &str) -> Option<&Entry> {
        self.entries.iter().rev().find(|e| e.key == key)
    }

    pub fn contains(&self, key: &str) -> bool {
        self.get(key).is_some()
    }

    pub fn keys(&self) -> impl Iterator<Item = &str> {
        self.entries.iter().map(|e| e.key.as_str())
    }

    /// The entry, or an error naming the dictionary's file and the missing keyword.
    pub fn entry(&self, key: &str) -> Result<&Entry> {
        self.get(key).ok_or_else(|| {
            let msg = format!("required keyword '{key}' is missing from this dictionary");
            match self.near_miss(key) {
                // Point at the likely misspelling rather than at the start of the dictionary.
                Some(near) => FoamError::at_key(
                    &near.key_loc,
                    key,
                    format!("{msg}; found '{}' here: a misspelling?", near.key),
                ),
                None => FoamError::at_key(&self.loc, key, msg),
            }
        })
    }

    /// The entry whose keyword is closest to `key` (at most two edits, case-insensitive), used to
    /// point at a misspelt keyword when a required one is missing.
    fn near_miss(&self, key: &str) -> Option<&Entry> {
        let want = key.to_ascii_lowercase();
        self.entries
            .iter()
            .filter(|e| e.key != key && e.key != "FoamFile")
            .map(|e| (strsim::levenshtein(&want, &e.key.to_ascii_lowercase()), e))
            .filter(|(d, _)| match key.len() {
                0..=2 => *d == 0, // only a difference of case
                3..=5 => *d <= 1,
                _ => *d <= 2,
            })
            .min_by_key(|(d, _)| *d)
            .map(|(_, e)| e)
    }

    /// A required sub-dictionary.
    pub fn sub_dict(&self, key: &str) -> Result<&Dict> {
        let e = self.entry(key)?;
        match &e.kind {
            EntryKind::Dict(d) => Ok(d),
            EntryKind::Value(_) => Err(FoamError::at_key(
                &e.key_loc,
                key,
                "expected a sub-dictionary { ... }, found a value",
            )),
        }
    }

    /// An optional sub-dictionary (error if the keyword exists but holds a value).
    pub fn opt_sub_dict(&self, key: &str) -> Result<Option<&Dict>> {
        match self.get(key) {
            None => Ok(None),
            Some(_) => self.sub_dict(key).map(Some),
        }
    }

    /// The value tokens of a required primitive entry.
    pub fn values(&self, key: &str) -> Result<&[Value]> {
        let e = self.entry(key)?;
        match &e.kind {
            EntryKind::Value(v) => Ok(v),
            EntryKind::Dict(_) => Err(FoamError::at_key(
                &e.key_loc,
                key,
                "expected a value, found a sub-dictionary",
            )),
        }
    }

    /// The single value of a required primitive entry (error if it has none or several tokens).
    pub fn value(&self, key: &str) -> Result<&Value> {
        let e = self.entry(key)?;
        let v = self.values(key)?;
        match v {
            [one] => Ok(one),
            [] => Err(FoamError::at_key(
                &e.key_loc,
                key,
                "expected a value before ';'",
            )),
            [_, second, ..] => Err(FoamError::at_key(
                &second.loc,
                key,
                "expected a single value; found more tokens before ';'",
            )),
        }
    }

    /// Required typed lookup: `d.lookup::<f64>("deltaT")`.
    pub fn lookup<T: FromValue>(&self, key: &str) -> Result<T> {
        let v = self.value(key)?;
        T::from_value(v).map_err(|e| e.with_key(key))
    }

    /// Optional typed lookup; for non-physical settings only (physical parameters have no defaults).
    pub fn lookup_opt<T: FromValue>(&self, key: &str) -> Result<Option<T>> {
        if self.contains(key) {
            self.lookup(key).map(Some)
        } else {
            Ok(None)
        }
    }

    /// A required finite number > 0; the error names the key, says what it is (`what`: "a
    /// diameter") and shows the value found.
    pub fn lookup_positive(&self, key: &str, what: &str) -> Result<f64> {
        self.lookup_checked(
            key,
            |x| x > 0.0 && x.is_finite(),
            || format!("{what} must be positive (a finite number > 0)"),
        )
    }

    /// A required finite number >= 0.
    pub fn lookup_non_negative(&self, key: &str, what: &str) -> Result<f64> {
        self.lookup_checked(
            key,
            |x| x >= 0.0 && x.is_finite(),
            || format!("{what} must be non-negative (a finite number >= 0)"),
        )
    }

    /// A required number in the closed interval `[lo, hi]`.
    pub fn lookup_closed(&self, key: &str, lo: f64, hi: f64, what: &str) -> Result<f64> {
        self.lookup_checked(
            key,
            |x| (lo..=hi).contains(&x),
            || format!("{what} must lie in [{lo}, {hi}]"),
        )
    }

    /// A required number in the open interval `(lo, hi)`.
    pub fn lookup_open(&self, key: &str, lo: f64, hi: f64, what: &str) -> Result<f64> {
        self.lookup_checked(
            key,
            |x| x > lo && x < hi,
            || format!("{what} must lie in ({lo}, {hi})"),
        )
    }

    /// A required number that passes `ok`; otherwise an error at the value: "`rule()`; found x".
    pub fn lookup_checked(
        &self,
        key: &str,
        ok: impl Fn(f64) -> bool,
        rule: impl Fn() -> String,
    ) -> Result<f64> {
        let x: f64 = self.lookup(key)?;
        if ok(x) {
            Ok(x)
        } else {
            Err(FoamError::at_key(
                &self.value(key)?.loc,
                key,
                format!("{}; found {x}", rule()),
            ))
        }
    }

    /// A word entry that must be one of `choices`; the error lists the valid choices.
    pub fn lookup_choice<'a>(&self, key: &str, choices: &[&'a str]) -> Result<&'a str> {
        let v = self.value(key)?;
        let w = v.as_word().map_err(|e| e.with_key(key))?;
        choices.iter().copied().find(|c| *c == w).ok_or_else(|| {
            FoamError::at_key(
                &v.loc,
                key,
                format!(
                    "unknown choice '{w}'; valid choices: {}",
                    choices.join(", ")
                ),
            )
        })
    }
}

impl FoamError {
    /// Attach a keyword to a located error that has none yet.
    pub fn with_key(self, key: &str) -> Self {
        match self {
            FoamError::At {
                loc,
                key: None,
                message,
            } => FoamError::At {
                loc,
                key: Some(key.to_string()),
                message,
            },
            other => other,
        }
    }
}

impl Value {
    pub fn new(kind: ValueKind, loc: Loc) -> Self {
        Value {
            kind,
            loc,
            counted: false,
        }
    }

    /// A short description of what this value is, for "expected X, found Y" messages.
    pub fn describe(&self) -> String {
        match &self.kind {
            ValueKind::Word(w) => format!("word '{w}'"),
            ValueKind::Str(s) => format!("string \"{s}\""),
            ValueKind::Int(i) => format!("integer {i}"),
            ValueKind::Float(x) => format!("number {x}"),
            ValueKind::List(l) => format!("list of {} elements", l.len()),
            ValueKind::Dict(_) => "dictionary".to_string(),
            ValueKind::Dimensions(_) => "dimension set".to_string(),
            ValueKind::Scalars(l) => format!("list of {} numbers", l.len()),
            ValueKind::Labels(l) => format!("list of {} integers", l.len()),
            ValueKind::Vectors(l) => format!("list of {} vectors", l.len()),
            ValueKind::LabelLists(l) => format!("list of {} integer lists", l.len()),
        }
    }

    fn expected(&self, what: &str) -> FoamError {
        FoamError::at(
            &self.loc,
            format!("expected {what}, found {}", self.describe()),
        )
    }

    pub fn as_word(&self) -> Result<&str> {
        match &self.kind {
            ValueKind::Word(w) => Ok(w),
            _ => Err(self.expected("a word")),
        }
    }

    /// A word or a quoted string.
    pub fn as_text(&self) -> Result<&str> {
        match &self.kind {
            ValueKind::Word(w) | ValueKind::Str(w) => Ok(w),
            _ => Err(self.expected("a word or string")),
        }
    }

    pub fn as_f64(&self) -> Result<f64> {
        match self.kind {
            ValueKind::Int(i) => Ok(i as f64),
            ValueKind::Float(x) => Ok(x),
            _ => Err(self.expected("a number")),
        }
    }

    pub fn as_i64(&self) -> Result<i64> {
        match self.kind {
            ValueKind::Int(i) => Ok(i),
            _ => Err(self.expected("an integer")),
        }
    }

    /// A bracketed list's elements (compact numeric lists are expanded into values).
    pub fn as_list(&self) -> Result<std::borrow::Cow<'_, [Value]>> {
        use std::borrow::Cow;
        let loc = &self.loc;
        let mk = |k: ValueKind| Value::new(k, loc.clone());
        match &self.kind {
            ValueKind::List(l) => Ok(Cow::Borrowed(l)),
            // A compact list does not remember which elements were written as integers; a whole
            // number comes back as an integer so that `(10 10.5 1)` read as labels reports the
            // offending 10.5 rather than the 10 (a written `10.0` is taken as the label 10).
            ValueKind::Scalars(s) => Ok(Cow::Owned(
                s.iter()
                    .map(|&x| {
                        if x.fract() == 0.0 && x.abs() < 9.0e15 {
                            mk(ValueKind::Int(x as i64))
                        } else {
                            mk(ValueKind::Float(x))
                        }
                    })
                    .collect(),
            )),
            ValueKind::Labels(s) => Ok(Cow::Owned(
                s.iter().map(|x| mk(ValueKind::Int(*x))).collect(),
            )),
            ValueKind::Vectors(s) => Ok(Cow::Owned(
                s.iter()
                    .map(|v| {
                        mk(ValueKind::List(
                            v.iter().map(|x| mk(ValueKind::Float(*x))).collect(),
                        ))
                    })
                    .collect(),
            )),
            ValueKind::LabelLists(s) => Ok(Cow::Owned(
                (0..s.len())
                    .map(|i| {
                        mk(ValueKind::List(
                            s.get(i).iter().map(|x| mk(ValueKind::Int(*x))).collect(),
                        ))
                    })
                    .collect(),
            )),
            _ => Err(self.expected("a list ( ... )")),
        }
    }

    pub fn as_vector(&self) -> Result<[f64; 3]> {
        let l = self.as_list()?;
        if l.len() != 3 {
            return Err(self.expected("a vector (x y z)"));
        }
        Ok([l[0].as_f64()?, l[1].as_f64()?, l[2].as_f64()?])
    }

    pub fn as_scalar_list(&self) -> Result<Vec<f64>> {
        match &self.kind {
            ValueKind::Scalars(s) => Ok(s.clone()),
            ValueKind::Labels(s) => Ok(s.iter().map(|x| *x as f64).collect()),
            _ => self.as_list()?.iter().map(|v| v.as_f64()).collect(),
        }
    }

    pub fn as_label_list(&self) -> Result<Vec<i64>> {
        match &self.kind {
            ValueKind::Labels(s) => Ok(s.clone()),
            _ => self.as_list()?.iter().map(|v| v.as_i64()).collect(),
        }
    }

    pub fn as_vector_list(&self) -> Result<Vec<[f64; 3]>> {
        match &self.kind {
            ValueKind::Vectors(s) => Ok(s.clone()),
            // A list of integer triples (`((0 0 0) (1 0 0))`) is parsed as label lists.
            ValueKind::LabelLists(l) if l.offsets.windows(2).all(|w| w[1] - w[0] == 3) => Ok(l
                .labels
                .chunks_exact(3)
                .map(|c| [c[0] as f64, c[1] as f64, c[2] as f64])
                .collect()),
            _ => self.as_list()?.iter().map(|v| v.as_vector()).collect(),
        }
    }

    pub fn as_label_lists(&self) -> Result<LabelLists> {
        match &self.kind {
            ValueKind::LabelLists(s) => Ok(s.clone()),
            _ => {
                let mut out = LabelLists {
                    offsets: vec![0],
                    labels: Vec::new(),
                };
                for v in self.as_list()?.iter() {
                    out.labels.extend(v.as_label_list()?);
                    out.offsets.push(out.labels.len());
                }
                Ok(out)
            }
        }
    }
}

/// Conversion of a single value to a Rust type, with a located error.
pub trait FromValue: Sized {
    fn from_value(v: &Value) -> Result<Self>;
}

impl FromValue for f64 {
    fn from_value(v: &Value) -> Result<Self> {
        v.as_f64()
    }
}
impl FromValue for i64 {
    fn from_value(v: &Value) -> Result<Self> {
        v.as_i64()
    }
}
impl FromValue for usize {
    fn from_value(v: &Value) -> Result<Self> {
        let i = v.as_i64()?;
        usize::try_from(i).map_err(|_| {
            FoamError::at(
                &v.loc,
                format!("expected a non-negative integer, found {i}"),
            )
        })
    }
}
impl FromValue for String {
    fn from_value(v: &Value) -> Result<Self> {
        v.as_text().map(str::to_string)
    }
}
impl FromValue for bool {
    /// OpenFOAM's Switch: true/false, on/off, yes/no, y/n, t/f, none.
    fn from_value(v: &Value) -> Result<Self> {
        let w = v.as_text()?;
        match w {
            "true" | "on" | "yes" | "y" | "t" => Ok(true),
            "false" | "off" | "no" | "n" | "f" | "none" => Ok(false),
            _ => Err(FoamError::at(
                &v.loc,
                format!("expected a switch (true/false, on/off, yes/no), found '{w}'"),
            )),
        }
    }
}
impl FromValue for [f64; 3] {
    fn from_value(v: &Value) -> Result<Self> {
        v.as_vector()
    }
}

impl Entry {
    /// A quoted keyword (`"(inlet|outlet)"`) is a pattern, matched as a POSIX extended regular
    /// expression against the whole name; the key is stored with its quotes.
    pub fn is_pattern(&self) -> bool {
        self.key.len() >= 2 && self.key.starts_with('"') && self.key.ends_with('"')
    }

    /// The keyword without quotes (the pattern text for a pattern keyword).
    pub fn key_text(&self) -> &str {
        if self.is_pattern() {
            &self.key[1..self.key.len() - 1]
        } else {
            &self.key
        }
    }

    /// Does this entry's keyword match `name` (exactly, or as a pattern)?
    pub fn matches(&self, name: &str) -> bool {
        if self.is_pattern() {
            regex_match(self.key_text(), name)
        } else {
            self.key == name
        }
    }

    pub fn as_dict(&self) -> Option<&Dict> {
        match &self.kind {
            EntryKind::Dict(d) => Some(d),
            EntryKind::Value(_) => None,
        }
    }

    pub fn as_values(&self) -> Option<&[Value]> {
        match &self.kind {
            EntryKind::Value(v) => Some(v),
            EntryKind::Dict(_) => None,
        }
    }
}

impl Dict {
    /// OpenFOAM's lookup with patterns: an exact keyword first, then pattern keywords
    /// (`"(inlet|outlet)"`, `".*Wall"`), the last one given winning (as in boundaryField).
    pub fn get_matching(&self, name: &str) -> Option<&Entry> {
        self.get(name).or_else(|| {
            self.entries
                .iter()
                .rev()
                .find(|e| e.is_pattern() && e.matches(name))
        })
    }

    /// Scoped lookup as foamDictionary's `-entry` takes it: `a/b/c` (or `a.b.c` when no entry
    /// has that dotted name); patterns are matched.
    pub fn get_scoped(&self, path: &str) -> Option<&Entry> {
        if path.contains('/') {
            let mut cur = self;
            let parts: Vec<&str> = path.split('/').filter(|p| !p.is_empty()).collect();
            let (last, dirs) = parts.split_last()?;
            for p in dirs {
                cur = cur.get_matching(p)?.as_dict()?;
            }
            return cur.get_matching(last);
        }
        if let Some(e) = self.get(path) {
            return Some(e);
        }
        if !path.contains('.') {
            return self.get_matching(path);
        }
        // Dotted: the keyword may itself contain dots; try each split point.
        let mut idx = 0;
        while let Some(k) = path[idx..].find('.') {
            let split = idx + k;
            if let Some(d) = self.get_matching(&path[..split]).and_then(Entry::as_dict) {
                if let Some(e) = d.get_scoped(&path[split + 1..]) {
                    return Some(e);
                }
            }
            idx = split + 1;
        }
        self.get_matching(path)
    }

    /// Write the dictionary's entries in OpenFOAM's layout (see [`super::dict_write`]).
    pub fn to_foam_string(&self) -> String {
        super::dict_write::write_entries(self, 0)
    }
}

/// Full match of `text` by the POSIX extended regular expression `pattern` (the subset OpenFOAM
/// dictionaries use: literals, `.`, `[...]` classes, `*`, `+`, `?`, `{m,n}`, `|`, groups, `\`
/// escapes). An invalid pattern matches only itself literally.
///
/// The matcher backtracks; a nested quantifier (`(.*)+`, `.*+`) against a long keyword makes that
/// exponential, so it runs on a budget of [`REGEX_STEPS`] node visits. Past it, the answer comes from
/// the `regex` crate's linear-time automaton on `^(?:pattern)$` (a full match is the same yes/no
/// under POSIX's leftmost-longest and the crate's leftmost-first rules); a pattern the crate does
/// not take then matches nothing. (A 290-byte fuzz input with `".*+ "` hung the parser for minutes.)
pub fn regex_match(pattern: &str, text: &str) -> bool {
    match regex::parse(pattern) {
        Some(re) => {
            let t: Vec<char> = text.chars().collect();
            let budget = std::cell::Cell::new(REGEX_STEPS);
            let m = regex::match_alt(&re, &t, 0, &budget, &mut |p| p == t.len());
            if budget.get() > 0 {
                return m;
            }
            ::regex::Regex::new(&format!("^(?:{pattern})$")).is_ok_and(|r| r.is_match(text))
        }
        None => pattern == text,
    }
}

/// Node visits the backtracking matcher of [`regex_match`] may make for one keyword.
pub const REGEX_STEPS: u64 = 200_000;

mod regex {
    pub enum Node {
        Char(char),
        Any,
        Class(Vec<(char, char)>, bool),
        Group(Vec<Vec<Node>>),
        Repeat(Box<Node>, usize, usize),
        Start,
        End,
    }

    pub fn parse(p: &str) -> Option<Vec<Vec<Node>>> {
        let c: Vec<char> = p.chars().collect();
        let mut i = 0;
        let r = alt(&c, &mut i)?;
        (i == c.len()).then_some(r)
    }

    fn alt(c: &[char], i: &mut usize) -> Option<Vec<Vec<Node>>> {
        let mut alts = vec![Vec::new()];
        while *i < c.len() {
            match c[*i] {
                '|' => {
                    *i += 1;
                    alts.push(Vec::new());
                }
                ')' => break,
                _ => {
                    let atom = atom(c, i)?;
                    let atom = repeat(c, i, atom)?;
                    alts.last_mut()?.push(atom);
                }
            }
        }
        Some(alts)
    }

    fn atom(c: &[char], i: &mut usize) -> Option<Node> {
        let ch = c[*i];
        *i += 1;
        Some(match ch {
            '.' => Node::Any,
            '^' => Node::Start,
            '$' => Node::End,
            '(' => {
                let g = alt(c, i)?;
                if c.get(*i) != Some(&')') {
                    return None;
                }
                *i += 1;
                Node::Group(g)
            }
            '[' => {
                let mut neg = false;
                if c.get(*i) == Some(&'^') {
                    neg = true;
                    *i += 1;
                }
                let mut ranges = Vec::new();
                let mut first = true;
                loop {
                    let a = *c.get(*i)?;
                    if a == ']' && !first {
                        *i += 1;
                        break;
                    }
                    first = false;
                    *i += 1;
                    if c.get(*i) == Some(&'-') && c.get(*i + 1).is_some_and(|&b| b != ']') {
                        let b = c[*i + 1];
                        *i += 2;
                        ranges.push((a, b));
                    } else {
                        ranges.push((a, a));
                    }
                }
                Node::Class(ranges, neg)
            }
            '\\' => {
                let e = *c.get(*i)?;
                *i += 1;
                match e {
                    'd' => Node::Class(vec![('0', '9')], false),
                    'w' => Node::Class(vec![('a', 'z'), ('A', 'Z'), ('0', '9'), ('_', '_')], false),
                    's' => Node::Class(vec![(' ', ' '), ('\t', '\t'), ('\n', '\n')], false),
                    _ => Node::Char(e),
                }
            }
            '*' | '+' | '?' => return None,
            _ => Node::Char(ch),
        })
    }

    fn repeat(c: &[char], i: &mut usize, mut a: Node) -> Option<Node> {
        loop {
            let (lo, hi) = match c.get(*i) {
                Some('*') => (0, usize::MAX),
                Some('+') => (1, usize::MAX),
                Some('?') => (0, 1),
                Some('{') => {
                    let close = c[*i..].iter().position(|&x| x == '}')? + *i;
                    let body: String = c[*i + 1..close].iter().collect();
                    let (lo, hi) = match body.split_once(',') {
                        Some((a, "")) => (a.trim().parse().ok()?, usize::MAX),
                        Some((a, b)) => (a.trim().parse().ok()?, b.trim().parse().ok()?),
                        None => {
                            let n = body.trim().parse().ok()?;
                            (n, n)
                        }
                    };
                    *i = close;
                    (lo, hi)
                }
                _ => return Some(a),
            };
            *i += 1;
            a = Node::Repeat(Box::new(a), lo, hi);
        }
    }

    /// Node visits left; at 0 every match attempt fails at once.
    pub type Budget = std::cell::Cell<u64>;

    pub fn match_alt(
        alts: &[Vec<Node>],
        t: &[char],
        p: usize,
        b: &Budget,
        k: &mut dyn FnMut(usize) -> bool,
    ) -> bool {
        alts.iter().any(|seq| match_seq(seq, t, p, b, k))
    }

    fn match_seq(
        seq: &[Node],
        t: &[char],
        p: usize,
        b: &Budget,
        k: &mut dyn FnMut(usize) -> bool,
    ) -> bool {
        match seq.split_first() {
            None => k(p),
            Some((n, rest)) => match_node(n, t, p, b, &mut |q| match_seq(rest, t, q, b, k)),
        }
    }

    fn match_node(
        n: &Node,
        t: &[char],
        p: usize,
        b: &Budget,
        k: &mut dyn FnMut(usize) -> bool,
    ) -> bool {
        if b.get() == 0 {
            return false;
        }
        b.set(b.get() - 1);
        match n {
            Node::Char(c) => p < t.len() && t[p] == *c && k(p + 1),
            Node::Any => p < t.len() && k(p + 1),
            Node::Class(r, neg) => {
                p < t.len() && (r.iter().any(|&(a, b)| a <= t[p] && t[p] <= b) != *neg) && k(p + 1)
            }
            Node::Group(g) => match_alt(g, t, p, b, k),
            Node::Start => p == 0 && k(p),
            Node::End => p == t.len() && k(p),
            Node::Repeat(a, lo, hi) => {
                let r = Rep {
                    node: a,
                    lo: *lo,
                    hi: *hi,
                };
                rep(&r, t, p, 0, b, k)
            }
        }
    }

    /// A repetition being matched: the node repeated, at least `lo` and at most `hi` times.
    struct Rep<'a> {
        node: &'a Node,
        lo: usize,
        hi: usize,
    }

    /// Match `r` at `p` after `n` repetitions so far.
    fn rep(
        r: &Rep,
        t: &[char],
        p: usize,
        n: usize,
        b: &Budget,
        k: &mut dyn FnMut(usize) -> bool,
    ) -> bool {
        // Greedy: try one more repetition first (guarding against empty loops).
        if n < r.hi && match_node(r.node, t, p, b, &mut |q| q > p && rep(r, t, q, n + 1, b, k)) {
            return true;
        }
        n >= r.lo && k(p)
    }
}

impl Value {
    /// A list of `name { ... }` pairs (polyMesh `boundary`, blockMeshDict `boundary`, zones):
    /// the names and their dictionaries, in order; an error names the first element that is not
    /// a word followed by a dictionary.
    pub fn as_named_dicts(&self) -> Result<Vec<(&str, &Dict)>> {
        let ValueKind::List(l) = &self.kind else {
            return match &self.kind {
                ValueKind::Scalars(s) if s.is_empty() => Ok(Vec::new()),
                ValueKind::Labels(s) if s.is_empty() => Ok(Vec::new()),
                _ => Err(self.expected("a list of 'name { ... }' entries")),
            };
        };
        let mut out = Vec::with_capacity(l.len() / 2);
        let mut i = 0;
        while i < l.len() {
            let name = l[i].as_text().map_err(|_| {
                l[i].expected("a name before a dictionary in this list of 'name { ... }' entries")
            })?;
            match l.get(i + 1).map(|v| &v.kind) {
                Some(ValueKind::Dict(d)) => out.push((name, d)),
                _ => {
                    return Err(FoamError::at(
                        &l[i].loc,
                        format!("expected a dictionary {{ ... }} after '{name}' in this list"),
                    ))
                }
            }
            i += 2;
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Dict {
        Dict::parse_str(text, Path::new("test/dict")).expect("parses")
    }

    /// Nested quantifiers against a long keyword: the backtracking matcher would take 2^40 paths;
    /// on its budget the automaton answers, the same yes/no as the matcher where it finishes.
    #[test]
    fn nested_quantifiers_match_in_bounded_time() {
        let long = "geomtimePrecisarticleCountgeomtimePrecis";
        let t = std::time::Instant::now();
        assert!(!regex_match("(.*)+x", long));
        assert!(!regex_match(".*+ ", long));
        assert!(regex_match("(.*)+s", long));
        assert!(regex_match("(g|e|o|m|t|i|P|r|c|s|a|l|C|u|n)+", long));
        assert!(t.elapsed().as_secs_f64() < 2.0, "{:?}", t.elapsed());
        // Small cases agree between the two engines (the matcher finishes within its budget).
        for (p, x, m) in [
            ("(a*)+b", "aaab", true),
            ("(a|ab)(c|bcd)", "abcd", true),
            ("a{2,3}", "aaaa", false),
        ] {
            assert_eq!(regex_match(p, x), m, "{p} on {x}");
            let re = ::regex::Regex::new(&format!("^(?:{p})$")).unwrap();
            assert_eq!(re.is_match(x), m, "{p} on {x} (regex crate)");
        }
        // The fuzz input that hung the parser (CI, session 4; not UTF-8, so read as a file): it must
        // end, with an error or not.
        let bytes = include_bytes!("../../tests/fixtures/fuzz_dict_regex_hang.bin");
        let t = std::time::Instant::now();
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("dict"), bytes).unwrap();
        let _ = Dict::read(&dir.path().join("dict"));
        assert!(t.elapsed().as_secs_f64() < 2.0, "{:?}", t.elapsed());
    }

    #[test]
    fn missing_keyword_points_at_a_near_misspelling() {
        let d = parse("scale 1;\nvertice ((0 0 0));\nblocks ();\n");
        let msg = d.entry("vertices").unwrap_err().to_string();
        assert!(
            msg.starts_with("test/dict:2:1: keyword 'vertices'"),
            "{msg}"
        );
        assert!(msg.contains("found 'vertice' here"), "{msg}");
        // Nothing close: the error points at the dictionary, with no suggestion.
        let msg = d.entry("convertToMeters").unwrap_err().to_string();
        assert!(!msg.contains("misspelling"), "{msg}");
        // Short keywords need a close match: 'U' is not a misspelling of 'T'.
        let d = parse("U 1;\n");
        assert!(!d
            .entry("T")
            .unwrap_err()
            .to_string()
            .contains("misspelling"));
    }

    #[test]
    fn labels_in_a_mixed_numeric_list_report_the_non_integer() {
        let d = parse("n (10 10.5 1);\n");
        let l = d.value("n").unwrap().as_list().unwrap().into_owned();
        assert!(l[0].as_i64().is_ok());
        let msg = l[1].as_i64().unwrap_err().to_string();
        assert!(msg.contains("found number 10.5"), "{msg}");
        assert_eq!(l[1].as_f64().unwrap(), 10.5);
    }

    #[test]
    fn pathological_nesting_is_an_error_not_a_stack_overflow() {
        for text in [
            format!("x {}1{};", "(".repeat(20_000), ")".repeat(20_000)),
            format!("{}{}", "a { ".repeat(20_000), "} ".repeat(20_000)),
        ] {
            let e = Dict::parse_str(&text, Path::new("deep")).unwrap_err();
            assert!(e.to_string().contains("nested more than"), "{e}");
        }
        // 200 levels are fine.
        let text = format!("x {}1{};", "(".repeat(200), ")".repeat(200));
        assert!(Dict::parse_str(&text, Path::new("deep")).is_ok());
    }

    #[test]
    fn a_device_or_directory_is_refused_not_read_forever() {
        for p in ["/dev/zero", "/"] {
            let e = Dict::read(Path::new(p)).unwrap_err().to_string();
            assert!(e.contains("not a regular file"), "{e}");
        }
        let e = Dict::parse_str("#include \"/dev/zero\"\n", Path::new("d")).unwrap_err();
        assert!(e.to_string().contains("not a regular file"), "{e}");
    }

    #[test]
    fn a_number_beyond_the_double_range_is_an_error() {
        let e = Dict::parse_str("x 1e999;\n", Path::new("d")).unwrap_err();
        assert!(e.to_string().contains("out of the range"), "{e}");
        assert!(Dict::parse_str("x 1e300;\n", Path::new("d")).is_ok());
    }
}
