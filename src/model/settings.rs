//! Learning and reduction settings: names, defaults and the range each must lie in.
//!
//! The same names are used in a file's `settings` block and by the CLI's `--set NAME=VALUE`.
//! Checking a value here is shared by both, so a bad value reads the same wherever it comes from.

use std::fmt;

/// A value as written: a number or a word.
///
/// ```
/// use friq::model::{SettingName, SettingValue};
///
/// let rb = friq::load("rulebases/cartpole.frb".as_ref())?;
/// assert_eq!(rb.settings.get(SettingName::Alpha), Some(SettingValue::Number(0.3)));
/// assert_eq!(SettingValue::Word("clean".into()).to_string(), "clean");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub enum SettingValue {
    /// A number.
    Number(f64),
    /// A word (`reference`, `min-q`, ...).
    Word(String),
}

impl fmt::Display for SettingValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SettingValue::Number(v) => f.write_str(&crate::number::format(*v)),
            SettingValue::Word(w) => f.write_str(w),
        }
    }
}

/// The compatibility mode (docs/friq-spec.md 7).
///
/// ```
/// use friq::model::{Compat, SettingName, SettingValue};
///
/// let mut rb = friq::load("rulebases/cartpole.frb".as_ref())?;
/// assert_eq!(rb.settings.compat(), Compat::Reference);
/// rb.settings.set(SettingName::CompatMode, SettingValue::Word(Compat::Clean.as_str().into()));
/// assert_eq!(rb.settings.compat(), Compat::Clean);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Compat {
    /// Reproduce the reference C port bit for bit, quirks included.
    #[default]
    Reference,
    /// The documented fixed behaviour.
    Clean,
}

impl Compat {
    /// The word of the `compat` setting.
    pub fn as_str(self) -> &'static str {
        match self {
            Compat::Reference => COMPAT_WORDS[0],
            Compat::Clean => COMPAT_WORDS[1],
        }
    }
}

/// The allowed range of a setting.
#[derive(Debug, Clone, Copy)]
enum Range {
    /// Any finite number.
    Finite,
    /// `(0, 1]`.
    OpenUnit,
    /// `[0, 1]`.
    ClosedUnit,
    /// A finite number above 0.
    Positive,
    /// A whole number from 1.
    Count,
    /// A whole number from 0 up to 2^53.
    Seed,
    /// A whole number from 1 to [`MAX_AGENTS`].
    Agents,
    /// From 0 to `inf`, both included.
    NonNegativeOrInf,
    /// One of the words listed.
    Words(&'static [&'static str]),
    /// A whole number from 1, or the word `none` (the setting's default: unset).
    CountOrNone,
}

macro_rules! settings {
    ($($variant:ident => $name:literal, $range:expr, $doc:literal;)*) => {
        /// A setting's name.
        ///
        /// ```
        /// use friq::model::{SettingName, SettingValue};
        ///
        /// let name = SettingName::parse("max_episodes").expect("a setting");
        /// assert_eq!(name, SettingName::MaxEpisodes);
        /// assert!(name.check(&SettingValue::Number(0.0)).is_err());
        /// assert_eq!(name.to_string(), "max_episodes");
        /// ```
        #[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
        pub enum SettingName { $(#[doc = $doc] $variant,)* }

        impl SettingName {
            /// Every setting, in canonical (printing) order.
            pub const ALL: &'static [SettingName] = &[$(SettingName::$variant,)*];

            /// The name as written in files and on the command line.
            pub fn as_str(self) -> &'static str {
                match self { $(SettingName::$variant => $name,)* }
            }

            /// One line saying what the setting does.
            pub fn description(self) -> &'static str {
                match self { $(SettingName::$variant => $doc,)* }
            }

            fn range(self) -> Range {
                match self { $(SettingName::$variant => $range,)* }
            }
        }
    };
}

/// The most learners `agents` may ask for: each holds its own rule-base, weight cache and
/// environment session.
pub const MAX_AGENTS: usize = 256;

/// The words `compat` takes.
pub const COMPAT_WORDS: &[&str] = &["reference", "clean"];

/// The word of a count that may be set back to its default, unset (`merge_steps = none`).
pub const NONE_WORD: &[&str] = &["none"];

/// The words of a switch (`minimal_antecedents`).
pub const ON_OFF: &[&str] = &["on", "off"];

settings! {
    Alpha => "alpha", Range::OpenUnit, "learning rate α (docs/friq-spec.md 3.6)";
    Gamma => "gamma", Range::ClosedUnit, "discount factor γ (docs/friq-spec.md 3.6)";
    Epsilon => "epsilon", Range::ClosedUnit, "exploration probability ε; the benchmarks are greedy (docs/friq-spec.md 3.5)";
    DqInsertAbove => "dq_insert_above", Range::Finite, "a rule is inserted when ΔQ is above this bound B+ (docs/friq-spec.md 3.6)";
    DqInsertBelow => "dq_insert_below", Range::Finite, "a rule is inserted when ΔQ is below this bound B- (docs/friq-spec.md 3.6)";
    StopTolerance => "stop_tolerance", Range::Positive, "construction stops when no q moved by this much T (docs/friq-spec.md 3.9)";
    SuccessAbove => "success_above", Range::Finite, "an episode succeeds when its reward is above R_good (docs/friq-spec.md 3.9, 5)";
    MaxSteps => "max_steps", Range::Count, "steps per episode at most (docs/friq-spec.md 3.4)";
    MaxEpisodes => "max_episodes", Range::Count, "construction episodes at most";
    ShepardPower => "shepard_power", Range::Positive, "Shepard power P; defaults to the number of antecedent dimensions (docs/friq-spec.md 2.9)";
    Seed => "seed", Range::Seed, "seed of the random number generator (exploration, k-means)";
    CompatMode => "compat", Range::Words(COMPAT_WORDS), "`reference` reproduces the C port, `clean` fixes its quirks (docs/friq-spec.md 7)";
    ReductionStrategy => "reduction_strategy", Range::Words(crate::model::settings::STRATEGY_WORDS), "the reduction strategy (docs/friq-spec.md 5)";
    ReductionTolerance => "reduction_tolerance", Range::NonNegativeOrInf, "accepted reward change of a reduction step (docs/friq-spec.md 5)";
    ReductionEpisodes => "reduction_episodes", Range::Count, "greedy episodes N a reduction judges every candidate on, from the run's seeded starts (default 1: the reference's single episode; docs/friq-spec.md 9)";
    ReductionHorizon => "reduction_horizon", Range::Count, "steps per reduction episode at most (default `max_steps`; docs/friq-spec.md 9)";
    ReductionSuccessRate => "reduction_success_rate", Range::ClosedUnit, "the success rate a reduction candidate must reach over its N episodes (default: the input's; docs/friq-spec.md 9)";
    ReductionEpisodesMax => "reduction_episodes_max", Range::Count, "forward selection doubles its starts, up to this many, when a rule-base solved on them does not hold on the held-out starts and no addition scores better on them (default `reduction_episodes`: never; docs/friq-spec.md 9)";
    ReductionScreenEpisodes => "reduction_screen_episodes", Range::Count, "starts forward selection judges every candidate of a round on before the best of them go on to more (default 5; fewer makes a slow environment's rounds cheaper; docs/friq-spec.md 9)";
    ReductionPaths => "reduction_paths", Range::Count, "how many of forward selection's best first additions start a path of their own (default 4; docs/friq-spec.md 9)";
    ReductionConfirm => "reduction_confirm", Range::Count, "how many of a round's best candidates forward selection judges on all its starts (default 32; at least 4 times as many go on from the first starts; docs/friq-spec.md 9)";
    ReductionSwaps => "reduction_swaps", Range::Count, "the most swaps per rule forward selection makes to improve each path's first addition (default 4; docs/friq-spec.md 9)";
    ReductionPairsMax => "reduction_pairs_max", Range::Count, "the most pairs of rules forward selection's first round tries; with more it tries single rules (default 20000; docs/friq-spec.md 9)";
    ValidationEpisodes => "validation_episodes", Range::Count, "held-out starts forward selection validates its result on, from a seed stream of their own (default `reduction_episodes`; docs/friq-spec.md 9)";
    ValidationHorizon => "validation_horizon", Range::Count, "steps per validation episode at most (default 10 × `reduction_horizon`; docs/friq-spec.md 9)";
    ValidationSuccessRate => "validation_success_rate", Range::ClosedUnit, "the success rate forward selection's result must reach on the held-out starts to be final (default `reduction_success_rate`; docs/friq-spec.md 9)";
    ValidationLowerBound => "validation_lower_bound", Range::Words(crate::model::settings::ON_OFF), "judge the held-out starts by the lower end of their 95% Wilson interval instead of their success rate: `on` holds a result only when that lower end reaches `validation_success_rate` at both horizons (default `off`; docs/friq-spec.md 9)";
    ReductionRepair => "reduction_repair", Range::Words(crate::model::settings::ON_OFF), "when a rule-base forward selection solved on its starts does not hold on the held-out starts, swap its rules while that scores better and validate it again before the search grows it (default `off`; fewer rules for more CPU; docs/friq-spec.md 9)";
    ReductionMeanAbove => "reduction_mean_above", Range::Finite, "the mean reward a reduction candidate must reach over its N episodes, e.g. the task's threshold, or keep when the input's is lower (default: none; docs/friq-spec.md 9)";
    MinimalAntecedents => "minimal_antecedents", Range::Words(crate::model::settings::ON_OFF), "leave out of the reduced rules every condition that does not change the greedy action on the visited states (default `on` in `compat = clean`, `off` in `reference`; docs/friq-spec.md 9)";
    StopWindow => "stop_window", Range::Count, "with random starts, construction stops when this many episodes in a row succeeded, inserted no rule and moved no q by `stop_tolerance` (docs/friq-spec.md 9)";
    Agents => "agents", Range::Agents, "learners that run side by side on threads, each with its own starts and exploration, and merge their rule-bases every `merge_every` episodes or `merge_steps` steps (default 1: one learner; docs/friq-spec.md 9)";
    MergeEvery => "merge_every", Range::Count, "with `agents` above 1, the episodes each agent runs between two merges (default 10; docs/friq-spec.md 9)";
    MergeSteps => "merge_steps", Range::CountOrNone, "with `agents` above 1, merge every this many environment steps of each agent instead of every `merge_every` episodes: an episode under way at a merge goes on from the merged base, so that the agents' rounds are equally long in steps until their shares of `max_episodes` run out (default `none`: merge by episodes; docs/friq-spec.md 9)";
    ReplyTimeout => "reply_timeout", Range::Positive, "seconds a process environment may take to answer one request (README \"Environment protocol\")";
    CacheLimit => "cache_limit", Range::NonNegativeOrInf, "MiB the weight cache of one learner or evaluator may hold (default 512; `inf`: no bound); results are the same at any limit (docs/friq-spec.md 9)";
    // The report's judgement (issue 11): how many seeded starts its success rate is over.
    ReportEpisodes => "report_episodes", Range::Count, "greedy episodes from seeded starts behind the report's success rate (README \"Reports\")";
}

/// Reduction strategy names, in the numbering of docs/friq-spec.md 5 (index + 1), plus `all`.
pub const STRATEGY_WORDS: &[&str] = &[
    "min-q",
    "max-q",
    "half-group-removal",
    "build-min-and-max-q",
    "antecedent-redundancy",
    "eliminate-duplicated-first",
    "eliminate-duplicated-min-q",
    "eliminate-duplicated-max-q",
    "eliminate-duplicated-merge-mean",
    "eliminate-similar-first",
    "eliminate-similar-min-q",
    "eliminate-similar-max-q",
    "eliminate-similar-merge-mean",
    "kmeans-remove-one",
    "kmeans-remove-many",
    "kmeans-replace-one",
    "kmeans-replace-many",
    "kmeans-build-centroid",
    "kmeans-build-min-and-max-q",
    "kmeans-build-max-abs-q",
    "kmeans-build-min-abs-q",
    "cluster-hierarchical",
    "forward-selection",
];

impl fmt::Display for SettingName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl SettingName {
    /// Look a name up.
    pub fn parse(name: &str) -> Option<SettingName> {
        SettingName::ALL
            .iter()
            .copied()
            .find(|s| s.as_str() == name)
    }

    /// The names, for "did you mean" and listings.
    pub fn names() -> impl Iterator<Item = &'static str> + Clone {
        SettingName::ALL.iter().map(|s| s.as_str())
    }

    /// The default, if the setting has one. `shepard_power` defaults to the number of antecedent
    /// dimensions, which only the rule-base knows; it is filled in by [`Settings::get`].
    pub fn default_value(self) -> Option<SettingValue> {
        use SettingValue::{Number, Word};
        match self {
            SettingName::Gamma => Some(Number(1.0)),
            SettingName::Epsilon => Some(Number(0.0)),
            SettingName::MaxSteps | SettingName::MaxEpisodes => Some(Number(1000.0)),
            SettingName::Seed => Some(Number(0.0)),
            SettingName::CompatMode => Some(Word("reference".into())),
            SettingName::ReductionStrategy => Some(Word("min-q".into())),
            SettingName::ReductionTolerance => Some(Number(0.0)),
            SettingName::StopWindow => Some(Number(10.0)),
            SettingName::ReplyTimeout => Some(Number(5.0)),
            SettingName::CacheLimit => Some(Number(512.0)),
            SettingName::ReportEpisodes => Some(Number(100.0)),
            _ => None,
        }
    }

    /// Whether a runnable experiment (a file naming an environment) must give this setting.
    /// `shepard_power` and the reduction's judging settings have defaults that depend on
    /// other settings or on the run (the dimensions, `max_steps`, the input's success rate),
    /// and `reduction_episodes`, `agents` and `merge_every` default to 1, 1 and 10 (`merge_steps`
    /// to none) without showing in tables (docs/friq-spec.md 9).
    pub fn is_required(self) -> bool {
        self.default_value().is_none()
            && !matches!(
                self,
                SettingName::ShepardPower
                    | SettingName::Agents
                    | SettingName::MergeEvery
                    | SettingName::MergeSteps
                    | SettingName::ReductionEpisodes
                    | SettingName::ReductionHorizon
                    | SettingName::ReductionSuccessRate
                    | SettingName::ReductionEpisodesMax
                    | SettingName::ReductionScreenEpisodes
                    | SettingName::ReductionPaths
                    | SettingName::ReductionPairsMax
                    | SettingName::ReductionConfirm
                    | SettingName::ReductionSwaps
                    | SettingName::ValidationEpisodes
                    | SettingName::ValidationHorizon
                    | SettingName::ValidationSuccessRate
                    | SettingName::ValidationLowerBound
                    | SettingName::ReductionRepair
                    | SettingName::ReductionMeanAbove
                    | SettingName::MinimalAntecedents
            )
    }

    /// The allowed values, in words, e.g. "a number in (0, 1]".
    pub fn expected(self) -> String {
        match self.range() {
            Range::Finite => "a finite number".into(),
            Range::OpenUnit => "a number in (0, 1]".into(),
            Range::ClosedUnit => "a number in [0, 1]".into(),
            Range::Positive => "a finite number above 0".into(),
            Range::Count => "a whole number from 1".into(),
            Range::Seed => "a whole number from 0 to 2^53".into(),
            Range::Agents => format!("a whole number from 1 to {MAX_AGENTS}"),
            Range::NonNegativeOrInf => "a number from 0 to `inf`".into(),
            Range::Words(words) => format!("one of {}", crate::error::list_words(words)),
            Range::CountOrNone => "a whole number from 1, or `none`".into(),
        }
    }

    /// Check a value against the setting's range. The message reads
    /// "`alpha` must be in (0, 1], got 1.5".
    pub fn check(self, value: &SettingValue) -> Result<(), String> {
        let fail = || {
            Err(format!(
                "`{self}` must be {}, got {value}",
                self.expected_phrase()
            ))
        };
        match (self.range(), value) {
            (Range::Words(words), SettingValue::Word(w)) if words.contains(&w.as_str()) => Ok(()),
            (Range::Words(_), _) => fail(),
            (Range::CountOrNone, SettingValue::Word(w)) if NONE_WORD.contains(&w.as_str()) => {
                Ok(())
            }
            (_, SettingValue::Word(_)) => fail(),
            (range, SettingValue::Number(v)) => {
                let v = *v;
                let ok = match range {
                    Range::Finite => v.is_finite(),
                    Range::OpenUnit => v > 0.0 && v <= 1.0,
                    Range::ClosedUnit => (0.0..=1.0).contains(&v),
                    Range::Positive => v.is_finite() && v > 0.0,
                    Range::Count | Range::CountOrNone => {
                        v.is_finite() && v >= 1.0 && v.fract() == 0.0
                    }
                    Range::Seed => (0.0..=9_007_199_254_740_992.0).contains(&v) && v.fract() == 0.0,
                    Range::Agents => (1.0..=MAX_AGENTS as f64).contains(&v) && v.fract() == 0.0,
                    Range::NonNegativeOrInf => v >= 0.0,
                    Range::Words(_) => false,
                };
                if ok { Ok(()) } else { fail() }
            }
        }
    }

    /// The words the setting takes, if it takes words.
    pub fn words(self) -> Option<&'static [&'static str]> {
        match self.range() {
            Range::Words(words) => Some(words),
            Range::CountOrNone => Some(NONE_WORD),
            _ => None,
        }
    }

    fn expected_phrase(self) -> String {
        match self.range() {
            Range::OpenUnit => "in (0, 1]".into(),
            Range::ClosedUnit => "in [0, 1]".into(),
            _ => self.expected(),
        }
    }
}

/// One `NAME = VALUE` line.
///
/// ```
/// let rb = friq::load("rulebases/cartpole.frb".as_ref())?;
/// for setting in &rb.settings.entries {
///     println!("{} = {}", setting.name, setting.value);
/// }
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Setting {
    /// The setting.
    pub name: SettingName,
    /// Its value.
    pub value: SettingValue,
    /// Comment lines directly above the line.
    pub comments: Vec<String>,
}

/// The settings a file gives, in canonical order; unset ones take their defaults.
///
/// ```
/// use friq::model::{SettingName, SettingValue};
///
/// let mut rb = friq::load("rulebases/cartpole.frb".as_ref())?;
/// assert_eq!(rb.settings.given(SettingName::CacheLimit), None);
/// assert_eq!(rb.settings.number(SettingName::CacheLimit), Some(512.0)); // the default
/// rb.settings.set(SettingName::MaxEpisodes, SettingValue::Number(5.0));
/// assert_eq!(rb.settings.number(SettingName::MaxEpisodes), Some(5.0));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Settings {
    /// The given settings, in canonical order.
    pub entries: Vec<Setting>,
    /// Comment lines directly above the `settings` block.
    pub comments: Vec<String>,
    /// Comment lines after the last setting, above the block's `}`.
    pub end_comments: Vec<String>,
}

impl Settings {
    /// The value given in the file, if any.
    pub fn given(&self, name: SettingName) -> Option<&SettingValue> {
        self.entries
            .iter()
            .find(|s| s.name == name)
            .map(|s| &s.value)
    }

    /// The value given, else the default.
    pub fn get(&self, name: SettingName) -> Option<SettingValue> {
        self.given(name).cloned().or_else(|| name.default_value())
    }

    /// The number given or defaulted, if the setting is numeric and has one.
    pub fn number(&self, name: SettingName) -> Option<f64> {
        match self.get(name)? {
            SettingValue::Number(v) => Some(v),
            SettingValue::Word(_) => None,
        }
    }

    /// The word given or defaulted, if the setting is a word and has one.
    pub fn word(&self, name: SettingName) -> Option<String> {
        match self.get(name)? {
            SettingValue::Word(w) => Some(w),
            SettingValue::Number(_) => None,
        }
    }

    /// The compatibility mode.
    pub fn compat(&self) -> Compat {
        match self.word(SettingName::CompatMode).as_deref() {
            Some("clean") => Compat::Clean,
            _ => Compat::Reference,
        }
    }

    /// Whether forward selection judges the held-out starts by the lower end of their 95%
    /// Wilson interval (`validation_lower_bound = on`) rather than their success rate.
    pub fn validation_lower_bound(&self) -> bool {
        self.word(SettingName::ValidationLowerBound).as_deref() == Some("on")
    }

    /// Whether forward selection repairs a solved rule-base that does not hold by swaps
    /// (`reduction_repair = on`) before it grows it.
    pub fn reduction_repair(&self) -> bool {
        self.word(SettingName::ReductionRepair).as_deref() == Some("on")
    }

    /// Whether reductions leave out the conditions that do not matter
    /// (`minimal_antecedents`): as set, else in `compat = clean` only, so that reference runs
    /// stay the reference's.
    pub fn minimal_antecedents(&self) -> bool {
        match self.word(SettingName::MinimalAntecedents).as_deref() {
            Some("on") => true,
            Some(_) => false,
            None => self.compat() == Compat::Clean,
        }
    }

    /// Set a value, replacing an earlier one and keeping canonical order.
    pub fn set(&mut self, name: SettingName, value: SettingValue) {
        match self.entries.iter_mut().find(|s| s.name == name) {
            Some(entry) => entry.value = value,
            None => {
                self.entries.push(Setting {
                    name,
                    value,
                    comments: Vec::new(),
                });
                self.entries.sort_by_key(|s| s.name);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_the_setting_and_range() {
        let err = SettingName::Alpha
            .check(&SettingValue::Number(1.5))
            .unwrap_err();
        assert_eq!(err, "`alpha` must be in (0, 1], got 1.5");
        let err = SettingName::CompatMode
            .check(&SettingValue::Word("strict".into()))
            .unwrap_err();
        assert_eq!(
            err,
            "`compat` must be one of `reference` or `clean`, got strict"
        );
        assert!(
            SettingName::ReductionTolerance
                .check(&SettingValue::Number(f64::INFINITY))
                .is_ok()
        );
        assert!(
            SettingName::StopTolerance
                .check(&SettingValue::Number(f64::INFINITY))
                .is_err()
        );
        assert!(
            SettingName::MaxSteps
                .check(&SettingValue::Number(2.5))
                .is_err()
        );
    }

    #[test]
    fn merge_steps_takes_a_count_or_none() {
        let check = |v: SettingValue| SettingName::MergeSteps.check(&v);
        assert_eq!(check(SettingValue::Number(4000.0)), Ok(()));
        assert_eq!(check(SettingValue::Word("none".into())), Ok(()));
        let expected = "`merge_steps` must be a whole number from 1, or `none`, got";
        assert_eq!(
            check(SettingValue::Word("off".into())),
            Err(format!("{expected} off"))
        );
        assert_eq!(
            check(SettingValue::Number(0.5)),
            Err(format!("{expected} 0.5"))
        );
        // `none` is the default, unset: a run merges by episodes.
        let mut s = Settings::default();
        s.set(SettingName::MergeSteps, SettingValue::Word("none".into()));
        assert_eq!(s.number(SettingName::MergeSteps), None);
    }

    #[test]
    fn judging_settings_are_optional_and_checked() {
        use SettingName::*;
        for name in [ReductionEpisodes, ReductionHorizon, ReductionSuccessRate] {
            assert!(!name.is_required(), "{name}");
            assert_eq!(
                name.default_value(),
                None,
                "{name}: defaults come from the run"
            );
        }
        let check = |name: SettingName, v: f64| name.check(&SettingValue::Number(v));
        assert!(check(ReductionEpisodes, 20.0).is_ok());
        assert_eq!(
            check(ReductionEpisodes, 0.0).unwrap_err(),
            "`reduction_episodes` must be a whole number from 1, got 0"
        );
        assert!(check(ReductionHorizon, 10.5).is_err());
        assert!(
            check(ReductionSuccessRate, 0.0).is_ok() && check(ReductionSuccessRate, 1.0).is_ok()
        );
        assert_eq!(
            check(ReductionSuccessRate, 1.5).unwrap_err(),
            "`reduction_success_rate` must be in [0, 1], got 1.5"
        );
    }

    #[test]
    fn set_keeps_canonical_order() {
        let mut s = Settings::default();
        s.set(SettingName::Seed, SettingValue::Number(3.0));
        s.set(SettingName::Alpha, SettingValue::Number(0.5));
        s.set(SettingName::Seed, SettingValue::Number(4.0));
        let names: Vec<_> = s.entries.iter().map(|e| e.name).collect();
        assert_eq!(names, [SettingName::Alpha, SettingName::Seed]);
        assert_eq!(s.number(SettingName::Seed), Some(4.0));
        assert_eq!(s.number(SettingName::Gamma), Some(1.0));
    }
}
