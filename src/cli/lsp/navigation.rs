//! What a name in the text stands for, and every place it is written: the ground of hover,
//! definition, references and rename.
//!
//! Names resolve as lowering resolves them: a condition's dimension is the first state
//! dimension of that name, a condition's term the first term of that name in that
//! dimension, a rule's action a term of the action dimension, a verdict the first quality
//! word of that name. So a rename of one dimension's `left` leaves another's `left` alone.

use super::library::{Named, Span, Spans, ValueSpan};

/// An item of the file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Symbol {
    /// A dimension, by its index in [`Spans::dimensions`].
    Dimension(usize),
    /// A term: its dimension's index and its own.
    Term(usize, usize),
    /// A quality word, by its index in [`Spans::quality_words`].
    Quality(usize),
    /// A setting line, by its index in [`Spans::setting_lines`].
    Setting(usize),
    /// A rule, by its index (the rule-base's rule order).
    Rule(usize),
}

/// Whether an offset is within a span or at its end (a cursor just after a name).
fn touches(span: &Span, offset: usize) -> bool {
    span.start <= offset && offset <= span.end
}

/// The item at `offset`, and the span of its name there (of the whole item for settings
/// and rules).
pub fn symbol_at(spans: &Spans, offset: usize) -> Option<(Symbol, Span)> {
    let after = spans.rules.partition_point(|r| r.span.start <= offset);
    if let Some(i) = after
        .checked_sub(1)
        .filter(|&i| touches(&spans.rules[i].span, offset))
    {
        return Some(in_rule(spans, i, offset));
    }
    for (d, dim) in spans.dimensions.iter().enumerate() {
        if touches(&dim.name.span, offset) {
            return Some((Symbol::Dimension(d), dim.name.span.clone()));
        }
        if let Some(t) = dim.terms.iter().position(|t| touches(&t.span, offset)) {
            return Some((Symbol::Term(d, t), dim.terms[t].name.span.clone()));
        }
    }
    if let Some(i) = spans
        .setting_lines
        .iter()
        .position(|s| touches(&s.span, offset))
    {
        return Some((Symbol::Setting(i), spans.setting_lines[i].span.clone()));
    }
    let q = spans
        .quality_words
        .iter()
        .position(|w| touches(&w.span, offset))?;
    Some((Symbol::Quality(q), spans.quality_words[q].name.span.clone()))
}

/// The item at `offset` inside rule `i`: a name it uses, or the rule itself.
fn in_rule(spans: &Spans, i: usize, offset: usize) -> (Symbol, Span) {
    let rule = &spans.rules[i];
    for c in &rule.conditions {
        let dim = state_dimension(spans, &c.dimension.name);
        if touches(&c.dimension.span, offset) {
            if let Some(d) = dim {
                return (Symbol::Dimension(d), c.dimension.span.clone());
            }
        }
        if let (ValueSpan::Term(t), Some(d)) = (&c.value, dim) {
            if let Some(found) = term(spans, d, &t.name).filter(|_| touches(&t.span, offset)) {
                return (found, t.span.clone());
            }
        }
    }
    if let (ValueSpan::Term(t), Some(d)) = (&rule.action, action_dimension(spans)) {
        if let Some(found) = term(spans, d, &t.name).filter(|_| touches(&t.span, offset)) {
            return (found, t.span.clone());
        }
    }
    if let Some(v) = rule.verdict.as_ref().filter(|v| touches(&v.span, offset)) {
        if let Some(q) = quality_word(spans, &v.name) {
            return (Symbol::Quality(q), v.span.clone());
        }
    }
    (Symbol::Rule(i), rule.span.clone())
}

/// The first state dimension called `name`.
pub fn state_dimension(spans: &Spans, name: &str) -> Option<usize> {
    spans
        .dimensions
        .iter()
        .position(|d| !d.action && d.name.name == name)
}

/// The action dimension (the first, if the file declares two).
pub fn action_dimension(spans: &Spans) -> Option<usize> {
    spans.dimensions.iter().position(|d| d.action)
}

/// The first term called `name` of dimension `d`.
fn term(spans: &Spans, d: usize, name: &str) -> Option<Symbol> {
    let t = spans.dimensions[d]
        .terms
        .iter()
        .position(|t| t.name.name == name)?;
    Some(Symbol::Term(d, t))
}

/// The first quality word called `name`.
fn quality_word(spans: &Spans, name: &str) -> Option<usize> {
    spans.quality_words.iter().position(|w| w.name.name == name)
}

/// The span of a symbol's declared name, for dimensions, terms and quality words.
pub fn declaration(spans: &Spans, symbol: Symbol) -> Option<Span> {
    Some(match symbol {
        Symbol::Dimension(d) => spans.dimensions[d].name.span.clone(),
        Symbol::Term(d, t) => spans.dimensions[d].terms[t].name.span.clone(),
        Symbol::Quality(q) => spans.quality_words[q].name.span.clone(),
        Symbol::Setting(_) | Symbol::Rule(_) => return None,
    })
}

/// Every use of a symbol's name in the rules, in source order.
pub fn uses(spans: &Spans, symbol: Symbol) -> Vec<Span> {
    let action = action_dimension(spans);
    let mut found = Vec::new();
    for rule in &spans.rules {
        for c in &rule.conditions {
            let dim = state_dimension(spans, &c.dimension.name);
            match (symbol, &c.value) {
                (Symbol::Dimension(d), _) if dim == Some(d) => found.push(c.dimension.span.clone()),
                (Symbol::Term(d, _), ValueSpan::Term(t))
                    if dim == Some(d) && term(spans, d, &t.name) == Some(symbol) =>
                {
                    found.push(t.span.clone());
                }
                _ => {}
            }
        }
        match (symbol, &rule.action, &rule.verdict) {
            (Symbol::Term(d, _), ValueSpan::Term(t), _)
                if action == Some(d) && term(spans, d, &t.name) == Some(symbol) =>
            {
                found.push(t.span.clone());
            }
            (Symbol::Quality(q), _, Some(v)) if quality_word(spans, &v.name) == Some(q) => {
                found.push(v.span.clone());
            }
            _ => {}
        }
    }
    found
}

/// Why a rename is refused.
#[derive(Debug, PartialEq)]
pub struct Refusal {
    /// The message.
    pub message: String,
    /// The declaration the new name clashes with, if any.
    pub clash: Option<Span>,
}

/// The spans a rename of `symbol` to `new` rewrites (its declaration and every use), or why
/// it is refused: the new name is empty or holds control characters, another item of the
/// same kind (in the same dimension, for a term) already has it, or the symbol is no name.
pub fn rename(spans: &Spans, symbol: Symbol, new: &str) -> Result<Vec<Span>, Refusal> {
    let refuse = |message: String, clash: Option<Span>| Err(Refusal { message, clash });
    if new.trim().is_empty() {
        return refuse("a name cannot be empty".into(), None);
    }
    if new.chars().any(char::is_control) {
        return refuse(
            "a name cannot hold line breaks, tabs or other control characters".into(),
            None,
        );
    }
    let Some(declared) = declaration(spans, symbol) else {
        return refuse(
            "only a dimension, a term or a quality word can be renamed".into(),
            None,
        );
    };
    if let Some((message, clash)) = clash(spans, symbol, new) {
        return refuse(message, Some(clash));
    }
    let mut edits = vec![declared];
    edits.extend(uses(spans, symbol));
    Ok(edits)
}

/// Another item of the symbol's kind already called `new`: the message and its name's span.
fn clash(spans: &Spans, symbol: Symbol, new: &str) -> Option<(String, Span)> {
    let (message, names, own): (String, Vec<&Named>, usize) = match symbol {
        Symbol::Dimension(d) => (
            format!("a dimension `{new}` is already declared"),
            spans.dimensions.iter().map(|o| &o.name).collect(),
            d,
        ),
        Symbol::Term(d, t) => {
            let dim = &spans.dimensions[d];
            (
                format!("`{}` already has a term `{new}`", dim.name.name),
                dim.terms.iter().map(|o| &o.name).collect(),
                t,
            )
        }
        Symbol::Quality(q) => (
            format!("a quality word `{new}` is already declared"),
            spans.quality_words.iter().map(|o| &o.name).collect(),
            q,
        ),
        Symbol::Setting(_) | Symbol::Rule(_) => return None,
    };
    let (_, other) = names
        .iter()
        .enumerate()
        .find(|(i, o)| *i != own && o.name == new)?;
    Some((message, other.span.clone()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::lsp::library::analyse;

    const FILE: &str = r#"rulebase t
state x { universe -1 .. 1 step 1 term left = -1 term right = 1 }
state y { universe -1 .. 1 step 1 term left = -1 term "far right" = 1 }
action f { universe -1 .. 1 step 1 term left = -1 term go = 1 }
quality { bad = -10 .. 0 good = 0 .. 10 }
if x is left and y is "far right" then go is good
if y is left then left (q = 1)
"#;

    fn spans() -> Spans {
        analyse("t.frb", FILE).spans.expect("the file parses")
    }

    fn at(text: &str, n: usize) -> usize {
        FILE.match_indices(text).nth(n).expect("the text occurs").0
    }

    fn texts(spans: &[Span]) -> Vec<&str> {
        spans.iter().map(|s| &FILE[s.clone()]).collect()
    }

    #[test]
    fn names_resolve_to_their_own_dimension() {
        let s = spans();
        // The `left` of `y is left` in the last rule is y's, the one after `then` f's.
        let (y_left, span) = symbol_at(&s, at("left", 4) + 2).unwrap();
        assert_eq!(y_left, Symbol::Term(1, 0));
        assert_eq!(&FILE[span], "left");
        assert_eq!(symbol_at(&s, at("left", 5)).unwrap().0, Symbol::Term(2, 0));
        assert_eq!(uses(&s, Symbol::Term(1, 0)).len(), 1);
        assert_eq!(texts(&uses(&s, Symbol::Term(1, 1))), ["\"far right\""]);
        assert_eq!(texts(&uses(&s, Symbol::Dimension(1))), ["y", "y"]);
        assert_eq!(uses(&s, Symbol::Quality(1)).len(), 1);
        assert_eq!(symbol_at(&s, at("(q", 0)).unwrap().0, Symbol::Rule(1));
        assert_eq!(symbol_at(&s, at("step", 0)), None);
    }

    #[test]
    fn renames_touch_one_dimension_and_refuse_clashes() {
        let s = spans();
        let edits = rename(&s, Symbol::Term(0, 0), "west").unwrap();
        assert_eq!(
            edits,
            [
                at("left", 0)..at("left", 0) + 4,
                at("left", 3)..at("left", 3) + 4
            ]
        );
        let refused = rename(&s, Symbol::Term(0, 0), "right").unwrap_err();
        assert_eq!(refused.message, "`x` already has a term `right`");
        assert_eq!(refused.clash.map(|c| &FILE[c]), Some("right"));
        assert!(rename(&s, Symbol::Dimension(0), "f").is_err());
        assert!(rename(&s, Symbol::Dimension(0), "z").is_ok());
        assert!(rename(&s, Symbol::Term(0, 0), " ").is_err());
        assert!(rename(&s, Symbol::Rule(0), "z").is_err());
    }
}
