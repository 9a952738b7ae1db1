//! The one file where the language server reaches the friq library.
//!
//! Everything the server knows about rule files comes through here: `friq check`'s findings
//! (errors, or else warnings, exactly as `check` gets them), the spans of the file's items,
//! `friq fmt`'s canonical text, a rule's sentence and standing, the settings' documentation,
//! and the model types the hovers read. The other files of the server see only this module.

use std::sync::Arc;

use friq::Error;
use friq::Source;
use friq::model::SettingName;
use friq::report::{RuleBaseContext, Template, Templates, Words};
use friq::unstable::language;

pub use friq::RuleBase;
pub use friq::model::{Dimension, FuzzySet, Term};
pub use friq::unstable::language::{Named, Span, Spans, ValueSpan, quote_name, quote_string};

/// What the server knows about one text.
pub struct Analysis {
    /// `friq check`'s errors, or its warnings when there are none, in its order.
    pub findings: Vec<Finding>,
    /// Where each item is written, when the text follows the grammar.
    pub spans: Option<Spans>,
    /// The rule-base, when the text has no errors.
    pub rulebase: Option<RuleBase>,
}

/// One error or warning of `friq check`, located in the text.
pub struct Finding {
    /// A warning rather than an error.
    pub warning: bool,
    /// The one-line message.
    pub message: String,
    /// The span the caret points at (empty at the start without a location).
    pub span: Span,
    /// The notes, each with the span it points at in the same text, if any.
    pub notes: Vec<(Option<Span>, String)>,
    /// The hint.
    pub hint: Option<String>,
    /// The replacement a "did you mean `X`?" hint suggests for the span.
    pub suggestion: Option<String>,
}

/// Check a text as `friq check` checks a file of that name.
pub fn analyse(name: &str, text: &str) -> Analysis {
    let source = Source::new(name, text);
    let (checked, spans) = friq::unstable::check::parse_located(&source);
    let (rulebase, findings) = match checked {
        Ok((rb, warnings)) => (Some(rb), warnings),
        Err(errors) => (None, errors.0),
    };
    Analysis {
        findings: findings.iter().map(|e| finding(e, &source)).collect(),
        spans,
        rulebase,
    }
}

fn finding(e: &Error, source: &Arc<Source>) -> Finding {
    let here = |loc: Option<&friq::Location>| {
        loc.filter(|l| Arc::ptr_eq(&l.source, source))
            .map(|l| l.span.clone())
    };
    Finding {
        warning: e.is_warning(),
        message: e.message().to_string(),
        span: here(e.location()).unwrap_or(0..0),
        notes: e
            .notes()
            .iter()
            .map(|(loc, note)| (here(loc.as_ref()), note.clone()))
            .collect(),
        hint: e.hint_text().map(str::to_string),
        suggestion: e.hint_text().and_then(suggestion).map(str::to_string),
    }
}

/// The `X` of a hint that starts "did you mean `X`?".
fn suggestion(hint: &str) -> Option<&str> {
    let rest = hint.strip_prefix("did you mean `")?;
    rest.find("`?").map(|end| &rest[..end])
}

/// `friq fmt`'s output for a text, or the text's first error.
pub fn format(name: &str, text: &str) -> Result<String, String> {
    friq::parse(&Source::new(name, text))
        .map(|rb| friq::print(&rb))
        .map_err(|d| {
            d.errors()
                .first()
                .map_or_else(String::new, ToString::to_string)
        })
}

/// How `friq sentences` reads one rule.
pub struct Reading {
    /// The sentence, without its number.
    pub sentence: String,
    /// The quality word of the rule's q, if any.
    pub quality: Option<String>,
    /// The rule's standing among the actions at its position (`best here`, `worse than X`).
    pub standing: Option<String>,
}

/// The reading of rule `index` (0-based) of a rule-base.
pub fn reading(rb: &RuleBase, index: usize) -> Option<Reading> {
    let context = RuleBaseContext::of_rules(rb, Words::Relative, index..index + 1);
    let rule = context.rules.first()?;
    let text = Templates::embedded()
        .render(Template::Sentences, &context)
        .ok()?;
    let numbered = format!("{}. ", rule.number);
    let sentence = text.trim().strip_prefix(&numbered)?.to_string();
    Some(Reading {
        sentence,
        quality: rule.quality.clone(),
        standing: rule.standing.as_ref().map(|s| s.label.clone()),
    })
}

/// What the documentation says about one setting.
pub struct SettingDoc {
    /// The name.
    pub name: &'static str,
    /// One line saying what it does.
    pub description: &'static str,
    /// The values it takes, in words.
    pub expected: String,
    /// The words it takes, if it takes words.
    pub words: &'static [&'static str],
}

/// Every setting, in canonical order.
pub fn settings() -> Vec<SettingDoc> {
    SettingName::ALL.iter().map(|s| setting_doc(*s)).collect()
}

/// The setting called `name`, if there is one.
pub fn setting(name: &str) -> Option<SettingDoc> {
    SettingName::parse(name).map(setting_doc)
}

fn setting_doc(s: SettingName) -> SettingDoc {
    SettingDoc {
        name: s.as_str(),
        description: s.description(),
        expected: s.expected(),
        words: s.words().unwrap_or(&[]),
    }
}

/// The default of setting `name` for a file with `states` state dimensions, in words.
pub fn default_text(name: &str, states: usize) -> Option<String> {
    let s = SettingName::parse(name)?;
    Some(match (s, s.default_value()) {
        (_, Some(v)) => v.to_string(),
        (SettingName::ShepardPower, None) => format!(
            "{}, the number of antecedent dimensions",
            number(states as f64 + 1.0)
        ),
        (_, None) if s.is_required() => "none: a runnable experiment must give it".to_string(),
        (_, None) => "set by the run (docs/friq-spec.md 9)".to_string(),
    })
}

/// The value of setting `name` in effect in a rule-base: given or defaulted.
pub fn in_effect(rb: &RuleBase, name: &str) -> Option<String> {
    let s = SettingName::parse(name)?;
    match s {
        SettingName::ShepardPower => Some(number(rb.shepard_power())),
        _ => rb.settings.get(s).map(|v| v.to_string()),
    }
}

/// A number as files write it.
pub fn number(v: f64) -> String {
    friq::unstable::number::format(v)
}

/// A fuzzy set as files write it (`triangle(-1, 0, 1)`).
pub fn fuzzy_set(set: &FuzzySet) -> String {
    language::print_fuzzy_set(set)
}

/// A universe as files write it (`-8 .. 8 step 0.016`).
pub fn universe(d: &Dimension) -> String {
    language::print_universe(&d.universe)
}

/// A scaling as files write it (a steepness or `terms`).
pub fn scaling(d: &Dimension) -> String {
    language::print_scaling(&d.scaling)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggestions_come_from_did_you_mean_hints() {
        assert_eq!(suggestion("did you mean `right`?"), Some("right"));
        assert_eq!(
            suggestion("did you mean `cartpole`? known environments: `a`"),
            Some("cartpole")
        );
        assert_eq!(suggestion("the terms of `x` are `a`"), None);
    }

    #[test]
    fn findings_are_check_s_with_their_spans() {
        let text = "rulebase t\nstate x { universe 0 .. 1 step 1 term a = 0 term b = 1 }\naction f { universe 0 .. 1 step 1 term go = 1 }\nif x is bb then go (q = 1)\n";
        let a = analyse("t.frb", text);
        assert!(a.rulebase.is_none() && a.spans.is_some());
        let f = &a.findings[0];
        assert_eq!(&text[f.span.clone()], "bb");
        assert_eq!(f.suggestion.as_deref(), Some("b"));
        assert!(!f.warning);
    }
}
