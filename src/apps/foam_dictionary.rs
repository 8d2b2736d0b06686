//! `rarefoam foamDictionary`: print a dictionary or one entry, like OpenFOAM v1912's
//! `foamDictionary -expand`.
//!
//! - no option: the banner, a `// "FILE"` comment, then the whole expanded dictionary (FoamFile
//!   header included) and the closing separator line;
//! - `-entry a/b` (or `a.b`; patterns match as in OpenFOAM): `b <value>;`, or the sub-dictionary
//!   `b\n{\n...\n}`;
//! - `-value`: only the value (a sub-dictionary as `\n{\n...\n}`);
//! - `-keywords`: the keywords of the dictionary or of the entry's sub-dictionary, one per line.

use crate::foam::dict::{Dict, EntryKind};
use crate::foam::dict_write::{write_dict_block, write_entries, write_entry, write_values};
use crate::foam::error::{FoamError, Result};
use crate::foam::format::{BANNER, SEPARATOR};
use std::path::Path;

/// Options of the command, as OpenFOAM's foamDictionary takes them.
#[derive(Debug, Default, Clone)]
pub struct Options {
    pub entry: Option<String>,
    pub value: bool,
    pub keywords: bool,
}

/// Run the command: returns the text to print.
pub fn command(file: &Path, opts: &Options) -> Result<String> {
    let d = Dict::read(file)?;
    render(&d, file, opts)
}

/// The command's output for an already parsed dictionary.
pub fn render(d: &Dict, file: &Path, opts: &Options) -> Result<String> {
    let Some(name) = opts.entry.as_deref() else {
        if opts.keywords {
            return Ok(keywords(d));
        }
        if opts.value {
            return Err(FoamError::file(
                file,
                "-value needs -entry NAME (the entry whose value to print)",
            ));
        }
        return Ok(format!(
            "{BANNER}//\n// \"{}\"\n//\n{}{SEPARATOR}\n",
            file.display(),
            write_entries(d, 0)
        ));
    };
    let e = d.get_scoped(name).ok_or_else(|| missing(d, file, name))?;
    if opts.keywords {
        return match &e.kind {
            EntryKind::Dict(sub) => Ok(keywords(sub)),
            EntryKind::Value(_) => Err(FoamError::at_key(
                &e.key_loc,
                &e.key,
                format!("-keywords: entry '{name}' is a value, not a sub-dictionary"),
            )),
        };
    }
    if opts.value {
        return Ok(match &e.kind {
            EntryKind::Dict(sub) => write_dict_block(sub, 0, &Default::default()),
            EntryKind::Value(v) => format!("{}\n", write_values(v)),
        });
    }
    Ok(write_entry(e, 0))
}

fn keywords(d: &Dict) -> String {
    let mut s = String::new();
    for k in d.keys() {
        s.push_str(k);
        s.push('\n');
    }
    s
}

/// "Cannot find entry", naming the deepest dictionary found and its keywords.
fn missing(d: &Dict, file: &Path, name: &str) -> FoamError {
    let sep = if name.contains('/') { '/' } else { '.' };
    let parts: Vec<&str> = name.split(sep).filter(|p| !p.is_empty()).collect();
    let mut cur = d;
    let mut found = Vec::new();
    for p in &parts {
        match cur.get_matching(p).and_then(|e| e.as_dict()) {
            Some(sub) => {
                cur = sub;
                found.push(*p);
            }
            None => break,
        }
    }
    let mut keys: Vec<&str> = cur.keys().collect();
    if keys.len() > 40 {
        keys.truncate(40);
        keys.push("...");
    }
    let wher = if found.is_empty() {
        "the top level".to_string()
    } else {
        format!("'{}'", found.join(&sep.to_string()))
    };
    FoamError::file(
        file,
        format!(
            "cannot find entry '{name}'; keywords in {wher}: {}",
            keys.join(", ")
        ),
    )
}
