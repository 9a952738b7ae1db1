//! The rule-base language: `.frb` text lowered into a [`RuleBase`], and printed back.
//!
//! The grammar is `grammar/friq.pest` (documented there for humans). [`lower()`] runs pest,
//! lowers the pairs into the model (one function per grammar rule, `lower.rs`) and reports every
//! syntax or semantic error the text shows, with its location, and the anchors of the items the
//! checks of [`crate::check`] point at. [`print()`] writes the canonical form. This module
//! knows the model and nothing above it: whether a file fits its environment is
//! [`crate::check`]'s question. [`lower_located`] also gives the [`Spans`] of the file's
//! items, for editors.

mod comments;
mod lower;
mod print;
mod spans;
mod syntax;
#[cfg(test)]
mod tests;

use std::sync::Arc;

pub use lower::{Anchors, Lowered};
pub use print::{
    fuzzy_set as print_fuzzy_set, position as print_position, print, rule as print_rule,
    scaling as print_scaling, universe as print_universe, value as print_value,
};
pub use print::{quote_name, quote_string};
pub use spans::{Named, Span, Spans, ValueSpan};

use crate::error::{Diagnostics, Error, ErrorKind};
use crate::model::{SettingName, SettingValue};
use crate::source::{Location, Source};

/// Lower a source into a rule-base with the anchors of its items and every error the text
/// alone shows, or its syntax error. The checks against environments and learning come
/// after ([`crate::check`], through which every rule file is read).
pub fn lower(source: &Arc<Source>) -> Result<Lowered, Diagnostics> {
    let pair = syntax::parse_file(source)?;
    Ok(lower::file(source, pair))
}

/// [`lower()`], and say where each item is written ([`Spans`], for editors): the spans are
/// there whenever the text follows the grammar, whatever its other errors.
pub fn lower_located(source: &Arc<Source>) -> Result<(Lowered, Spans), Diagnostics> {
    let pair = syntax::parse_file(source)?;
    let spans = spans::file(pair.clone());
    Ok((lower::file(source, pair), spans))
}

/// Parse `NAME=VALUE`, a setting and its value, and check the value.
///
/// ```
/// use friq::model::{SettingName, SettingValue};
///
/// let (name, value) = friq::workflow::parse_assignment("alpha=0.5")?;
/// assert_eq!((name, value), (SettingName::Alpha, SettingValue::Number(0.5)));
/// let e = friq::workflow::parse_assignment("alpha=7").unwrap_err();
/// assert_eq!(e.message(), "`alpha` must be in (0, 1], got 7");
/// assert_eq!(e.location().map(|l| l.position()).as_deref(), Some("setting:1:7"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn parse_assignment(text: &str) -> Result<(SettingName, SettingValue), Error> {
    parse_assignment_in("setting", text, "alpha=0.5")
}

/// [`parse_assignment`] of a text that comes from `origin` (the name its errors point at, as
/// `--set` for the command line), with `example` the hint for a text without `=`.
pub fn parse_assignment_in(
    origin: &str,
    text: &str,
    example: &str,
) -> Result<(SettingName, SettingValue), Error> {
    let source = Source::new(origin, text);
    let whole = |s: &Arc<Source>| Location {
        source: s.clone(),
        span: 0..s.text.len(),
    };
    let Some((name, value)) = text.split_once('=') else {
        return Err(Error::new(
            ErrorKind::Syntax,
            format!("expected `NAME=VALUE`, got `{text}`"),
        )
        .at(whole(&source))
        .hint(format!("e.g. `{example}`")));
    };
    let name = name.trim();
    let Some(setting) = SettingName::parse(name) else {
        let mut e = Error::new(ErrorKind::UnknownName, format!("unknown setting `{name}`"))
            .at(whole(&source));
        if let Some(s) = crate::error::did_you_mean(name, SettingName::names()) {
            e = e.hint(format!("did you mean `{s}`?"));
        }
        return Err(e);
    };
    // The value's span in the whole `NAME=VALUE`, for the caret.
    let start = text.len() - value.trim_start().len();
    let span = start..start + value.trim().len();
    let value_source = Source::new(origin, value.trim());
    let pair = syntax::parse_setting_value(&value_source)?;
    let value = lower::setting_value(pair);
    setting.check(&value).map_err(|m| {
        Error::new(ErrorKind::InvalidValue, m).at(Location {
            source: source.clone(),
            span,
        })
    })?;
    Ok((setting, value))
}
