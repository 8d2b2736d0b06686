//! Keywords as data: every keyword a configuration reader accepts is a [`Key`] (its name, what its
//! value must be, its unit, what it means, what its absence means), grouped in [`Section`]s (one
//! dictionary of one case file). The readers read values only through their keys, so the
//! error messages (file, line, keyword, the rule or the valid choices) and the keyword reference
//! (`docs/keywords.md`, [`super::keywords_markdown`]) come from the same declaration.

use super::Keyword;
use crate::foam::dict::{Dict, FromValue};
use crate::foam::error::Result;
use crate::foam::mesh_io::Vec3;

/// The rule a number must satisfy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Rule {
    /// Any finite number.
    Finite,
    /// A finite number > 0.
    Positive,
    /// A finite number >= 0.
    NonNegative,
    /// A number in `[lo, hi]`.
    Closed(f64, f64),
    /// A number in `(lo, hi)`.
    Open(f64, f64),
}

impl Rule {
    fn describe(self) -> String {
        match self {
            Rule::Finite => "a number".into(),
            Rule::Positive => "> 0".into(),
            Rule::NonNegative => ">= 0".into(),
            Rule::Closed(lo, hi) => format!("in [{lo}, {hi}]"),
            Rule::Open(lo, hi) => format!("in ({lo}, {hi})"),
        }
    }
}

/// What a keyword's value is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Kind {
    /// A number with a rule.
    Scalar(Rule),
    /// A whole number >= the given minimum.
    Integer(i64),
    /// A switch: on/off, true/false, yes/no.
    Switch,
    /// One word of a closed set.
    Choice(&'static [&'static str]),
    /// A vector `(x y z)`.
    Vector,
    /// A word or a string: a name, a file.
    Text,
    /// A sub-dictionary (its keywords are a section of their own).
    Dict,
    /// Something else, described in words: a list of points, a table.
    Other(&'static str),
}

impl Kind {
    fn describe(self) -> String {
        match self {
            Kind::Scalar(r) => format!("number {}", r.describe()),
            Kind::Integer(min) => format!("integer >= {min}"),
            Kind::Switch => "switch (on/off, true/false, yes/no)".into(),
            Kind::Choice(c) => format!("one of: {}", c.join(", ")),
            Kind::Vector => "vector (x y z)".into(),
            Kind::Text => "word or string".into(),
            Kind::Dict => "dictionary { ... }".into(),
            Kind::Other(s) => s.into(),
        }
    }
}

/// One keyword of a case file.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Key {
    pub name: &'static str,
    pub kind: Kind,
    /// SI unit of the value ("1" for a number without one, "" for words and dictionaries).
    pub unit: &'static str,
    /// What the value is, as a noun phrase: the reference's meaning column and the subject of
    /// the error messages ("the restitution coefficient must lie in [0, 1]").
    pub what: &'static str,
    /// `None`: the keyword is required. `Some(text)`: it may be left out, and `text` says what
    /// that means (never a silent default for a physical parameter).
    pub absent: Option<&'static str>,
}

impl Key {
    /// A required number.
    pub const fn scalar(
        name: &'static str,
        rule: Rule,
        unit: &'static str,
        what: &'static str,
    ) -> Key {
        Key {
            name,
            kind: Kind::Scalar(rule),
            unit,
            what,
            absent: None,
        }
    }

    /// A required number > 0.
    pub const fn positive(name: &'static str, unit: &'static str, what: &'static str) -> Key {
        Key::scalar(name, Rule::Positive, unit, what)
    }

    /// A required number in [0, 1].
    pub const fn fraction(name: &'static str, what: &'static str) -> Key {
        Key::scalar(name, Rule::Closed(0.0, 1.0), "1", what)
    }

    /// A keyword of another kind.
    pub const fn of(name: &'static str, kind: Kind, unit: &'static str, what: &'static str) -> Key {
        Key {
            name,
            kind,
            unit,
            what,
            absent: None,
        }
    }

    /// A required choice among the keywords of `T`.
    pub const fn choice<T: Keyword>(name: &'static str, what: &'static str) -> Key {
        Key::of(name, Kind::Choice(T::KEYWORDS), "", what)
    }

    /// The same keyword, optional: `meaning` says what leaving it out means.
    pub const fn optional(self, meaning: &'static str) -> Key {
        Key {
            absent: Some(meaning),
            ..self
        }
    }

    /// Whether the dictionary has this keyword.
    pub fn is_in(&self, d: &Dict) -> bool {
        d.contains(self.name)
    }

    /// The number, checked against its rule.
    pub fn number(&self, d: &Dict) -> Result<f64> {
        let what = self.what;
        match self.kind {
            Kind::Scalar(Rule::Positive) => d.lookup_positive(self.name, what),
            Kind::Scalar(Rule::NonNegative) => d.lookup_non_negative(self.name, what),
            Kind::Scalar(Rule::Closed(lo, hi)) => d.lookup_closed(self.name, lo, hi, what),
            Kind::Scalar(Rule::Open(lo, hi)) => d.lookup_open(self.name, lo, hi, what),
            Kind::Scalar(Rule::Finite) => d.lookup_checked(
                self.name,
                |x| x.is_finite(),
                || format!("{what} must be a finite number"),
            ),
            k => panic!("key {} is a {k:?}, not a number", self.name),
        }
    }

    /// The number if given.
    pub fn opt_number(&self, d: &Dict) -> Result<Option<f64>> {
        self.is_in(d).then(|| self.number(d)).transpose()
    }

    /// The choice, as its enum.
    pub fn choice_of<T: Keyword>(&self, d: &Dict) -> Result<T> {
        debug_assert_eq!(self.kind, Kind::Choice(T::KEYWORDS), "key {}", self.name);
        T::lookup(d, self.name)
    }

    /// The choice if given.
    pub fn opt_choice_of<T: Keyword>(&self, d: &Dict) -> Result<Option<T>> {
        self.is_in(d).then(|| self.choice_of(d)).transpose()
    }

    /// A value read as it is written (a switch, an integer, a word, a vector as `[f64; 3]`);
    /// the kind says which.
    pub fn value<T: FromValue>(&self, d: &Dict) -> Result<T> {
        d.lookup(self.name)
    }

    /// As [`Key::value`], if given.
    pub fn opt_value<T: FromValue>(&self, d: &Dict) -> Result<Option<T>> {
        d.lookup_opt(self.name)
    }

    /// A vector `(x y z)`.
    pub fn vector(&self, d: &Dict) -> Result<Vec3> {
        let v: [f64; 3] = d.lookup(self.name)?;
        Ok(Vec3::new(v[0], v[1], v[2]))
    }

    /// The sub-dictionary.
    pub fn dict<'a>(&self, d: &'a Dict) -> Result<&'a Dict> {
        d.sub_dict(self.name)
    }

    /// The sub-dictionary if given.
    pub fn opt_dict<'a>(&self, d: &'a Dict) -> Result<Option<&'a Dict>> {
        d.opt_sub_dict(self.name)
    }

    /// The reference's row: keyword, value, unit, meaning.
    fn row(&self) -> String {
        let need = match self.absent {
            None => "required".to_string(),
            Some(m) => format!("optional: {m}"),
        };
        format!(
            "| `{}` | {} | {} | {} ({need}) |",
            self.name,
            self.kind.describe(),
            if self.unit.is_empty() { "-" } else { self.unit },
            self.what
        )
    }
}

/// One dictionary of one case file: its keywords.
#[derive(Clone, Copy, Debug)]
pub struct Section {
    /// The case file, from the case directory (`constant/kinematicCloudProperties`).
    pub file: &'static str,
    /// Where in the file, `/`-separated (`subModels/particleForces/freeMolecularDrag`); `<...>`
    /// stands for a name the case chooses.
    pub path: &'static str,
    /// What the dictionary sets, and the source files of its models.
    pub doc: &'static str,
    pub keys: &'static [Key],
}

impl Section {
    /// The section of the keyword reference (under its file's heading).
    pub fn markdown(&self) -> String {
        let mut s = format!(
            "### {}\n\n{}\n\n| keyword | value | unit | meaning |\n|---|---|---|---|\n",
            if self.path.is_empty() {
                "top level".to_string()
            } else {
                format!("`{}`", self.path)
            },
            self.doc
        );
        for k in self.keys {
            s.push_str(&k.row());
            s.push('\n');
        }
        s
    }
}
