//! [`RuleBaseContext`]: what the `table`, `labels` and `sentences` templates receive, a
//! serializable view of a [`RuleBase`] with every word a template needs already chosen.
//!
//! A template sees the fields by their names: `name`, `states`, `action`, `rules`, `tables`,
//! and so on, e.g. `{% for rule in rules %}{{ rule.number }}: {{ rule.action.label }}{% endfor %}`.

use crate::number::display_column;
pub use crate::number::display_number;
use serde::Serialize;

use crate::language::{print_fuzzy_set, print_scaling, print_universe};
use crate::model::{Dimension, Rule, RuleBase, Term};

use super::words::{self, Standing, TERM_TOLERANCE, Words};

/// A rule-base as the templates see it.
///
/// ```
/// use friq::report::{RuleBaseContext, Template, Templates, Words};
///
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?; // the paper's Table II
/// let context = RuleBaseContext::with_words(&rb, Words::Absolute);
/// assert_eq!(context.name, "cart-pole, Table II");
/// assert_eq!(context.rules.len(), 5);
/// let table = Templates::embedded().render(Template::Labels, &context)?;
/// assert!(table.lines().nth(6).unwrap().ends_with("very bad"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Serialize)]
pub struct RuleBaseContext {
    /// The rule-base's name (`rulebase "NAME"`).
    pub name: String,
    /// The `description`, if the file has one.
    pub description: Option<String>,
    /// The `environment` (e.g. `cartpole`), if the file names one.
    pub environment: Option<String>,
    /// The state dimensions, in order.
    pub states: Vec<DimensionContext>,
    /// The action dimension.
    pub action: DimensionContext,
    /// Where the rules' quality words come from.
    pub quality_source: QualitySource,
    /// The rules, in rule-base order.
    pub rules: Vec<RuleContext>,
    /// The rules as ready-made tables.
    pub tables: Tables,
    /// Which words the shipped templates describe rules with: `relative` (each rule's
    /// `standing`) or `absolute` (its `quality` and `badness`).
    pub words: Words,
}

/// Where quality words come from.
///
/// ```
/// use friq::report::{QualitySource, RuleBaseContext};
///
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// assert_eq!(
///     RuleBaseContext::new(&rb).quality_source,
///     QualitySource::File
/// );
/// let mut bare = rb.clone();
/// bare.quality.clear();
/// assert_eq!(
///     RuleBaseContext::new(&bare).quality_source,
///     QualitySource::Humanize
/// );
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum QualitySource {
    /// The file's `quality` block.
    File,
    /// The reference's humanize labels against the rules' q range (the file has no words).
    Humanize,
}

/// Whether a dimension is a state or the action.
///
/// ```
/// use friq::report::{Role, RuleBaseContext};
///
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// let context = RuleBaseContext::new(&rb);
/// assert!(context.states.iter().all(|d| d.role == Role::State));
/// assert_eq!(context.action.role, Role::Action);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Role {
    /// A state dimension.
    State,
    /// The action dimension.
    Action,
}

/// One dimension.
///
/// ```
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// let pole = &friq::report::RuleBaseContext::new(&rb).states[2];
/// assert_eq!(
///     (pole.name.as_str(), pole.label.as_str()),
///     ("pole", "pole pos")
/// );
/// assert_eq!(pole.phrase, "the pole is {term}");
/// assert_eq!(pole.terms.len(), 9);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Serialize)]
pub struct DimensionContext {
    /// The name rules use (`shift`).
    pub name: String,
    /// The column header of label tables: the `label`, else the name.
    pub label: String,
    /// The unit of the values (`m/s`), if the file gives one; the tables' headers show it
    /// as `NAME (UNIT)`.
    pub unit: Option<String>,
    /// `state` or `action`.
    pub role: Role,
    /// The sentence fragment, `{term}` standing for a term's phrase: the file's phrase, else
    /// `LABEL is {term}` for a state and `LABEL {term}` for the action.
    pub phrase: String,
    /// The universe as the file writes it (`-8 .. 8 step 0.016`).
    pub universe: String,
    /// The scaling as the file writes it (a steepness or `terms`).
    pub scaling: String,
    /// The learning grid step, if given.
    pub resolution: Option<f64>,
    /// The terms, in ascending order of value.
    pub terms: Vec<TermContext>,
    /// The partition plot's path relative to the report, when one was drawn (report only).
    pub plot: Option<String>,
}

/// One term.
///
/// ```
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// let context = friq::report::RuleBaseContext::new(&rb);
/// let upright = context.states[2]
///     .terms
///     .iter()
///     .find(|t| t.name == "upright")
///     .unwrap();
/// assert_eq!((upright.value, upright.label.as_str()), (0.0, "stands"));
/// assert_eq!(upright.phrase, "standing");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Serialize)]
pub struct TermContext {
    /// The name (`little left`).
    pub name: String,
    /// The crisp value.
    pub value: f64,
    /// The value for reading ([`display_number`]).
    pub value_text: String,
    /// The label: the term's `label`, else its name.
    pub label: String,
    /// The sentence words: the `phrase`, else the label.
    pub phrase: String,
    /// The fuzzy set as the file writes it (`triangle(-1, 0, 1)`), if any.
    pub set: Option<String>,
}

/// One rule.
///
/// ```
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// let rule = &friq::report::RuleBaseContext::new(&rb).rules[0];
/// assert_eq!(rule.number, 1);
/// assert_eq!(rule.conditions[0], "the cart is to the right of the center");
/// assert_eq!(rule.quality.as_deref(), Some("good"));
/// assert_eq!(rule.standing.as_ref().unwrap().label, "best here");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Serialize)]
pub struct RuleContext {
    /// 1-based position in the rule-base (the tables' R#).
    pub number: usize,
    /// One cell per state dimension, in dimension order.
    pub states: Vec<CellContext>,
    /// The action cell.
    pub action: CellContext,
    /// The clauses of the states the rule cares about, in order: ready to join with "and".
    pub conditions: Vec<String>,
    /// The consequent q.
    pub q: f64,
    /// q for reading ([`display_number`]).
    pub q_text: String,
    /// The quality word: the file's word for q, else the humanize label; none when neither
    /// applies (q outside the file's words, or every q is 0).
    pub quality: Option<String>,
    /// `bad` or `very bad` when the rule says what not to do: the quality word contains "very
    /// bad" or "bad", or (humanized) q < 0.
    pub badness: Option<Badness>,
    /// The rule's action against the other actions at its position (docs/friq-spec.md 9);
    /// none when the rule-base has no answer there.
    pub standing: Option<Standing>,
}

/// How bad a rule's action is.
///
/// ```
/// use friq::report::{Badness, RuleBaseContext};
///
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// let badness: Vec<Option<Badness>> = RuleBaseContext::new(&rb)
///     .rules
///     .iter()
///     .map(|r| r.badness)
///     .collect();
/// assert_eq!(
///     badness,
///     [None, None, None, Some(Badness::Bad), Some(Badness::VeryBad)]
/// );
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Badness {
    /// A bad rule: its action should not be taken.
    #[serde(rename = "bad")]
    Bad,
    /// A very bad rule.
    #[serde(rename = "very bad")]
    VeryBad,
}

/// What a rule says about one dimension.
///
/// ```
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// let rule = &friq::report::RuleBaseContext::new(&rb).rules[1];
/// let pole = &rule.states[2];
/// assert_eq!(
///     (pole.name.as_str(), pole.value),
///     ("little left", Some(-0.0524))
/// );
/// assert_eq!(
///     pole.clause.as_deref(),
///     Some("the pole is a little bit to the left")
/// );
/// assert_eq!(rule.action.label, "full left");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Serialize)]
pub struct CellContext {
    /// `term` (the value is a term's, within 1e-4, the reference's humanize tolerance),
    /// `number` (between terms) or `any` (don't care).
    pub kind: CellKind,
    /// The value; none for don't care.
    pub value: Option<f64>,
    /// The term's name, the number ([`display_number`]) or `*`.
    pub name: String,
    /// The term's label, the number or `*`.
    pub label: String,
    /// The dimension's phrase with `{term}` replaced by the term's phrase or, between terms,
    /// the nearest term's phrase with a hedge (`about P`, `between P and Q`; the number when
    /// the dimension has no gap to measure by); none for don't care.
    pub clause: Option<String>,
}

/// What kind of value a cell holds.
///
/// ```
/// use friq::report::{CellKind, RuleBaseContext};
///
/// let text = std::fs::read_to_string("tests/fixtures/valid/table2.frb")?;
/// let rb = friq::parse_str(
///     "t.frb",
///     &text.replacen("and speed is stands", "and speed is any", 1),
/// )?;
/// let rule = &RuleBaseContext::new(&rb).rules[0];
/// assert_eq!(rule.states[0].kind, CellKind::Term);
/// assert_eq!(
///     (rule.states[1].kind, rule.states[1].name.as_str()),
///     (CellKind::Any, "*")
/// );
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum CellKind {
    /// A term name.
    Term,
    /// A number (a value between terms, or q).
    Number,
    /// `any`: the rule does not care about the dimension.
    Any,
}

/// The rules as tables.
///
/// ```
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// let tables = friq::report::RuleBaseContext::new(&rb).tables;
/// assert_eq!(tables.names.headers.last().unwrap(), "q");
/// assert_eq!(tables.labels.headers.last().unwrap(), "quality");
/// assert_eq!(tables.labels.rows.len(), 5);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Serialize)]
pub struct Tables {
    /// Table I of the paper: R#, one column per state (by name), the action, q; cells are
    /// term names.
    pub names: Table,
    /// Table II of the paper: the same with dimension and term labels, and in the last column
    /// the rule's standing (`best here`, `worse than LABEL`) or, with [`Words::Absolute`] or
    /// without a standing, the quality word (else q).
    pub labels: Table,
}

/// A table of text cells.
///
/// ```
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// let names = friq::report::RuleBaseContext::new(&rb).tables.names;
/// assert_eq!(names.headers[..2], ["R#", "shift"]);
/// assert_eq!(names.rows[0][1], "right");
/// assert_eq!(names.widths[1], 5); // the longest of `shift` and its cells
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Serialize)]
pub struct Table {
    /// The column headers.
    pub headers: Vec<String>,
    /// The rows, one cell per column.
    pub rows: Vec<Vec<String>>,
    /// How each column aligns: `left` or `right` (numbers).
    pub align: Vec<Align>,
    /// Each column's width in characters: its longest cell or header.
    pub widths: Vec<usize>,
}

/// Column alignment.
///
/// ```
/// use friq::report::{Align, RuleBaseContext};
///
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// let names = RuleBaseContext::new(&rb).tables.names;
/// assert_eq!(names.align[1], Align::Left); // term names
/// assert_eq!(names.align.last(), Some(&Align::Right)); // q
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Align {
    /// Left-aligned (words).
    Left,
    /// Right-aligned (numbers).
    Right,
}

impl RuleBaseContext {
    /// The view of a rule-base, with rules described by their standing ([`Words::Relative`]).
    pub fn new(rb: &RuleBase) -> RuleBaseContext {
        RuleBaseContext::with_words(rb, Words::default())
    }

    /// The view of a rule-base, with rules described by `words`.
    pub fn with_words(rb: &RuleBase, words: Words) -> RuleBaseContext {
        RuleBaseContext::of_rules(rb, words, 0..rb.rules.len())
    }

    /// The view of a rule-base that holds only the rules in `range` (within the rule count),
    /// with their numbers and standings in the whole rule-base: one rule's sentence without
    /// the cost of every other rule's standing.
    ///
    /// ```
    /// use friq::report::{RuleBaseContext, Template, Templates, Words};
    /// let rb = friq::load(std::path::Path::new("rulebases/cartpole.frb")).unwrap();
    /// let one = RuleBaseContext::of_rules(&rb, Words::Relative, 4..5);
    /// let text = Templates::embedded().render(Template::Sentences, &one).unwrap();
    /// assert!(text.trim_start().starts_with("5. If the cart is to the left of the center"));
    /// ```
    pub fn of_rules(rb: &RuleBase, words: Words, range: std::ops::Range<usize>) -> RuleBaseContext {
        let states: Vec<DimensionContext> = rb
            .states
            .iter()
            .map(|d| DimensionContext::new(d, Role::State))
            .collect();
        let action = DimensionContext::new(&rb.action, Role::Action);
        let first = range.start;
        let describe = |v: f64| {
            let cell = action.cell(v);
            (cell.label, cell.clause)
        };
        let standings = words::standings(rb, &describe, range.clone());
        let rules: Vec<RuleContext> = rb.rules[range]
            .iter()
            .zip(standings)
            .enumerate()
            .map(|(i, (r, s))| RuleContext::new(rb, &states, &action, first + i + 1, r, s))
            .collect();
        let mut rules = rules;
        for precision in [Precision::Display, Precision::Exact] {
            sharpen_alike(&mut rules, rb, &states, &action, precision);
        }
        let tables = Tables::new(&states, &action, &rules, words);
        RuleBaseContext {
            name: rb.name.clone(),
            description: rb.description.clone(),
            environment: rb.environment.as_ref().map(ToString::to_string),
            states,
            action,
            quality_source: if rb.quality.is_empty() {
                QualitySource::Humanize
            } else {
                QualitySource::File
            },
            rules,
            tables,
            words,
        }
    }
}

impl DimensionContext {
    fn new(d: &Dimension, role: Role) -> DimensionContext {
        let label = d.display_label().to_string();
        let phrase = d.phrase.clone().unwrap_or_else(|| match role {
            Role::State => format!("{label} is {{term}}"),
            Role::Action => format!("{label} {{term}}"),
        });
        DimensionContext {
            name: d.name.clone(),
            label,
            unit: d.unit.clone(),
            role,
            phrase,
            universe: print_universe(&d.universe),
            scaling: print_scaling(&d.scaling),
            resolution: d.resolution,
            terms: d.terms.iter().map(TermContext::new).collect(),
            plot: None,
        }
    }

    /// The cell for value `v` of this dimension.
    pub(super) fn cell(&self, v: f64) -> CellContext {
        if v.is_nan() {
            return CellContext {
                kind: CellKind::Any,
                value: None,
                name: "*".into(),
                label: "*".into(),
                clause: None,
            };
        }
        let term = self
            .terms
            .iter()
            .find(|t| (t.value - v).abs() <= TERM_TOLERANCE);
        let (kind, name, label, words) = match term {
            Some(t) => (
                CellKind::Term,
                t.name.clone(),
                t.label.clone(),
                t.phrase.clone(),
            ),
            None => {
                let text = display_number(v);
                let words = self.hedge(v).unwrap_or_else(|| text.clone());
                (CellKind::Number, text.clone(), text, words)
            }
        };
        CellContext {
            kind,
            value: Some(v),
            name,
            label,
            clause: Some(self.phrase.replace("{term}", &words)),
        }
    }
}

/// How a hedged value gets its number in brackets when two rules would read alike.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Precision {
    /// [`display_number`]: 6 significant digits (`about above the set point (0.3)`).
    Display,
    /// The shortest text that reads back as the same double.
    Exact,
}

/// What a rule reads as before its verdict: its conditions and its action.
fn reading(r: &RuleContext) -> (Vec<String>, Option<String>) {
    (r.conditions.clone(), r.action.clause.clone())
}

/// Issue 24 item 10: distinct rules (other positions or actions) that would read alike get
/// the number of each hedged value in brackets, at `precision`. O(R²) for R rules.
fn sharpen_alike(
    rules: &mut [RuleContext],
    rb: &RuleBase,
    states: &[DimensionContext],
    action: &DimensionContext,
    precision: Precision,
) {
    let alike: Vec<bool> = (0..rules.len())
        .map(|i| {
            (0..rules.len()).any(|j| {
                j != i
                    && reading(&rules[i]) == reading(&rules[j])
                    && !same_rule(&rb.rules[i], &rb.rules[j])
            })
        })
        .collect();
    for (i, r) in rules.iter_mut().enumerate() {
        if !alike[i] {
            continue;
        }
        let rule = &rb.rules[i];
        for (cell, (d, &v)) in r.states.iter_mut().zip(states.iter().zip(&rule.states)) {
            d.sharpen(cell, v, precision);
        }
        action.sharpen(&mut r.action, rule.action, precision);
        r.conditions = r.states.iter().filter_map(|c| c.clause.clone()).collect();
    }
}

/// The same position and action, bit for bit (`any` equal to `any`).
fn same_rule(a: &Rule, b: &Rule) -> bool {
    let bits = |v: &f64| if v.is_nan() { u64::MAX } else { v.to_bits() };
    a.action.to_bits() == b.action.to_bits()
        && a.states.iter().map(bits).eq(b.states.iter().map(bits))
}

impl DimensionContext {
    /// A hedged cell's clause with its number in brackets (`about P (0.3)`).
    fn sharpen(&self, cell: &mut CellContext, v: f64, precision: Precision) {
        if cell.kind != CellKind::Number {
            return;
        }
        let number = match precision {
            Precision::Display => display_number(v),
            Precision::Exact => crate::number::format(v),
        };
        let words = match self.hedge(v) {
            Some(h) => format!("{h} ({number})"),
            None => number,
        };
        cell.clause = Some(self.phrase.replace("{term}", &words));
    }
}

impl DimensionContext {
    /// A column header: `TEXT (UNIT)`, or `TEXT` without a unit.
    fn header(&self, text: &str) -> String {
        crate::model::with_unit(text, self.unit.as_deref())
    }

    /// A value between terms in words ([`words::hedge`]).
    fn hedge(&self, v: f64) -> Option<String> {
        let terms: Vec<(f64, &str)> = self
            .terms
            .iter()
            .map(|t| (t.value, t.phrase.as_str()))
            .collect();
        words::hedge(&terms, self.resolution, v, self.role == Role::Action)
    }
}

impl TermContext {
    fn new(t: &Term) -> TermContext {
        TermContext {
            name: t.name.clone(),
            value: t.value,
            value_text: display_number(t.value),
            label: t.display_label().to_string(),
            phrase: t.display_phrase().to_string(),
            set: t.set.as_ref().map(print_fuzzy_set),
        }
    }
}

impl RuleContext {
    fn new(
        rb: &RuleBase,
        states: &[DimensionContext],
        action: &DimensionContext,
        number: usize,
        r: &Rule,
        standing: Option<Standing>,
    ) -> RuleContext {
        let cells: Vec<CellContext> = states
            .iter()
            .zip(&r.states)
            .map(|(d, v)| d.cell(*v))
            .collect();
        let quality = rb.quality_label(r.q).map(str::to_string);
        RuleContext {
            number,
            conditions: cells.iter().filter_map(|c| c.clause.clone()).collect(),
            states: cells,
            action: action.cell(r.action),
            q: r.q,
            q_text: display_number(r.q),
            badness: badness(rb, r.q, quality.as_deref()),
            quality,
            standing,
        }
    }

    /// The state cells, then the action cell.
    fn cells(&self) -> impl Iterator<Item = &CellContext> {
        self.states.iter().chain(std::iter::once(&self.action))
    }
}

fn badness(rb: &RuleBase, q: f64, quality: Option<&str>) -> Option<Badness> {
    match quality {
        Some(w) if w.contains("very bad") => Some(Badness::VeryBad),
        Some(w) if w.contains("bad") => Some(Badness::Bad),
        _ if rb.quality.is_empty() && q < 0.0 => Some(Badness::Bad),
        _ => None,
    }
}

impl Tables {
    fn new(
        states: &[DimensionContext],
        action: &DimensionContext,
        rules: &[RuleContext],
        words: Words,
    ) -> Tables {
        let dims: Vec<&DimensionContext> = states.iter().chain(std::iter::once(action)).collect();
        // One number format per column: the q column's decimals come from all its values.
        let q_column = display_column(&rules.iter().map(|r| r.q).collect::<Vec<_>>());
        let names = Table::new(
            framed(
                "R#".into(),
                dims.iter().map(|d| d.header(&d.name)),
                "q".into(),
            ),
            rules
                .iter()
                .zip(&q_column)
                .map(|(r, q)| {
                    let cells = r.cells().map(|c| c.name.clone());
                    framed(r.number.to_string(), cells, q.clone())
                })
                .collect(),
            framed(Align::Right, dims.iter().map(|_| Align::Left), Align::Right),
        );
        let labels = Table::new(
            framed(
                "R#".into(),
                dims.iter().map(|d| d.header(&d.label)),
                "quality".into(),
            ),
            rules
                .iter()
                .zip(&q_column)
                .map(|(r, q)| {
                    let quality = match (&r.standing, words) {
                        (Some(s), Words::Relative) => s.label.clone(),
                        _ => r.quality.clone().unwrap_or_else(|| q.clone()),
                    };
                    framed(
                        r.number.to_string(),
                        r.cells().map(|c| c.label.clone()),
                        quality,
                    )
                })
                .collect(),
            framed(Align::Right, dims.iter().map(|_| Align::Left), Align::Left),
        );
        Tables { names, labels }
    }
}

/// `first`, then `middle`, then `last`: a table row or header around the dimension columns.
fn framed<T>(first: T, middle: impl Iterator<Item = T>, last: T) -> Vec<T> {
    std::iter::once(first)
        .chain(middle)
        .chain(std::iter::once(last))
        .collect()
}

impl Table {
    /// A table; the widths are computed.
    pub fn new(headers: Vec<String>, rows: Vec<Vec<String>>, align: Vec<Align>) -> Table {
        let widths = (0..headers.len())
            .map(|i| {
                std::iter::once(&headers[i])
                    .chain(rows.iter().map(|r| &r[i]))
                    .map(|c| c.chars().count())
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        Table {
            headers,
            rows,
            align,
            widths,
        }
    }
}
