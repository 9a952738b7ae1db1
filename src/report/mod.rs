//! Reports: rule-bases as tables, sentences and a Markdown report, through templates.
//!
//! This module owns the *contexts* the templates receive ([`RuleBaseContext`] for `table`,
//! `labels` and `sentences`; [`ReportContext`] for `report`; every field is documented there,
//! for users writing their own templates), the shipped templates (`templates/*.j2`, embedded)
//! and their loading and rendering ([`Templates`]).
//!
//! - `table`: Table I of the paper, one column per state with term names, the action and q;
//! - `labels`: Table II, the same with labels and the quality word;
//! - `sentences`: "If the cart is to the right of the center and ... then full throttle to
//!   the right is the best action here.", each rule's action against the other actions at
//!   its position ([`Words::Relative`], docs/friq-spec.md 9), or with [`Words::Absolute`]
//!   "... is a bad idea: do something else." for bad rules;
//! - `report`: what was learned first (the summary: solved or not, the stop test, the greedy
//!   run, the success rate over seeded starts, the strategy), the rules in words and as tables,
//!   the policy surface, rule usage, learning curve and reduction history when the context has
//!   them, then the settings and the dimensions with their partition plots.

mod context;
mod document;
mod escape;
mod outcome;
mod surface;
mod templates;
mod words;

pub(crate) use context::display_number;
pub use context::{
    Align, Badness, CellContext, CellKind, DimensionContext, QualitySource, Role, RuleBaseContext,
    RuleContext, Table, Tables, TermContext,
};
pub use document::{
    LearningContext, ReductionContext, ReportContext, SettingContext, Stage, Summary, UsageContext,
    UsageRow,
};
pub use escape::{code_span, link_destination, markdown as escape_markdown, plain as escape_plain};
pub use outcome::{
    GreedyRun, OutcomeContext, StopTest, SuccessRate, TaskVerdict, ValidationContext, ValidationRow,
};
pub(crate) use surface::choose_surface;
pub use surface::{Held, SurfaceContext};
pub use templates::{Template, Templates, embedded_names};
pub use words::{Rank, Standing, Words, hedge};

use crate::error::Error;
use crate::model::RuleBase;

/// Which words a rule table shows.
///
/// ```
/// use friq::report::{TableStyle, Templates, TextFormat};
///
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// let table =
///     |style| friq::report::table(&rb, style, TextFormat::Text, &Templates::embedded());
/// assert!(table(TableStyle::Names)?.starts_with("R#  shift  speed   pole "));
/// assert!(table(TableStyle::Labels)?.starts_with("R#  shift  speed   pole pos"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TableStyle {
    /// Term names and q (Table I of the paper).
    Names,
    /// Labels and quality words (Table II).
    Labels,
}

/// Plain text for a terminal, or Markdown.
///
/// ```
/// use friq::report::{TableStyle, Templates, TextFormat};
///
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// let md = friq::report::table(
///     &rb,
///     TableStyle::Names,
///     TextFormat::Markdown,
///     &Templates::embedded(),
/// )?;
/// assert!(md.starts_with("| R#"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TextFormat {
    /// Plain text.
    Text,
    /// Markdown.
    Markdown,
}

impl Template {
    /// The table template of a style and format.
    pub fn table(style: TableStyle, format: TextFormat) -> Template {
        match (style, format) {
            (TableStyle::Names, TextFormat::Text) => Template::Table,
            (TableStyle::Names, TextFormat::Markdown) => Template::TableMarkdown,
            (TableStyle::Labels, TextFormat::Text) => Template::Labels,
            (TableStyle::Labels, TextFormat::Markdown) => Template::LabelsMarkdown,
        }
    }
}

/// The rules of a rule-base as a table, with relative words (for other words, render a
/// [`RuleBaseContext::with_words`] with [`Template::table`]).
///
/// ```
/// use friq::report::{TableStyle, Templates, TextFormat};
///
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// let text = friq::report::table(
///     &rb,
///     TableStyle::Names,
///     TextFormat::Text,
///     &Templates::embedded(),
/// )?;
/// let first = text.lines().nth(2).unwrap();
/// assert_eq!(
///     first,
///     " 1  right  stands  upright      right  right10   1325.10"
/// );
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn table(
    rb: &RuleBase,
    style: TableStyle,
    format: TextFormat,
    templates: &Templates,
) -> Result<String, Error> {
    templates.render(Template::table(style, format), &RuleBaseContext::new(rb))
}

/// The rules of a rule-base as numbered sentences, with relative words (for other words,
/// render a [`RuleBaseContext::with_words`] with [`Template::Sentences`]).
///
/// ```
/// use friq::report::Templates;
///
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// let text = friq::report::sentences(&rb, &Templates::embedded())?;
/// assert_eq!(text.lines().count(), 5);
/// assert!(
///     text.lines()
///         .nth(2)
///         .unwrap()
///         .ends_with("then go to the left with high speed is the best action here.")
/// );
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn sentences(rb: &RuleBase, templates: &Templates) -> Result<String, Error> {
    templates.render(Template::Sentences, &RuleBaseContext::new(rb))
}

/// The report, as Markdown or plain text.
///
/// ```
/// use friq::report::{ReportContext, Templates, TextFormat};
///
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// let md = friq::report::report(
///     &ReportContext::new(&rb),
///     TextFormat::Markdown,
///     &Templates::embedded(),
/// )?;
/// assert!(md.starts_with("# "));
/// assert!(md.contains("| R#")); // the rules as a table
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn report(
    context: &ReportContext,
    format: TextFormat,
    templates: &Templates,
) -> Result<String, Error> {
    let template = match format {
        TextFormat::Markdown => Template::Report,
        TextFormat::Text => Template::ReportText,
    };
    templates.render(template, context)
}
