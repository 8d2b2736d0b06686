//! The typed configuration of a case: every keyword a model reads, parsed once into enums and
//! plain structs with SI values. Physics code receives these types and never a dictionary.
//!
//! A closed set of model keywords is declared with [`keyword_enum!`]: each variant names its
//! keyword once, the reader ([`Keyword::lookup`]) lists the valid choices when a case gives
//! another, and `Display` writes the keyword back (for the log and `rarefoam check`).

pub mod axisym;
pub mod cloud;
pub mod functions;
pub mod gas;
pub mod key;

pub use key::{Key, Kind, Rule, Section};

use crate::foam::dict::Dict;
use crate::foam::error::Result;

/// Every section of every case file the configuration reads, in the reference's order.
pub fn sections() -> Vec<&'static Section> {
    [
        axisym::SECTIONS,
        gas::SECTIONS,
        gas::species::SECTIONS,
        gas::collision::SECTIONS,
        gas::wall::SECTIONS,
        gas::free_stream::SECTIONS,
        gas::nozzle::SECTIONS,
        gas::initialise::SECTIONS,
        gas::averaging::SECTIONS,
        gas::boundary::SECTIONS,
        functions::SECTIONS,
    ]
    .iter()
    .flat_map(|s| s.iter())
    .chain(cloud::sections())
    .collect()
}

/// The keyword reference, `docs/keywords.md` (`rarefoam keywords` prints it; a test fails when
/// the file differs).
pub fn keywords_markdown() -> String {
    let mut s = String::from(
        "# Keyword reference\n\n\
         Generated from the configuration types (`src/config/`) by `rarefoam keywords`; \
         `cargo test --test keywords_doc` fails when this file is stale (run it with \
         `RAREFOAM_WRITE_KEYWORDS=1` to rewrite it). Every keyword below is read once, into typed \
         values with SI units; a value outside its rule, or a word outside its choices, is an \
         error that names the file, the line and the keyword.\n",
    );
    let mut file = "";
    for sec in sections() {
        if sec.file != file {
            file = sec.file;
            s.push_str(&format!("\n## `{file}`\n"));
        }
        s.push('\n');
        s.push_str(&sec.markdown());
    }
    s
}

/// An enum whose variants are the keywords of one dictionary entry.
pub trait Keyword: Copy + PartialEq + 'static {
    /// The keywords, in the order an error message lists them.
    const KEYWORDS: &'static [&'static str];
    /// The variants, in the order of [`Keyword::KEYWORDS`].
    const VARIANTS: &'static [Self];

    /// The keyword of this variant.
    fn keyword(self) -> &'static str {
        let i = Self::VARIANTS
            .iter()
            .position(|v| *v == self)
            .expect("every variant is listed");
        Self::KEYWORDS[i]
    }

    /// The variant of a keyword, if it is one.
    fn from_keyword(word: &str) -> Option<Self> {
        Self::KEYWORDS
            .iter()
            .position(|k| *k == word)
            .map(|i| Self::VARIANTS[i])
    }

    /// Read `key` of `d`: an unknown word is an error naming the file, line, key and the valid
    /// choices.
    fn lookup(d: &Dict, key: &str) -> Result<Self> {
        let w = d.lookup_choice(key, Self::KEYWORDS)?;
        Ok(Self::from_keyword(w).expect("lookup_choice returns one of the keywords"))
    }
}

/// Declare an enum of keywords: `keyword_enum! { /// doc  pub enum Name { /// doc  Variant =
/// "keyword", ... } }`. It derives `Clone, Copy, Debug, PartialEq, Eq`, implements [`Keyword`]
/// and `Display` (the keyword).
#[macro_export]
macro_rules! keyword_enum {
    (
        $(#[$meta:meta])*
        $vis:vis enum $name:ident {
            $( $(#[$vmeta:meta])* $variant:ident = $kw:literal ),+ $(,)?
        }
    ) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        $vis enum $name {
            $( $(#[$vmeta])* $variant ),+
        }
        impl $crate::config::Keyword for $name {
            const KEYWORDS: &'static [&'static str] = &[$($kw),+];
            const VARIANTS: &'static [Self] = &[$($name::$variant),+];
        }
        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str($crate::config::Keyword::keyword(*self))
            }
        }
    };
}

#[cfg(test)]
mod tests {
    use super::Keyword;

    keyword_enum! {
        /// A test set.
        enum Fruit {
            /// One.
            Apple = "apple",
            Pear = "pear",
        }
    }

    #[test]
    fn keywords_round_trip_and_unknown_words_list_the_choices() {
        assert_eq!(Fruit::Pear.keyword(), "pear");
        assert_eq!(Fruit::from_keyword("apple"), Some(Fruit::Apple));
        assert_eq!(Fruit::from_keyword("plum"), None);
        assert_eq!(format!("{}", Fruit::Apple), "apple");
        let d =
            crate::foam::dict::Dict::parse_str("fruit plum;", std::path::Path::new("f")).unwrap();
        let e = Fruit::lookup(&d, "fruit").unwrap_err().to_string();
        assert!(e.contains("valid choices: apple, pear"), "{e}");
        assert!(e.contains("f:1"), "{e}");
    }
}
