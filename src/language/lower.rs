//! Lowering: pest pairs to the typed model, one function per grammar rule.
//!
//! Semantic errors are built from the pairs' spans, so they look exactly like syntax errors.
//! Lowering goes on after an error, collecting every error of the file. What the text alone
//! decides is checked here (names, order, ranges, quality words); what needs the environments
//! or learning (does the file fit its environment, is its Shepard power usable) is checked in
//! `crate::check`, which locates its errors with the [`Anchors`] lowering records.

use pest::iterators::Pair;
use std::collections::HashMap;
use std::sync::Arc;

use super::comments::CommentIndex;
use super::print::quote_name;
use super::syntax::Rule as Grammar;
use crate::error::{Error, ErrorKind, did_you_mean, list_joined, list_words};
use crate::model::{
    Dimension, EnvironmentDecl, FuzzySet, QualityWord, Rule, RuleBase, Scaling, Setting,
    SettingName, SettingValue, Settings, Start, Term, UniverseSpec,
};
use crate::number;
use crate::source::{Location, Source};

/// Where the items the checks of `crate::check` point at stand in the source (their located
/// errors' anchors; an editor's table of every item is [`super::Spans`]).
#[derive(Debug, Clone)]
pub struct Anchors {
    /// The header (`rulebase NAME ...`), where an error about the whole file points.
    pub header: Location,
    /// The target of the `environment` line (`cartpole`, `process "..."`).
    pub environment: Option<Location>,
    /// Where each setting's value is written.
    pub settings: Vec<(SettingName, Location)>,
    /// The state dimensions, in order.
    pub states: Vec<DimensionAnchors>,
    /// The action dimension, when the file declares one.
    pub action: Option<DimensionAnchors>,
}

/// A dimension's name and terms in the source.
#[derive(Debug, Clone)]
pub struct DimensionAnchors {
    /// The dimension's name.
    pub name: Location,
    /// Its terms, in order.
    pub terms: Vec<Location>,
}

/// What lowering makes of a file: the rule-base (when the file declares an action dimension)
/// with the anchors of its items, and the errors and warnings found so far, in the order found
/// (`crate::check` adds its own and sorts them).
#[derive(Debug)]
pub struct Lowered {
    /// The rule-base; `None` without an action dimension.
    pub rulebase: Option<RuleBase>,
    /// The `environment` line, also when there is no rule-base.
    pub environment: Option<EnvironmentDecl>,
    /// Where the items the checks point at stand.
    pub anchors: Anchors,
    /// The errors, unsorted.
    pub errors: Vec<Error>,
    /// The warnings (duplicate rules).
    pub warnings: Vec<Error>,
}

/// Lower a parsed `file` pair into a rule-base with its anchors and every error found.
pub fn file(source: &Arc<Source>, pair: Pair<'_, Grammar>) -> Lowered {
    let mut l = Lowerer {
        source,
        comments: CommentIndex::new(&source.text, &pair),
        errors: Vec::new(),
        warnings: Vec::new(),
        setting_locations: Vec::new(),
        misspelt_settings: Vec::new(),
    };
    let (rulebase, environment, anchors) = l.file(pair);
    Lowered {
        rulebase,
        environment,
        anchors,
        errors: l.errors,
        warnings: l.warnings,
    }
}

/// Lower a `setting_value` pair (used by `--set`).
pub fn setting_value(pair: Pair<'_, Grammar>) -> SettingValue {
    let inner = first(pair);
    match inner.as_rule() {
        Grammar::number => SettingValue::Number(number::parse(inner.as_str()).unwrap_or(f64::NAN)),
        _ => SettingValue::Word(inner.as_str().to_string()),
    }
}

fn first(pair: Pair<'_, Grammar>) -> Pair<'_, Grammar> {
    tokens(pair)
        .next()
        .expect("the grammar guarantees an inner pair")
}

/// The inner pairs without the keyword tokens (`if`, `then`, `and`, `is`).
fn tokens(pair: Pair<'_, Grammar>) -> impl Iterator<Item = Pair<'_, Grammar>> {
    pair.into_inner().filter(|p| {
        !matches!(
            p.as_rule(),
            Grammar::kw_if | Grammar::kw_then | Grammar::kw_and | Grammar::kw_is
        )
    })
}

struct Lowerer<'s> {
    source: &'s Arc<Source>,
    comments: CommentIndex,
    errors: Vec<Error>,
    warnings: Vec<Error>,
    /// Where each setting's value is written, for checks on the whole rule-base.
    setting_locations: Vec<(SettingName, Location)>,
    /// The settings an unknown setting name is a near miss of.
    misspelt_settings: Vec<String>,
}

/// The header's items and their comments.
#[derive(Default)]
struct Header<'i> {
    name: String,
    description: Option<String>,
    environment: Option<(EnvironmentDecl, Pair<'i, Grammar>)>,
    comments: Vec<String>,
    description_comments: Vec<String>,
    environment_comments: Vec<String>,
}

/// The `quality` block: its words, the comments above it and those above its `}`.
#[derive(Default)]
struct QualityBlock {
    words: Vec<QualityWord>,
    comments: Vec<String>,
    end_comments: Vec<String>,
}

/// A dimension under construction, with the spans later checks point at.
struct DimensionDraft<'i> {
    dim: Dimension,
    name_pair: Pair<'i, Grammar>,
    term_pairs: Vec<Pair<'i, Grammar>>,
    start_pair: Option<Pair<'i, Grammar>>,
}

impl<'s> Lowerer<'s> {
    fn loc(&self, pair: &Pair<'_, Grammar>) -> Location {
        let span = pair.as_span();
        Location {
            source: self.source.clone(),
            span: span.start()..span.start() + content_len(span.as_str()),
        }
    }

    fn error(
        &mut self,
        kind: ErrorKind,
        pair: &Pair<'_, Grammar>,
        message: impl Into<String>,
    ) -> &mut Error {
        let e = Error::new(kind, message).at(self.loc(pair));
        self.errors.push(e);
        self.errors.last_mut().expect("just pushed")
    }

    /// The comments of the item `pair` starts ([`CommentIndex::take`]).
    fn comments_above(&mut self, pair: &Pair<'_, Grammar>) -> Vec<String> {
        self.comments.take(pair.as_span().start())
    }

    /// The comments of the closing `}` of a block pair.
    fn comments_before_end(&mut self, pair: &Pair<'_, Grammar>) -> Vec<String> {
        self.comments.take(pair.as_span().end() - 1)
    }

    // --- file, header ------------------------------------------------------------------------

    fn file(
        &mut self,
        pair: Pair<'_, Grammar>,
    ) -> (Option<RuleBase>, Option<EnvironmentDecl>, Anchors) {
        let mut inner = pair.into_inner();
        let header = inner.next().expect("`file` starts with a header");
        let header_items = self.header(header.clone());
        let (name, description, environment) = (
            header_items.name,
            header_items.description,
            header_items.environment,
        );
        let mut anchors = Anchors {
            header: self.loc(&header),
            environment: environment.as_ref().map(|(_, target)| self.loc(target)),
            settings: Vec::new(),
            states: Vec::new(),
            action: None,
        };
        let declared = environment.as_ref().map(|(decl, _)| decl.clone());
        let mut settings: Option<Settings> = None;
        let mut states: Vec<DimensionDraft<'_>> = Vec::new();
        let mut action: Option<DimensionDraft<'_>> = None;
        let mut quality: Option<QualityBlock> = None;
        let mut rule_pairs = Vec::new();
        for item in inner {
            match item.as_rule() {
                Grammar::settings => {
                    if settings.is_some() {
                        self.error(ErrorKind::Duplicate, &item, "`settings` is given twice")
                            .hint_mut("merge the two blocks into one");
                    }
                    settings = Some(self.settings(item));
                }
                Grammar::state => states.push(self.dimension(item)),
                Grammar::action => {
                    if let Some(first) = &action {
                        let note = Some(self.loc(&first.name_pair));
                        self.error(
                            ErrorKind::Duplicate,
                            &item,
                            "a rule-base has one action dimension",
                        )
                        .note_mut(note, "the action is already declared");
                    }
                    let draft = self.dimension(item);
                    if let Some(p) = &draft.start_pair {
                        self.error(
                            ErrorKind::InvalidValue,
                            p,
                            "the action dimension has no start: episodes start in a state",
                        )
                        .hint_mut("move `start` into a state dimension");
                    }
                    action = Some(draft);
                }
                Grammar::quality => {
                    if quality.is_some() {
                        self.error(ErrorKind::Duplicate, &item, "`quality` is given twice");
                    }
                    quality = Some(self.quality(item));
                }
                Grammar::rule => rule_pairs.push(item),
                _ => {}
            }
        }
        self.check_dimension_names(&states, &action);
        let settings = settings.unwrap_or_default();
        if let Some((_, env_pair)) = &environment {
            self.check_required_settings(&settings, env_pair);
        }
        let Some(action) = action else {
            self.error(
                ErrorKind::Missing,
                &header,
                "the rule-base has no action dimension",
            )
            .hint_mut("declare one: `action NAME { universe ..; term ... }`");
            anchors.states = states.iter().map(|d| self.dimension_anchors(d)).collect();
            anchors.settings = std::mem::take(&mut self.setting_locations);
            return (None, declared, anchors);
        };
        if states.is_empty() {
            self.error(
                ErrorKind::Missing,
                &header,
                "the rule-base has no state dimension",
            )
            .hint_mut("declare one: `state NAME { universe ..; term ... }`");
        }
        anchors.states = states.iter().map(|d| self.dimension_anchors(d)).collect();
        anchors.action = Some(self.dimension_anchors(&action));
        let QualityBlock {
            words: quality,
            comments: quality_comments,
            end_comments: quality_end_comments,
        } = quality.unwrap_or_default();
        let state_dims: Vec<Dimension> = states.into_iter().map(|d| d.dim).collect();
        let mut rules: Vec<(Rule, Pair<'_, Grammar>)> = Vec::new();
        // The first rule at each position: duplicates in O(n) expected, never pairwise.
        let mut first_at: HashMap<Vec<u64>, usize> = HashMap::new();
        for pair in rule_pairs {
            if let Some(rule) = self.rule(pair.clone(), &state_dims, &action.dim, &quality) {
                let first = *first_at.entry(position_key(&rule)).or_insert(rules.len());
                if first < rules.len() {
                    let i = first;
                    // FIVE defines several rules at one position (docs/friq-spec.md 2.9, Q9), and
                    // reduction by antecedent redundancy makes them, so this only warns.
                    let note = Some(self.loc(&rules[i].1));
                    let warning = Error::new(
                        ErrorKind::Duplicate,
                        format!(
                            "duplicate rule: the same conditions and action as rule {}",
                            i + 1
                        ),
                    )
                    .at(self.loc(&pair))
                    .note(note, "first given here")
                    .note(
                        None,
                        "at their position `compat = reference` answers with the first of them and `compat = clean` the mean of them (docs/friq-spec.md 2.9, Q9); elsewhere both count",
                    )
                    .hint("remove one of them, or change a condition")
                    .warning();
                    self.warnings.push(warning);
                }
                rules.push((rule, pair));
            }
        }
        let rb = RuleBase {
            name,
            description,
            environment: environment.map(|(n, _)| n),
            comments: header_items.comments,
            description_comments: header_items.description_comments,
            environment_comments: header_items.environment_comments,
            settings,
            states: state_dims,
            action: action.dim,
            quality,
            quality_comments,
            quality_end_comments,
            rules: rules.into_iter().map(|(r, _)| r).collect(),
            trailing_comments: self.comments.trailing(),
        };
        anchors.settings = std::mem::take(&mut self.setting_locations);
        (Some(rb), declared, anchors)
    }

    fn dimension_anchors(&self, d: &DimensionDraft<'_>) -> DimensionAnchors {
        DimensionAnchors {
            name: self.loc(&d.name_pair),
            terms: d.term_pairs.iter().map(|t| self.loc(t)).collect(),
        }
    }

    fn header<'i>(&mut self, pair: Pair<'i, Grammar>) -> Header<'i> {
        let mut h = Header {
            comments: self.comments_above(&pair),
            ..Header::default()
        };
        for item in pair.into_inner() {
            match item.as_rule() {
                Grammar::name_decl => h.name = self.name(first(item)),
                Grammar::description => {
                    h.description_comments = self.comments_above(&item);
                    h.description = Some(self.string(first(item)));
                }
                Grammar::environment => {
                    h.environment_comments = self.comments_above(&item);
                    let target = first(item);
                    let env = self.environment(target.clone());
                    h.environment = Some((env, target));
                }
                _ => {}
            }
        }
        h
    }

    /// The `environment` line's target: a built-in's name, a process's command
    /// line or a Gymnasium id.
    fn environment(&mut self, target: Pair<'_, Grammar>) -> EnvironmentDecl {
        match target.as_rule() {
            Grammar::env_process => {
                let mut parts = target.clone().into_inner();
                let command = self.string(parts.next().expect("a command string"));
                let folder = parts.next().map(|f| self.string(first(f)));
                // `load` resolves the folder against the file's folder.
                EnvironmentDecl::Process {
                    dir: folder.as_ref().map(std::path::PathBuf::from),
                    command,
                    folder,
                }
            }
            Grammar::env_gymnasium => EnvironmentDecl::Gymnasium(self.string(first(target))),
            _ => EnvironmentDecl::Builtin(target.as_str().to_string()),
        }
    }

    fn check_required_settings(&mut self, settings: &Settings, env_pair: &Pair<'_, Grammar>) {
        // A misspelt setting already has its error with the right name as hint (`alpah`,
        // did you mean `alpha`): it is not reported missing a second time.
        let misspelt = &self.misspelt_settings;
        let missing: Vec<&str> = SettingName::ALL
            .iter()
            .filter(|s| s.is_required() && settings.given(**s).is_none())
            .map(|s| s.as_str())
            .filter(|s| !misspelt.iter().any(|m| m == s))
            .collect();
        if !missing.is_empty() {
            let plural = if missing.len() == 1 {
                "setting"
            } else {
                "settings"
            };
            self.error(
                ErrorKind::Missing,
                env_pair,
                format!(
                    "a runnable experiment needs the {plural} {}",
                    list_joined(&missing, "and")
                ),
            )
            .hint_mut(format!(
                "add them to the `settings` block, e.g. `{} = ...`",
                missing[0]
            ));
        }
    }

    fn check_dimension_names(
        &mut self,
        states: &[DimensionDraft<'_>],
        action: &Option<DimensionDraft<'_>>,
    ) {
        let all: Vec<&DimensionDraft<'_>> = states.iter().chain(action.iter()).collect();
        for (i, d) in all.iter().enumerate() {
            if let Some(first) = all[..i].iter().find(|e| e.dim.name == d.dim.name) {
                let note = Some(self.loc(&first.name_pair));
                self.error(
                    ErrorKind::Duplicate,
                    &d.name_pair,
                    format!("dimension `{}` is declared twice", d.dim.name),
                )
                .note_mut(note, "first declared here");
            }
        }
    }

    // --- settings ----------------------------------------------------------------------------

    fn settings(&mut self, pair: Pair<'_, Grammar>) -> Settings {
        let comments = self.comments_above(&pair);
        let block = pair.clone();
        let mut entries: Vec<(Setting, Pair<'_, Grammar>)> = Vec::new();
        for item in pair.into_inner() {
            if let Some(setting) = self.setting(item.clone()) {
                if let Some((_, first)) = entries.iter().find(|(s, _)| s.name == setting.name) {
                    let note = Some(self.loc(first));
                    self.error(
                        ErrorKind::Duplicate,
                        &item,
                        format!("setting `{}` is given twice", setting.name),
                    )
                    .note_mut(note, "first given here");
                }
                entries.push((setting, item));
            }
        }
        let mut entries: Vec<Setting> = entries.into_iter().map(|(s, _)| s).collect();
        entries.sort_by_key(|s| s.name);
        Settings {
            entries,
            comments,
            end_comments: self.comments_before_end(&block),
        }
    }

    fn setting(&mut self, pair: Pair<'_, Grammar>) -> Option<Setting> {
        let comments = self.comments_above(&pair);
        let mut inner = pair.into_inner();
        let id = inner.next().expect("setting name");
        let value_pair = inner.next().expect("setting value");
        let Some(name) = SettingName::parse(id.as_str()) else {
            let text = id.as_str().to_string();
            let e = self.error(
                ErrorKind::UnknownName,
                &id,
                format!("unknown setting `{text}`"),
            );
            match did_you_mean(&text, SettingName::names()) {
                Some(s) => {
                    e.hint_mut(format!("did you mean `{s}`?"));
                    self.misspelt_settings.push(s.to_string());
                }
                None => {
                    e.hint_mut("`friq --help` lists the settings");
                }
            };
            return None;
        };
        let value = setting_value(value_pair.clone());
        let at = self.loc(&value_pair);
        self.setting_locations.push((name, at));
        if let Err(message) = name.check(&value) {
            let kind = match value {
                SettingValue::Number(v) if !v.is_finite() => ErrorKind::NonFinite,
                _ => ErrorKind::InvalidValue,
            };
            // A near miss of a word gets the word; the message already lists them all.
            let near = match (&value, name.words()) {
                (SettingValue::Word(w), Some(words)) => did_you_mean(w, words.iter().copied()),
                _ => None,
            };
            let hint = match near {
                Some(s) => format!("did you mean `{s}`?"),
                None if name.words().is_some() => format!("`friq --help` describes `{name}`"),
                None => format!("{} takes {}", name, name.expected()),
            };
            self.error(kind, &value_pair, message).hint_mut(hint);
        }
        Some(Setting {
            name,
            value,
            comments,
        })
    }

    // --- dimensions --------------------------------------------------------------------------

    fn dimension<'i>(&mut self, pair: Pair<'i, Grammar>) -> DimensionDraft<'i> {
        let comments = self.comments_above(&pair);
        let block = pair.clone();
        let mut inner = pair.into_inner();
        let name_pair = inner.next().expect("dimension name");
        let name = self.name(name_pair.clone());
        let mut dim = Dimension {
            name,
            phrase: None,
            label: None,
            unit: None,
            universe: UniverseSpec::Points(Vec::new()),
            scaling: Scaling::Constant(1.0),
            resolution: None,
            start: None,
            terms: Vec::new(),
            comments,
            item_comments: Default::default(),
        };
        let mut universe_pair = None;
        let mut scaling_pair = None;
        let mut start_pair = None;
        let mut unit_pair = None;
        let mut term_pairs = Vec::new();
        for item in inner {
            // A term takes its comments itself; a phrase is no anchor.
            let item_comments = match item.as_rule() {
                Grammar::term | Grammar::string => Vec::new(),
                _ => self.comments_above(&item),
            };
            match item.as_rule() {
                Grammar::string => {
                    let phrase = self.string(item.clone());
                    self.check_phrase(&phrase, &item);
                    dim.phrase = Some(phrase);
                }
                Grammar::label => {
                    dim.item_comments.label = item_comments;
                    dim.label = Some(self.string(first(item)));
                }
                Grammar::unit => {
                    dim.item_comments.unit = item_comments;
                    if self.once(&unit_pair, &item, "unit") {
                        dim.unit = self.unit(first(item.clone()));
                    }
                    unit_pair = Some(item);
                }
                Grammar::universe => {
                    dim.item_comments.universe = item_comments;
                    if self.once(&universe_pair, &item, "universe") {
                        dim.universe = self.universe(item.clone());
                    }
                    universe_pair = Some(item);
                }
                Grammar::scaling => {
                    dim.item_comments.scaling = item_comments;
                    if self.once(&scaling_pair, &item, "scaling") {
                        dim.scaling = self.scaling(item.clone());
                    }
                    scaling_pair = Some(item);
                }
                Grammar::resolution => {
                    dim.item_comments.resolution = item_comments;
                    let n = first(item);
                    dim.resolution = Some(self.positive(&n, "the resolution"));
                }
                Grammar::start => {
                    dim.item_comments.start = item_comments;
                    if self.once(&start_pair, &item, "start") {
                        dim.start = Some(self.start(item.clone()));
                    }
                    start_pair = Some(item);
                }
                Grammar::term => {
                    let term = self.term(item.clone());
                    term_pairs.push(item);
                    dim.terms.push(term);
                }
                _ => {}
            }
        }
        dim.item_comments.end = self.comments_before_end(&block);
        match &universe_pair {
            None => {
                self.error(
                    ErrorKind::Missing,
                    &name_pair,
                    format!("dimension `{}` has no universe", dim.name),
                )
                .hint_mut("add `universe MIN .. MAX step STEP`");
            }
            Some(u) => self.check_terms(&dim, &term_pairs, u),
        }
        if term_pairs.is_empty() {
            self.error(
                ErrorKind::Missing,
                &name_pair,
                format!("dimension `{}` has no terms", dim.name),
            )
            .hint_mut("add at least one `term NAME = VALUE`");
        }
        if let (Scaling::Terms, Some(sp)) = (&dim.scaling, &scaling_pair) {
            if let Some(t) = dim.terms.iter().find(|t| t.set.is_none()) {
                let msg = format!(
                    "`scaling terms` needs a fuzzy set on every term, and `{}` has none",
                    t.name
                );
                self.error(ErrorKind::Missing, sp, msg)
                    .hint_mut("give each term `triangle(a, b, c)` or `trapezoid(a, b, c, d)`, or use `scaling STEEPNESS`");
            }
        }
        DimensionDraft {
            dim,
            name_pair,
            term_pairs,
            start_pair,
        }
    }

    /// A unit is shown beside numbers (`shift (m)`): one short piece of text.
    fn unit(&mut self, pair: Pair<'_, Grammar>) -> Option<String> {
        let unit = self.string(pair.clone());
        let problem = if unit.trim().is_empty() {
            Some("a unit cannot be empty")
        } else if unit.trim() != unit {
            Some("a unit cannot start or end with a space")
        } else if unit.chars().any(|c| c.is_control() || c == '{' || c == '}') {
            Some("a unit cannot hold control characters or braces")
        } else {
            None
        };
        match problem {
            None => Some(unit),
            Some(message) => {
                self.error(ErrorKind::InvalidValue, &pair, message)
                    .hint_mut("write the unit alone, e.g. `unit \"m/s\"`, or leave the line out");
                None
            }
        }
    }

    /// A phrase may hold `{term}` and no other placeholder.
    fn check_phrase(&mut self, phrase: &str, pair: &Pair<'_, Grammar>) {
        let rest = phrase.replace("{term}", "");
        if rest.contains('{') || rest.contains('}') {
            self.error(
                ErrorKind::InvalidValue,
                pair,
                "a dimension's phrase knows only the placeholder `{term}`",
            )
            .hint_mut("write `{term}` where the term's phrase goes, e.g. \"the cart is {term}\"");
        }
    }

    /// Report a second `what` in one block; true if this is the first.
    fn once(
        &mut self,
        earlier: &Option<Pair<'_, Grammar>>,
        item: &Pair<'_, Grammar>,
        what: &str,
    ) -> bool {
        if let Some(first) = earlier {
            let note = Some(self.loc(first));
            self.error(
                ErrorKind::Duplicate,
                item,
                format!("`{what}` is given twice"),
            )
            .note_mut(note, "first given here");
            return false;
        }
        true
    }

    fn universe(&mut self, pair: Pair<'_, Grammar>) -> UniverseSpec {
        let spec = first(pair);
        match spec.as_rule() {
            Grammar::universe_range => self.universe_range(spec),
            _ => self.universe_points(spec),
        }
    }

    fn universe_range(&mut self, pair: Pair<'_, Grammar>) -> UniverseSpec {
        let whole = pair.clone();
        let mut inner = pair.into_inner();
        let (lo, hi, st) = (
            inner.next().unwrap(),
            inner.next().unwrap(),
            inner.next().unwrap(),
        );
        let min = self.finite(&lo, "the universe's lower bound");
        let max = self.finite(&hi, "the universe's upper bound");
        let step = self.positive(&st, "the universe step");
        if min.is_finite() && max.is_finite() && min >= max {
            self.error(
                ErrorKind::OutOfOrder,
                &whole,
                format!(
                    "the universe's lower bound {} is not below its upper bound {}",
                    number::format(min),
                    number::format(max)
                ),
            );
        } else if min.is_finite() && max.is_finite() && !(max - min).is_finite() {
            self.error(
                ErrorKind::InvalidValue,
                &whole,
                format!(
                    "the universe {} .. {} is wider than the range of numbers (its width is beyond 1.8e308)",
                    number::format(min),
                    number::format(max)
                ),
            )
            .hint_mut("narrow the universe: distances across it must be numbers");
        } else if min.is_finite() && max.is_finite() && step.is_finite() && step > 0.0 {
            let cells = (max - min) / step;
            if cells.round() + 1.0 > crate::five::MAX_UNIVERSE_LEN as f64 {
                self.too_many_points(&st, cells.round() + 1.0, max - min);
            } else if (cells - cells.round()).abs() > 1e-9 * cells.max(1.0) {
                let n = cells.round().max(1.0);
                let suggestion = number::format((max - min) / n);
                self.error(
                    ErrorKind::StepDoesNotDivide,
                    &st,
                    format!(
                        "the step {} does not divide the range {} .. {} ({} cells)",
                        number::format(step),
                        number::format(min),
                        number::format(max),
                        number::format(cells)
                    ),
                )
                .hint_mut(format!(
                    "use a step that divides {}, e.g. {suggestion} ({} cells)",
                    number::format(max - min),
                    number::format(n)
                ));
            }
        }
        UniverseSpec::Range { min, max, step }
    }

    fn universe_points(&mut self, pair: Pair<'_, Grammar>) -> UniverseSpec {
        let whole = pair.clone();
        let mut points = Vec::new();
        let mut prev: Option<f64> = None;
        for p in pair.into_inner() {
            let v = self.finite(&p, "a universe point");
            if let Some(before) = prev.filter(|b| v.is_finite() && *b >= v) {
                self.error(
                    ErrorKind::OutOfOrder,
                    &p,
                    format!(
                        "universe points must ascend, but {} follows {}",
                        number::format(v),
                        number::format(before)
                    ),
                );
            }
            if v.is_finite() {
                prev = Some(v);
            }
            points.push(v);
        }
        if points.len() > crate::five::MAX_UNIVERSE_LEN {
            self.too_many_points(&whole, points.len() as f64, f64::NAN);
        } else if points.len() < 2 {
            // One point has no spacing: FIVE needs a distance between neighbours.
            self.error(
                ErrorKind::InvalidValue,
                &whole,
                "a universe needs at least two points",
            );
        }
        UniverseSpec::Points(points)
    }

    /// A universe of more points than FIVE builds ([`crate::five::MAX_UNIVERSE_LEN`]); `range`
    /// is its width for a range universe (NaN for a list of points).
    fn too_many_points(&mut self, at: &Pair<'_, Grammar>, points: f64, range: f64) {
        let limit = crate::five::MAX_UNIVERSE_LEN;
        let hint = if range.is_finite() {
            format!(
                "use a step of at least {} ({} cells)",
                number::display_number(range / (limit - 1) as f64),
                number::thousands((limit - 1) as f64)
            )
        } else {
            "list fewer points".to_owned()
        };
        self.error(
            ErrorKind::InvalidValue,
            at,
            format!(
                "the universe would have {} points, more than the {} friq takes",
                number::thousands(points),
                number::thousands(limit as f64)
            ),
        )
        .note_mut(
            None,
            "every point costs memory and time in every query and about 45 bytes in a generated controller (README \"Limits\")",
        )
        .hint_mut(hint);
    }

    fn scaling(&mut self, pair: Pair<'_, Grammar>) -> Scaling {
        let inner = first(pair);
        match inner.as_rule() {
            Grammar::scaling_terms => Scaling::Terms,
            _ => Scaling::Constant(self.positive(&inner, "the steepness")),
        }
    }

    fn term(&mut self, pair: Pair<'_, Grammar>) -> Term {
        let comments = self.comments_above(&pair);
        let mut inner = pair.into_inner();
        let name = self.name(inner.next().expect("term name"));
        let value_pair = inner.next().expect("term value");
        let value = self.finite(&value_pair, "a term's value");
        let mut term = Term {
            name,
            value,
            set: None,
            label: None,
            phrase: None,
            comments,
        };
        for item in inner {
            match item.as_rule() {
                Grammar::triangle | Grammar::trapezoid => {
                    term.set = Some(self.fuzzy_set(item, value))
                }
                Grammar::label => term.label = Some(self.string(first(item))),
                Grammar::phrase => term.phrase = Some(self.string(first(item))),
                _ => {}
            }
        }
        term
    }

    /// `triangle(a, b, c)` / `trapezoid(a, b, c, d)`, checked against the term's core value.
    fn fuzzy_set(&mut self, pair: Pair<'_, Grammar>, core: f64) -> FuzzySet {
        let whole = pair.clone();
        let kind = pair.as_rule();
        let mut values = Vec::new();
        for p in pair.into_inner() {
            values.push(self.finite(&p, "a fuzzy set point"));
        }
        if values.iter().all(|v| v.is_finite()) {
            if values.windows(2).any(|w| w[0] > w[1]) {
                self.error(
                    ErrorKind::OutOfOrder,
                    &whole,
                    "the points of a fuzzy set must not descend",
                );
            } else {
                let (lo, hi) = if kind == Grammar::triangle {
                    (values[1], values[1])
                } else {
                    (values[1], values[2])
                };
                if core.is_finite() && (core < lo || core > hi) {
                    self.error(
                        ErrorKind::InvalidValue,
                        &whole,
                        format!(
                            "the term's value {} is not in the fuzzy set's core",
                            number::format(core)
                        ),
                    )
                    .hint_mut("a triangle's peak and a trapezoid's top must hold the term's value");
                }
            }
        }
        match kind {
            Grammar::triangle => FuzzySet::Triangle([values[0], values[1], values[2]]),
            _ => FuzzySet::Trapezoid([values[0], values[1], values[2], values[3]]),
        }
    }

    /// Terms: unique names, ascending values, inside the universe.
    fn check_terms(
        &mut self,
        dim: &Dimension,
        pairs: &[Pair<'_, Grammar>],
        universe: &Pair<'_, Grammar>,
    ) {
        let (lo, hi) = dim.bounds();
        for (i, (term, pair)) in dim.terms.iter().zip(pairs).enumerate() {
            if let Some(earlier) = dim.terms[..i].iter().position(|t| t.name == term.name) {
                let note = Some(self.loc(&pairs[earlier]));
                self.error(
                    ErrorKind::Duplicate,
                    pair,
                    format!("term `{}` of `{}` is declared twice", term.name, dim.name),
                )
                .note_mut(note, "first declared here");
            }
            if !term.value.is_finite() {
                continue;
            }
            if let Some(prev) = dim.terms[..i].iter().rev().find(|t| t.value.is_finite()) {
                if prev.value >= term.value {
                    self.error(
                        ErrorKind::OutOfOrder,
                        pair,
                        format!(
                            "terms must be in ascending order, but `{}` = {} follows `{}` = {}",
                            term.name,
                            number::format(term.value),
                            prev.name,
                            number::format(prev.value)
                        ),
                    )
                    .hint_mut("list the terms from the smallest value to the largest");
                }
            }
            if lo.is_finite() && hi.is_finite() && (term.value < lo || term.value > hi) {
                let note = Some(self.loc(universe));
                self.error(
                    ErrorKind::OutOfUniverse,
                    pair,
                    format!(
                        "term `{}` = {} lies outside the universe {} .. {} of `{}`",
                        term.name,
                        number::format(term.value),
                        number::format(lo),
                        number::format(hi),
                        dim.name
                    ),
                )
                .note_mut(note, "the universe is declared here");
            }
            let points: &[f64] = match &term.set {
                Some(FuzzySet::Triangle(p)) => p,
                Some(FuzzySet::Trapezoid(p)) => p,
                None => &[],
            };
            // The scaling function is sampled on the universe: a set reaching past it has no
            // meaning there (and would not plot).
            if let Some(p) = points.iter().find(|p| **p < lo || **p > hi) {
                let note = Some(self.loc(universe));
                self.error(
                    ErrorKind::OutOfUniverse,
                    pair,
                    format!(
                        "the fuzzy set of term `{}` reaches {} outside the universe {} .. {} of `{}`",
                        term.name,
                        number::format(*p),
                        number::format(lo),
                        number::format(hi),
                        dim.name
                    ),
                )
                .note_mut(note, "the universe is declared here")
                .hint_mut("keep the set's points inside the universe");
            }
        }
    }

    // --- quality -----------------------------------------------------------------------------

    fn quality(&mut self, pair: Pair<'_, Grammar>) -> QualityBlock {
        let comments = self.comments_above(&pair);
        let block = pair.clone();
        let mut words: Vec<QualityWord> = Vec::new();
        let mut pairs = Vec::new();
        for item in pair.into_inner() {
            let word = self.quality_word(item.clone());
            if let Some(i) = words.iter().position(|w| w.word == word.word) {
                let note = Some(self.loc(&pairs[i]));
                self.error(
                    ErrorKind::Duplicate,
                    &item,
                    format!("quality word `{}` is declared twice", word.word),
                )
                .note_mut(note, "first declared here");
            } else if let Some(prev) = words
                .last()
                .filter(|p| p.high != word.low && p.high.is_finite() && word.low.is_finite())
            {
                let msg = format!(
                    "quality ranges must ascend without gaps, but `{}` starts at {} and `{}` ends at {}",
                    word.word,
                    number::format(word.low),
                    prev.word,
                    number::format(prev.high)
                );
                self.error(ErrorKind::OutOfOrder, &item, msg)
                    .hint_mut(format!(
                        "start `{}` at {}",
                        word.word,
                        number::format(prev.high)
                    ));
            }
            words.push(word);
            pairs.push(item);
        }
        QualityBlock {
            words,
            comments,
            end_comments: self.comments_before_end(&block),
        }
    }

    fn quality_word(&mut self, pair: Pair<'_, Grammar>) -> QualityWord {
        let comments = self.comments_above(&pair);
        let whole = pair.clone();
        let mut inner = pair.into_inner();
        let word = self.name(inner.next().expect("quality word"));
        let (lo_pair, hi_pair) = (inner.next().expect("low"), inner.next().expect("high"));
        let low = self.not_nan(&lo_pair, "a quality range's bound");
        let high = self.not_nan(&hi_pair, "a quality range's bound");
        let typical = inner.next().map(|t| {
            let n = first(t);
            let v = self.finite(&n, "a typical q");
            if v.is_finite() && (v < low || v > high) {
                self.error(
                    ErrorKind::InvalidValue,
                    &n,
                    format!(
                        "the typical q {} of `{word}` lies outside its range",
                        number::format(v)
                    ),
                );
            }
            v
        });
        if low >= high {
            self.error(
                ErrorKind::OutOfOrder,
                &whole,
                format!(
                    "the range of `{word}` is empty: {} .. {}",
                    number::format(low),
                    number::format(high)
                ),
            );
        }
        let q = QualityWord {
            word,
            low,
            high,
            typical,
            comments,
        };
        if q.representative().is_none() && low < high {
            self.error(
                ErrorKind::Missing,
                &whole,
                format!(
                    "quality word `{}` has an unbounded range and no typical q",
                    q.word
                ),
            )
            .hint_mut("add `typical Q`: the q a rule gets when it gives only the word");
        }
        q
    }

    // --- rules -------------------------------------------------------------------------------

    fn rule(
        &mut self,
        pair: Pair<'_, Grammar>,
        states: &[Dimension],
        action: &Dimension,
        quality: &[QualityWord],
    ) -> Option<Rule> {
        let comments = self.comments_above(&pair);
        let whole = pair.clone();
        let mut inner = tokens(pair);
        let conditions = inner.next().expect("conditions");
        let values = self.conditions(conditions, states, action);
        let action_pair = inner.next().expect("action value");
        let action_value = self.value(action_pair.clone(), action);
        if action_value.is_some_and(f64::is_nan) {
            self.error(
                ErrorKind::InvalidValue,
                &action_pair,
                "the action of a rule cannot be `any`",
            )
            .hint_mut(format!("name a term of `{}` or give a number", action.name));
        }
        let mut verdict = None;
        let mut q_pair = None;
        for item in inner {
            match item.as_rule() {
                Grammar::verdict => verdict = Some(first(item)),
                _ => q_pair = Some(first(item)),
            }
        }
        let q = self.rule_q(&whole, verdict, q_pair, quality)?;
        let states_values = values?;
        Some(Rule {
            states: states_values,
            action: action_value?,
            q,
            comments,
        })
    }

    fn conditions(
        &mut self,
        pair: Pair<'_, Grammar>,
        states: &[Dimension],
        action: &Dimension,
    ) -> Option<Vec<f64>> {
        let mut values = vec![f64::NAN; states.len()];
        let mut given: Vec<Option<Pair<'_, Grammar>>> = vec![None; states.len()];
        let mut ok = true;
        for cond in pair
            .into_inner()
            .filter(|p| p.as_rule() == Grammar::condition)
        {
            let mut inner = tokens(cond.clone());
            let name_pair = inner.next().expect("dimension name");
            let dim_name = self.name(name_pair.clone());
            let Some(k) = states.iter().position(|d| d.name == dim_name) else {
                ok = false;
                self.unknown_dimension(&name_pair, &dim_name, states, action);
                continue;
            };
            if let Some(first) = &given[k] {
                let note = Some(self.loc(first));
                self.error(
                    ErrorKind::Duplicate,
                    &cond,
                    format!("`{dim_name}` appears twice in one rule"),
                )
                .note_mut(note, "first given here");
            }
            match self.value(inner.next().expect("value"), &states[k]) {
                Some(v) => values[k] = v,
                None => ok = false,
            }
            given[k] = Some(cond);
        }
        ok.then_some(values)
    }

    fn unknown_dimension(
        &mut self,
        pair: &Pair<'_, Grammar>,
        name: &str,
        states: &[Dimension],
        action: &Dimension,
    ) {
        if name == action.name {
            self.error(
                ErrorKind::InvalidValue,
                pair,
                format!("`{name}` is the action: it goes after `then`"),
            )
            .hint_mut(format!(
                "write `then TERM`, e.g. `then {}`",
                quote_name(action.terms.first().map_or("TERM", |t| t.name.as_str()))
            ));
            return;
        }
        let names: Vec<&str> = states.iter().map(|d| d.name.as_str()).collect();
        let e = self.error(
            ErrorKind::UnknownName,
            pair,
            format!("unknown dimension `{name}`"),
        );
        match did_you_mean(name, names.iter().copied()) {
            Some(s) => e.hint_mut(format!("did you mean `{s}`?")),
            None => e.hint_mut(format!("the state dimensions are {}", list_words(&names))),
        };
    }

    /// A value of dimension `dim`: a term, a number inside the universe, or NaN for `any`.
    fn value(&mut self, pair: Pair<'_, Grammar>, dim: &Dimension) -> Option<f64> {
        let inner = first(pair);
        match inner.as_rule() {
            Grammar::any_keyword => Some(f64::NAN),
            Grammar::number => {
                let v = self.finite(&inner, "a rule's value");
                if !v.is_finite() {
                    return None;
                }
                let (lo, hi) = dim.bounds();
                if v < lo || v > hi {
                    self.error(
                        ErrorKind::OutOfUniverse,
                        &inner,
                        format!(
                            "{} lies outside the universe {} .. {} of `{}`",
                            number::format(v),
                            number::format(lo),
                            number::format(hi),
                            dim.name
                        ),
                    );
                    return None;
                }
                Some(dim.read_position(inner.as_str()).unwrap_or(v))
            }
            _ => {
                let name = self.name(inner.clone());
                if let Some(t) = dim.term_named(&name) {
                    return Some(t.value);
                }
                let message = if name == dim.name {
                    // `then force is good`: the dimension's name where one of its terms goes.
                    format!("`{name}` is the dimension, not one of its terms")
                } else {
                    format!("unknown term `{name}` of `{}`", dim.name)
                };
                let e = self.error(ErrorKind::UnknownName, &inner, message);
                let mut names: Vec<&str> = dim.terms.iter().map(|t| t.name.as_str()).collect();
                names.dedup();
                match did_you_mean(&name, names.iter().copied()) {
                    Some(s) => e.hint_mut(format!("did you mean `{s}`?")),
                    None => e.hint_mut(format!(
                        "the terms of `{}` are {}",
                        dim.name,
                        list_words(&names)
                    )),
                };
                None
            }
        }
    }

    /// The rule's q from `(q = ..)` and/or `is WORD`, which must agree.
    fn rule_q(
        &mut self,
        rule: &Pair<'_, Grammar>,
        verdict: Option<Pair<'_, Grammar>>,
        q: Option<Pair<'_, Grammar>>,
        quality: &[QualityWord],
    ) -> Option<f64> {
        let q_value = match &q {
            Some(p) => Some(self.finite(p, "a rule's q")).filter(|v| v.is_finite()),
            None => None,
        };
        let Some(word_pair) = verdict else {
            if q.is_none() {
                self.error(ErrorKind::Missing, rule, "the rule has no q")
                    .hint_mut("end it with `(q = NUMBER)` or with `is QUALITY`");
            }
            return q_value;
        };
        let word = self.name(word_pair.clone());
        let Some(entry) = quality.iter().find(|w| w.word == word) else {
            let names: Vec<&str> = quality.iter().map(|w| w.word.as_str()).collect();
            let e = self.error(
                ErrorKind::UnknownName,
                &word_pair,
                format!("unknown quality word `{word}`"),
            );
            match did_you_mean(&word, names.iter().copied()) {
                Some(s) => e.hint_mut(format!("did you mean `{s}`?")),
                None if names.is_empty() => {
                    e.hint_mut("declare it in a `quality { WORD = LOW .. HIGH }` block")
                }
                None => e.hint_mut(format!("the quality words are {}", list_words(&names))),
            };
            return None;
        };
        let Some(v) = q_value else {
            return if q.is_some() {
                None
            } else {
                entry.representative()
            };
        };
        let actual = crate::model::word_for(quality, v);
        if actual.map(|w| w.word.as_str()) != Some(word.as_str()) {
            let says = actual.map_or("no quality word".to_string(), |w| format!("`{}`", w.word));
            let q_pair = q.expect("q_value came from q");
            self.error(
                ErrorKind::QualityMismatch,
                &q_pair,
                format!("q = {} is {says}, not `{word}`", number::format(v)),
            )
            .hint_mut("change the word or the q, or leave one of them out");
            return None;
        }
        Some(v)
    }

    // --- tokens ------------------------------------------------------------------------------

    fn name(&mut self, pair: Pair<'_, Grammar>) -> String {
        let inner = first(pair);
        match inner.as_rule() {
            Grammar::string => self.string(inner),
            _ => inner.as_str().to_string(),
        }
    }

    fn string(&mut self, pair: Pair<'_, Grammar>) -> String {
        super::syntax::unescape(first(pair).as_str())
    }

    /// `start V` or `start LOW .. HIGH`: finite, and `LOW <= HIGH`.
    fn start(&mut self, pair: Pair<'_, Grammar>) -> Start {
        let numbers: Vec<Pair<'_, Grammar>> = pair.clone().into_inner().collect();
        let low = self.finite(&numbers[0], "a start");
        let Some(high_pair) = numbers.get(1) else {
            return Start::Fixed(low);
        };
        let high = self.finite(high_pair, "a start");
        if low > high {
            self.error(
                ErrorKind::InvalidValue,
                &pair,
                format!(
                    "the start range {} .. {} is empty",
                    number::format(low),
                    number::format(high)
                ),
            )
            .hint_mut("give the smaller value first");
        }
        Start::Uniform { low, high }
    }

    fn number(&mut self, pair: &Pair<'_, Grammar>) -> f64 {
        number::parse(pair.as_str()).unwrap_or(f64::NAN)
    }

    /// A number that must be finite; reports and returns it as it is otherwise.
    fn finite(&mut self, pair: &Pair<'_, Grammar>, what: &str) -> f64 {
        let v = self.number(pair);
        if !v.is_finite() {
            self.error(
                ErrorKind::NonFinite,
                pair,
                format!("{what} must be a finite number, got {}", number::format(v)),
            );
        }
        v
    }

    /// A number that may be infinite but not NaN.
    fn not_nan(&mut self, pair: &Pair<'_, Grammar>, what: &str) -> f64 {
        let v = self.number(pair);
        if v.is_nan() {
            self.error(
                ErrorKind::NonFinite,
                pair,
                format!("{what} must be a number, got nan"),
            );
        }
        v
    }

    /// A finite number above 0.
    fn positive(&mut self, pair: &Pair<'_, Grammar>, what: &str) -> f64 {
        let v = self.finite(pair, what);
        if v.is_finite() && v <= 0.0 {
            self.error(
                ErrorKind::InvalidValue,
                pair,
                format!("{what} must be above 0, got {}", number::format(v)),
            );
        }
        v
    }
}

/// Builder-style mutation of a recorded error.
trait ErrorMut {
    fn hint_mut(&mut self, hint: impl Into<String>) -> &mut Self;
    fn note_mut(&mut self, location: Option<Location>, note: impl Into<String>) -> &mut Self;
}

impl ErrorMut for Error {
    fn hint_mut(&mut self, hint: impl Into<String>) -> &mut Self {
        *self = std::mem::replace(self, Error::new(ErrorKind::Syntax, "")).hint(hint);
        self
    }

    fn note_mut(&mut self, location: Option<Location>, note: impl Into<String>) -> &mut Self {
        *self = std::mem::replace(self, Error::new(ErrorKind::Syntax, "")).note(location, note);
        self
    }
}

/// The length of `text` without its trailing whitespace and comments: a pest pair whose last
/// part is optional and absent ends after the trivia skipped before it, so a caret would
/// underline a trailing `# comment`. `#` inside a string is text. O(len).
pub(super) fn content_len(text: &str) -> usize {
    let (mut end, mut in_string, mut escaped, mut in_comment) = (0, false, false, false);
    for (i, c) in text.char_indices() {
        if in_comment {
            in_comment = c != '\n';
        } else if in_string {
            in_string = escaped || c != '"';
            escaped = !escaped && c == '\\';
            end = i + c.len_utf8();
        } else if c == '#' {
            in_comment = true;
        } else if !c.is_whitespace() {
            in_string = c == '"';
            end = i + c.len_utf8();
        }
    }
    if end == 0 { text.len() } else { end }
}

/// The key of a rule's position for [`Rule::same_position`]: the bits of its antecedents and
/// action with `-0.0` as `0.0` and every NaN (`any`) as one NaN, so equal keys are exactly
/// equal positions.
fn position_key(rule: &Rule) -> Vec<u64> {
    rule.antecedents()
        .map(|x| {
            if x.is_nan() {
                f64::NAN.to_bits()
            } else {
                (x + 0.0).to_bits()
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::content_len;

    #[test]
    fn content_ends_before_trailing_whitespace_and_comments() {
        assert_eq!(
            content_len("alpha = 1.5   # too big\n  "),
            "alpha = 1.5".len()
        );
        assert_eq!(content_len("term a = 1 # x\n# y\n"), "term a = 1".len());
        assert_eq!(
            content_len(r#"label "a # \" b" # c"#),
            r#"label "a # \" b""#.len()
        );
        assert_eq!(content_len("x"), 1);
    }
}
