//! The FoamFile parser (nom for the lexemes, a recursive-descent driver for the structure).
//!
//! Design:
//! - The input is bytes: ascii files and binary files (`format binary;`) go through the same code;
//!   count-prefixed lists `N(...)` hold raw bytes in a binary file when the element type is known from
//!   the context (the header `class` for a bare top-level list, a preceding `List<scalar>` word).
//! - Directives and `$macro`s are expanded while parsing: the dictionaries under construction are
//!   kept on a stack, so a `$var` sees what was read before it, in its dictionary and the enclosing
//!   ones, like OpenFOAM's dictionary reader.
//! - Lists of plain numbers go straight into the compact variants (`Scalars`, `Labels`), lists of
//!   numeric lists into `Vectors` / `LabelLists`, without a [`Value`] per number.
//! - Locations are computed lazily from byte offsets (lines counted incrementally).
//!
//! Directives: `#include`, `#includeIfPresent`/`#sinclude` (relative to the including file; `$VAR`,
//! `$FOAM_CASE`, `<case>`, `<system>`, `<constant>`, `~` expanded), `#includeEtc`, `#includeFunc`
//! (v1912's `functionObjectList::readFunctionObject`: `<case>/system/NAME` or a file NAME under
//! `etc/caseDicts/postProcessing`, with positional and `key=value` arguments), `#inputMode`,
//! `#remove`, `#ifeq`/`#if`/`#elif`/`#else`/`#endif`. `#calc`, `#codeStream` (a C++ compiler) and
//! `#eval` (OpenFOAM's expression evaluator) are refused with an error naming file and line.
//!
//! `#includeEtc` and `#includeFunc` resolve against `$WM_PROJECT_DIR/etc` (or Debian's
//! `/usr/share/openfoam/etc` when `WM_PROJECT_DIR` is unset and that directory exists); OpenFOAM's
//! user and site etc directories are not searched.
//!
//! Where OpenFOAM is lenient we follow it: an undefined `$name` at keyword position is ignored
//! (with a warning on stderr); a count before a list that does not match, outside typed contexts,
//! is just a number.

use super::dict::{Dict, Entry, EntryKind, LabelLists, Value, ValueKind};
use super::error::{FoamError, Loc, Result, SourceFile};
use nom::bytes::complete::{tag, take_until, take_while};
use nom::IResult;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Read a file (`.gz` transparently; `path.gz` if `path` is absent) and parse it.
pub(crate) fn read_file(path: &Path) -> Result<Dict> {
    let (real, bytes) = read_bytes(path)?;
    parse_bytes(bytes, &real)
}

/// Parse text; `name` is the file name used in locations and for relative includes.
pub(crate) fn parse_text(text: String, name: &Path) -> Result<Dict> {
    let file = SourceFile::new(name, text);
    let mut ctx = Ctx::new(Loc::new(file.clone(), 1, 1));
    {
        let mut p = Parser::new(file.text.as_bytes(), file.clone(), name, true);
        p.parse_entries(&mut ctx, None)?;
    }
    Ok(ctx.finish())
}

/// Read the bytes of a file, trying `path.gz` if `path` does not exist; gunzip `*.gz`.
pub(crate) fn read_bytes(path: &Path) -> Result<(PathBuf, Vec<u8>)> {
    let real = if path.exists() {
        path.to_path_buf()
    } else {
        let mut gz = path.as_os_str().to_owned();
        gz.push(".gz");
        let gz = PathBuf::from(gz);
        if gz.exists() {
            gz
        } else {
            return Err(FoamError::file(
                path,
                "file not found (nor a gzipped version with .gz)",
            ));
        }
    };
    // A device or fifo (`#include "/dev/zero"`) would be read forever; a directory cannot be read.
    if !real.is_file() {
        return Err(FoamError::file(
            &real,
            "not a regular file: only files can be read as dictionaries",
        ));
    }
    let raw = std::fs::read(&real).map_err(|e| FoamError::io(&real, e))?;
    if real.extension().is_some_and(|e| e == "gz") || raw.starts_with(&[0x1f, 0x8b]) {
        let mut out = Vec::with_capacity(raw.len() * 4);
        flate2::read::MultiGzDecoder::new(&raw[..])
            .read_to_end(&mut out)
            .map_err(|e| FoamError::file(&real, format!("cannot gunzip: {e}")))?;
        Ok((real, out))
    } else {
        Ok((real, raw))
    }
}

fn parse_bytes(bytes: Vec<u8>, path: &Path) -> Result<Dict> {
    match String::from_utf8(bytes) {
        Ok(text) => parse_text(text, path),
        Err(e) => {
            // Binary content: the parser reads the raw bytes; the source text kept for error
            // messages has every non-ascii byte replaced by '?', so offsets stay the same.
            let bytes = e.into_bytes();
            let ascii: Vec<u8> = bytes
                .iter()
                .map(|&b| if b < 128 { b } else { b'?' })
                .collect();
            let text = String::from_utf8(ascii).expect("ascii is utf-8");
            let file = SourceFile::new(path, text);
            let mut ctx = Ctx::new(Loc::new(file.clone(), 1, 1));
            {
                let mut p = Parser::new(&bytes, file.clone(), path, true);
                p.parse_entries(&mut ctx, None)?;
            }
            Ok(ctx.finish())
        }
    }
}

/// The largest `N{value}` expanded (numbers, vectors), and for other values (each a full [`Value`]).
const MAX_UNIFORM: usize = 1 << 28;
const MAX_UNIFORM_GENERIC: usize = 1 << 20;

/// What a list's elements are, when the context says it.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Hint {
    None,
    Scalar,
    Label,
    Bool,
    Vector,
    /// A tensor-like type with this many scalar components (binary: stored flattened as Scalars).
    Components(usize),
    /// A list of integer lists (faceList, labelListList, cellList).
    LabelList,
    /// Two consecutive label lists: offsets and labels (faceCompactList).
    Compact,
}

impl Hint {
    fn from_list_word(w: &str) -> Hint {
        match w {
            "List<scalar>" => Hint::Scalar,
            "List<label>" => Hint::Label,
            "List<bool>" => Hint::Bool,
            "List<vector>" => Hint::Vector,
            "List<sphericalTensor>" => Hint::Components(1),
            "List<symmTensor>" => Hint::Components(6),
            "List<tensor>" => Hint::Components(9),
            _ => Hint::None,
        }
    }

    fn from_class(c: &str) -> Hint {
        match c {
            "labelList" | "labelField" => Hint::Label,
            "boolList" | "boolField" => Hint::Bool,
            "scalarList" | "scalarField" => Hint::Scalar,
            "vectorList" | "vectorField" | "pointField" | "vectorIOField" | "vectorIOList" => {
                Hint::Vector
            }
            "faceList" | "cellList" | "labelListList" => Hint::LabelList,
            "faceCompactList"
            | "cellCompactList"
            | "labelListListCompact"
            | "faceCompactIOList" => Hint::Compact,
            _ => Hint::None,
        }
    }
}

#[derive(Clone, Copy, Debug)]
struct Arch {
    label_bytes: usize,
    scalar_bytes: usize,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum InputMode {
    Merge,
    Overwrite,
    Protect,
    Warn,
    Error,
}

/// Parsing state shared across included files: the dictionaries under construction.
struct Ctx {
    stack: Vec<Dict>,
    /// The case directory (for `<case>`, `<system>`, `$FOAM_CASE`), from the top file's place.
    case_dir: PathBuf,
    mode: InputMode,
    include_depth: usize,
}

impl Ctx {
    fn new(loc: Loc) -> Self {
        let dir = loc
            .path()
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_else(|| PathBuf::from("."));
        Ctx {
            case_dir: guess_case_dir(&dir),
            stack: vec![Dict::new(loc)],
            mode: InputMode::Merge,
            include_depth: 0,
        }
    }

    fn finish(mut self) -> Dict {
        self.stack.pop().expect("top dictionary")
    }

    fn cur(&mut self) -> &mut Dict {
        self.stack.last_mut().expect("current dictionary")
    }

    /// Add an entry to the current dictionary under the current `#inputMode`.
    fn add(&mut self, e: Entry) -> Result<()> {
        let mode = self.mode;
        let d = self.cur();
        add_entry(d, e, mode)
    }
}

/// OpenFOAM's `dictionary::add` semantics (merge: a sub-dictionary given twice is merged, any other
/// repeated keyword replaces the earlier entry in place).
fn add_entry(d: &mut Dict, e: Entry, mode: InputMode) -> Result<()> {
    let Some(i) = d.entries.iter().position(|x| x.key == e.key) else {
        d.entries.push(e);
        return Ok(());
    };
    match mode {
        InputMode::Merge => match (&mut d.entries[i].kind, e.kind) {
            (EntryKind::Dict(old), EntryKind::Dict(new)) => merge_dict(old, new),
            (_, kind) => {
                d.entries[i] = Entry {
                    key: e.key,
                    key_loc: e.key_loc,
                    kind,
                }
            }
        },
        InputMode::Overwrite => d.entries[i] = e,
        InputMode::Protect => {}
        InputMode::Warn => {
            eprintln!(
                "warning: {}: keyword '{}' is already defined at {}; the new entry is ignored \
                 (#inputMode warn)",
                e.key_loc, e.key, d.entries[i].key_loc
            );
        }
        InputMode::Error => {
            return Err(FoamError::at_key(
                &e.key_loc,
                &e.key,
                format!(
                    "keyword '{}' is already defined at {} (#inputMode error)",
                    e.key, d.entries[i].key_loc
                ),
            ))
        }
    }
    Ok(())
}

/// Merge `new` into `old` (OpenFOAM's `dictionary::merge`).
pub(crate) fn merge_dict(old: &mut Dict, new: Dict) {
    for e in new.entries {
        // Merging never fails in Merge mode.
        let _ = add_entry(old, e, InputMode::Merge);
    }
}

/// Where skipping a conditional branch stopped.
enum Branch {
    Else,
    Elif,
    Endif,
}

/// An `#ifeq` operand.
enum Operand {
    Num(f64),
    Text(String),
}

/// Result of scanning a number.
enum Num {
    Int(i64),
    Float(f64),
}

/// Delimiters that end a number or a word.
#[inline]
fn is_delim(b: u8) -> bool {
    matches!(
        b,
        b' ' | b'\t'
            | b'\n'
            | b'\r'
            | b'\x0c'
            | b'\x0b'
            | b'('
            | b')'
            | b'{'
            | b'}'
            | b'['
            | b']'
            | b';'
            | b'"'
    )
}

#[inline]
fn is_ws(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\n' | b'\r' | b'\x0c' | b'\x0b')
}

/// Does a number start at `p`? (`[+-]?(digit|.digit)`)
#[inline]
fn number_starts(s: &[u8], p: usize) -> bool {
    let mut i = p;
    if i < s.len() && (s[i] == b'+' || s[i] == b'-') {
        i += 1;
    }
    if i < s.len() && s[i] == b'.' {
        i += 1;
    }
    i < s.len() && s[i].is_ascii_digit()
}

/// nom: a line comment (`// ...` up to, not including, the end of line).
fn line_comment(i: &[u8]) -> IResult<&[u8], &[u8]> {
    let (i, _) = tag("//")(i)?;
    take_while(|b| b != b'\n')(i)
}

/// nom: a block comment `/* ... */`.
fn block_comment(i: &[u8]) -> IResult<&[u8], &[u8]> {
    let (i, _) = tag("/*")(i)?;
    let (i, body) = take_until("*/")(i)?;
    let (i, _) = tag("*/")(i)?;
    Ok((i, body))
}

/// nom: a verbatim block `#{ ... #}` (the body, without the markers).
fn verbatim(i: &[u8]) -> IResult<&[u8], &[u8]> {
    let (i, _) = tag("#{")(i)?;
    let (i, body) = take_until("#}")(i)?;
    let (i, _) = tag("#}")(i)?;
    Ok((i, body))
}

/// Deepest nesting of lists and dictionaries accepted; real dictionaries stay below ten.
const MAX_NESTING: usize = 256;

struct Parser<'a> {
    s: &'a [u8],
    pos: usize,
    file: Arc<SourceFile>,
    dir: PathBuf,
    /// Lazy line tracking: the line number at byte `lpos`, and where that line starts.
    lpos: usize,
    lline: u32,
    lstart: usize,
    binary: Option<Arch>,
    class: Option<String>,
    /// The top-level file (its FoamFile header is kept; an included file's is dropped).
    is_top: bool,
    /// The next counted list is a bare top-level list (its count is checked).
    bare_pending: bool,
    /// The dictionary stack depth at this file's top level (1, or deeper for an include).
    base_depth: usize,
    /// Open `#if`/`#ifeq` branches being read: where the `#if` is, and the dictionary depth.
    conds: Vec<(usize, usize)>,
    /// Current depth of nested lists and dictionaries (see [`MAX_NESTING`]).
    nesting: usize,
}

impl<'a> Parser<'a> {
    fn new(s: &'a [u8], file: Arc<SourceFile>, path: &Path, is_top: bool) -> Self {
        let dir = path
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_else(|| PathBuf::from("."));
        Parser {
            s,
            pos: 0,
            file,
            dir,
            lpos: 0,
            lline: 1,
            lstart: 0,
            binary: None,
            class: None,
            is_top,
            bare_pending: false,
            base_depth: 1,
            nesting: 0,
            conds: Vec::new(),
        }
    }

    fn loc_at(&mut self, p: usize) -> Loc {
        let p = p.min(self.s.len());
        if p < self.lpos {
            self.lpos = 0;
            self.lline = 1;
            self.lstart = 0;
        }
        let seg = &self.s[self.lpos..p];
        let n = seg.iter().filter(|&&b| b == b'\n').count();
        if n > 0 {
            let last = seg.iter().rposition(|&b| b == b'\n').unwrap_or(0);
            self.lstart = self.lpos + last + 1;
        }
        self.lline += n as u32;
        self.lpos = p;
        Loc::new(self.file.clone(), self.lline, (p - self.lstart + 1) as u32)
    }

    fn loc(&mut self) -> Loc {
        self.loc_at(self.pos)
    }

    fn err_at(&mut self, p: usize, msg: impl Into<String>) -> FoamError {
        let l = self.loc_at(p);
        FoamError::at(&l, msg)
    }

    #[inline]
    fn peek(&self) -> Option<u8> {
        self.s.get(self.pos).copied()
    }

    /// Skip whitespace and comments.
    fn skip_ws(&mut self) -> Result<()> {
        let s = self.s;
        let mut p = self.pos;
        loop {
            while p < s.len() && is_ws(s[p]) {
                p += 1;
            }
            if p + 1 < s.len() && s[p] == b'/' {
                if s[p + 1] == b'/' {
                    let (rest, _) =
                        line_comment(&s[p..]).map_err(|_| self.err_at(p, "bad comment"))?;
                    p = s.len() - rest.len();
                    continue;
                }
                if s[p + 1] == b'*' {
                    match block_comment(&s[p..]) {
                        Ok((rest, _)) => {
                            p = s.len() - rest.len();
                            continue;
                        }
                        Err(_) => {
                            return Err(self
                                .err_at(p, "unterminated comment: this '/*' has no closing '*/'"))
                        }
                    }
                }
            }
            break;
        }
        self.pos = p;
        Ok(())
    }

    /// Scan a number at `pos` (which must satisfy `number_starts`): an error if it is number-like
    /// but malformed (`1.2.3`, `1e-XXX`). (`None` is never returned now; callers keep handling it
    /// as a word.)
    #[inline]
    fn scan_number(&mut self) -> Result<Option<Num>> {
        let s = self.s;
        let start = self.pos;
        let mut i = start;
        let neg = s[i] == b'-';
        if s[i] == b'-' || s[i] == b'+' {
            i += 1;
        }
        let dstart = i;
        let mut v: u64 = 0;
        while i < s.len() && s[i].is_ascii_digit() {
            v = v.wrapping_mul(10).wrapping_add((s[i] - b'0') as u64);
            i += 1;
        }
        let ndig = i - dstart;
        let ends = i >= s.len()
            || is_delim(s[i])
            || (s[i] == b'/' && i + 1 < s.len() && matches!(s[i + 1], b'/' | b'*'));
        if ends && ndig > 0 && ndig <= 18 {
            self.pos = i;
            let v = v as i64;
            return Ok(Some(Num::Int(if neg { -v } else { v })));
        }
        // General case: the run of number characters.
        let mut j = i;
        while j < s.len() && matches!(s[j], b'0'..=b'9' | b'.' | b'e' | b'E' | b'+' | b'-') {
            j += 1;
        }
        // As OpenFOAM's tokenizer: the number ends at the first character that cannot be part
        // of one (`2D` is the label 2 and the word D), and a run that does not parse is an error.
        let txt = std::str::from_utf8(&s[start..j]).unwrap_or("");
        let is_int = s[dstart..j].iter().all(|b| b.is_ascii_digit());
        if is_int {
            if let Ok(v) = txt.parse::<i64>() {
                self.pos = j;
                return Ok(Some(Num::Int(v)));
            }
        }
        match txt.parse::<f64>() {
            // A written number too large for a double (`1e999`) must not become inf silently.
            Ok(x) if x.is_infinite() => Err(self.err_at(
                start,
                format!("number '{txt}' is out of the range of a double (about 1.8e308)"),
            )),
            Ok(x) => {
                self.pos = j;
                Ok(Some(Num::Float(x)))
            }
            Err(_) => Err(self.err_at(start, format!("bad number '{txt}'"))),
        }
    }

    /// A word token at `pos` (may contain balanced parentheses: `div(phi,U)`).
    fn scan_word(&mut self) -> &'a str {
        let s = self.s;
        let start = self.pos;
        let mut i = start;
        let mut depth = 0usize;
        while i < s.len() {
            let b = s[i];
            if is_ws(b) || matches!(b, b'"' | b';' | b'{' | b'}') {
                break;
            }
            if b == b'/' && i + 1 < s.len() && matches!(s[i + 1], b'/' | b'*') {
                break;
            }
            if b == b'(' {
                depth += 1;
            } else if b == b')' {
                if depth == 0 {
                    break;
                }
                depth -= 1;
            }
            i += 1;
        }
        self.pos = i;
        // Non-utf8 bytes (only possible in a binary file) are replaced.
        std::str::from_utf8(&s[start..i]).unwrap_or("?")
    }

    /// A double-quoted string at `pos`; OpenFOAM's rules: `\"` is a quote, a backslash before a
    /// newline continues the line, other backslashes are kept.
    fn scan_string(&mut self) -> Result<String> {
        let s = self.s;
        let start = self.pos;
        let mut i = start + 1;
        let mut out = Vec::new();
        let mut escaped = false;
        while i < s.len() {
            let b = s[i];
            i += 1;
            match b {
                b'"' if escaped => {
                    // `\"`: the quote replaces the backslash.
                    out.pop();
                    out.push(b'"');
                    escaped = false;
                }
                b'"' => {
                    self.pos = i;
                    return Ok(String::from_utf8_lossy(&out).into_owned());
                }
                b'\\' => {
                    escaped = !escaped;
                    out.push(b);
                }
                b'\n' if escaped => {
                    // Backslash-newline: the newline is kept, the backslash dropped.
                    out.pop();
                    out.push(b);
                    escaped = false;
                }
                b'\n' => {
                    return Err(self.err_at(
                        start,
                        "unterminated string: this '\"' has no closing '\"' on its line \
                         (end a line with '\\' to continue a string)",
                    ))
                }
                _ => {
                    out.push(b);
                    escaped = false;
                }
            }
        }
        Err(self.err_at(
            start,
            "unterminated string: this '\"' has no closing '\"' before the end of the file",
        ))
    }

    /// Parse entries into the current dictionary (`ctx.stack.last()`) until `}` (when `open` is
    /// the position of the `{`) or the end of the input.
    fn parse_entries(&mut self, ctx: &mut Ctx, open: Option<usize>) -> Result<()> {
        let Some(at) = open else {
            return self.parse_entries_body(ctx, open);
        };
        self.enter(at)?;
        let r = self.parse_entries_body(ctx, open);
        self.nesting -= 1;
        r
    }

    fn parse_entries_body(&mut self, ctx: &mut Ctx, open: Option<usize>) -> Result<()> {
        loop {
            self.skip_ws()?;
            if matches!(self.peek(), None | Some(b'}')) {
                if let Some(&(at, depth)) = self.conds.last() {
                    if depth == ctx.stack.len() {
                        return Err(self.err_at(
                            at,
                            "this #if/#ifeq has no #endif before the end of its dictionary",
                        ));
                    }
                }
            }
            let Some(c) = self.peek() else {
                if let Some(o) = open {
                    return Err(self.err_at(
                        o,
                        "unclosed '{': this sub-dictionary is not closed by a '}' before the end \
                         of the file",
                    ));
                }
                return Ok(());
            };
            match c {
                b'}' => {
                    if open.is_some() {
                        self.pos += 1;
                        return Ok(());
                    }
                    return Err(
                        self.err_at(self.pos, "unexpected '}': no sub-dictionary is open here")
                    );
                }
                b';' => {
                    // A lone ';' is ignored, as OpenFOAM does.
                    self.pos += 1;
                }
                b'#' => self.directive(ctx)?,
                b'$' => self.key_variable(ctx)?,
                b')' => return Err(self.err_at(self.pos, "unexpected ')': no list is open here")),
                b'{' => {
                    return Err(self.err_at(
                        self.pos,
                        "unexpected '{': expected a keyword before a sub-dictionary",
                    ))
                }
                b'(' | b'0'..=b'9' | b'-' | b'+' | b'.'
                    if ctx.stack.len() == 1 && (c == b'(' || number_starts(self.s, self.pos)) =>
                {
                    self.bare_list(ctx)?
                }
                b'"' => {
                    // A pattern keyword keeps its quotes (written back as OpenFOAM writes it).
                    let kl = self.loc();
                    let s = self.scan_string()?;
                    self.entry_body(ctx, super::dict_write::quote(&s), kl)?;
                }
                b'[' | b'(' => {
                    return Err(self.err_at(
                        self.pos,
                        format!("expected a keyword, found '{}'", c as char),
                    ))
                }
                _ => {
                    if number_starts(self.s, self.pos) {
                        let p = self.pos;
                        let save = self.pos;
                        if self.scan_number()?.is_some() {
                            self.pos = save;
                            return Err(self.err_at(p, "expected a keyword, found a number"));
                        }
                    }
                    let kl = self.loc();
                    let w = self.scan_word().to_string();
                    self.entry_body(ctx, w, kl)?;
                }
            }
        }
    }

    /// After a keyword: a sub-dictionary `{ ... }` or values up to `;`.
    fn entry_body(&mut self, ctx: &mut Ctx, key: String, key_loc: Loc) -> Result<()> {
        self.skip_ws()?;
        if self.peek() == Some(b'{') {
            let open = self.pos;
            self.pos += 1;
            let dl = self.loc_at(open);
            ctx.stack.push(Dict::new(dl.clone()));
            let r = self.parse_entries(ctx, Some(open));
            let d = ctx.stack.pop().expect("pushed dictionary");
            // An unclosed '{' of this sub-dictionary: name it.
            r.map_err(|e| match &e {
                FoamError::At { loc, .. } if loc.line == dl.line && loc.col == dl.col => {
                    e.with_key(&key)
                }
                _ => e,
            })?;
            return self.finish_entry(ctx, key, key_loc, EntryKind::Dict(d));
        }
        let (vals, from_dict_var) = self.parse_values(ctx, &key, &key_loc)?;
        let mut vals = vals;
        if from_dict_var && vals.len() == 1 {
            match vals.pop() {
                Some(Value {
                    kind: ValueKind::Dict(d),
                    ..
                }) => return self.finish_entry(ctx, key, key_loc, EntryKind::Dict(d)),
                Some(v) => vals.push(v),
                None => {}
            }
        }
        self.finish_entry(ctx, key, key_loc, EntryKind::Value(vals))
    }

    fn finish_entry(
        &mut self,
        ctx: &mut Ctx,
        key: String,
        key_loc: Loc,
        kind: EntryKind,
    ) -> Result<()> {
        // The FoamFile header of this file (at its own top level): read; an included file's
        // header is dropped, as OpenFOAM does.
        if key == "FoamFile" && ctx.stack.len() == self.base_depth {
            if let EntryKind::Dict(h) = &kind {
                self.read_header(h)?;
            }
            if !self.is_top {
                return Ok(());
            }
        }
        ctx.add(Entry { key, key_loc, kind })
    }

    fn read_header(&mut self, h: &Dict) -> Result<()> {
        if let Some(c) = h.get("class") {
            if let EntryKind::Value(v) = &c.kind {
                if let Some(Ok(w)) = v.first().map(|x| x.as_text()) {
                    self.class = Some(w.to_string());
                }
            }
        }
        let fmt = h.get("format").and_then(|e| match &e.kind {
            EntryKind::Value(v) => v.first().and_then(|x| x.as_text().ok()).map(str::to_string),
            _ => None,
        });
        if fmt.as_deref() == Some("binary") {
            let mut arch = Arch {
                label_bytes: 4,
                scalar_bytes: 8,
            };
            if let Some(e) = h.get("arch") {
                if let EntryKind::Value(v) = &e.kind {
                    if let Some(Ok(a)) = v.first().map(|x| x.as_text()) {
                        let aloc = v[0].loc.clone();
                        for part in a.split(';') {
                            let part = part.trim();
                            if let Some(n) = part.strip_prefix("label=") {
                                arch.label_bytes = match n {
                                    "32" => 4,
                                    "64" => 8,
                                    _ => {
                                        return Err(FoamError::at_key(
                                            &aloc,
                                            "arch",
                                            format!("unsupported label size '{n}'; valid: 32, 64"),
                                        ))
                                    }
                                };
                            } else if let Some(n) = part.strip_prefix("scalar=") {
                                arch.scalar_bytes = match n {
                                    "32" => 4,
                                    "64" => 8,
                                    _ => {
                                        return Err(FoamError::at_key(
                                            &aloc,
                                            "arch",
                                            format!("unsupported scalar size '{n}'; valid: 32, 64"),
                                        ))
                                    }
                                };
                            } else if part == "MSB" {
                                return Err(FoamError::at_key(
                                    &aloc,
                                    "arch",
                                    "big-endian (MSB) binary files are not supported; valid: LSB",
                                ));
                            }
                        }
                    }
                }
            }
            self.binary = Some(arch);
        }
        Ok(())
    }

    /// Values up to the `;` ending an entry. The flag tells whether the values came from one `$var`
    /// (so that `key $dict;` becomes a dictionary entry).
    fn parse_values(
        &mut self,
        ctx: &mut Ctx,
        key: &str,
        key_loc: &Loc,
    ) -> Result<(Vec<Value>, bool)> {
        let mut vals: Vec<Value> = Vec::new();
        let mut hint = Hint::None;
        let mut last_end = self.pos;
        let mut only_var = true;
        let mut n_tokens = 0usize;
        loop {
            self.skip_ws()?;
            let Some(c) = self.peek() else {
                return Err(self.missing_semicolon(key, key_loc, last_end, "the end of the file"));
            };
            match c {
                b';' => {
                    self.pos += 1;
                    return Ok((vals, only_var && n_tokens == 1));
                }
                b'}' => {
                    return Err(self.missing_semicolon(key, key_loc, last_end, "'}'"));
                }
                b')' => {
                    return Err(self.err_at(
                        self.pos,
                        format!("unexpected ')' in entry '{key}': no list is open here"),
                    ))
                }
                _ => {
                    n_tokens += 1;
                    if c != b'$' {
                        only_var = false;
                    }
                    self.parse_value(ctx, &mut hint, &mut vals)?;
                    last_end = self.pos;
                }
            }
        }
    }

    fn missing_semicolon(&mut self, key: &str, key_loc: &Loc, at: usize, found: &str) -> FoamError {
        let l = self.loc_at(at);
        FoamError::at_key(
            &l,
            key,
            format!(
                "missing ';' at the end of entry '{key}' (keyword at line {}), found {found}",
                key_loc.line
            ),
        )
    }

    /// One value token (or bracketed group) appended to `out` (a `$var` may append several).
    fn parse_value(&mut self, ctx: &mut Ctx, hint: &mut Hint, out: &mut Vec<Value>) -> Result<()> {
        let c = self.peek().expect("caller checked");
        let start = self.pos;
        match c {
            b'(' => {
                let h = std::mem::replace(hint, Hint::None);
                let v = self.list(ctx, None, h, start)?;
                out.push(v);
            }
            b'[' => out.push(self.dimensions()?),
            b'"' => {
                let l = self.loc();
                let s = self.scan_string()?;
                out.push(Value::new(ValueKind::Str(s), l));
            }
            b'{' => {
                let l = self.loc();
                self.pos += 1;
                ctx.stack.push(Dict::new(l.clone()));
                let r = self.parse_entries(ctx, Some(start));
                let d = ctx.stack.pop().expect("pushed dictionary");
                r?;
                out.push(Value::new(ValueKind::Dict(d), l));
            }
            b'$' => {
                let l = self.loc();
                let raw = self.scan_variable()?;
                let name = expand_inner_vars(&ctx.stack, &raw, &l)?;
                self.expand_variable(ctx, &name, &l, out)?;
            }
            b'#' => {
                if self.s[start..].starts_with(b"#{") {
                    let l = self.loc();
                    match verbatim(&self.s[start..]) {
                        Ok((rest, body)) => {
                            self.pos = self.s.len() - rest.len();
                            out.push(Value::new(
                                ValueKind::Str(String::from_utf8_lossy(body).into_owned()),
                                l,
                            ));
                        }
                        Err(_) => {
                            return Err(self.err_at(
                                start,
                                "unterminated verbatim block: this '#{' has no closing '#}'",
                            ))
                        }
                    }
                } else {
                    self.pos += 1;
                    let w = self.scan_word().to_string();
                    return Err(self.refuse_directive(start, &w, true));
                }
            }
            _ if number_starts(self.s, self.pos) => {
                let l = self.loc();
                match self.scan_number()? {
                    Some(n) => {
                        // A count: `N(...)`, `N{v}`, `N (...)`.
                        if let Num::Int(count) = n {
                            if count >= 0 {
                                let after = self.pos;
                                self.skip_ws()?;
                                // `N(` and OpenFOAM's long-list layout `N\n(\n` are counts;
                                // otherwise (blockMesh's `arc 2 3 (0 1 0)`, also split over
                                // lines) it is a number before a list.
                                let counted = self.pos == after
                                    || (self.s[after..self.pos].contains(&b'\n')
                                        && self
                                            .s
                                            .get(self.pos + 1..)
                                            .unwrap_or_default()
                                            .iter()
                                            .find(|&&b| b != b' ' && b != b'\t')
                                            .is_none_or(|&b| b == b'\n' || b == b'\r'));
                                match self.peek() {
                                    Some(b'(') => {
                                        let h = std::mem::replace(hint, Hint::None);
                                        let bare = std::mem::take(&mut self.bare_pending);
                                        let lp = self.pos;
                                        // Typed contexts (a List<T> word, a polyMesh file's
                                        // list) check the count; elsewhere a count that does not
                                        // match is an ordinary number before a list, as in
                                        // OpenFOAM's token streams.
                                        if h != Hint::None || bare {
                                            let v = self.list(ctx, Some(count as usize), h, lp)?;
                                            out.push(Value {
                                                loc: l,
                                                counted: true,
                                                ..v
                                            });
                                            return Ok(());
                                        }
                                        let v = self.list(ctx, None, h, lp)?;
                                        if counted && list_len(&v.kind) == Some(count as usize) {
                                            out.push(Value {
                                                loc: l,
                                                counted: true,
                                                ..v
                                            });
                                        } else {
                                            out.push(Value::new(ValueKind::Int(count), l));
                                            out.push(v);
                                        }
                                        return Ok(());
                                    }
                                    Some(b'{') => {
                                        let h = std::mem::replace(hint, Hint::None);
                                        let v = self.uniform_list(ctx, count as usize, h, l)?;
                                        out.push(v);
                                        return Ok(());
                                    }
                                    _ => {
                                        self.pos = after;
                                    }
                                }
                            }
                            out.push(Value::new(ValueKind::Int(count), l));
                        } else if let Num::Float(x) = n {
                            out.push(Value::new(ValueKind::Float(x), l));
                        }
                        *hint = Hint::None;
                    }
                    None => {
                        let w = self.scan_word().to_string();
                        out.push(Value::new(ValueKind::Word(w), l));
                    }
                }
            }
            _ => {
                let l = self.loc();
                let w = self.scan_word();
                if w.is_empty() {
                    return Err(self.err_at(start, format!("unexpected '{}'", c as char)));
                }
                *hint = Hint::from_list_word(w);
                out.push(Value::new(ValueKind::Word(w.to_string()), l));
            }
        }
        Ok(())
    }

    /// `N{value}`: N copies (compact for numbers and vectors).
    fn uniform_list(&mut self, ctx: &mut Ctx, n: usize, hint: Hint, l: Loc) -> Result<Value> {
        let open = self.pos;
        if n > MAX_UNIFORM {
            return Err(FoamError::at(
                &l,
                format!("uniform list N{{value}} with N = {n}: more than {MAX_UNIFORM} elements"),
            ));
        }
        self.pos += 1;
        self.skip_ws()?;
        let mut one = Vec::new();
        let mut h = Hint::None;
        match self.peek() {
            None => {
                return Err(self.err_at(
                    open,
                    "unclosed '{': this uniform list N{value} is not closed",
                ))
            }
            Some(b'}') => {
                return Err(self.err_at(self.pos, "expected a value in N{value}, found '}'"))
            }
            _ => self.parse_value(ctx, &mut h, &mut one)?,
        }
        self.skip_ws()?;
        if self.peek() != Some(b'}') {
            return Err(self.err_at(
                open,
                "expected '}' after the value of this uniform list N{value}",
            ));
        }
        self.pos += 1;
        if one.len() != 1 {
            return Err(self.err_at(open, "expected a single value in N{value}"));
        }
        let v = one.pop().expect("one value");
        let kind = match (&v.kind, hint) {
            (ValueKind::Int(i), Hint::Scalar) => ValueKind::Scalars(vec![*i as f64; n]),
            (ValueKind::Int(i), _) => ValueKind::Labels(vec![*i; n]),
            (ValueKind::Float(x), _) => ValueKind::Scalars(vec![*x; n]),
            (ValueKind::Scalars(_), _) | (ValueKind::Labels(_), _) if s_len3(&v.kind) => {
                let a = v.as_vector()?;
                ValueKind::Vectors(vec![a; n])
            }
            _ => {
                if n > MAX_UNIFORM_GENERIC {
                    return Err(FoamError::at(
                        &l,
                        format!(
                            "uniform list N{{value}} of non-numeric values with N = {n}: more \
                             than {MAX_UNIFORM_GENERIC} elements"
                        ),
                    ));
                }
                ValueKind::List(vec![v.clone(); n])
            }
        };
        Ok(Value::new(kind, l))
    }

    /// `[0 1 -1 0 0 0 0]`
    fn dimensions(&mut self) -> Result<Value> {
        let open = self.pos;
        let l = self.loc();
        self.pos += 1;
        let mut dims = Vec::new();
        loop {
            self.skip_ws()?;
            match self.peek() {
                None => {
                    return Err(
                        self.err_at(open, "unclosed '[': this dimension set has no closing ']'")
                    )
                }
                Some(b']') => {
                    self.pos += 1;
                    break;
                }
                Some(_) if number_starts(self.s, self.pos) => match self.scan_number()? {
                    Some(Num::Int(i)) => dims.push(i as f64),
                    Some(Num::Float(x)) => dims.push(x),
                    None => return self.named_dimensions(open, l),
                },
                Some(_) => return self.named_dimensions(open, l),
            }
        }
        if dims.len() != 5 && dims.len() != 7 {
            return Err(FoamError::at(
                &l,
                format!(
                    "a dimension set has 5 or 7 exponents, found {} (valid: [kg m s K mol] or \
                     [kg m s K mol A cd])",
                    dims.len()
                ),
            ));
        }
        Ok(Value::new(ValueKind::Dimensions(dims), l))
    }

    /// A named dimension set `[m^2 s^-1]`, `[kg/m^3]`: converted to the 7 exponents.
    fn named_dimensions(&mut self, open: usize, l: Loc) -> Result<Value> {
        let s = self.s;
        let Some(k) = s[open..].iter().position(|&b| b == b']' || b == b'\n') else {
            return Err(self.err_at(open, "unclosed '[': this dimension set has no closing ']'"));
        };
        if s[open + k] != b']' {
            return Err(self.err_at(
                open,
                "unclosed '[': this dimension set has no closing ']' on its line",
            ));
        }
        let body = String::from_utf8_lossy(&s[open + 1..open + k]).into_owned();
        self.pos = open + k + 1;
        let dims = named_units(&body).map_err(|m| FoamError::at(&l, m))?;
        Ok(Value::new(ValueKind::Dimensions(dims.to_vec()), l))
    }

    /// A list starting at `(` (at `open`), with an optional count prefix.
    fn list(
        &mut self,
        ctx: &mut Ctx,
        count: Option<usize>,
        hint: Hint,
        open: usize,
    ) -> Result<Value> {
        self.enter(open)?;
        let r = self.list_body(ctx, count, hint, open);
        self.nesting -= 1;
        r
    }

    /// One more level of `(` or `{` nesting; refused past [`MAX_NESTING`] so that a pathological
    /// file gives an error instead of overflowing the stack of this recursive parser.
    fn enter(&mut self, open: usize) -> Result<()> {
        if self.nesting >= MAX_NESTING {
            return Err(self.err_at(
                open,
                format!("lists and dictionaries nested more than {MAX_NESTING} deep"),
            ));
        }
        self.nesting += 1;
        Ok(())
    }

    fn list_body(
        &mut self,
        ctx: &mut Ctx,
        count: Option<usize>,
        hint: Hint,
        open: usize,
    ) -> Result<Value> {
        let l = self.loc_at(open);
        self.pos = open + 1;
        if let (Some(arch), Some(n)) = (self.binary, count) {
            if hint != Hint::None && hint != Hint::LabelList && hint != Hint::Compact {
                let kind = self.binary_list(arch, n, hint, open)?;
                return Ok(Value::new(kind, l));
            }
        }
        let body = self.pos;
        if let Some(kind) = self.try_numeric_list(hint, open, count)? {
            self.check_count(count, &kind, open)?;
            return Ok(Value::new(kind, l));
        }
        self.pos = body;
        if let Some(kind) = self.try_tuple_list(hint, open, count)? {
            self.check_count(count, &kind, open)?;
            return Ok(Value::new(kind, l));
        }
        self.pos = body;
        // Generic list.
        let mut items = Vec::with_capacity(count.unwrap_or(0).min(1 << 16));
        let mut h = Hint::None;
        loop {
            self.skip_ws()?;
            match self.peek() {
                None => {
                    return Err(self.err_at(
                        open,
                        "unclosed '(': this list has no closing ')' before the end of the file",
                    ))
                }
                Some(b')') => {
                    self.pos += 1;
                    break;
                }
                Some(b';') => {
                    let ol = self.loc_at(open);
                    return Err(self.err_at(
                        self.pos,
                        format!(
                            "unexpected ';' inside the list opened at line {}, column {} \
                             (missing ')'?)",
                            ol.line, ol.col
                        ),
                    ));
                }
                Some(b'}') => {
                    let ol = self.loc_at(open);
                    return Err(self.err_at(
                        self.pos,
                        format!(
                            "unexpected '}}' inside the list opened at line {}, column {} \
                             (missing ')'?)",
                            ol.line, ol.col
                        ),
                    ));
                }
                Some(_) => self.parse_value(ctx, &mut h, &mut items)?,
            }
        }
        let kind = if items.is_empty() {
            match hint {
                Hint::Scalar | Hint::Components(_) => ValueKind::Scalars(Vec::new()),
                Hint::Label | Hint::Bool => ValueKind::Labels(Vec::new()),
                Hint::Vector => ValueKind::Vectors(Vec::new()),
                Hint::LabelList => ValueKind::LabelLists(LabelLists {
                    offsets: vec![0],
                    labels: Vec::new(),
                }),
                _ => ValueKind::List(items),
            }
        } else {
            ValueKind::List(items)
        };
        self.check_count(count, &kind, open)?;
        Ok(Value::new(kind, l))
    }

    /// A capacity for a list of `count` elements of at least `min_bytes` each in the input.
    fn reserve_for(&self, count: Option<usize>, min_bytes: usize) -> usize {
        count
            .unwrap_or(0)
            .min((self.s.len() - self.pos) / min_bytes)
    }

    fn check_count(&mut self, count: Option<usize>, kind: &ValueKind, open: usize) -> Result<()> {
        if let (Some(n), Some(len)) = (count, list_len(kind)) {
            if n != len {
                return Err(self.err_at(
                    open,
                    format!("the list's count says {n} elements but it holds {len}"),
                ));
            }
        }
        Ok(())
    }

    /// A list of plain numbers (at `pos`, just after the `(`), or `None` if something else is in
    /// it (then the caller rewinds).
    fn try_numeric_list(
        &mut self,
        hint: Hint,
        open: usize,
        count: Option<usize>,
    ) -> Result<Option<ValueKind>> {
        self.skip_ws()?;
        if !number_starts(self.s, self.pos) {
            return Ok(None);
        }
        // Reserve from the count (bounded by what the rest of the input can hold).
        let cap = self.reserve_for(count, 2);
        let mut nums = NumBuf::new(matches!(hint, Hint::Scalar | Hint::Components(_)), cap);
        loop {
            self.skip_ws()?;
            match self.peek() {
                Some(b')') => {
                    self.pos += 1;
                    break;
                }
                None => {
                    return Err(self.err_at(
                        open,
                        "unclosed '(': this list has no closing ')' before the end of the file",
                    ))
                }
                Some(_) if number_starts(self.s, self.pos) => match self.scan_number()? {
                    Some(n) => nums.push(n),
                    None => return Ok(None),
                },
                Some(_) => return Ok(None),
            }
        }
        Ok(Some(if nums.float_mode {
            ValueKind::Scalars(nums.floats)
        } else {
            ValueKind::Labels(nums.ints)
        }))
    }

    /// A list whose elements are all numeric lists `(a b c)` / `N(a b ...)`: `LabelLists` (all
    /// integers) or `Vectors` (all of length 3); `None` otherwise.
    fn try_tuple_list(
        &mut self,
        hint: Hint,
        open: usize,
        count: Option<usize>,
    ) -> Result<Option<ValueKind>> {
        let s = self.s;
        self.skip_ws()?;
        match self.peek() {
            Some(b'(') => {}
            Some(_) if number_starts(s, self.pos) => {}
            _ => return Ok(None),
        }
        // Reserve from the count: `N(...)` elements of (typically) 3 or 4 numbers.
        let cap = self.reserve_for(count, 8);
        let mut offsets: Vec<usize> = Vec::with_capacity(cap + 1);
        offsets.push(0);
        let vector_hint = hint == Hint::Vector;
        let mut nums = NumBuf::new(vector_hint, if vector_hint { 3 * cap } else { 4 * cap });
        let mut all3 = true;
        loop {
            self.skip_ws()?;
            let Some(c) = self.peek() else {
                return Err(self.err_at(
                    open,
                    "unclosed '(': this list has no closing ')' before the end of the file",
                ));
            };
            if c == b')' {
                self.pos += 1;
                break;
            }
            // Optional count.
            let mut cnt = None;
            if c != b'(' {
                if !number_starts(s, self.pos) {
                    return Ok(None);
                }
                match self.scan_number()? {
                    Some(Num::Int(n)) if n >= 0 => cnt = Some(n as usize),
                    _ => return Ok(None),
                }
                if self.peek() != Some(b'(') {
                    return Ok(None);
                }
            }
            let sub_open = self.pos;
            self.pos += 1;
            let before = nums.len();
            loop {
                // Inner loop: numbers up to ')'.
                while self.pos < s.len() && is_ws(s[self.pos]) {
                    self.pos += 1;
                }
                match self.peek() {
                    Some(b')') => {
                        self.pos += 1;
                        break;
                    }
                    Some(b'/') => {
                        self.skip_ws()?;
                        if self.peek() == Some(b'/') {
                            return Ok(None);
                        }
                    }
                    None => {
                        return Err(self.err_at(
                            sub_open,
                            "unclosed '(': this list has no closing ')' before the end of the file",
                        ))
                    }
                    Some(_) if number_starts(s, self.pos) => match self.scan_number()? {
                        Some(n) => nums.push(n),
                        None => return Ok(None),
                    },
                    Some(_) => return Ok(None),
                }
            }
            let now = nums.len();
            let len = now - before;
            if let Some(n) = cnt {
                if n != len {
                    return Err(self.err_at(
                        sub_open,
                        format!("the list's count says {n} elements but it holds {len}"),
                    ));
                }
            }
            if len != 3 {
                all3 = false;
            }
            offsets.push(now);
        }
        if !nums.float_mode && !vector_hint {
            return Ok(Some(ValueKind::LabelLists(LabelLists {
                offsets,
                labels: nums.ints,
            })));
        }
        if all3 {
            let floats = nums.into_floats();
            let v: Vec<[f64; 3]> = floats.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
            return Ok(Some(ValueKind::Vectors(v)));
        }
        Ok(None)
    }

    /// Raw bytes of a binary list of `n` elements (at `pos`, just after the `(`).
    fn binary_list(&mut self, arch: Arch, n: usize, hint: Hint, open: usize) -> Result<ValueKind> {
        let (elem, ncomp) = match hint {
            Hint::Label => (arch.label_bytes, 1),
            Hint::Bool => (1, 1),
            Hint::Scalar => (arch.scalar_bytes, 1),
            Hint::Vector => (arch.scalar_bytes, 3),
            Hint::Components(k) => (arch.scalar_bytes, k),
            _ => unreachable!("binary_list called with a non-contiguous hint"),
        };
        let nbytes = n
            .checked_mul(elem * ncomp)
            .ok_or_else(|| self.err_at(open, "binary list too long"))?;
        let start = self.pos;
        if start + nbytes >= self.s.len() + usize::from(nbytes == 0)
            && start + nbytes > self.s.len()
        {
            return Err(self.err_at(
                open,
                format!(
                    "binary list of {n} elements ({nbytes} bytes) runs past the end of the file"
                ),
            ));
        }
        let data = &self.s[start..start + nbytes];
        if self.s.get(start + nbytes) != Some(&b')') {
            return Err(self.err_at(
                open,
                format!(
                    "expected ')' after the {nbytes} bytes of this binary list of {n} elements \
                     (wrong element type or arch label/scalar size?)"
                ),
            ));
        }
        self.pos = start + nbytes + 1;
        let scal = |c: &[u8]| -> f64 {
            if c.len() == 8 {
                f64::from_le_bytes(c.try_into().expect("8 bytes"))
            } else {
                f32::from_le_bytes(c.try_into().expect("4 bytes")) as f64
            }
        };
        Ok(match hint {
            Hint::Label => {
                if elem == 4 {
                    ValueKind::Labels(
                        data.chunks_exact(4)
                            .map(|c| i32::from_le_bytes(c.try_into().expect("4 bytes")) as i64)
                            .collect(),
                    )
                } else {
                    ValueKind::Labels(
                        data.chunks_exact(8)
                            .map(|c| i64::from_le_bytes(c.try_into().expect("8 bytes")))
                            .collect(),
                    )
                }
            }
            Hint::Bool => ValueKind::Labels(data.iter().map(|&b| (b != 0) as i64).collect()),
            Hint::Vector => ValueKind::Vectors(
                data.chunks_exact(3 * elem)
                    .map(|c| {
                        [
                            scal(&c[..elem]),
                            scal(&c[elem..2 * elem]),
                            scal(&c[2 * elem..]),
                        ]
                    })
                    .collect(),
            ),
            _ => ValueKind::Scalars(data.chunks_exact(elem).map(scal).collect()),
        })
    }

    /// A bare top-level list (`N ( ... )` without a keyword): polyMesh files.
    fn bare_list(&mut self, ctx: &mut Ctx) -> Result<()> {
        let l = self.loc();
        let hint = self
            .class
            .as_deref()
            .map(Hint::from_class)
            .unwrap_or(Hint::None);
        let elem_hint = if hint == Hint::Compact {
            Hint::Label
        } else {
            hint
        };
        let mut vals = Vec::new();
        let mut h = elem_hint;
        self.bare_pending = true;
        self.parse_value(ctx, &mut h, &mut vals)?;
        self.bare_pending = false;
        if hint == Hint::Compact {
            // faceCompactList: offsets list, then labels list.
            self.skip_ws()?;
            if self.peek().is_some() && number_starts(self.s, self.pos) || self.peek() == Some(b'(')
            {
                let mut h = Hint::Label;
                self.parse_value(ctx, &mut h, &mut vals)?;
            }
            if vals.len() == 2 {
                let take = |v: &mut Value| match std::mem::replace(&mut v.kind, ValueKind::Int(0)) {
                    ValueKind::Labels(l) => Ok(l),
                    ValueKind::List(l) if l.is_empty() => Ok(Vec::new()),
                    other => Err(FoamError::at(
                        &v.loc,
                        format!(
                            "a compact list (faceCompactList) holds two label lists; found {}",
                            Value::new(other, v.loc.clone()).describe()
                        ),
                    )),
                };
                let offs = take(&mut vals[0])?;
                let labels = take(&mut vals[1])?;
                let ok = offs.first() == Some(&0)
                    && offs.windows(2).all(|w| w[0] <= w[1])
                    && offs.last().is_some_and(|&x| x as usize == labels.len());
                if !ok {
                    return Err(FoamError::at(
                        &vals[0].loc,
                        format!(
                            "inconsistent compact list: the {} offsets must start at 0, not \
                             decrease and end at the number of labels ({})",
                            offs.len(),
                            labels.len()
                        ),
                    ));
                }
                let ll = LabelLists {
                    offsets: offs.into_iter().map(|x| x as usize).collect(),
                    labels,
                };
                vals = vec![Value::new(ValueKind::LabelLists(ll), l.clone())];
            }
        }
        let d = ctx.cur();
        if let Some(e) = d.entries.iter_mut().find(|e| e.key.is_empty()) {
            if let EntryKind::Value(v) = &mut e.kind {
                v.extend(vals);
                return Ok(());
            }
        }
        d.entries.push(Entry {
            key: String::new(),
            key_loc: l,
            kind: EntryKind::Value(vals),
        });
        Ok(())
    }

    /// `$name` or `${name}` at `pos`; returns the name (scoping characters kept).
    fn scan_variable(&mut self) -> Result<String> {
        let start = self.pos;
        self.pos += 1;
        if self.peek() == Some(b'{') {
            let s = self.s;
            let mut depth = 0usize;
            let mut k = self.pos;
            while k < s.len() {
                match s[k] {
                    b'{' => depth += 1,
                    b'}' => {
                        depth -= 1;
                        if depth == 0 {
                            break;
                        }
                    }
                    b'\n' => k = s.len() - 1,
                    _ => {}
                }
                k += 1;
            }
            if k >= s.len() {
                return Err(self.err_at(start, "unclosed '${': no closing '}' on its line"));
            }
            let name = String::from_utf8_lossy(&s[self.pos + 1..k]).into_owned();
            self.pos = k + 1;
            return Ok(name);
        }
        let w = self.scan_word();
        if w.is_empty() {
            return Err(self.err_at(start, "expected a variable name after '$'"));
        }
        Ok(w.to_string())
    }

    /// `$var` in a value: the referenced entry's tokens (or a copy of the dictionary).
    fn expand_variable(
        &mut self,
        ctx: &mut Ctx,
        name: &str,
        l: &Loc,
        out: &mut Vec<Value>,
    ) -> Result<()> {
        match lookup_scoped(&ctx.stack, name) {
            Some(e) => match &e.kind {
                EntryKind::Value(v) => out.extend(v.iter().cloned()),
                EntryKind::Dict(d) => out.push(Value::new(ValueKind::Dict(d.clone()), l.clone())),
            },
            None => match std::env::var(name.trim_start_matches(':')) {
                Ok(v) if !v.is_empty() => out.push(Value::new(ValueKind::Word(v), l.clone())),
                _ => {
                    return Err(FoamError::at(
                        l,
                        format!(
                            "undefined variable '${name}': no such entry in this dictionary or \
                             the enclosing ones, and no such environment variable"
                        ),
                    ))
                }
            },
        }
        Ok(())
    }

    /// `$dict` at keyword position: merge a copy of the dictionary's entries into the current one.
    fn key_variable(&mut self, ctx: &mut Ctx) -> Result<()> {
        let l = self.loc();
        let raw = self.scan_variable()?;
        let name = expand_inner_vars(&ctx.stack, &raw, &l)?;
        let Some(e) = lookup_scoped(&ctx.stack, &name) else {
            // OpenFOAM ignores an undefined `$name` at keyword position; say so at least.
            eprintln!(
                "warning: {l}: '${name}' names no entry here or in the enclosing dictionaries; \
                 ignored (as OpenFOAM does)"
            );
            self.skip_ws()?;
            if self.peek() == Some(b';') {
                self.pos += 1;
            }
            return Ok(());
        };
        let EntryKind::Dict(d) = &e.kind else {
            return Err(FoamError::at(
                &l,
                format!(
                    "'${name}' at keyword position must name a sub-dictionary (its entries are \
                     inserted here); it names a value"
                ),
            ));
        };
        let d = d.clone();
        for e in d.entries {
            ctx.add(e)?;
        }
        self.skip_ws()?;
        if self.peek() == Some(b';') {
            self.pos += 1;
        }
        Ok(())
    }

    fn refuse_directive(&mut self, at: usize, name: &str, in_value: bool) -> FoamError {
        match name {
            "eval" => self.err_at(
                at,
                "#eval (OpenFOAM's built-in expression evaluator) is not supported: write the \
                 value out",
            ),
            "calc" | "codeStream" | "code" | "codeInclude" | "codeOptions" | "codeLibs" => self
                .err_at(
                    at,
                    format!(
                        "#{name} needs a C++ compiler (OpenFOAM compiles it at run time); it is \
                         not supported: write the value out"
                    ),
                ),
            _ => self.err_at(
                at,
                format!(
                    "unknown directive '#{name}'{}; valid directives: #include, \
                     #includeIfPresent, #sinclude, #includeEtc, #includeFunc, #inputMode, #remove, \
                     #ifeq, #if, #elif, #else, #endif (#calc, #codeStream, #eval are refused)",
                    if in_value { " in a value" } else { "" }
                ),
            ),
        }
    }

    /// A `#directive` at keyword position.
    fn directive(&mut self, ctx: &mut Ctx) -> Result<()> {
        let start = self.pos;
        if self.s[start..].starts_with(b"#{") {
            return Err(self.err_at(start, "unexpected verbatim block '#{' at keyword position"));
        }
        self.pos += 1;
        let name = self.scan_word().to_string();
        match name.as_str() {
            "include"
            | "includeIfPresent"
            | "sinclude"
            | "includeEtc"
            | "includeEtcIfPresent"
            | "sincludeEtc" => self.include_directive(ctx, start, &name)?,
            "includeFunc" => self.include_func_directive(ctx, start)?,
            "ifeq" | "if" => {
                let taken = if name == "ifeq" {
                    self.cond_ifeq(ctx)?
                } else {
                    self.cond_if(ctx)?
                };
                return self.enter_conditional(ctx, start, taken);
            }
            "elif" | "else" => return self.end_taken_branch(ctx, start, &name),
            "endif" => {
                match self.conds.last() {
                    Some(&(_, depth)) if depth == ctx.stack.len() => {
                        self.conds.pop();
                    }
                    _ => return Err(self.err_at(start, "#endif without an #if or #ifeq")),
                }
                return Ok(());
            }
            "inputMode" => self.input_mode_directive(ctx)?,
            "remove" => self.remove_directive(ctx, start)?,
            _ => return Err(self.refuse_directive(start, &name, false)),
        }
        self.skip_ws()?;
        if self.peek() == Some(b';') {
            self.pos += 1;
        }
        Ok(())
    }

    /// The file name after an include directive (quoted or a word; empty when none).
    fn directive_argument(&mut self) -> Result<String> {
        Ok(match self.peek() {
            Some(b'"') => self.scan_string()?,
            Some(_) => self.scan_word().to_string(),
            None => String::new(),
        })
    }

    /// `#include` and its variants (`IfPresent`/`sinclude`: optional; `Etc`: in OpenFOAM's etc
    /// directory).
    fn include_directive(&mut self, ctx: &mut Ctx, start: usize, name: &str) -> Result<()> {
        self.skip_ws()?;
        let fl = self.loc();
        let fname = self.directive_argument()?;
        if fname.is_empty() {
            return Err(self.err_at(start, format!("#{name}: expected a file name")));
        }
        let optional = matches!(
            name,
            "includeIfPresent" | "sinclude" | "includeEtcIfPresent" | "sincludeEtc"
        );
        let path = if name.contains("Etc") {
            match etc_dir() {
                Some(etc) => etc.join(&fname),
                None => {
                    return Err(FoamError::at(
                        &fl,
                        format!(
                            "#{name} \"{fname}\": the OpenFOAM etc directory is not known; set \
                             WM_PROJECT_DIR (e.g. WM_PROJECT_DIR=/usr/share/openfoam)"
                        ),
                    ))
                }
            }
        } else {
            self.include_path(ctx, &fname, &fl)?
        };
        self.include_file(ctx, &path, optional, &fl, name)
    }

    /// `#includeFunc NAME(args)`.
    fn include_func_directive(&mut self, ctx: &mut Ctx, start: usize) -> Result<()> {
        self.skip_ws()?;
        let fl = self.loc();
        let call = self.directive_argument()?;
        if call.is_empty() {
            return Err(self.err_at(start, "#includeFunc: expected a function name"));
        }
        let e = include_func(ctx, &call, &fl)?;
        ctx.add(e)
    }

    /// `#elif`/`#else` ending a branch that was taken: skip the others up to `#endif`.
    fn end_taken_branch(&mut self, ctx: &mut Ctx, start: usize, name: &str) -> Result<()> {
        match self.conds.last() {
            Some(&(_, depth)) if depth == ctx.stack.len() => {}
            _ => return Err(self.err_at(start, format!("#{name} without an #if or #ifeq"))),
        }
        let (open, _) = self.conds.pop().expect("checked");
        if name == "elif" {
            self.rest_of_line();
        }
        self.skip_branch(open, false)?;
        Ok(())
    }

    /// `#inputMode merge|overwrite|protect|warn|error|default`.
    fn input_mode_directive(&mut self, ctx: &mut Ctx) -> Result<()> {
        self.skip_ws()?;
        let ml = self.pos;
        let w = self.scan_word();
        ctx.mode = match w {
            "merge" | "default" => InputMode::Merge,
            "overwrite" => InputMode::Overwrite,
            "protect" => InputMode::Protect,
            "warn" => InputMode::Warn,
            "error" => InputMode::Error,
            _ => {
                return Err(self.err_at(
                    ml,
                    format!(
                        "#inputMode: unknown mode '{w}'; valid modes: merge, overwrite, protect, \
                         warn, error, default"
                    ),
                ))
            }
        };
        Ok(())
    }

    /// `#remove key` or `#remove (key "pattern" ...)`: drop the matching entries of the current
    /// dictionary.
    fn remove_directive(&mut self, ctx: &mut Ctx, start: usize) -> Result<()> {
        self.skip_ws()?;
        let mut vals = Vec::new();
        let mut h = Hint::None;
        if self.peek().is_none() {
            return Err(self.err_at(start, "#remove: expected a keyword or a list of keywords"));
        }
        self.parse_value(ctx, &mut h, &mut vals)?;
        let mut keys = Vec::new();
        for v in &vals {
            match &v.kind {
                ValueKind::List(l) => {
                    for x in l {
                        keys.push(remove_key(x)?);
                    }
                }
                _ => keys.push(remove_key(v)?),
            }
        }
        let d = ctx.cur();
        d.entries.retain(|e| {
            !keys.iter().any(|(k, pat)| {
                if *pat {
                    super::dict::regex_match(k, &e.key)
                } else {
                    e.key == *k
                }
            })
        });
        Ok(())
    }

    /// After a condition: read the taken branch normally (the matching `#else`/`#elif`/`#endif`
    /// ends it), or skip to the next branch.
    fn enter_conditional(&mut self, ctx: &mut Ctx, at: usize, taken: bool) -> Result<()> {
        let mut taken = taken;
        loop {
            if taken {
                self.conds.push((at, ctx.stack.len()));
                return Ok(());
            }
            match self.skip_branch(at, true)? {
                Branch::Else => taken = true,
                Branch::Elif => taken = self.cond_if(ctx)?,
                Branch::Endif => return Ok(()),
            }
        }
    }

    /// Skip tokens up to the `#else`/`#elif` (when `stop_at_else`) or `#endif` that matches the
    /// conditional opened at `at`; nested conditionals are skipped whole.
    fn skip_branch(&mut self, at: usize, stop_at_else: bool) -> Result<Branch> {
        let mut nest = 0usize;
        loop {
            self.skip_ws()?;
            let Some(c) = self.peek() else {
                return Err(self.err_at(at, "this #if/#ifeq has no matching #endif"));
            };
            match c {
                b'"' => {
                    self.scan_string()?;
                }
                b'#' if self.s[self.pos..].starts_with(b"#{") => {
                    let p = self.pos;
                    match verbatim(&self.s[p..]) {
                        Ok((rest, _)) => self.pos = self.s.len() - rest.len(),
                        Err(_) => {
                            return Err(self.err_at(
                                p,
                                "unterminated verbatim block: this '#{' has no closing '#}'",
                            ))
                        }
                    }
                }
                b'#' => {
                    self.pos += 1;
                    match self.scan_word() {
                        "if" | "ifeq" => nest += 1,
                        "endif" if nest == 0 => return Ok(Branch::Endif),
                        "endif" => nest -= 1,
                        "else" if nest == 0 && stop_at_else => return Ok(Branch::Else),
                        "elif" if nest == 0 && stop_at_else => return Ok(Branch::Elif),
                        _ => {}
                    }
                }
                _ => {
                    let before = self.pos;
                    self.scan_word();
                    if self.pos == before {
                        self.pos += 1;
                    }
                }
            }
        }
    }

    /// Skip to the end of the line.
    fn rest_of_line(&mut self) {
        while let Some(c) = self.peek() {
            self.pos += 1;
            if c == b'\n' {
                break;
            }
        }
    }

    /// `#if COND`: the rest of the line, expanded, as a switch (true/false, on/off, yes/no, a
    /// number: non-zero).
    fn cond_if(&mut self, ctx: &mut Ctx) -> Result<bool> {
        let at = self.pos;
        let mut vals = Vec::new();
        let mut h = Hint::None;
        loop {
            while matches!(self.peek(), Some(b' ' | b'\t' | b'\r')) {
                self.pos += 1;
            }
            match self.peek() {
                None | Some(b'\n') => break,
                Some(b'/') if matches!(self.s.get(self.pos + 1), Some(b'/' | b'*')) => {
                    self.skip_ws()?;
                    break;
                }
                Some(b';') => {
                    self.pos += 1;
                }
                Some(_) => self.parse_value(ctx, &mut h, &mut vals)?,
            }
        }
        match vals.as_slice() {
            [v] => match &v.kind {
                ValueKind::Int(i) => Ok(*i != 0),
                ValueKind::Float(x) => Ok(*x != 0.0),
                _ => <bool as super::dict::FromValue>::from_value(v).map_err(|_| {
                    FoamError::at(
                        &v.loc,
                        format!(
                            "#if: expected a switch (true/false, on/off, yes/no) or a number, \
                             found {}",
                            v.describe()
                        ),
                    )
                }),
            },
            _ => Err(self.err_at(
                at,
                format!(
                    "#if: expected one condition value on its line, found {}",
                    vals.len()
                ),
            )),
        }
    }

    /// `#ifeq A B`: equal as text (words, strings) or as numbers; a `$var` is the entry's first
    /// token, else the environment variable, else empty (as OpenFOAM's ifeqEntry does).
    fn cond_ifeq(&mut self, ctx: &mut Ctx) -> Result<bool> {
        let a = self.ifeq_operand(ctx)?;
        let b = self.ifeq_operand(ctx)?;
        Ok(match (&a, &b) {
            (Operand::Num(x), Operand::Num(y)) => x == y,
            (Operand::Text(x), Operand::Text(y)) => x == y,
            _ => false,
        })
    }

    fn ifeq_operand(&mut self, ctx: &mut Ctx) -> Result<Operand> {
        self.skip_ws()?;
        let at = self.pos;
        let from_value = |v: &Value| match &v.kind {
            ValueKind::Int(i) => Operand::Num(*i as f64),
            ValueKind::Float(x) => Operand::Num(*x),
            ValueKind::Word(w) | ValueKind::Str(w) => Operand::Text(w.clone()),
            _ => Operand::Text(super::dict_write::write_value(v)),
        };
        match self.peek() {
            None => Err(self.err_at(at, "#ifeq: expected two values to compare")),
            Some(b'$') => {
                let raw = self.scan_variable()?;
                let l = self.loc_at(at);
                let name = expand_inner_vars(&ctx.stack, &raw, &l).unwrap_or(raw);
                Ok(match lookup_scoped(&ctx.stack, &name).map(|e| &e.kind) {
                    Some(EntryKind::Value(v)) if !v.is_empty() => from_value(&v[0]),
                    _ => Operand::Text(std::env::var(&name).unwrap_or_default()),
                })
            }
            Some(_) => {
                let mut vals = Vec::new();
                let mut h = Hint::None;
                self.parse_value(ctx, &mut h, &mut vals)?;
                match vals.first() {
                    Some(v) => Ok(from_value(v)),
                    None => Err(self.err_at(at, "#ifeq: expected a value")),
                }
            }
        }
    }

    /// Expand `$VAR`, `<case>`, `<system>`, `<constant>`, `~` in an include file name and make it
    /// relative to the including file's directory.
    fn include_path(&self, ctx: &Ctx, fname: &str, fl: &Loc) -> Result<PathBuf> {
        let case_dir = ctx.case_dir.clone();
        let mut s = fname.to_string();
        for (tag, sub) in [
            ("<case>", ""),
            ("<system>", "system"),
            ("<constant>", "constant"),
        ] {
            if let Some(rest) = s.strip_prefix(tag) {
                let p = case_dir.join(sub);
                s = format!("{}{}", p.display(), rest);
            }
        }
        if let Some(rest) = s.strip_prefix("~/") {
            if let Ok(h) = std::env::var("HOME") {
                s = format!("{h}/{rest}");
            }
        }
        let s = expand_env(&s, &case_dir).map_err(|v| {
            FoamError::at(
                fl,
                format!("include file name '{fname}': unknown environment variable '${v}'"),
            )
        })?;
        let p = PathBuf::from(&s);
        Ok(if p.is_absolute() { p } else { self.dir.join(p) })
    }

    fn include_file(
        &mut self,
        ctx: &mut Ctx,
        path: &Path,
        optional: bool,
        fl: &Loc,
        directive: &str,
    ) -> Result<()> {
        let gz = {
            let mut g = path.as_os_str().to_owned();
            g.push(".gz");
            PathBuf::from(g)
        };
        if !path.exists() && !gz.exists() {
            if optional {
                return Ok(());
            }
            return Err(FoamError::at(
                fl,
                format!("#{directive}: cannot open include file {}", path.display()),
            ));
        }
        if ctx.include_depth >= 64 {
            return Err(FoamError::at(
                fl,
                "#include nested more than 64 deep (a file including itself?)",
            ));
        }
        let (real, bytes) = read_bytes(path)?;
        let text = String::from_utf8(bytes)
            .map_err(|_| FoamError::file(&real, "included file is not text (binary content)"))?;
        let file = SourceFile::new(&real, text);
        ctx.include_depth += 1;
        let mut p = Parser::new(file.text.as_bytes(), file.clone(), &real, false);
        p.base_depth = ctx.stack.len();
        let r = p.parse_entries(ctx, None);
        ctx.include_depth -= 1;
        r
    }
}

fn s_len3(k: &ValueKind) -> bool {
    match k {
        ValueKind::Scalars(s) => s.len() == 3,
        ValueKind::Labels(s) => s.len() == 3,
        _ => false,
    }
}

fn list_len(k: &ValueKind) -> Option<usize> {
    Some(match k {
        // `( name { ... } name { ... } )`: a keyword and its dictionary count as one element.
        ValueKind::List(l) => {
            l.len()
                - l.windows(2)
                    .filter(|w| {
                        matches!(w[1].kind, ValueKind::Dict(_))
                            && matches!(w[0].kind, ValueKind::Word(_) | ValueKind::Str(_))
                    })
                    .count()
        }
        ValueKind::Scalars(l) => l.len(),
        ValueKind::Labels(l) => l.len(),
        ValueKind::Vectors(l) => l.len(),
        ValueKind::LabelLists(l) => l.len(),
        _ => return None,
    })
}

/// A key of `#remove`: a word, or a quoted pattern (`true`).
fn remove_key(v: &Value) -> Result<(String, bool)> {
    match &v.kind {
        ValueKind::Word(w) => Ok((w.clone(), false)),
        ValueKind::Str(w) => Ok((w.clone(), true)),
        _ => Err(FoamError::at(
            &v.loc,
            format!("#remove: expected a keyword, found {}", v.describe()),
        )),
    }
}

/// The OpenFOAM etc directory for `#includeEtc`.
fn etc_dir() -> Option<PathBuf> {
    if let Ok(d) = std::env::var("WM_PROJECT_DIR") {
        if !d.is_empty() {
            return Some(PathBuf::from(d).join("etc"));
        }
    }
    let deb = PathBuf::from("/usr/share/openfoam/etc");
    deb.is_dir().then_some(deb)
}

/// The case directory for `<case>` and `$FOAM_CASE`: the parent of `system`/`constant`/a time dir.
fn guess_case_dir(dir: &Path) -> PathBuf {
    let mut d = dir.to_path_buf();
    for _ in 0..4 {
        if d.join("system").is_dir() || d.join("constant").is_dir() {
            return d;
        }
        match d.parent() {
            Some(p) if !p.as_os_str().is_empty() => d = p.to_path_buf(),
            _ => break,
        }
    }
    dir.parent()
        .filter(|p| !p.as_os_str().is_empty())
        .map(Path::to_path_buf)
        .unwrap_or_else(|| dir.to_path_buf())
}

/// Expand `$VAR` and `${VAR}` from the environment (`FOAM_CASE` defaults to the case directory).
fn expand_env(s: &str, case_dir: &Path) -> std::result::Result<String, String> {
    let mut out = String::new();
    let mut rest = s;
    while let Some(i) = rest.find('$') {
        out.push_str(&rest[..i]);
        let r = &rest[i + 1..];
        let (name, after) = if let Some(r2) = r.strip_prefix('{') {
            match r2.find('}') {
                Some(j) => (&r2[..j], &r2[j + 1..]),
                None => return Err(r.to_string()),
            }
        } else {
            let j = r
                .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                .unwrap_or(r.len());
            (&r[..j], &r[j..])
        };
        match std::env::var(name) {
            Ok(v) => out.push_str(&v),
            Err(_) if name == "FOAM_CASE" => out.push_str(&case_dir.display().to_string()),
            Err(_) => return Err(name.to_string()),
        }
        rest = after;
    }
    out.push_str(rest);
    Ok(out)
}

/// Where a scoped lookup currently is: a level of the stack under construction, or a finished
/// sub-dictionary below it.
fn lookup_scoped<'d>(stack: &'d [Dict], name: &str) -> Option<&'d Entry> {
    // The chain of dictionaries from the top to the current one.
    let mut chain: Vec<&'d Dict> = stack.iter().collect();
    if name.contains('/') {
        let mut parts: Vec<&str> = name.split('/').collect();
        if name.starts_with('/') {
            chain.truncate(1);
            parts.remove(0);
        }
        let last = parts.pop()?;
        let mut first = true;
        for p in parts {
            match p {
                "" | "." => {}
                ".." => {
                    if chain.len() <= 1 {
                        return None;
                    }
                    chain.pop();
                }
                _ => {
                    let cur = *chain.last()?;
                    let e = if first {
                        find_up(&chain, p)?
                    } else {
                        cur.get_matching(p)?
                    };
                    match &e.kind {
                        EntryKind::Dict(d) => chain.push(d),
                        EntryKind::Value(_) => return None,
                    }
                }
            }
            first = false;
        }
        if first {
            return find_up(&chain, last);
        }
        return chain.last()?.get_matching(last);
    }
    let mut n = name;
    if let Some(r) = n.strip_prefix(':').or_else(|| n.strip_prefix('^')) {
        chain.truncate(1);
        n = r;
        return dot_scoped(&chain, n, false);
    }
    dot_scoped(&chain, n, true)
}

fn find_up<'d>(chain: &[&'d Dict], key: &str) -> Option<&'d Entry> {
    chain.iter().rev().find_map(|d| d.get_matching(key))
}

/// OpenFOAM's dot-scoped search: `a.b.c`, `..a` (parent), `.a` (this dictionary only); a keyword
/// that itself contains dots (`a.b` as one keyword) is found too.
fn dot_scoped<'d>(chain: &[&'d Dict], name: &str, recursive: bool) -> Option<&'d Entry> {
    let mut chain: Vec<&'d Dict> = chain.to_vec();
    let mut n = name;
    let mut recursive = recursive;
    if let Some(r) = n.strip_prefix('.') {
        recursive = false;
        n = r;
        while let Some(r2) = n.strip_prefix('.') {
            if chain.len() <= 1 {
                return None;
            }
            chain.pop();
            n = r2;
        }
    }
    let find = |chain: &[&'d Dict], k: &str| {
        if recursive {
            find_up(chain, k)
        } else {
            chain.last().and_then(|d| d.get_matching(k))
        }
    };
    if !n.contains('.') {
        return find(&chain, n);
    }
    // Whole keyword first, then the longest prefixes that are sub-dictionaries.
    if let Some(e) = find(&chain, n) {
        return Some(e);
    }
    let mut idx = 0;
    while let Some(k) = n[idx..].find('.') {
        let split = idx + k;
        let head = &n[..split];
        if let Some(e) = find(&chain, head) {
            if let EntryKind::Dict(d) = &e.kind {
                return dot_scoped(&[d], &n[split..], false);
            }
        }
        idx = split + 1;
    }
    None
}

/// Exponents [kg m s K mol A cd] of a named unit expression: `m^2 s^-1`, `kg/m^3`, `N`, `Pa`.
fn named_units(body: &str) -> std::result::Result<[f64; 7], String> {
    let mut total = [0.0; 7];
    let mut sign = 1.0;
    // `/` divides by the rest (OpenFOAM: everything after '/' is in the denominator).
    let spaced = body.replace('/', " / ").replace('*', " ");
    for tok in spaced.split_whitespace() {
        if tok == "/" {
            sign = -1.0;
            continue;
        }
        let (name, pow) = match tok.split_once('^') {
            Some((n, p)) => (
                n,
                p.parse::<f64>()
                    .map_err(|_| format!("bad exponent '{p}' in dimension set [{body}]"))?,
            ),
            None => (tok, 1.0),
        };
        let u: [f64; 7] = match name {
            "kg" => [1., 0., 0., 0., 0., 0., 0.],
            "m" => [0., 1., 0., 0., 0., 0., 0.],
            "s" => [0., 0., 1., 0., 0., 0., 0.],
            "K" => [0., 0., 0., 1., 0., 0., 0.],
            "mol" => [0., 0., 0., 0., 1., 0., 0.],
            "A" => [0., 0., 0., 0., 0., 1., 0.],
            "cd" => [0., 0., 0., 0., 0., 0., 1.],
            "N" => [1., 1., -2., 0., 0., 0., 0.],
            "Pa" => [1., -1., -2., 0., 0., 0., 0.],
            "J" => [1., 2., -2., 0., 0., 0., 0.],
            "W" => [1., 2., -3., 0., 0., 0., 0.],
            "Hz" => [0., 0., -1., 0., 0., 0., 0.],
            "kmol" => [0., 0., 0., 0., 1., 0., 0.],
            _ => {
                return Err(format!(
                    "unknown unit '{name}' in dimension set [{body}]; valid units: kg m s K mol A \
                     cd N Pa J W Hz (or write the exponents [0 2 -1 0 0 0 0])"
                ))
            }
        };
        for i in 0..7 {
            total[i] += sign * pow * u[i];
        }
    }
    Ok(total)
}

/// Expand `$x` / `${x}` inside a variable name (`${:$LESModel}`, `${_${FOAM_EXECUTABLE}}`): from
/// a single-token entry, else from the environment.
fn expand_inner_vars(stack: &[Dict], raw: &str, l: &Loc) -> Result<String> {
    if !raw.contains('$') {
        return Ok(raw.to_string());
    }
    let mut out = String::new();
    let mut rest = raw;
    while let Some(i) = rest.find('$') {
        out.push_str(&rest[..i]);
        let r = &rest[i + 1..];
        let (name, after) = if let Some(r2) = r.strip_prefix('{') {
            // Matching brace.
            let mut depth = 1;
            let mut end = None;
            for (j, c) in r2.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' => {
                        depth -= 1;
                        if depth == 0 {
                            end = Some(j);
                            break;
                        }
                    }
                    _ => {}
                }
            }
            let j = end.ok_or_else(|| FoamError::at(l, format!("unclosed '${{' in '{raw}'")))?;
            (expand_inner_vars(stack, &r2[..j], l)?, &r2[j + 1..])
        } else {
            let j = r
                .find(|c: char| c == '$' || c == '}' || c.is_whitespace())
                .unwrap_or(r.len());
            (r[..j].to_string(), &r[j..])
        };
        let value = match lookup_scoped(stack, &name).map(|e| &e.kind) {
            Some(EntryKind::Value(v)) if v.len() == 1 => match &v[0].kind {
                ValueKind::Word(w) | ValueKind::Str(w) => w.clone(),
                ValueKind::Int(i) => i.to_string(),
                _ => String::new(),
            },
            _ => std::env::var(&name).unwrap_or_default(),
        };
        if value.is_empty() {
            return Err(FoamError::at(
                l,
                format!("undefined variable '${name}' inside '${{{raw}}}'"),
            ));
        }
        out.push_str(&value);
        rest = after;
    }
    out.push_str(rest);
    Ok(out)
}

/// `#includeFunc name(arg, key=value)`, as OpenFOAM v1912's `functionObjectList::
/// readFunctionObject`: the function's file (`<case>/system/name`, else a file `name` under
/// `etc/caseDicts/postProcessing`) is read as a dictionary of its own; named arguments are set as
/// entries; one positional argument sets `field` and `fields`, several set `fields`; the result is
/// the sub-dictionary `name(args)` of the current dictionary.
fn include_func(ctx: &Ctx, call: &str, fl: &Loc) -> Result<Entry> {
    // Split the call into the name, positional and named arguments.
    let valid = |t: &str| -> String {
        t.chars()
            .filter(|c| !c.is_whitespace() && !matches!(c, '"' | '\'' | '/' | ';' | '{' | '}'))
            .collect()
    };
    let mut name = valid(call);
    let mut args: Vec<String> = Vec::new();
    let mut named: Vec<(String, String)> = Vec::new();
    let mut level = 0;
    let mut start = 0;
    let mut arg_name: Option<String> = None;
    for (i, c) in call.char_indices() {
        match c {
            '(' => {
                if level == 0 {
                    name = valid(&call[start..i]);
                    start = i + 1;
                }
                level += 1;
            }
            ',' | ')' => {
                if level == 1 {
                    let text = &call[start..i];
                    match arg_name.take() {
                        Some(k) => named.push((k, text.to_string())),
                        None => args.push(valid(text)),
                    }
                    start = i + 1;
                }
                if c == ')' {
                    if level == 1 {
                        break;
                    }
                    level -= 1;
                }
            }
            '=' if level == 1 => {
                arg_name = Some(valid(&call[start..i]));
                start = i + 1;
            }
            _ => {}
        }
    }
    args.retain(|a| !a.is_empty());
    let path = find_function_file(&ctx.case_dir, &name).ok_or_else(|| {
        FoamError::at(
            fl,
            format!(
                "#includeFunc {call}: no function object file '{name}' in {}/system or under \
                 the OpenFOAM etc directory's caseDicts/postProcessing (set WM_PROJECT_DIR)",
                ctx.case_dir.display()
            ),
        )
    })?;
    let mut funcs = read_file(&path)?;
    funcs.entries.retain(|e| e.key != "FoamFile");
    let mut func = match funcs.get(&name).and_then(Entry::as_dict) {
        Some(d) => d.clone(),
        None => funcs,
    };
    for (k, v) in &named {
        let d = parse_text(format!("{k} {v};"), &path)?;
        for e in d.entries {
            add_entry(&mut func, e, InputMode::Overwrite)?;
        }
    }
    let word = |w: &str| Value::new(ValueKind::Word(w.to_string()), fl.clone());
    let set = |func: &mut Dict, key: &str, v: Vec<Value>| {
        let e = Entry {
            key: key.to_string(),
            key_loc: fl.clone(),
            kind: EntryKind::Value(v),
        };
        add_entry(func, e, InputMode::Overwrite)
    };
    if !args.is_empty() {
        if args.len() == 1 {
            set(&mut func, "field", vec![word(&args[0])])?;
        }
        let list = Value::new(
            ValueKind::List(args.iter().map(|a| word(a)).collect()),
            fl.clone(),
        );
        set(&mut func, "fields", vec![list])?;
    }
    Ok(Entry {
        key: valid(call),
        key_loc: fl.clone(),
        kind: EntryKind::Dict(func),
    })
}

fn find_function_file(case_dir: &Path, name: &str) -> Option<PathBuf> {
    let local = case_dir.join("system").join(name);
    if local.is_file() {
        return Some(local);
    }
    fn search(dir: &Path, name: &str) -> Option<PathBuf> {
        let mut items: Vec<PathBuf> = std::fs::read_dir(dir)
            .ok()?
            .flatten()
            .map(|e| e.path())
            .collect();
        items.sort();
        if let Some(f) = items
            .iter()
            .find(|p| p.is_file() && p.file_name().is_some_and(|n| n == name))
        {
            return Some(f.clone());
        }
        items
            .iter()
            .filter(|p| p.is_dir())
            .find_map(|d| search(d, name))
    }
    search(&etc_dir()?.join("caseDicts/postProcessing"), name)
}

/// The numbers of a compact list as they are scanned: integers while every number is one, then
/// (from the first number with a decimal point or exponent, or from the start when the context
/// says so) doubles.
struct NumBuf {
    float_mode: bool,
    ints: Vec<i64>,
    floats: Vec<f64>,
}

impl NumBuf {
    fn new(float_mode: bool, cap: usize) -> Self {
        let (ints, floats) = if float_mode {
            (Vec::new(), Vec::with_capacity(cap))
        } else {
            (Vec::with_capacity(cap), Vec::new())
        };
        NumBuf {
            float_mode,
            ints,
            floats,
        }
    }

    #[inline]
    fn push(&mut self, n: Num) {
        match n {
            Num::Int(i) if !self.float_mode => self.ints.push(i),
            Num::Int(i) => self.floats.push(i as f64),
            Num::Float(x) => {
                if !self.float_mode {
                    self.float_mode = true;
                    self.floats = self.ints.iter().map(|&i| i as f64).collect();
                    self.ints = Vec::new();
                }
                self.floats.push(x)
            }
        }
    }

    fn len(&self) -> usize {
        if self.float_mode {
            self.floats.len()
        } else {
            self.ints.len()
        }
    }

    fn into_floats(self) -> Vec<f64> {
        if self.float_mode {
            self.floats
        } else {
            self.ints.into_iter().map(|i| i as f64).collect()
        }
    }
}
