//! The canonical text of a rule-base: what `friq fmt` prints and every command writes.
//!
//! Order: comments, header, `settings`, states, the action, `quality`, rules. Numbers are
//! written so they parse back to the same f64 ([`crate::number::format`]), so
//! `parse(print(x)) == x`.

use std::fmt::Write;

use crate::model::{Dimension, EnvironmentDecl, FuzzySet, Rule, RuleBase, Scaling, UniverseSpec};
use crate::number::format as num;

/// The canonical text (what `friq fmt` prints): it reads back to the same rule-base.
///
/// ```
/// let rb = friq::load("rulebases/mountaincar.frb".as_ref())?;
/// let text = friq::print(&rb);
/// assert_eq!(friq::parse_str("again.frb", &text)?, rb);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn print(rb: &RuleBase) -> String {
    let mut out = String::new();
    comments(&mut out, "", &rb.comments);
    let _ = writeln!(out, "rulebase {}", quote_string(&rb.name));
    comments(&mut out, "", &rb.description_comments);
    if let Some(d) = &rb.description {
        let _ = writeln!(out, "description {}", quote_string(d));
    }
    comments(&mut out, "", &rb.environment_comments);
    match &rb.environment {
        Some(EnvironmentDecl::Builtin(name)) => {
            let _ = writeln!(out, "environment {name}");
        }
        Some(EnvironmentDecl::Process {
            command, folder, ..
        }) => {
            let _ = write!(out, "environment process {}", quote_string(command));
            if let Some(folder) = folder {
                let _ = write!(out, " in {}", quote_string(folder));
            }
            out.push('\n');
        }
        Some(EnvironmentDecl::Gymnasium(id)) => {
            let _ = writeln!(out, "environment gymnasium {}", quote_string(id));
        }
        None => {}
    }
    let settings = &rb.settings;
    if !(settings.entries.is_empty()
        && settings.comments.is_empty()
        && settings.end_comments.is_empty())
    {
        out.push('\n');
        comments(&mut out, "", &settings.comments);
        out.push_str("settings {\n");
        for s in &settings.entries {
            comments(&mut out, "    ", &s.comments);
            let _ = writeln!(out, "    {} = {}", s.name, s.value);
        }
        comments(&mut out, "    ", &settings.end_comments);
        out.push_str("}\n");
    }
    for d in &rb.states {
        dimension(&mut out, "state", d);
    }
    dimension(&mut out, "action", &rb.action);
    if !(rb.quality.is_empty()
        && rb.quality_comments.is_empty()
        && rb.quality_end_comments.is_empty())
    {
        out.push('\n');
        comments(&mut out, "", &rb.quality_comments);
        out.push_str("quality {\n");
        for w in &rb.quality {
            comments(&mut out, "    ", &w.comments);
            let _ = write!(
                out,
                "    {} = {} .. {}",
                quote_name(&w.word),
                num(w.low),
                num(w.high)
            );
            if let Some(t) = w.typical {
                let _ = write!(out, " typical {}", num(t));
            }
            out.push('\n');
        }
        comments(&mut out, "    ", &rb.quality_end_comments);
        out.push_str("}\n");
    }
    if !rb.rules.is_empty() {
        out.push('\n');
    }
    for r in &rb.rules {
        comments(&mut out, "", &r.comments);
        out.push_str(&rule(rb, r));
        out.push('\n');
    }
    if !rb.trailing_comments.is_empty() {
        out.push('\n');
        comments(&mut out, "", &rb.trailing_comments);
    }
    out
}

/// Comment lines, each as `# TEXT` (`#` alone when empty). A comment with newlines (from a
/// YAML or JSON twin, or a program) is written as one comment line per line, so that it stays
/// a comment.
fn comments(out: &mut String, indent: &str, lines: &[String]) {
    for line in lines.iter().flat_map(|l| l.split('\n')) {
        let line = line.trim_end();
        if line.is_empty() {
            let _ = writeln!(out, "{indent}#");
        } else {
            let _ = writeln!(out, "{indent}# {line}");
        }
    }
}

fn dimension(out: &mut String, keyword: &str, d: &Dimension) {
    out.push('\n');
    comments(out, "", &d.comments);
    let _ = write!(out, "{keyword} {}", quote_name(&d.name));
    if let Some(p) = &d.phrase {
        let _ = write!(out, " {}", quote_string(p));
    }
    out.push_str(" {\n");
    let c = &d.item_comments;
    if let Some(l) = &d.label {
        comments(out, "    ", &c.label);
        let _ = writeln!(out, "    label {}", quote_string(l));
    }
    if let Some(u) = &d.unit {
        comments(out, "    ", &c.unit);
        let _ = writeln!(out, "    unit {}", quote_string(u));
    }
    comments(out, "    ", &c.universe);
    let _ = writeln!(out, "    universe {}", universe(&d.universe));
    comments(out, "    ", &c.scaling);
    let _ = writeln!(out, "    scaling {}", scaling(&d.scaling));
    if let Some(r) = d.resolution {
        comments(out, "    ", &c.resolution);
        let _ = writeln!(out, "    resolution {}", num(r));
    }
    if let Some(start) = d.start {
        comments(out, "    ", &c.start);
        let _ = writeln!(out, "    start {start}");
    }
    for t in &d.terms {
        comments(out, "    ", &t.comments);
        let _ = write!(out, "    term {} = {}", quote_name(&t.name), num(t.value));
        if let Some(set) = &t.set {
            let _ = write!(out, " {}", fuzzy_set(set));
        }
        if let Some(l) = &t.label {
            let _ = write!(out, " label {}", quote_string(l));
        }
        if let Some(p) = &t.phrase {
            let _ = write!(out, " phrase {}", quote_string(p));
        }
        out.push('\n');
    }
    comments(out, "    ", &c.end);
    out.push_str("}\n");
}

/// A value of a dimension as a rule writes it: its term's name, a number, or `any`.
pub fn value(d: &Dimension, v: f64) -> String {
    if v.is_nan() {
        return "any".into();
    }
    match d.term_at(v) {
        Some(t) => quote_name(&t.name),
        None => d.position_text(v),
    }
}

/// A universe as a dimension block writes it after `universe`: `-8 .. 8 step 0.016` or
/// `points -1, 0, 1`.
pub fn universe(u: &UniverseSpec) -> String {
    match u {
        UniverseSpec::Range { min, max, step } => {
            format!("{} .. {} step {}", num(*min), num(*max), num(*step))
        }
        UniverseSpec::Points(p) => {
            let list: Vec<String> = p.iter().map(|v| num(*v)).collect();
            format!("points {}", list.join(", "))
        }
    }
}

/// A term's fuzzy set as a term line writes it: `triangle(a, b, c)` or `trapezoid(a, b, c, d)`.
pub fn fuzzy_set(set: &FuzzySet) -> String {
    let (kind, points): (&str, &[f64]) = match set {
        FuzzySet::Triangle(p) => ("triangle", p),
        FuzzySet::Trapezoid(p) => ("trapezoid", p),
    };
    let points: Vec<String> = points.iter().map(|v| num(*v)).collect();
    format!("{kind}({})", points.join(", "))
}

/// A scaling as a dimension block writes it after `scaling`: a steepness or `terms`.
pub fn scaling(s: &Scaling) -> String {
    match s {
        Scaling::Constant(s) => num(*s),
        Scaling::Terms => "terms".into(),
    }
}

/// One rule in canonical form (without its comments). Don't-care conditions are left out.
pub fn rule(rb: &RuleBase, r: &Rule) -> String {
    let mut out = position(rb, r);
    if let Some(word) = rb.quality_word(r.q) {
        let _ = write!(out, " is {}", quote_name(word));
    }
    let _ = write!(out, " (q = {})", num(r.q));
    out
}

/// A rule's position in canonical form, without quality word and q: `if .. then ACTION`.
pub fn position(rb: &RuleBase, r: &Rule) -> String {
    let conditions: Vec<String> = rb
        .states
        .iter()
        .zip(&r.states)
        .filter(|(_, v)| !v.is_nan())
        .map(|(d, v)| format!("{} is {}", quote_name(&d.name), value(d, *v)))
        .collect();
    let mut out = if conditions.is_empty() {
        "if any".to_string()
    } else {
        format!("if {}", conditions.join(" and "))
    };
    let _ = write!(out, " then {}", value(&rb.action, r.action));
    out
}

/// A name as the language writes it: bare if it is an identifier, else quoted.
pub fn quote_name(name: &str) -> String {
    let mut chars = name.chars();
    let ident = chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        && !matches!(
            name,
            "if" | "then" | "and" | "is" | "any" | "inf" | "nan" | "infinity"
        )
        && !name.to_ascii_lowercase().starts_with("inf")
        && !name.to_ascii_lowercase().starts_with("nan");
    if ident {
        name.to_string()
    } else {
        quote_string(name)
    }
}

/// A string literal with `"` and `\` escaped.
pub fn quote_string(text: &str) -> String {
    let mut out = String::from("\"");
    for c in text.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\t' => out.push_str("\\t"),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}
