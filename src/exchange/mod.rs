//! Rule-bases in other formats: the reference's numeric table (`csv`) and the serde twins
//! of the rule file (`yaml`, `json`).

mod document;
mod table;

use std::fmt;

pub use document::{
    DimensionDoc, Document, ItemComments, Num, QualityDoc, RuleDoc, SettingDoc, TermDoc,
    UniverseDoc, Value,
};

use crate::error::{Diagnostics, Error, ErrorKind};
use crate::language;
use crate::model::RuleBase;

/// An exchange format.
///
/// ```
/// use friq::exchange::{Format, export, import};
///
/// let rb = friq::load("rulebases/mountaincar.frb".as_ref())?;
/// for format in [Format::Yaml, Format::Json] {
///     let text = export(&rb, format);
///     let back = import(&format!("mountaincar.{format}"), &text, format, None)?;
///     assert_eq!(back.rules, rb.rules);
/// }
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// The reference's numeric rows (`%.18f`).
    Csv,
    /// The YAML twin of the rule file.
    Yaml,
    /// The JSON twin of the rule file.
    Json,
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Format::Csv => "csv",
            Format::Yaml => "yaml",
            Format::Json => "json",
        })
    }
}

/// The rule-base in a format.
///
/// ```
/// use friq::exchange::Format;
///
/// let rb = friq::load("rulebases/cartpole.frb".as_ref())?;
/// let json: serde_json::Value =
///     serde_json::from_str(&friq::exchange::export(&rb, Format::Json))?;
/// assert_eq!(json["rulebase"], "cart-pole");
/// assert_eq!(json["rules"].as_array().unwrap().len(), 32);
/// let table = friq::exchange::export(&rb, Format::Csv);
/// assert_eq!(table.lines().count(), 32); // one numeric row per rule
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn export(rb: &RuleBase, format: Format) -> String {
    match format {
        Format::Csv => table::write(rb),
        Format::Yaml => serde_saphyr::to_string(&Document::from_rulebase(rb))
            .expect("a document always serializes"),
        Format::Json => {
            let mut s = serde_json::to_string_pretty(&Document::from_rulebase(rb))
                .expect("a document always serializes");
            s.push('\n');
            s
        }
    }
}

/// Read a rule-base from a format. A `csv` table needs the seed whose dimensions it fits.
///
/// ```
/// use friq::exchange::Format;
///
/// let seed = friq::load("rulebases/cartpole.frb".as_ref())?;
/// let table = friq::exchange::export(&seed, Format::Csv);
/// // A table holds numbers only: the seed gives it its dimensions.
/// let back = friq::exchange::import("rules.csv", &table, Format::Csv, Some(&seed))?;
/// assert_eq!(back.rules.len(), 32);
/// assert!(friq::exchange::import("rules.csv", &table, Format::Csv, None).is_err());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn import(
    name: &str,
    text: &str,
    format: Format,
    like: Option<&RuleBase>,
) -> Result<RuleBase, Diagnostics> {
    let doc: Document = match format {
        Format::Csv => {
            let seed = like.ok_or_else(|| {
                Error::new(
                    ErrorKind::Import,
                    "a csv table has no dimensions: give the rule-base it fits",
                )
                .hint("pass the seed rule-base whose dimensions the table fits as `like`")
            })?;
            let rb = table::read(name, text, seed)?;
            // Through the language again, so a table gets every check a rule file gets.
            return crate::check::parse_str(&format!("{name} (as .frb)"), &language::print(&rb));
        }
        Format::Yaml => serde_saphyr::from_str(text).map_err(|e| {
            let at = e
                .location()
                .map(|l| (l.line() as usize, l.column() as usize));
            parse_error(name, text, e.without_snippet(), at)
        })?,
        Format::Json => serde_json::from_str(text)
            .map_err(|e| parse_error(name, text, &e, Some((e.line(), e.column()))))?,
    };
    doc.into_rulebase(name)
}

/// A parser's error as friq's: the message without the parser's own `error:` prefix, position
/// or snippet, located in the named file (1-based line and column) with friq's excerpt.
fn parse_error(name: &str, text: &str, e: &dyn fmt::Display, at: Option<(usize, usize)>) -> Error {
    let full = e.to_string();
    let mut message = full.trim_start_matches("error: ");
    // serde-saphyr starts with `line L column C: `, serde_json ends with ` at line L column C`.
    if let Some((_, rest)) = message
        .split_once(": ")
        .filter(|(p, _)| p.starts_with("line "))
    {
        message = rest;
    }
    let message = message.split(" at line ").next().unwrap_or(message);
    let error = Error::new(ErrorKind::Import, message.trim().to_string());
    match at.and_then(|(line, col)| offset_of(text, line, col)) {
        Some(offset) => error.at(crate::source::Location {
            source: crate::source::Source::new(name, text),
            span: offset..offset + 1,
        }),
        None => error,
    }
}

/// The byte offset of a 1-based line and column (in characters), if the text has it.
fn offset_of(text: &str, line: usize, col: usize) -> Option<usize> {
    let start: usize = text
        .split_inclusive('\n')
        .take(line.checked_sub(1)?)
        .map(str::len)
        .sum();
    let line_text = text[start..].split('\n').next()?;
    let within = line_text
        .char_indices()
        .nth(col.saturating_sub(1))
        .map_or(line_text.len(), |(i, _)| i);
    Some(start + within)
}
