//! Lowering: pest pairs to the typed model, one function per grammar rule.
//!
//! Semantic errors are built from the pairs' spans, so they look exactly like syntax errors.
//! Lowering goes on after an error, collecting every error of the file.

use pest::iterators::Pair;
use std::collections::HashMap;
use std::sync::Arc;

use super::comments::CommentIndex;
use super::print::quote_name;
use super::syntax::Rule as G;
use crate::error::{Diagnostics, Error, ErrorKind, did_you_mean, list_joined, list_words};
use crate::model::{
    Compat, Dimension, EnvironmentDecl, FuzzySet, QualityWord, Rule, RuleBase, Scaling, Setting,
    SettingName, SettingValue, Settings, Start, Term, UniverseSpec,
};
use crate::number;
use crate::source::{Location, Source};

/// Lower a parsed `file` pair into a rule-base, or every error found.
/// Warnings come with the rule-base: they do not stop it from being used.
pub fn file(
    source: &Arc<Source>,
    pair: Pair<'_, G>,
) -> Result<(RuleBase, Vec<Error>), Diagnostics> {
    let mut l = Lowerer {
        source,
        comments: CommentIndex::new(&source.text, &pair),
        errors: Vec::new(),
        warnings: Vec::new(),
        setting_locations: Vec::new(),
        misspelt_settings: Vec::new(),
    };
    let rb = l.file(pair);
    if l.errors.is_empty() {
        let rb = rb.expect("a rule-base is built whenever no error was recorded");
        Ok((rb, l.warnings))
    } else {
        l.errors
            .sort_by_key(|e| e.location().map_or(usize::MAX, |loc| loc.span.start));
        Err(Diagnostics(l.errors))
    }
}

/// Lower a `setting_value` pair (used by `--set`).
pub fn setting_value(pair: Pair<'_, G>) -> SettingValue {
    let inner = first(pair);
    match inner.as_rule() {
        G::number => SettingValue::Number(number::parse(inner.as_str()).unwrap_or(f64::NAN)),
        _ => SettingValue::Word(inner.as_str().to_string()),
    }
}

fn first(pair: Pair<'_, G>) -> Pair<'_, G> {
    tokens(pair)
        .next()
        .expect("the grammar guarantees an inner pair")
}

/// The inner pairs without the keyword tokens (`if`, `then`, `and`, `is`).
fn tokens(pair: Pair<'_, G>) -> impl Iterator<Item = Pair<'_, G>> {
    pair.into_inner()
        .filter(|p| !matches!(p.as_rule(), G::kw_if | G::kw_then | G::kw_and | G::kw_is))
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
    environment: Option<(EnvironmentDecl, Pair<'i, G>)>,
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
    name_pair: Pair<'i, G>,
    term_pairs: Vec<Pair<'i, G>>,
    start_pair: Option<Pair<'i, G>>,
}

impl<'s> Lowerer<'s> {
    fn loc(&self, pair: &Pair<'_, G>) -> Location {
        let span = pair.as_span();
        Location {
            source: self.source.clone(),
            span: span.start()..span.start() + content_len(span.as_str()),
        }
    }

    fn error(
        &mut self,
        kind: ErrorKind,
        pair: &Pair<'_, G>,
        message: impl Into<String>,
    ) -> &mut Error {
        let e = Error::new(kind, message).at(self.loc(pair));
        self.errors.push(e);
        self.errors.last_mut().expect("just pushed")
    }

    /// The comments of the item `pair` starts ([`CommentIndex::take`]).
    fn comments_above(&mut self, pair: &Pair<'_, G>) -> Vec<String> {
        self.comments.take(pair.as_span().start())
    }

    /// The comments of the closing `}` of a block pair.
    fn comments_before_end(&mut self, pair: &Pair<'_, G>) -> Vec<String> {
        self.comments.take(pair.as_span().end() - 1)
    }

    // --- file, header ------------------------------------------------------------------------

    fn file(&mut self, pair: Pair<'_, G>) -> Option<RuleBase> {
        let mut inner = pair.into_inner();
        let header = inner.next().expect("`file` starts with a header");
        let header_items = self.header(header.clone());
        let (name, description, environment) = (
            header_items.name,
            header_items.description,
            header_items.environment,
        );
        let mut settings: Option<Settings> = None;
        let mut states: Vec<DimensionDraft<'_>> = Vec::new();
        let mut action: Option<DimensionDraft<'_>> = None;
        let mut quality: Option<QualityBlock> = None;
        let mut rule_pairs = Vec::new();
        for item in inner {
            match item.as_rule() {
                G::settings => {
                    if settings.is_some() {
                        self.error(ErrorKind::Duplicate, &item, "`settings` is given twice")
                            .hint_mut("merge the two blocks into one");
                    }
                    settings = Some(self.settings(item));
                }
                G::state => states.push(self.dimension(item)),
                G::action => {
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
                G::quality => {
                    if quality.is_some() {
                        self.error(ErrorKind::Duplicate, &item, "`quality` is given twice");
                    }
                    quality = Some(self.quality(item));
                }
                G::rule => rule_pairs.push(item),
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
            return None;
        };
        if states.is_empty() {
            self.error(
                ErrorKind::Missing,
                &header,
                "the rule-base has no state dimension",
            )
            .hint_mut("declare one: `state NAME { universe ..; term ... }`");
        }
        if let Some(env) = &environment {
            self.check_fit(env, &states, &action);
            self.check_grids(&env.0, &settings, &states);
        }
        let QualityBlock {
            words: quality,
            comments: quality_comments,
            end_comments: quality_end_comments,
        } = quality.unwrap_or_default();
        let names: Vec<Location> = states
            .iter()
            .chain(std::iter::once(&action))
            .map(|d| self.loc(&d.name_pair))
            .collect();
        let state_dims: Vec<Dimension> = states.into_iter().map(|d| d.dim).collect();
        let mut rules: Vec<(Rule, Pair<'_, G>)> = Vec::new();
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
        self.check_shepard_power(&rb, &header, &names);
        Some(rb)
    }

    /// The Shepard power must keep every weight `1/d^P` in the f64 range on this rule-base's
    /// vague environments (docs/friq-spec.md 2.9; [`crate::five::power_limit`]), or every
    /// answer would be NaN.
    ///
    /// A dimension FIVE cannot build at all is an error here too (at `names`, the dimensions'
    /// names in file order), so `check` refuses what every other command refuses.
    fn check_shepard_power(&mut self, rb: &RuleBase, header: &Pair<'_, G>, names: &[Location]) {
        if !self.errors.is_empty() {
            return; // the dimensions may not be sound enough to build
        }
        let mut envs = Vec::new();
        for (d, at) in rb.dimensions().zip(names) {
            match crate::inference::vague_env(d) {
                Ok(env) => envs.push(env),
                Err(e) => self.errors.push(e.at(at.clone())),
            }
        }
        if envs.len() < names.len() {
            return;
        }
        let power = rb.shepard_power();
        let limit = crate::five::power_limit(&envs);
        if power <= limit {
            return;
        }
        let at = self
            .setting_locations
            .iter()
            .find(|(n, _)| *n == SettingName::ShepardPower)
            .map_or_else(|| self.loc(header), |(_, l)| l.clone());
        let e = Error::new(
            ErrorKind::InvalidValue,
            format!(
                "`shepard_power` {} is too large for these universes: the rule weights 1/d^P would leave the range of numbers",
                number::format(power)
            ),
        )
        .at(at);
        let most = (limit * 1e3).floor() / 1e3;
        let e = if most > 0.0 {
            e.hint(format!(
                "use a power of at most {} (the default is the number of antecedent dimensions, {})",
                number::format(most),
                rb.antecedent_dims()
            ))
        } else {
            // No positive power keeps the weights in range: the universes are the problem.
            e.hint("no power works for these dimensions: the ratio of their largest to their smallest scaled distance leaves the range of numbers; widen very narrow fuzzy sets, narrow the universes or coarsen their steps")
        };
        self.errors.push(e);
    }

    fn header<'i>(&mut self, pair: Pair<'i, G>) -> Header<'i> {
        let mut h = Header {
            comments: self.comments_above(&pair),
            ..Header::default()
        };
        for item in pair.into_inner() {
            match item.as_rule() {
                G::name_decl => h.name = self.name(first(item)),
                G::description => {
                    h.description_comments = self.comments_above(&item);
                    h.description = Some(self.string(first(item)));
                }
                G::environment => {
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

    /// The `environment` line's target: a built-in's name (checked here), a process's command
    /// line or a Gymnasium id.
    fn environment(&mut self, target: Pair<'_, G>) -> EnvironmentDecl {
        match target.as_rule() {
            G::env_process => {
                let mut parts = target.clone().into_inner();
                let command = self.string(parts.next().expect("a command string"));
                let folder = parts.next().map(|f| self.string(first(f)));
                if crate::env::command::split(&command).is_none_or(|argv| argv.is_empty()) {
                    self.error(
                        ErrorKind::InvalidValue,
                        &target,
                        "the process environment's command line is empty or has an unclosed quote",
                    )
                    .hint_mut("give the program and its arguments, e.g. `environment process \"python3 my_env.py\"`");
                }
                // `load` resolves the folder against the file's folder.
                EnvironmentDecl::Process {
                    dir: folder.as_ref().map(std::path::PathBuf::from),
                    command,
                    folder,
                }
            }
            G::env_gymnasium => EnvironmentDecl::Gymnasium(self.string(first(target))),
            _ => {
                let name = target.as_str().to_string();
                self.check_environment(&name, &target);
                EnvironmentDecl::Builtin(name)
            }
        }
    }

    fn check_environment(&mut self, name: &str, pair: &Pair<'_, G>) {
        let known = crate::env::NAMES;
        if known.contains(&name) {
            return;
        }
        let e = self.error(
            ErrorKind::UnknownName,
            pair,
            format!("unknown environment `{name}`"),
        );
        match did_you_mean(name, known.iter().copied()) {
            Some(s) => e.hint_mut(format!(
                "did you mean `{s}`? known environments: {}",
                list_words(known)
            )),
            None => e.hint_mut(format!("known environments: {}", list_words(known))),
        };
    }

    /// A file naming a known environment must fit it (docs/friq-spec.md 4): the check `train`
    /// makes through [`crate::env::check_fit`], here with the location of what does not fit.
    fn check_fit(
        &mut self,
        (decl, env_pair): &(EnvironmentDecl, Pair<'_, G>),
        states: &[DimensionDraft<'_>],
        action: &DimensionDraft<'_>,
    ) {
        // Process and Gymnasium environments are checked when they start and say what they take.
        let Some(name) = decl.builtin() else {
            return;
        };
        if crate::env::shape(name).is_none() {
            return; // already reported as an unknown environment
        }
        let values: Vec<f64> = action.dim.terms.iter().map(|t| t.value).collect();
        let Err(e) = crate::env::check_fit(name, states.len(), &values) else {
            return;
        };
        let env_loc = Some(self.loc(env_pair));
        let (at, note) = match &e {
            crate::env::EnvError::DimensionMismatch { expected, .. }
                if states.len() > *expected =>
            {
                (&states[*expected].name_pair, env_loc)
            }
            crate::env::EnvError::ActionOutOfRange {
                index: Some(index), ..
            } => (&action.term_pairs[*index], env_loc),
            _ => (env_pair, None),
        };
        let hint = e.hint();
        let err = self.error(ErrorKind::InvalidValue, at, e.to_string());
        if let Some(loc) = note {
            err.note_mut(Some(loc), format!("the environment `{name}` is named here"));
        }
        if let Some(h) = hint {
            err.hint_mut(h);
        }
    }

    /// Warns where an edit of the grid would not do what the user expects (docs/friq-spec.md 9):
    /// in `compat = reference` the paper's benchmarks quantise their own way, elsewhere a term
    /// off the `resolution` lattice is a grid point of its own.
    fn check_grids<'i>(
        &mut self,
        decl: &EnvironmentDecl,
        settings: &Settings,
        states: &[DimensionDraft<'i>],
    ) {
        let grids: Vec<crate::env::StateGrid> = states
            .iter()
            .map(|d| crate::env::StateGrid {
                values: d.dim.grid(),
                step: d.dim.grid_step().unwrap_or(f64::NAN),
            })
            .collect();
        let reference = decl.builtin().filter(|n| {
            settings.compat() == Compat::Reference && crate::learn::has_reference_quantiser(n)
        });
        let at = |d: &DimensionDraft<'i>, term: Option<usize>| -> Pair<'i, G> {
            term.and_then(|t| d.term_pairs.get(t))
                .unwrap_or(&d.name_pair)
                .clone()
        };
        if let Some(name) = reference {
            for ignored in crate::env::grid::ignored_in_reference(name, &grids) {
                let d = &states[ignored.dim];
                let w = Error::new(
                    ErrorKind::InvalidValue,
                    format!(
                        "in `compat = reference` `{name}` does not quantise onto the grid of `{}`",
                        d.dim.name
                    ),
                )
                .at(self.loc(&at(d, ignored.term)))
                .note(None, ignored.reason)
                .hint("set `compat = clean` to learn on the file's own grid (docs/friq-spec.md 9)")
                .warning();
                self.warnings.push(w);
            }
            return;
        }
        let Ok(grid) = crate::env::FileGrid::new("file", &grids) else {
            return; // the terms are reported elsewhere
        };
        for (k, off) in grid.off_lattice().into_iter().enumerate() {
            let Some(t) = off else { continue };
            let d = &states[k];
            let term = &d.dim.terms[t];
            let step = number::format(grids[k].step);
            let w = Error::new(
                ErrorKind::InvalidValue,
                format!(
                    "term `{}` = {} is not on the lattice of {} steps from the first term {}",
                    term.name,
                    number::format(term.value),
                    if d.dim.resolution.is_some() { format!("`resolution` {step}") } else { format!("the smallest term gap {step}") },
                    number::format(grids[k].values[0])
                ),
            )
            .at(self.loc(&at(d, Some(t))))
            .note(None, "observations snap to the nearest of the terms and the lattice points, so this term is a grid point of its own between lattice points (docs/friq-spec.md 9)")
            .hint("move the term onto the lattice, or give a `resolution` that divides the gaps between the terms")
            .warning();
            self.warnings.push(w);
        }
    }

    fn check_required_settings(&mut self, settings: &Settings, env_pair: &Pair<'_, G>) {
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

    fn settings(&mut self, pair: Pair<'_, G>) -> Settings {
        let comments = self.comments_above(&pair);
        let block = pair.clone();
        let mut entries: Vec<(Setting, Pair<'_, G>)> = Vec::new();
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

    fn setting(&mut self, pair: Pair<'_, G>) -> Option<Setting> {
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

    fn dimension<'i>(&mut self, pair: Pair<'i, G>) -> DimensionDraft<'i> {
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
                G::term | G::string => Vec::new(),
                _ => self.comments_above(&item),
            };
            match item.as_rule() {
                G::string => {
                    let phrase = self.string(item.clone());
                    self.check_phrase(&phrase, &item);
                    dim.phrase = Some(phrase);
                }
                G::label => {
                    dim.item_comments.label = item_comments;
                    dim.label = Some(self.string(first(item)));
                }
                G::unit => {
                    dim.item_comments.unit = item_comments;
                    if self.once(&unit_pair, &item, "unit") {
                        dim.unit = self.unit(first(item.clone()));
                    }
                    unit_pair = Some(item);
                }
                G::universe => {
                    dim.item_comments.universe = item_comments;
                    if self.once(&universe_pair, &item, "universe") {
                        dim.universe = self.universe(item.clone());
                    }
                    universe_pair = Some(item);
                }
                G::scaling => {
                    dim.item_comments.scaling = item_comments;
                    if self.once(&scaling_pair, &item, "scaling") {
                        dim.scaling = self.scaling(item.clone());
                    }
                    scaling_pair = Some(item);
                }
                G::resolution => {
                    dim.item_comments.resolution = item_comments;
                    let n = first(item);
                    dim.resolution = Some(self.positive(&n, "the resolution"));
                }
                G::start => {
                    dim.item_comments.start = item_comments;
                    if self.once(&start_pair, &item, "start") {
                        dim.start = Some(self.start(item.clone()));
                    }
                    start_pair = Some(item);
                }
                G::term => {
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
    fn unit(&mut self, pair: Pair<'_, G>) -> Option<String> {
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
    fn check_phrase(&mut self, phrase: &str, pair: &Pair<'_, G>) {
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
    fn once(&mut self, earlier: &Option<Pair<'_, G>>, item: &Pair<'_, G>, what: &str) -> bool {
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

    fn universe(&mut self, pair: Pair<'_, G>) -> UniverseSpec {
        let spec = first(pair);
        match spec.as_rule() {
            G::universe_range => self.universe_range(spec),
            _ => self.universe_points(spec),
        }
    }

    fn universe_range(&mut self, pair: Pair<'_, G>) -> UniverseSpec {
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

    fn universe_points(&mut self, pair: Pair<'_, G>) -> UniverseSpec {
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
    fn too_many_points(&mut self, at: &Pair<'_, G>, points: f64, range: f64) {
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

    fn scaling(&mut self, pair: Pair<'_, G>) -> Scaling {
        let inner = first(pair);
        match inner.as_rule() {
            G::scaling_terms => Scaling::Terms,
            _ => Scaling::Constant(self.positive(&inner, "the steepness")),
        }
    }

    fn term(&mut self, pair: Pair<'_, G>) -> Term {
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
                G::triangle | G::trapezoid => term.set = Some(self.fuzzy_set(item, value)),
                G::label => term.label = Some(self.string(first(item))),
                G::phrase => term.phrase = Some(self.string(first(item))),
                _ => {}
            }
        }
        term
    }

    /// `triangle(a, b, c)` / `trapezoid(a, b, c, d)`, checked against the term's core value.
    fn fuzzy_set(&mut self, pair: Pair<'_, G>, core: f64) -> FuzzySet {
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
                let (lo, hi) = if kind == G::triangle {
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
            G::triangle => FuzzySet::Triangle([values[0], values[1], values[2]]),
            _ => FuzzySet::Trapezoid([values[0], values[1], values[2], values[3]]),
        }
    }

    /// Terms: unique names, ascending values, inside the universe.
    fn check_terms(&mut self, dim: &Dimension, pairs: &[Pair<'_, G>], universe: &Pair<'_, G>) {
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

    fn quality(&mut self, pair: Pair<'_, G>) -> QualityBlock {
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

    fn quality_word(&mut self, pair: Pair<'_, G>) -> QualityWord {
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
        pair: Pair<'_, G>,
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
                G::verdict => verdict = Some(first(item)),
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
        pair: Pair<'_, G>,
        states: &[Dimension],
        action: &Dimension,
    ) -> Option<Vec<f64>> {
        let mut values = vec![f64::NAN; states.len()];
        let mut given: Vec<Option<Pair<'_, G>>> = vec![None; states.len()];
        let mut ok = true;
        for cond in pair.into_inner().filter(|p| p.as_rule() == G::condition) {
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
        pair: &Pair<'_, G>,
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
    fn value(&mut self, pair: Pair<'_, G>, dim: &Dimension) -> Option<f64> {
        let inner = first(pair);
        match inner.as_rule() {
            G::any_keyword => Some(f64::NAN),
            G::number => {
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
        rule: &Pair<'_, G>,
        verdict: Option<Pair<'_, G>>,
        q: Option<Pair<'_, G>>,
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

    fn name(&mut self, pair: Pair<'_, G>) -> String {
        let inner = first(pair);
        match inner.as_rule() {
            G::string => self.string(inner),
            _ => inner.as_str().to_string(),
        }
    }

    fn string(&mut self, pair: Pair<'_, G>) -> String {
        super::syntax::unescape(first(pair).as_str())
    }

    /// `start V` or `start LOW .. HIGH`: finite, and `LOW <= HIGH`.
    fn start(&mut self, pair: Pair<'_, G>) -> Start {
        let numbers: Vec<Pair<'_, G>> = pair.clone().into_inner().collect();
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

    fn number(&mut self, pair: &Pair<'_, G>) -> f64 {
        number::parse(pair.as_str()).unwrap_or(f64::NAN)
    }

    /// A number that must be finite; reports and returns it as it is otherwise.
    fn finite(&mut self, pair: &Pair<'_, G>, what: &str) -> f64 {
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
    fn not_nan(&mut self, pair: &Pair<'_, G>, what: &str) -> f64 {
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
    fn positive(&mut self, pair: &Pair<'_, G>, what: &str) -> f64 {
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
