//! What a sweep runs: every combination of training seeds and setting values, checked.

use std::ops::RangeInclusive;

use crate::error::{Error, ErrorKind};
use crate::model::{SettingName, SettingValue};

/// The most runs one sweep may hold.
pub const MAX_RUNS: usize = 10_000;

/// The seed of the starts every run of a sweep is judged on, unless the plan says otherwise:
/// episode i of the judging starts from `reset(episode_seed(JUDGE_SEED, i))`, the same starts
/// for every run, which the training seeds of a sweep over `1..N` do not use.
pub const JUDGE_SEED: u64 = 1_000_000;

/// A sweep, checked: built by [`SweepPlan::new`], read through its getters.
///
/// ```
/// use friq::model::{SettingName, SettingValue};
/// use friq::workflow::SweepPlan;
/// let alphas = vec![SettingValue::Number(0.3), SettingValue::Number(0.5)];
/// let plan = SweepPlan::new(1..=3, vec![(SettingName::Alpha, alphas)], false)?;
/// let names: Vec<String> = plan.runs().into_iter().map(|r| r.name).collect();
/// assert_eq!(names[..2], ["seed-1-alpha-0.3", "seed-2-alpha-0.3"]);
/// assert_eq!(names.len(), 6);
/// # Ok::<(), friq::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct SweepPlan {
    seeds: RangeInclusive<u64>,
    axes: Vec<(SettingName, Vec<SettingValue>)>,
    extract: bool,
    judge_seed: u64,
}

/// One run of a sweep: its folder's name, its seed and the settings it applies.
///
/// ```
/// use friq::model::{SettingName, SettingValue};
/// use friq::workflow::SweepPlan;
///
/// let plan = SweepPlan::new(
///     7..=7,
///     vec![(SettingName::Gamma, vec![SettingValue::Number(0.9)])],
///     false,
/// )?;
/// let run = &plan.runs()[0];
/// assert_eq!((run.name.as_str(), run.seed), ("seed-7", 7)); // one value: not in the name
/// assert_eq!(
///     run.settings,
///     [(SettingName::Gamma, SettingValue::Number(0.9))]
/// );
/// # Ok::<(), friq::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRun {
    /// The folder's name: `seed-S`, then `-NAME-VALUE` for every setting the sweep varies.
    pub name: String,
    /// The training seed (the `seed` setting).
    pub seed: u64,
    /// The value of every setting of the sweep for this run, in the sweep's order (the
    /// varied ones and those given one value).
    pub settings: Vec<(SettingName, SettingValue)>,
}

impl SweepRun {
    /// The settings to apply to the seed rule-base, in order: the sweep's, then `seed`
    /// (as `friq train --set NAME=V ... --seed S` applies them).
    pub fn overrides(&self) -> Vec<(SettingName, SettingValue)> {
        let mut all = self.settings.clone();
        all.push((SettingName::Seed, SettingValue::Number(self.seed as f64)));
        all
    }
}

impl SweepPlan {
    /// Every seed of `seeds` with every combination of the values of `settings` (a setting
    /// with one value applies it to every run); with `extract`, each run is a whole
    /// `friq extract`, else a `friq train`. Runs are judged on the starts of [`JUDGE_SEED`].
    ///
    /// # Errors
    /// No seeds, a seed above 2^53, a value out of its setting's range, `seed` among the
    /// settings, a setting given twice or with a value twice, or more than [`MAX_RUNS`] runs.
    pub fn new(
        seeds: RangeInclusive<u64>,
        settings: Vec<(SettingName, Vec<SettingValue>)>,
        extract: bool,
    ) -> Result<SweepPlan, Error> {
        let invalid = |m: String| Error::new(ErrorKind::InvalidValue, m);
        if seeds.is_empty() {
            return Err(invalid(format!(
                "the seeds {}..{} are none: the first must not be above the last",
                seeds.start(),
                seeds.end()
            )));
        }
        if *seeds.end() > 1 << 53 {
            return Err(invalid(format!(
                "the seeds must be at most 2^53, got {}",
                seeds.end()
            )));
        }
        for (i, (name, values)) in settings.iter().enumerate() {
            check_axis(*name, values, &settings[..i])?;
        }
        let runs = settings
            .iter()
            .try_fold(seeds.end() - seeds.start() + 1, |n, (_, v)| {
                n.checked_mul(v.len() as u64)
            });
        if runs.is_none_or(|n| n > MAX_RUNS as u64) {
            return Err(invalid(format!(
                "a sweep runs at most {MAX_RUNS} combinations of seeds and values"
            ))
            .hint("split it into several sweeps into other folders"));
        }
        Ok(SweepPlan {
            seeds,
            axes: settings,
            extract,
            judge_seed: JUDGE_SEED,
        })
    }

    /// The plan with its runs judged on the starts of `seed` instead of [`JUDGE_SEED`].
    ///
    /// # Errors
    /// A seed above 2^53.
    pub fn judged_from(mut self, seed: u64) -> Result<SweepPlan, Error> {
        SettingName::Seed
            .check(&SettingValue::Number(seed as f64))
            .map_err(|m| Error::new(ErrorKind::InvalidValue, m))?;
        self.judge_seed = seed;
        Ok(self)
    }

    /// Whether each run is a whole `extract` (train, reduce, report), else a `train`.
    pub fn extract(&self) -> bool {
        self.extract
    }

    /// The seed of the judging starts.
    pub fn judge_seed(&self) -> u64 {
        self.judge_seed
    }

    /// The settings the sweep gives, with their values.
    pub fn settings(&self) -> &[(SettingName, Vec<SettingValue>)] {
        &self.axes
    }

    /// Every run, the combinations of values in order (the first setting's varying
    /// slowest), every seed for each.
    pub fn runs(&self) -> Vec<SweepRun> {
        let mut combinations: Vec<Vec<(SettingName, SettingValue)>> = vec![Vec::new()];
        for (name, values) in &self.axes {
            combinations = combinations
                .into_iter()
                .flat_map(|c| {
                    values.iter().map(move |v| {
                        let mut c = c.clone();
                        c.push((*name, v.clone()));
                        c
                    })
                })
                .collect();
        }
        combinations
            .into_iter()
            .flat_map(|settings| {
                self.seeds.clone().map(move |seed| SweepRun {
                    name: self.run_name(seed, &settings),
                    seed,
                    settings: settings.clone(),
                })
            })
            .collect()
    }

    /// `seed-S` and `-NAME-VALUE` for every setting with more than one value.
    fn run_name(&self, seed: u64, settings: &[(SettingName, SettingValue)]) -> String {
        let mut name = format!("seed-{seed}");
        for ((setting, value), (_, values)) in settings.iter().zip(&self.axes) {
            if values.len() > 1 {
                name.push_str(&format!("-{setting}-{}", file_safe(&value.to_string())));
            }
        }
        name
    }
}

/// A setting's values checked: in range, not `seed`, not given twice.
fn check_axis(
    name: SettingName,
    values: &[SettingValue],
    before: &[(SettingName, Vec<SettingValue>)],
) -> Result<(), Error> {
    let invalid = |m: String| Error::new(ErrorKind::InvalidValue, m);
    if name == SettingName::Seed {
        return Err(invalid("a sweep sets `seed` from its seeds".into())
            .hint("give the training seeds as `--seeds A..B`"));
    }
    if before.iter().any(|(n, _)| *n == name) {
        return Err(invalid(format!("`{name}` is given twice"))
            .hint(format!("give all its values at once: `--set {name}=V1,V2`")));
    }
    if values.is_empty() {
        return Err(invalid(format!("`{name}` has no values")));
    }
    for (i, v) in values.iter().enumerate() {
        name.check(v).map_err(invalid)?;
        if values[..i]
            .iter()
            .any(|w| file_safe(&w.to_string()) == file_safe(&v.to_string()))
        {
            return Err(invalid(format!("`{name}` has the value {v} twice")));
        }
    }
    Ok(())
}

/// A value as a folder name's part: letters, digits, `.`, `+` and `-` as they are, any other
/// character `_` (setting values are numbers and words, so this changes nothing in practice).
fn file_safe(text: &str) -> String {
    text.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || ".+-".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use SettingValue::{Number, Word};

    #[test]
    fn runs_cover_every_combination_named_by_what_varies() {
        let plan = SweepPlan::new(
            2..=3,
            vec![
                (SettingName::CompatMode, vec![Word("clean".into())]),
                (SettingName::Agents, vec![Number(1.0), Number(4.0)]),
            ],
            true,
        )
        .unwrap();
        let runs = plan.runs();
        let names: Vec<&str> = runs.iter().map(|r| r.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "seed-2-agents-1",
                "seed-3-agents-1",
                "seed-2-agents-4",
                "seed-3-agents-4"
            ]
        );
        assert_eq!(
            runs[3].overrides(),
            [
                (SettingName::CompatMode, Word("clean".into())),
                (SettingName::Agents, Number(4.0)),
                (SettingName::Seed, Number(3.0)),
            ]
        );
    }

    #[test]
    #[allow(clippy::reversed_empty_ranges)] // an empty range is the case under test
    fn bad_plans_are_refused_with_the_fix() {
        let one = |name, values| SweepPlan::new(1..=2, vec![(name, values)], false);
        let message = |r: Result<SweepPlan, Error>| r.unwrap_err().to_string();
        assert_eq!(
            message(SweepPlan::new(5..=4, vec![], false)),
            "the seeds 5..4 are none: the first must not be above the last"
        );
        assert_eq!(
            message(one(SettingName::Seed, vec![Number(1.0)])),
            "a sweep sets `seed` from its seeds"
        );
        assert_eq!(
            message(one(SettingName::Alpha, vec![Number(0.5), Number(2.0)])),
            "`alpha` must be in (0, 1], got 2"
        );
        assert_eq!(
            message(one(SettingName::Alpha, vec![Number(0.5), Number(0.5)])),
            "`alpha` has the value 0.5 twice"
        );
        let twice = SweepPlan::new(
            1..=1,
            vec![
                (SettingName::Alpha, vec![Number(0.5)]),
                (SettingName::Alpha, vec![Number(0.3)]),
            ],
            false,
        );
        assert_eq!(message(twice), "`alpha` is given twice");
        let many = SweepPlan::new(
            1..=10_000,
            vec![(SettingName::Agents, vec![Number(1.0), Number(2.0)])],
            false,
        );
        assert!(message(many).contains("at most 10000 combinations"));
        assert!(message(SweepPlan::new(1..=(1 << 54), vec![], false)).contains("2^53"));
    }
}
