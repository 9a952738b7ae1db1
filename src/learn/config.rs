//! The checked learning configuration (docs/friq-spec.md 3.1, 4): every setting of a rule file,
//! plus `--set` overrides, validated once before learning starts.
//!
//! The range messages are those of [`SettingName::check`] ("`alpha` must be in (0, 1], got
//! 1.5"), so a bad value reads the same in a file, on the command line and here. On top of the
//! ranges this module checks what only makes sense together: the insertion bounds must be
//! ordered, and every dimension needs at least two terms (docs/friq-spec.md 3.3 builds the corner
//! rules from the smallest and the largest term).

use crate::error::{Diagnostics, Error, ErrorKind};
use crate::model::{Compat, RuleBase, SettingName, SettingValue, Settings};

/// The learning parameters of docs/friq-spec.md 3.1, checked: built only by
/// [`LearnConfig::from_settings`], read through its getters.
///
/// ```
/// let rb = friq::load("rulebases/cartpole.frb".as_ref())?;
/// let config = friq::LearnConfig::from_settings(&rb.settings)?;
/// assert_eq!(config.compat(), friq::model::Compat::Reference);
/// assert!(config.alpha() > 0.0 && config.alpha() <= 1.0);
/// # Ok::<(), friq::Diagnostics>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct LearnConfig {
    /// Learning rate α, in (0, 1].
    alpha: f64,
    /// Discount factor γ, in [0, 1].
    gamma: f64,
    /// Exploration probability ε, in [0, 1]; used only with [`Compat::Clean`] (the reference
    /// runs are greedy, docs/friq-spec.md 3.5).
    epsilon: f64,
    /// B+: a rule is inserted when ΔQ is above it (docs/friq-spec.md 3.6).
    insert_above: f64,
    /// B-: a rule is inserted when ΔQ is below it.
    insert_below: f64,
    /// T: construction stops only when no q moved by this much in an episode (3.9).
    stop_tolerance: f64,
    /// R_good: an episode succeeds when its reward is above it (3.9, 5).
    success_above: f64,
    /// Steps per episode at most (3.4).
    max_steps: usize,
    /// Construction episodes at most, honoured exactly (Q1 is not reproduced, see
    /// [`crate::learn`]).
    max_episodes: usize,
    /// Seed of the exploration random number generator.
    seed: u64,
    /// Reproduce the reference, or the documented fixed behaviour (docs/friq-spec.md 7).
    compat: Compat,
    /// W: with random starts, the stop test needs W good episodes in a row (spec 9).
    stop_window: usize,
    /// How long a process environment may take per reply.
    reply_timeout: std::time::Duration,
    /// Bytes the weight cache may hold (`cache_limit` MiB).
    cache_limit: usize,
    /// Learners side by side (docs/friq-spec.md 9); 1 is the single learner of 3.9.
    agents: usize,
    /// With several agents, the episodes each runs between two merges.
    merge_every: usize,
    /// With several agents, the steps each runs between two merges, if by steps.
    merge_steps: Option<usize>,
}

/// The episodes each agent runs between two merges unless `merge_every` says otherwise.
pub const DEFAULT_MERGE_EVERY: usize = 10;

/// One `--set` override that changed a setting, for the provenance of a trained file.
#[derive(Debug, Clone, PartialEq)]
pub struct AppliedOverride {
    /// The setting.
    pub name: SettingName,
    /// Its value before (given or default), if it had one.
    pub old: Option<SettingValue>,
    /// Its value now.
    pub new: SettingValue,
}

/// Apply overrides in order (a later one wins) and return those that changed a value.
pub fn apply_overrides(
    settings: &mut Settings,
    overrides: &[(SettingName, SettingValue)],
) -> Vec<AppliedOverride> {
    let before = settings.clone();
    for (name, value) in overrides {
        settings.set(*name, value.clone());
    }
    let mut changes: Vec<AppliedOverride> = Vec::new();
    for (name, _) in overrides {
        if changes.iter().any(|c| c.name == *name) {
            continue;
        }
        let old = before.get(*name);
        let new = settings.get(*name).expect("an override was just set");
        if old.as_ref() != Some(&new) {
            changes.push(AppliedOverride {
                name: *name,
                old,
                new,
            });
        }
    }
    changes.sort_by_key(|c| c.name);
    changes
}

impl LearnConfig {
    /// Learning rate α, in (0, 1].
    pub fn alpha(&self) -> f64 {
        self.alpha
    }

    /// Discount factor γ, in [0, 1].
    pub fn gamma(&self) -> f64 {
        self.gamma
    }

    /// Exploration probability ε, in [0, 1] (clean mode only).
    pub fn epsilon(&self) -> f64 {
        self.epsilon
    }

    /// B+: a rule is inserted when ΔQ is above it.
    pub fn insert_above(&self) -> f64 {
        self.insert_above
    }

    /// B-: a rule is inserted when ΔQ is below it.
    pub fn insert_below(&self) -> f64 {
        self.insert_below
    }

    /// T: the stop tolerance on |Δq|.
    pub fn stop_tolerance(&self) -> f64 {
        self.stop_tolerance
    }

    /// R_good: an episode succeeds when its reward is above it.
    pub fn success_above(&self) -> f64 {
        self.success_above
    }

    /// The same configuration with episodes of at most `max_steps` steps from the starts of
    /// run seed `seed` (the held-out starts of a reduction's validation).
    pub(crate) fn with_episodes(mut self, max_steps: usize, seed: u64) -> LearnConfig {
        self.max_steps = max_steps;
        self.seed = seed;
        self
    }

    /// Steps per episode at most.
    pub fn max_steps(&self) -> usize {
        self.max_steps
    }

    /// Construction episodes at most.
    pub fn max_episodes(&self) -> usize {
        self.max_episodes
    }

    /// Seed of the exploration random number generator.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Reference or clean behaviour.
    pub fn compat(&self) -> Compat {
        self.compat
    }

    /// How FIVE answers a point several rules hit exactly in this run: the first hitting rule
    /// in `compat = reference`, their mean in `compat = clean` (docs/friq-spec.md 2.9, Q9).
    /// The learner, its evaluator, its cache and reduction's judges all ask this.
    pub fn exact_hit(&self) -> crate::five::ExactHit {
        crate::inference::exact_hit_policy(self.compat)
    }

    /// W: the episodes in a row the stop test for random starts needs.
    pub fn stop_window(&self) -> usize {
        self.stop_window
    }

    /// How long a process environment may take to answer one request.
    pub fn reply_timeout(&self) -> std::time::Duration {
        self.reply_timeout
    }

    /// Bytes a weight cache may hold (the `cache_limit` setting, given in MiB; `usize::MAX`
    /// for `inf`). Never changes a result, only how much is recomputed.
    pub fn cache_limit(&self) -> usize {
        self.cache_limit
    }

    /// Learners that run side by side and merge their rule-bases (`agents`, default 1).
    pub fn agents(&self) -> usize {
        self.agents
    }

    /// With several agents, the episodes each runs between two merges (`merge_every`,
    /// default `DEFAULT_MERGE_EVERY`).
    pub fn merge_every(&self) -> usize {
        self.merge_every
    }

    /// With several agents, the environment steps each runs between two merges, when they
    /// merge by steps (`merge_steps`, default none: by `merge_every` episodes).
    pub fn merge_steps(&self) -> Option<usize> {
        self.merge_steps
    }

    /// Check every setting (given or defaulted) and build the configuration. All problems are
    /// reported at once.
    ///
    /// # Errors
    /// A missing required setting, a value out of its range, or
    /// `dq_insert_below >= dq_insert_above`.
    pub fn from_settings(settings: &Settings) -> Result<LearnConfig, Diagnostics> {
        let mut errors = Vec::new();
        for &name in SettingName::ALL {
            match settings.get(name) {
                Some(value) => {
                    if let Err(m) = name.check(&value) {
                        errors.push(Error::new(ErrorKind::InvalidValue, m));
                    }
                }
                None if name.is_required() => errors.push(
                    Error::new(ErrorKind::Missing, format!("missing setting `{name}`"))
                        .hint(format!("{name}: {}", name.description())),
                ),
                None => {}
            }
        }
        if !errors.is_empty() {
            return Err(Diagnostics(errors));
        }
        let num = |name| settings.number(name).expect("checked above");
        let config = LearnConfig {
            alpha: num(SettingName::Alpha),
            gamma: num(SettingName::Gamma),
            epsilon: num(SettingName::Epsilon),
            insert_above: num(SettingName::DqInsertAbove),
            insert_below: num(SettingName::DqInsertBelow),
            stop_tolerance: num(SettingName::StopTolerance),
            success_above: num(SettingName::SuccessAbove),
            // Whole numbers from 1 (and the seed up to 2^53), checked above: exact casts.
            max_steps: num(SettingName::MaxSteps) as usize,
            max_episodes: num(SettingName::MaxEpisodes) as usize,
            seed: num(SettingName::Seed) as u64,
            compat: settings.compat(),
            stop_window: num(SettingName::StopWindow) as usize,
            // Positive and finite, checked above; a year at most keeps the Duration in range.
            reply_timeout: std::time::Duration::from_secs_f64(
                num(SettingName::ReplyTimeout).min(3.2e7),
            ),
            // A number from 0 to inf, checked above; the cast saturates (inf: no bound).
            cache_limit: (num(SettingName::CacheLimit) * (1u64 << 20) as f64) as usize,
            // Whole numbers from 1 (agents at most MAX_AGENTS), checked above; defaults that
            // do not show in tables.
            agents: settings
                .number(SettingName::Agents)
                .map_or(1, |v| v as usize),
            merge_every: settings
                .number(SettingName::MergeEvery)
                .map_or(DEFAULT_MERGE_EVERY, |v| v as usize),
            merge_steps: settings.number(SettingName::MergeSteps).map(|v| v as usize),
        };
        if config.insert_below >= config.insert_above {
            return Err(Error::new(
                ErrorKind::InvalidValue,
                format!(
                    "`dq_insert_below` must be below `dq_insert_above`, got {} and {}",
                    crate::number::format(config.insert_below),
                    crate::number::format(config.insert_above)
                ),
            )
            .into());
        }
        Ok(config)
    }
}

/// Check that every dimension can be learned on: at least two terms (the grid of
/// docs/friq-spec.md 3.1 and the corners of 3.3).
///
/// # Errors
/// One error per dimension with fewer than two terms.
pub fn check_dimensions(rb: &RuleBase) -> Result<(), Diagnostics> {
    let errors: Vec<Error> = rb
        .dimensions()
        .filter(|d| d.terms.len() < 2)
        .map(|d| {
            Error::new(
                ErrorKind::InvalidValue,
                format!(
                    "dimension `{}` needs at least 2 terms to learn on, has {}",
                    d.name,
                    d.terms.len()
                ),
            )
        })
        .collect();
    if errors.is_empty() {
        Ok(())
    } else {
        Err(Diagnostics(errors))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use SettingValue::Number;

    fn settings(pairs: &[(SettingName, f64)]) -> Settings {
        let mut s = Settings::default();
        for &(name, v) in pairs {
            s.set(name, Number(v));
        }
        s
    }

    fn complete() -> Settings {
        use SettingName::*;
        settings(&[
            (Alpha, 0.3),
            (DqInsertAbove, 1.0),
            (DqInsertBelow, -200.0),
            (StopTolerance, 250.0),
            (SuccessAbove, 0.0),
        ])
    }

    fn messages(s: &Settings) -> Vec<String> {
        match LearnConfig::from_settings(s) {
            Ok(_) => vec![],
            Err(d) => d.errors().iter().map(|e| e.message().to_owned()).collect(),
        }
    }

    #[test]
    fn a_complete_file_gives_the_defaults_for_the_rest() {
        let c = LearnConfig::from_settings(&complete()).unwrap();
        assert_eq!(c.alpha(), 0.3);
        assert_eq!(c.gamma(), 1.0);
        assert_eq!(c.epsilon(), 0.0);
        assert_eq!((c.max_steps(), c.max_episodes(), c.seed()), (1000, 1000, 0));
        assert_eq!(c.compat(), Compat::Reference);
    }

    #[test]
    fn every_problem_is_reported_with_the_shared_messages() {
        let mut s = complete();
        s.set(SettingName::Alpha, Number(1.5));
        s.set(SettingName::MaxSteps, Number(2.5));
        s.entries.retain(|e| e.name != SettingName::StopTolerance);
        assert_eq!(
            messages(&s),
            [
                "`alpha` must be in (0, 1], got 1.5",
                "missing setting `stop_tolerance`",
                "`max_steps` must be a whole number from 1, got 2.5",
            ]
        );
    }

    #[test]
    fn insertion_bounds_must_be_ordered() {
        let mut s = complete();
        s.set(SettingName::DqInsertBelow, Number(1.0));
        assert_eq!(
            messages(&s),
            ["`dq_insert_below` must be below `dq_insert_above`, got 1 and 1"]
        );
    }

    #[test]
    fn overrides_report_only_real_changes() {
        let mut s = complete();
        let changes = apply_overrides(
            &mut s,
            &[
                (SettingName::Seed, Number(7.0)),
                (SettingName::Alpha, Number(0.3)),
                (SettingName::Seed, Number(8.0)),
            ],
        );
        assert_eq!(
            changes,
            [AppliedOverride {
                name: SettingName::Seed,
                old: Some(Number(0.0)),
                new: Number(8.0),
            }]
        );
        assert_eq!(s.number(SettingName::Seed), Some(8.0));
    }
}
