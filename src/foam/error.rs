//! Errors for everything read from or written to a case directory.
//!
//! Every error that comes from a case file names the file, the line and column, the key when there is
//! one, what was expected, and shows the offending line, like a compiler does.

use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A source file kept in memory so that errors can show the offending line.
#[derive(Debug)]
pub struct SourceFile {
    pub path: PathBuf,
    pub text: String,
}

impl SourceFile {
    pub fn new(path: impl Into<PathBuf>, text: String) -> Arc<Self> {
        Arc::new(SourceFile {
            path: path.into(),
            text,
        })
    }

    /// The text of line `line` (1-based), without its end of line.
    pub fn line_text(&self, line: u32) -> Option<&str> {
        if line == 0 {
            return None;
        }
        self.text.lines().nth(line as usize - 1)
    }
}

/// Where a token or value came from: file, 1-based line and column.
#[derive(Clone)]
pub struct Loc {
    pub file: Arc<SourceFile>,
    pub line: u32,
    pub col: u32,
}

impl Loc {
    pub fn new(file: Arc<SourceFile>, line: u32, col: u32) -> Self {
        Loc { file, line, col }
    }

    /// A location for values built in code (no file behind them).
    pub fn synthetic(what: &str) -> Self {
        Loc {
            file: SourceFile::new(format!("<{what}>"), String::new()),
            line: 0,
            col: 0,
        }
    }

    pub fn path(&self) -> &Path {
        &self.file.path
    }
}

impl fmt::Debug for Loc {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.file.path.display(), self.line, self.col)
    }
}

impl fmt::Display for Loc {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.file.path.display(), self.line, self.col)
    }
}

/// The one error type of the `foam` module.
#[derive(Debug, thiserror::Error)]
pub enum FoamError {
    /// An error at a known place in a case file.
    #[error("{}", render_located(.loc, .key.as_deref(), .message))]
    At {
        loc: Loc,
        key: Option<String>,
        message: String,
    },
    /// An error about a whole file (missing, unreadable, inconsistent with another file).
    #[error("{}: {message}", .path.display())]
    File { path: PathBuf, message: String },
    /// An I/O error with the path it happened on.
    #[error("{}: {source}", .path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

impl FoamError {
    pub fn at(loc: &Loc, message: impl Into<String>) -> Self {
        FoamError::At {
            loc: loc.clone(),
            key: None,
            message: message.into(),
        }
    }

    pub fn at_key(loc: &Loc, key: &str, message: impl Into<String>) -> Self {
        FoamError::At {
            loc: loc.clone(),
            key: Some(key.to_string()),
            message: message.into(),
        }
    }

    pub fn file(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        FoamError::File {
            path: path.into(),
            message: message.into(),
        }
    }

    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        FoamError::Io {
            path: path.into(),
            source,
        }
    }
}

fn render_located(loc: &Loc, key: Option<&str>, message: &str) -> String {
    let mut s = format!("{loc}: ");
    if let Some(k) = key {
        s.push_str(&format!("keyword '{k}': "));
    }
    s.push_str(message);
    if let Some(text) = loc.file.line_text(loc.line) {
        let (shown, caret) = excerpt(text, loc.col.saturating_sub(1) as usize);
        let gutter = format!("{}", loc.line);
        s.push_str(&format!(
            "\n {gutter} | {shown}\n {} | ",
            " ".repeat(gutter.len())
        ));
        s.push_str(&" ".repeat(caret));
        s.push('^');
    }
    s
}

/// At most 100 characters of a long line, around byte column `col`, with `...` where the line is
/// cut; returns the text and the caret's offset (in characters) in it.
fn excerpt(text: &str, col: usize) -> (String, usize) {
    const EXCERPT: usize = 100;
    let chars: Vec<char> = text.chars().collect();
    let col = text.char_indices().take_while(|(i, _)| *i < col).count();
    if chars.len() <= EXCERPT {
        return (text.to_string(), col);
    }
    let start = col.saturating_sub(EXCERPT / 2).min(chars.len() - EXCERPT);
    let end = start + EXCERPT;
    let mut out = String::new();
    let mut caret = col - start;
    if start > 0 {
        out.push_str("...");
        caret += 3;
    }
    out.extend(&chars[start..end]);
    if end < chars.len() {
        out.push_str("...");
    }
    (out, caret)
}

pub type Result<T, E = FoamError> = std::result::Result<T, E>;

#[cfg(test)]
mod tests {
    use super::excerpt;

    #[test]
    fn long_lines_are_cut_around_the_column() {
        let line = format!("{}X{}", "a".repeat(500), "b".repeat(500));
        let (shown, caret) = excerpt(&line, 500);
        assert!(
            shown.starts_with("...") && shown.ends_with("..."),
            "{shown}"
        );
        assert_eq!(shown.chars().nth(caret), Some('X'));
        assert_eq!(excerpt("short", 2), ("short".to_string(), 2));
        // Multi-byte characters before the column keep the caret under the right character.
        let (shown, caret) = excerpt("\u{e9} = 1;", 5);
        assert_eq!(shown.chars().nth(caret), Some('1'));
    }
}
