//! Where each item of a rule file is written: the table of source spans.
//!
//! Built from the syntax tree alone, so it exists for every file that follows the grammar,
//! whatever its semantic errors: an editor finds the term a rule names, or every use of a
//! dimension, while the file still has an unknown term elsewhere. Names are resolved by
//! their text; the table only says where they stand. Items are in source order, so the
//! rules' spans are in the rule-base's rule order.

use pest::iterators::Pair;
use std::ops::Range;

use super::syntax::{Rule as Grammar, unescape};

/// A byte range of the source text.
pub type Span = Range<usize>;

/// A name as written: its text (quotes and escapes resolved) and the span of the token
/// (quotes included).
#[derive(Debug, Clone, PartialEq)]
pub struct Named {
    /// The name, as rules and queries refer to it.
    pub name: String,
    /// The token.
    pub span: Span,
}

/// Every located item of a file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Spans {
    /// The `settings { ... }` block, if the file has one (the first, if it has two).
    pub settings: Option<Span>,
    /// The `NAME = VALUE` lines of every `settings` block.
    pub setting_lines: Vec<SettingSpans>,
    /// The state and action dimensions, in source order.
    pub dimensions: Vec<DimensionSpans>,
    /// The `quality { ... }` block, if the file has one (the first, if it has two).
    pub quality: Option<Span>,
    /// The quality words of every `quality` block: `WORD = LOW .. HIGH` lines.
    pub quality_words: Vec<Declared>,
    /// The rules, in rule-base order.
    pub rules: Vec<RuleSpans>,
}

/// A name's declaration: the name and the whole line.
#[derive(Debug, Clone, PartialEq)]
pub struct Declared {
    /// The declared name.
    pub name: Named,
    /// The whole declaration (`term little = -0.05 phrase "a little"`).
    pub span: Span,
}

/// A `NAME = VALUE` setting line.
#[derive(Debug, Clone, PartialEq)]
pub struct SettingSpans {
    /// The setting's name as written (it may be no known setting).
    pub name: Named,
    /// The value.
    pub value: Span,
    /// The whole line.
    pub span: Span,
}

/// A `state` or `action` block.
#[derive(Debug, Clone, PartialEq)]
pub struct DimensionSpans {
    /// Whether it is the action (`action NAME { ... }`).
    pub action: bool,
    /// The dimension's name.
    pub name: Named,
    /// The whole block.
    pub span: Span,
    /// The `term` lines, in order.
    pub terms: Vec<Declared>,
}

/// An `if ... then ...` rule.
#[derive(Debug, Clone, PartialEq)]
pub struct RuleSpans {
    /// The whole rule.
    pub span: Span,
    /// The `DIM is VALUE` conditions, in order (none for `if any`).
    pub conditions: Vec<ConditionSpans>,
    /// The value after `then`.
    pub action: ValueSpan,
    /// The quality word of `is WORD`, if given.
    pub verdict: Option<Named>,
    /// The number of `(q = NUMBER)`, if given.
    pub q: Option<Span>,
}

/// A `DIM is VALUE` condition.
#[derive(Debug, Clone, PartialEq)]
pub struct ConditionSpans {
    /// The dimension's name.
    pub dimension: Named,
    /// Its value.
    pub value: ValueSpan,
}

/// A value in a rule: a term's name, a number or `any`.
#[derive(Debug, Clone, PartialEq)]
pub enum ValueSpan {
    /// A term's name.
    Term(Named),
    /// A number.
    Number(Span),
    /// `any`.
    Any(Span),
}

/// The span table of a `file` pair.
pub fn file(pair: Pair<'_, Grammar>) -> Spans {
    let mut spans = Spans::default();
    for item in pair.into_inner() {
        match item.as_rule() {
            Grammar::settings => {
                spans.settings.get_or_insert(span(&item));
                spans.setting_lines.extend(item.into_inner().map(setting));
            }
            Grammar::state | Grammar::action => spans.dimensions.push(dimension(item)),
            Grammar::quality => {
                spans.quality.get_or_insert(span(&item));
                spans.quality_words.extend(item.into_inner().map(declared));
            }
            Grammar::rule => spans.rules.push(rule(item)),
            _ => {}
        }
    }
    spans
}

/// A pair's span.
fn span(pair: &Pair<'_, Grammar>) -> Span {
    let s = pair.as_span();
    s.start()..s.end()
}

/// A pair's span up to the end of its last inner pair: without the trivia that pest counts
/// into a pair whose optional last part is absent.
fn tight(pair: &Pair<'_, Grammar>) -> Span {
    let end = pair
        .clone()
        .into_inner()
        .last()
        .map_or(pair.as_span().end(), |p| p.as_span().end());
    pair.as_span().start()..end
}

/// A `name` pair (an identifier or a string) or an identifier.
fn named(pair: Pair<'_, Grammar>) -> Named {
    let span = span(&pair);
    let token = match pair.as_rule() {
        Grammar::name => pair.into_inner().next().expect("a name holds a token"),
        _ => pair,
    };
    let name = match token.as_rule() {
        Grammar::string => unescape(token.into_inner().next().map_or("", |p| p.as_str())),
        _ => token.as_str().to_string(),
    };
    Named { name, span }
}

/// A term line or a quality word line: its first inner pair is the name.
fn declared(pair: Pair<'_, Grammar>) -> Declared {
    let whole = tight(&pair);
    let name = named(
        pair.into_inner()
            .next()
            .expect("a declaration starts with its name"),
    );
    Declared { name, span: whole }
}

fn setting(pair: Pair<'_, Grammar>) -> SettingSpans {
    let whole = tight(&pair);
    let mut inner = pair.into_inner();
    let name = named(inner.next().expect("a setting's name"));
    let value = span(&inner.next().expect("a setting's value"));
    SettingSpans {
        name,
        value,
        span: whole,
    }
}

fn dimension(pair: Pair<'_, Grammar>) -> DimensionSpans {
    let action = pair.as_rule() == Grammar::action;
    let whole = span(&pair);
    let mut inner = pair.into_inner();
    let name = named(inner.next().expect("a dimension's name"));
    let terms = inner
        .filter(|p| p.as_rule() == Grammar::term)
        .map(declared)
        .collect();
    DimensionSpans {
        action,
        name,
        span: whole,
        terms,
    }
}

fn rule(pair: Pair<'_, Grammar>) -> RuleSpans {
    let whole = tight(&pair);
    let mut conditions = Vec::new();
    let mut action = None;
    let (mut verdict, mut q) = (None, None);
    for item in pair.into_inner() {
        match item.as_rule() {
            Grammar::conditions => conditions = item.into_inner().filter_map(condition).collect(),
            Grammar::value => action = Some(value(item)),
            Grammar::verdict => verdict = item.into_inner().last().map(named),
            Grammar::q_value => q = item.into_inner().next().map(|n| span(&n)),
            _ => {}
        }
    }
    RuleSpans {
        span: whole,
        conditions,
        action: action.expect("a rule has an action"),
        verdict,
        q,
    }
}

/// A `condition` pair; `None` for the `any` of `if any` and for the `and` keywords.
fn condition(pair: Pair<'_, Grammar>) -> Option<ConditionSpans> {
    if pair.as_rule() != Grammar::condition {
        return None;
    }
    let mut inner = pair.into_inner().filter(|p| p.as_rule() != Grammar::kw_is);
    let dimension = named(inner.next().expect("a condition's dimension"));
    let value = value(inner.next().expect("a condition's value"));
    Some(ConditionSpans { dimension, value })
}

/// A `value` pair.
fn value(pair: Pair<'_, Grammar>) -> ValueSpan {
    let inner = pair.into_inner().next().expect("a value holds a token");
    match inner.as_rule() {
        Grammar::any_keyword => ValueSpan::Any(span(&inner)),
        Grammar::number => ValueSpan::Number(span(&inner)),
        _ => ValueSpan::Term(named(inner)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::source::Source;

    fn spans(text: &str) -> Spans {
        let source = Source::new("t.frb", text);
        file(super::super::syntax::parse_file(&source).expect("the test file parses"))
    }

    fn text<'t>(text: &'t str, span: &Span) -> &'t str {
        &text[span.clone()]
    }

    const FILE: &str = r#"rulebase t
settings {
    alpha = 0.5   # learning rate
}
state "cart x" { universe 0 .. 2 step 1  term "a \"b\"" = 0 term c = 2 # right
}
action f { universe 0 .. 1 step 1 term go = 1 }
quality { good = 0 .. 1 }
if "cart x" is "a \"b\"" then go is good # a comment
if any then 0.5 (q = 1)
if "cart x" is any and x is 1 then go (q = 2)
"#;

    #[test]
    fn names_are_unquoted_and_spans_cover_their_tokens() {
        let s = spans(FILE);
        let cart = &s.dimensions[0];
        assert!(!cart.action && s.dimensions[1].action);
        assert_eq!(cart.name.name, "cart x");
        assert_eq!(text(FILE, &cart.name.span), "\"cart x\"");
        assert_eq!(cart.terms[0].name.name, "a \"b\"");
        assert_eq!(text(FILE, &cart.terms[1].span), "term c = 2");
        assert!(text(FILE, &cart.span).ends_with("# right\n}"));
        assert_eq!(text(FILE, &s.setting_lines[0].span), "alpha = 0.5");
        assert_eq!(text(FILE, &s.setting_lines[0].value), "0.5");
        assert_eq!(s.quality_words[0].name.name, "good");
    }

    #[test]
    fn rules_keep_their_conditions_values_and_verdicts() {
        let s = spans(FILE);
        assert_eq!(s.rules.len(), 3);
        let first = &s.rules[0];
        assert_eq!(
            text(FILE, &first.span),
            r#"if "cart x" is "a \"b\"" then go is good"#
        );
        assert_eq!(first.conditions[0].dimension.name, "cart x");
        assert!(matches!(&first.conditions[0].value, ValueSpan::Term(t) if t.name == "a \"b\""));
        assert_eq!(
            first.verdict.as_ref().map(|v| v.name.as_str()),
            Some("good")
        );
        assert!(s.rules[1].conditions.is_empty());
        assert!(matches!(&s.rules[1].action, ValueSpan::Number(n) if text(FILE, n) == "0.5"));
        assert_eq!(s.rules[1].q.as_ref().map(|q| text(FILE, q)), Some("1"));
        let third = &s.rules[2];
        assert!(matches!(third.conditions[0].value, ValueSpan::Any(_)));
        assert_eq!(third.conditions[1].dimension.name, "x");
    }
}
