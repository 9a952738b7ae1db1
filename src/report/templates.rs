//! The templates: embedded in the binary, replaceable by name from a folder, rendered strictly.
//!
//! Every template is a minijinja (Jinja2) file. Undefined variables are errors, blocks trim
//! their newline (`trim_blocks`, `lstrip_blocks`) and a file's final newline is kept. Every
//! printed value is escaped for the template's format ([`super::escape`]: `*.md.j2` for
//! Markdown, `*.txt.j2` for a terminal). Besides the minijinja built-ins, these filters are
//! available: `ljust(width)` and `rjust(width)` pad a value to a width in characters,
//! `number` writes a number for reading ([`crate::number::display_number`]), `percent` a
//! percentage, `code` makes a Markdown code span ([`super::code_span`]) and `link` a link
//! destination ([`super::link_destination`]).

use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

use minijinja::syntax::SyntaxConfig;
use minijinja::{Environment, UndefinedBehavior};
use serde::Serialize;

use super::escape;
use crate::error::{Error, ErrorKind};
use crate::source::{Location, Source};

/// A template friq renders, by the file name it has in `templates/` and in a `--templates`
/// folder.
///
/// ```
/// use friq::report::{RuleBaseContext, Template, Templates};
///
/// assert_eq!(Template::Sentences.file_name(), "sentences.txt.j2");
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// let text = Templates::embedded().render(Template::Sentences, &RuleBaseContext::new(&rb))?;
/// assert!(text.starts_with("1. If the cart is to the right of the center"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Template {
    /// `table.txt.j2`: the rules with term names, an aligned plain-text table.
    Table,
    /// `table.md.j2`: the same as Markdown.
    TableMarkdown,
    /// `labels.txt.j2`: the rules with labels and quality words, plain text.
    Labels,
    /// `labels.md.j2`: the same as Markdown.
    LabelsMarkdown,
    /// `sentences.txt.j2`: one numbered sentence per rule.
    Sentences,
    /// `report.md.j2`: the Markdown report of a run.
    Report,
    /// `report.txt.j2`: the same as plain text.
    ReportText,
}

/// The shipped templates by file name; `macros.j2` holds the macros the others import.
const EMBEDDED: &[(&str, &str)] = &[
    ("macros.j2", include_str!("../../templates/macros.j2")),
    ("table.txt.j2", include_str!("../../templates/table.txt.j2")),
    ("table.md.j2", include_str!("../../templates/table.md.j2")),
    (
        "labels.txt.j2",
        include_str!("../../templates/labels.txt.j2"),
    ),
    ("labels.md.j2", include_str!("../../templates/labels.md.j2")),
    (
        "sentences.txt.j2",
        include_str!("../../templates/sentences.txt.j2"),
    ),
    ("report.md.j2", include_str!("../../templates/report.md.j2")),
    (
        "report.txt.j2",
        include_str!("../../templates/report.txt.j2"),
    ),
];

impl Template {
    /// Every template friq renders.
    pub const ALL: &'static [Template] = &[
        Template::Table,
        Template::TableMarkdown,
        Template::Labels,
        Template::LabelsMarkdown,
        Template::Sentences,
        Template::Report,
        Template::ReportText,
    ];

    /// The file name.
    pub fn file_name(self) -> &'static str {
        match self {
            Template::Table => "table.txt.j2",
            Template::TableMarkdown => "table.md.j2",
            Template::Labels => "labels.txt.j2",
            Template::LabelsMarkdown => "labels.md.j2",
            Template::Sentences => "sentences.txt.j2",
            Template::Report => "report.md.j2",
            Template::ReportText => "report.txt.j2",
        }
    }
}

/// The file names of the shipped templates, macros included.
///
/// ```
/// let names: Vec<&str> = friq::report::embedded_names().collect();
/// assert!(names.contains(&"report.md.j2") && names.contains(&"macros.j2"));
/// ```
pub fn embedded_names() -> impl Iterator<Item = &'static str> {
    EMBEDDED.iter().map(|(name, _)| *name)
}

/// A set of loaded templates.
///
/// ```
/// use friq::report::{RuleBaseContext, Template, Templates};
///
/// let dir = tempfile::tempdir()?;
/// std::fs::write(
///     dir.path().join("table.txt.j2"),
///     "{{ name }}: {{ rules | length }} rules\n",
/// )?;
/// let templates = Templates::with_overrides(dir.path())?;
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// let text = templates.render(Template::Table, &RuleBaseContext::new(&rb))?;
/// assert_eq!(text, "cart-pole, Table II: 5 rules\n");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct Templates {
    env: Environment<'static>,
    /// Each template's source under its display name (a path, or `templates/NAME`), so that
    /// errors can quote the line.
    sources: HashMap<String, Arc<Source>>,
}

impl Templates {
    /// The shipped templates.
    pub fn embedded() -> Templates {
        let mut t = Templates::empty();
        for (name, text) in EMBEDDED {
            t.add(name, Source::new(format!("templates/{name}"), *text))
                .expect("the shipped templates compile (tested)");
        }
        t
    }

    /// The shipped templates, with every `*.j2` file of `dir` replacing the shipped one of the
    /// same name. Other `*.j2` files are added too, so templates can import them. A syntax
    /// error is reported here, with the file, line and column.
    pub fn with_overrides(dir: &Path) -> Result<Templates, Error> {
        let mut t = Templates::embedded();
        let entries = std::fs::read_dir(dir).map_err(|e| Error::io(dir, "read the folder", e))?;
        let mut files = Vec::new();
        for entry in entries {
            let path = entry
                .map_err(|e| Error::io(dir, "read the folder", e))?
                .path();
            if path.is_file() && path.extension().is_some_and(|e| e == "j2") {
                files.push(path);
            }
        }
        files.sort();
        for path in files {
            let name = path
                .file_name()
                .expect("a file has a name")
                .to_string_lossy()
                .into_owned();
            let text = crate::input::read_text(&path, crate::input::Kind::Document)?;
            t.add(&name, Source::new(path.display().to_string(), text))?;
        }
        Ok(t)
    }

    /// Render a template with a context (any serializable value, usually a
    /// [`super::RuleBaseContext`] or [`super::ReportContext`]).
    pub fn render<S: Serialize>(&self, template: Template, context: &S) -> Result<String, Error> {
        let name = template.file_name();
        let tmpl = self.env.get_template(name).map_err(|e| self.error(&e))?;
        tmpl.render(minijinja::value::Serde(context))
            .map_err(|e| self.error(&e))
    }

    fn empty() -> Templates {
        let mut env = Environment::new();
        env.set_undefined_behavior(UndefinedBehavior::Strict);
        env.set_auto_escape_callback(escape::mode);
        env.set_formatter(escape::format);
        env.set_debug(true);
        env.set_syntax(
            SyntaxConfig::builder()
                .trim_blocks(true)
                .lstrip_blocks(true)
                .keep_trailing_newline(true)
                .build()
                .expect("the default delimiters are valid"),
        );
        env.add_filter("ljust", |s: String, width: usize| pad(s, width, false));
        env.add_filter("rjust", |s: String, width: usize| pad(s, width, true));
        env.add_filter("code", escape::code_filter);
        env.add_filter("link", escape::link_filter);
        env.add_filter("number", super::display_number);
        env.add_filter("percent", percent);
        // One precision for a column: `{{ share|fixed(2) }}` is "10.30", "9.19".
        env.add_filter("fixed", |v: f64, digits: usize| format!("{v:.digits$}"));
        Templates {
            env,
            sources: HashMap::new(),
        }
    }

    fn add(&mut self, name: &str, source: Arc<Source>) -> Result<(), Error> {
        self.sources.insert(name.to_string(), source.clone());
        self.env
            .add_template_owned(name.to_string(), source.text.clone())
            .map_err(|e| self.error(&e))
    }

    /// A minijinja error as a located friq error: `FILE:LINE:COL: template `NAME`: WHAT`.
    fn error(&self, e: &minijinja::Error) -> Error {
        let name = e.name().unwrap_or("?");
        let mut message = format!("template `{name}`: {}", e.kind());
        if let Some(detail) = e.detail() {
            message = format!("{message}: {detail}");
        }
        let source = self.sources.get(name);
        let span = e
            .range()
            .or_else(|| Some(line_span(&source?.text, e.line()?)));
        match (source, span) {
            (Some(source), Some(span)) => Error::new(ErrorKind::Template, message).at(Location {
                source: source.clone(),
                span,
            }),
            _ => {
                let line = e.line().map(|l| format!(" (line {l})")).unwrap_or_default();
                Error::new(ErrorKind::Template, format!("{message}{line}"))
            }
        }
    }
}

/// The widest padding a template may ask for (in characters).
const MAX_WIDTH: usize = 1 << 24;

/// `s` padded with spaces to `width` characters, on the left when `right`-aligned. A text as
/// long as the width or longer stays as it is.
fn pad(s: String, width: usize, right: bool) -> Result<String, minijinja::Error> {
    if width > MAX_WIDTH {
        return Err(minijinja::Error::new(
            minijinja::ErrorKind::InvalidOperation,
            format!("a width of {width} is more than {MAX_WIDTH} characters"),
        ));
    }
    let fill = " ".repeat(width.saturating_sub(s.chars().count()));
    Ok(if right { fill + &s } else { s + &fill })
}

/// A percentage with one decimal and the sign: `96.3%`, `100%` (no `.0`).
fn percent(v: f64) -> String {
    let text = format!("{v:.1}");
    format!("{}%", text.strip_suffix(".0").unwrap_or(&text))
}

/// The byte span of a 1-based line.
fn line_span(text: &str, line: usize) -> std::ops::Range<usize> {
    let start: usize = text
        .split_inclusive('\n')
        .take(line - 1)
        .map(str::len)
        .sum();
    let len = text[start..].find('\n').unwrap_or(text.len() - start);
    start..start + len
}
