//! The pest parser of `grammar/friq.pest`, and syntax errors in prose.

use pest::Parser;
use pest::error::{ErrorVariant, InputLocation};
use pest::iterators::Pair;
use pest_derive::Parser;
use std::sync::Arc;

use crate::error::{Error, ErrorKind, did_you_mean};
use crate::source::{Location, Source};

/// The generated parser.
#[derive(Parser)]
#[grammar = "grammar/friq.pest"]
pub struct FrbParser;

/// Parse a whole file into its `file` pair.
pub fn parse_file(source: &Arc<Source>) -> Result<Pair<'_, Rule>, Error> {
    FrbParser::parse(Rule::file, &source.text)
        .map(|mut pairs| {
            pairs
                .next()
                .expect("the `file` rule always yields one pair")
        })
        .map_err(|e| syntax_error(source, e))
}

/// Parse a setting value as `--set NAME=VALUE` gives it.
pub fn parse_setting_value(source: &Arc<Source>) -> Result<Pair<'_, Rule>, Error> {
    FrbParser::parse(Rule::setting_value, source.text.trim())
        .ok()
        .and_then(|mut p| p.next())
        .filter(|p| p.as_str().len() == source.text.trim().len())
        .ok_or_else(|| {
            Error::new(
                ErrorKind::Syntax,
                format!("expected a number or a word, found `{}`", source.text),
            )
            .at(Location {
                source: source.clone(),
                span: 0..source.text.len(),
            })
        })
}

/// The text of a string literal's `inner` part, its escapes (`\"`, `\\`, `\n`, `\t`) resolved.
pub fn unescape(raw: &str) -> String {
    let mut out = String::with_capacity(raw.len());
    let mut chars = raw.chars();
    while let Some(c) = chars.next() {
        if c == '\\' {
            match chars.next() {
                Some('n') => out.push('\n'),
                Some('t') => out.push('\t'),
                Some(other) => out.push(other),
                None => {}
            }
        } else {
            out.push(c);
        }
    }
    out
}

/// What a grammar rule is called in messages.
fn prose(r: Rule) -> Option<&'static str> {
    Some(match r {
        Rule::EOI => "the end of the file",
        Rule::name_decl => "`rulebase NAME`",
        Rule::description => "`description \"TEXT\"`",
        Rule::environment => "`environment NAME`",
        Rule::settings => "`settings { ... }`",
        Rule::setting => "a setting `NAME = VALUE`",
        Rule::setting_value => "a number or a word",
        Rule::state => "`state NAME { ... }`",
        Rule::action => "`action NAME { ... }`",
        Rule::label => "`label \"TEXT\"`",
        Rule::unit => "`unit \"TEXT\"`",
        Rule::universe => "`universe MIN .. MAX step STEP`",
        Rule::universe_range => "`MIN .. MAX step STEP`",
        Rule::universe_points => "`points P1, P2, ...`",
        Rule::scaling => "`scaling STEEPNESS`",
        Rule::scaling_terms => "`terms`",
        Rule::resolution => "`resolution STEP`",
        Rule::term => "`term NAME = VALUE`",
        Rule::triangle => "`triangle(A, B, C)`",
        Rule::trapezoid => "`trapezoid(A, B, C, D)`",
        Rule::phrase => "`phrase \"TEXT\"`",
        Rule::quality => "`quality { ... }`",
        Rule::quality_word => "a quality word `WORD = LOW .. HIGH`",
        Rule::typical => "`typical Q`",
        Rule::rule => "a rule `if ... then ...`",
        Rule::conditions => "a condition `DIMENSION is VALUE`",
        Rule::condition => "a condition `DIMENSION is VALUE`",
        Rule::value => "a term name, a number or `any`",
        Rule::verdict => "`is QUALITY`",
        Rule::q_value => "`(q = NUMBER)`",
        Rule::any_keyword => "`any`",
        Rule::kw_if => "`if`",
        Rule::kw_then => "`then`",
        Rule::kw_and => "`and`",
        Rule::kw_is => "`is`",
        Rule::name => "a name",
        Rule::identifier => "a name",
        Rule::word => "a word",
        Rule::number => "a number",
        Rule::string => "a quoted string",
        _ => return None,
    })
}

/// The keyword that starts a rule's text, for "did you mean" on misspelt keywords.
fn keyword(r: Rule) -> Option<&'static str> {
    Some(match r {
        Rule::name_decl => "rulebase",
        Rule::description => "description",
        Rule::environment => "environment",
        Rule::settings => "settings",
        Rule::state => "state",
        Rule::action => "action",
        Rule::label => "label",
        Rule::unit => "unit",
        Rule::universe => "universe",
        Rule::scaling => "scaling",
        Rule::resolution => "resolution",
        Rule::term => "term",
        Rule::quality => "quality",
        Rule::rule | Rule::kw_if => "if",
        Rule::kw_then => "then",
        Rule::kw_and => "and",
        Rule::kw_is => "is",
        Rule::typical => "typical",
        Rule::phrase => "phrase",
        Rule::triangle => "triangle",
        Rule::trapezoid => "trapezoid",
        _ => return None,
    })
}

/// The token at a byte offset, for "found `...`", and its length in bytes.
fn found_at(text: &str, pos: usize) -> (String, usize) {
    let rest = text.get(pos..).unwrap_or("");
    let token: String = rest
        .chars()
        .take_while(|c| !c.is_whitespace())
        .take(24)
        .collect();
    match (token.is_empty(), rest.is_empty()) {
        (false, _) => (format!("`{token}`"), token.len()),
        (true, true) => ("the end of the file".into(), 0),
        (true, false) => ("a line break".into(), 0),
    }
}

fn syntax_error(source: &Arc<Source>, err: pest::error::Error<Rule>) -> Error {
    let pos = match err.location {
        InputLocation::Pos(p) => p,
        InputLocation::Span((s, _)) => s,
    };
    let mut expected: Vec<&str> = Vec::new();
    let mut keywords: Vec<&str> = Vec::new();
    if let ErrorVariant::ParsingError { positives, .. } = &err.variant {
        for r in positives {
            if let Some(p) = prose(*r).filter(|p| !expected.contains(p)) {
                expected.push(p);
            }
            keywords.extend(keyword(*r));
        }
    }
    let (found, found_len) = found_at(&source.text, pos);
    let message = if expected.is_empty() {
        format!("unexpected {found}")
    } else {
        format!("expected {}, found {found}", join_prose(&expected))
    };
    let mut error = Error::new(ErrorKind::Syntax, message).at(Location {
        source: source.clone(),
        span: pos..pos + found_len,
    });
    let word = found.trim_matches('`');
    if let Some(k) = did_you_mean(word, keywords.iter().copied()).filter(|k| *k != word) {
        error = error.hint(format!("did you mean `{k}`?"));
    }
    error
}

/// Join prose names with commas and "or" (they carry their own backticks).
fn join_prose(items: &[&str]) -> String {
    match items.split_last() {
        None => String::new(),
        Some((last, [])) => (*last).to_string(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
    }
}
