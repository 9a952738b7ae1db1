//! `textDocument/hover`: what a name or a rule means, in Markdown.
//!
//! - a term (declaration or use): its dimension, value and unit, its sentence phrase, its
//!   label and its membership shape;
//! - a dimension: its kind, universe, scaling, resolution, unit and terms;
//! - a rule: its sentence as `friq sentences` reads it, its q and quality word, and its
//!   standing among the actions at its position ("best here");
//! - a setting: its documentation, the values it takes, its default and the value in effect;
//! - a quality word: its range of q.
//!
//! Terms and dimensions are read from the current rule-base, or from the last one without
//! errors while the file has some (the hover says so); rules only from the current one.

use std::fmt::Write as _;

use lsp_types::{Hover, HoverContents, MarkupContent, MarkupKind};

use super::document::Document;
use super::library::{self, Dimension, RuleBase, Spans, Term};
use super::navigation::{Symbol, symbol_at};

/// The hover at a byte offset.
pub fn hover(doc: &mut Document, offset: usize) -> Option<Hover> {
    let doc = doc.analysed();
    let analysis = doc.analysis()?;
    let spans = analysis.spans.as_ref()?;
    let (symbol, span) = symbol_at(spans, offset)?;
    let current = analysis.rulebase.as_ref();
    let text = match symbol {
        Symbol::Rule(i) => rule(current?, i)?,
        Symbol::Setting(i) => setting(spans, doc.text(), current, i)?,
        Symbol::Quality(q) => quality(spans, current.or(doc.last_checked()), q),
        Symbol::Dimension(d) => with_model(doc, current.is_some(), |rb| {
            dimension(model_dimension(rb, spans, d)?)
        })?,
        Symbol::Term(d, t) => with_model(doc, current.is_some(), |rb| {
            let dim = model_dimension(rb, spans, d)?;
            term(
                dim,
                dim.term_named(&spans.dimensions[d].terms[t].name.name)?,
            )
        })?,
    };
    let range = Some(doc.range(&span));
    Some(Hover {
        contents: HoverContents::Markup(MarkupContent {
            kind: MarkupKind::Markdown,
            value: text,
        }),
        range,
    })
}

/// A hover read from the current rule-base, or else from the last one without errors with a
/// note that it is older.
fn with_model(
    doc: &Document,
    current: bool,
    read: impl Fn(&RuleBase) -> Option<String>,
) -> Option<String> {
    let text = read(doc.last_checked()?)?;
    Some(if current {
        text
    } else {
        format!("{text}\n\n*as of the last version without errors*")
    })
}

/// The model's dimension that spans' dimension `d` declares.
fn model_dimension<'r>(rb: &'r RuleBase, spans: &Spans, d: usize) -> Option<&'r Dimension> {
    let declared = &spans.dimensions[d];
    if declared.action {
        Some(&rb.action).filter(|a| a.name == declared.name.name)
    } else {
        rb.states.iter().find(|s| s.name == declared.name.name)
    }
}

fn term(dim: &Dimension, term: &Term) -> Option<String> {
    let mut out = format!("**term** {} of {}", code(&term.name), code(&dim.name));
    let unit = dim
        .unit
        .as_deref()
        .map_or(String::new(), |u| format!(" {}", escape(u)));
    let _ = write!(out, "\n\nvalue: {}{unit}", library::number(term.value));
    let phrase = dim.phrase.as_deref().map_or_else(
        || term.display_phrase().to_string(),
        |p| p.replace("{term}", term.display_phrase()),
    );
    let _ = write!(out, "  \nphrase: {}", escape(&phrase));
    let _ = write!(out, "  \nlabel: {}", escape(term.display_label()));
    let shape = match &term.set {
        Some(set) => library::fuzzy_set(set),
        None => format!(
            "a crisp point (no fuzzy set); `scaling {}` sets FIVE's distances",
            library::scaling(dim)
        ),
    };
    let _ = write!(out, "  \nmembership: {shape}");
    Some(out)
}

fn dimension(dim: &Dimension) -> Option<String> {
    let mut out = format!("**dimension** {}", code(&dim.name));
    if let Some(label) = &dim.label {
        let _ = write!(out, " ({})", escape(label));
    }
    let _ = write!(out, "\n\nuniverse: {}", library::universe(dim));
    if let Some(unit) = &dim.unit {
        let _ = write!(out, "  \nunit: {}", escape(unit));
    }
    let _ = write!(out, "  \nscaling: {}", library::scaling(dim));
    if let Some(r) = dim.resolution {
        let _ = write!(out, "  \nresolution: {}", library::number(r));
    }
    let terms: Vec<String> = dim
        .terms
        .iter()
        .map(|t| format!("{} = {}", code(&t.name), library::number(t.value)))
        .collect();
    let _ = write!(out, "  \nterms: {}", terms.join(", "));
    Some(out)
}

fn rule(rb: &RuleBase, i: usize) -> Option<String> {
    let r = rb.rules.get(i)?;
    let reading = library::reading(rb, i)?;
    let mut out = format!("**rule {}**\n\n{}", i + 1, escape(&reading.sentence));
    let _ = write!(out, "\n\nq = {}", library::number(r.q));
    if let Some(word) = &reading.quality {
        let _ = write!(out, " ({})", escape(word));
    }
    if let Some(standing) = &reading.standing {
        let _ = write!(out, "  \nstanding: {}", escape(standing));
    }
    Some(out)
}

fn setting(spans: &Spans, text: &str, rb: Option<&RuleBase>, i: usize) -> Option<String> {
    let line = &spans.setting_lines[i];
    let doc = library::setting(&line.name.name)?;
    let states = spans.dimensions.iter().filter(|d| !d.action).count();
    // The documentation is the library's own Markdown; only the file's value is escaped.
    let mut out = format!("**setting** {}: {}", code(doc.name), doc.description);
    let _ = write!(out, "\n\ntakes: {}", doc.expected);
    let default = library::default_text(doc.name, states)?;
    let _ = write!(out, "  \ndefault: {default}");
    let in_effect = match rb {
        Some(rb) => library::in_effect(rb, doc.name),
        None => Some(text[line.value.clone()].to_string()),
    };
    if let Some(v) = in_effect {
        let _ = write!(out, "  \nin effect: {}", escape(&v));
    }
    Some(out)
}

fn quality(spans: &Spans, rb: Option<&RuleBase>, q: usize) -> String {
    let name = &spans.quality_words[q].name.name;
    let mut out = format!("**quality word** {}", code(name));
    if let Some(word) = rb.and_then(|rb| rb.quality.iter().find(|w| &w.word == name)) {
        let _ = write!(
            out,
            "\n\nq from {} up to {}",
            library::number(word.low),
            library::number(word.high)
        );
        if let Some(typical) = word.representative() {
            let _ = write!(
                out,
                "  \na rule that gives only the word has q = {}",
                library::number(typical)
            );
        }
    }
    out
}

/// A name as Markdown inline code: fenced by more backticks than it holds.
fn code(name: &str) -> String {
    let longest = name.split(|c| c != '`').map(str::len).max().unwrap_or(0);
    let fence = "`".repeat(longest + 1);
    let pad = if name.starts_with('`') || name.ends_with('`') {
        " "
    } else {
        ""
    };
    format!("{fence}{pad}{}{pad}{fence}", name.replace('\n', " "))
}

/// Text for Markdown: the characters that start markup, HTML or entities escaped, line
/// breaks as spaces, so that no name becomes markup.
fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '\n' | '\r' => out.push(' '),
            '\\' | '`' | '*' | '_' | '[' | ']' | '<' | '>' | '#' | '|' | '~' | '&' | '!' => {
                out.push('\\');
                out.push(c);
            }
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_never_become_markup() {
        assert_eq!(code("far left"), "`far left`");
        assert_eq!(code("a`b"), "``a`b``");
        assert_eq!(code("`x"), "`` `x ``");
        assert_eq!(
            escape("<img onerror=x> *b* 0.5"),
            "\\<img onerror=x\\> \\*b\\* 0.5"
        );
    }
}
