//! Train to a file: learn from a seed, write the rule-base with its provenance and its
//! episode log as a pair (docs/friq-spec.md 3.9).

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::Runner;
use super::observer::Observer;
use super::{output, provenance};
use crate::env::SessionFactory;
use crate::error::{Diagnostics, Error, ErrorKind};
use crate::evaluation::{EvaluateOptions, Evaluation};
use crate::language;
use crate::learn::{self, Backend, Construction, Problem, TrainSummary};
use crate::logs::{self, EpisodeRecord, TrainingLog};
use crate::model::{RuleBase, SettingName, SettingValue};

/// What [`train_to_file`] wrote.
///
/// ```
/// use friq::model::{SettingName, SettingValue};
///
/// let dir = tempfile::tempdir()?;
/// let seed = friq::load("rulebases/cartpole.frb".as_ref())?;
/// let out = dir.path().join("learned.frb");
/// let trained = friq::workflow::train_to_file(&seed, &[], &out, &friq::workflow::Silent)?;
/// assert!(trained.solved()); // the reference run: 58 episodes, then a successful greedy run
/// assert_eq!(trained.log.episodes.len(), trained.summary.episodes);
/// assert_eq!(friq::load(&out)?, trained.learned);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct Trained {
    /// The learned rule-base, as written.
    pub learned: RuleBase,
    /// How construction went; `summary.interrupted` when the observer stopped it.
    pub summary: TrainSummary,
    /// The episode log, as written.
    pub log: TrainingLog,
    /// The episode log's path (`OUT.log.csv`).
    pub log_path: PathBuf,
    /// The greedy run of the learned rule-base after training: one episode from the run's
    /// first start, without learning (`friq run`'s first episode); none when interrupted.
    pub greedy: Option<Evaluation>,
}

impl Trained {
    /// Whether the run is a finished success: the stop test held and the greedy run
    /// succeeded. `friq train` exits 1 otherwise (130 when interrupted).
    pub fn solved(&self) -> bool {
        self.summary.stop_met && self.greedy.as_ref().is_some_and(|g| g.successes == 1)
    }

    /// Why a finished run is no success, naming the settings involved ("the stop test never
    /// held in 300 episodes (`max_episodes` = 300)"); `None` when it is [`solved`](Self::solved)
    /// or was interrupted.
    pub fn shortfall(&self) -> Option<String> {
        if self.solved() || self.summary.interrupted {
            return None;
        }
        let (summary, config) = (&self.summary, &self.learned.settings);
        let mut why = Vec::new();
        if !summary.stop_met {
            let max = config.number(SettingName::MaxEpisodes).unwrap_or(0.0);
            let s = if summary.episodes == 1 { "" } else { "s" };
            why.push(format!(
                "the stop test never held in {} episode{s} (`max_episodes` = {max})",
                summary.episodes
            ));
        }
        if let Some(g) = self.greedy.as_ref().filter(|g| g.successes == 0) {
            let above = config.number(SettingName::SuccessAbove).unwrap_or(0.0);
            why.push(format!(
                "the greedy run fails ({} steps, reward {}; success needs a reward above `success_above` = {above})",
                g.steps.mean,
                crate::number::display_number(g.reward.mean)
            ));
        }
        Some(why.join(" and "))
    }
}

/// A training that failed, with what was learned before the failure when learning had begun
/// (an environment that failed in episode 40 leaves 39 episodes' rules).
///
/// ```
/// use friq::workflow::{Silent, train_to_file};
///
/// let dir = tempfile::tempdir()?;
/// let seed = friq::load("rulebases/cartpole.frb".as_ref())?;
/// let seed = friq::parse_str(
///     "no-env.frb",
///     &friq::print(&seed).replace("environment cartpole\n", ""),
/// )?;
/// let e = train_to_file(&seed, &[], &dir.path().join("learned.frb"), &Silent).unwrap_err();
/// assert!(e.learned.is_none()); // refused before learning: nothing written
/// assert!(!e.diagnostics.errors().is_empty());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct TrainError {
    /// What went wrong, located where it can be.
    pub diagnostics: Diagnostics,
    /// What was learned until the failure (its greedy run never ran): written to the output
    /// by [`train_to_file`] (the error's note names it), kept in memory by [`Runner::train`]. `None`
    /// when the run failed before learning (a seed, setting or output refused).
    pub learned: Option<Box<Trained>>,
}

impl From<Diagnostics> for TrainError {
    fn from(diagnostics: Diagnostics) -> TrainError {
        TrainError {
            diagnostics,
            learned: None,
        }
    }
}

impl From<Error> for TrainError {
    fn from(e: Error) -> TrainError {
        Diagnostics::from(e).into()
    }
}

impl From<TrainError> for Diagnostics {
    fn from(e: TrainError) -> Diagnostics {
        e.diagnostics
    }
}

impl std::fmt::Display for TrainError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.diagnostics.fmt(f)
    }
}

impl std::error::Error for TrainError {}

/// Learn from `seed` with the settings `overrides` applied in order, then write the learned
/// rule-base to `out` and its episode log to `OUT.log.csv` ([`logs::training_log_path`]).
///
/// `out`'s folder is created and checked before training starts. The same seed and settings
/// always give the same bytes in `out` (the log alone holds times). When `observer` asks to
/// stop, training ends after the current episode and what was learned is still written.
///
/// After writing, the learned rule-base runs one greedy episode ([`Trained::greedy`]), unless
/// the observer stopped training.
///
/// ```
/// use friq::model::{SettingName, SettingValue};
/// use friq::workflow::{self, Silent};
///
/// let dir = tempfile::tempdir()?;
/// let seed = friq::load("rulebases/mountaincar.frb".as_ref())?;
/// let few = [(SettingName::MaxEpisodes, SettingValue::Number(3.0))];
/// let out = dir.path().join("learned.frb");
/// let trained = workflow::train_to_file(&seed, &few, &out, &Silent)?;
/// assert_eq!(trained.summary.episodes, 3);
/// assert!(trained.log_path.ends_with("learned.log.csv"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
/// An output that cannot be written, a seed the learner refuses (settings, dimensions, a
/// missing environment), a result that does not read back, or an environment that failed
/// during training or the greedy run: then what was learned until then is written first, the
/// error says so, and [`TrainError::learned`] holds it. When the environment fails before the
/// first episode finishes, nothing was learned and nothing is written: the files of an earlier
/// run stay as they were.
pub fn train_to_file(
    seed: &RuleBase,
    overrides: &[(SettingName, SettingValue)],
    out: &Path,
    observer: &dyn Observer,
) -> Result<Trained, TrainError> {
    Runner::new()
        .observer(observer)
        .train_to_file(seed, overrides, out)
}

/// [`train_to_file`] for a [`Runner`] (which may name sessions of its own); without `out`,
/// in memory: the same learned rule-base (its provenance records the log it would have
/// written) and log, and [`Trained::log_path`] is empty.
pub(super) fn train_in(
    seed: &RuleBase,
    overrides: &[(SettingName, SettingValue)],
    sessions: Option<SessionFactory>,
    out: Option<&Path>,
    observer: &dyn Observer,
) -> Result<Trained, TrainError> {
    if let Some(out) = out {
        output::prepare_pair(out, &logs::training_log_path(out))?;
    }
    let mut rb = seed.clone();
    let changes = learn::apply_overrides(&mut rb.settings, overrides);
    let problem = Problem::builder(&rb).sessions(sessions.clone());
    let mut learner = Construction::build(&problem, Backend::Cached)?;
    observer.training_started(learner.problem().config().max_episodes());
    let mut log = TrainingLog::default();
    let started = Instant::now();
    let result = learner.train(|r| {
        log.episodes.push(EpisodeRecord {
            episode: r.episode as u64,
            steps: r.outcome.steps as u64,
            reward: r.outcome.reward,
            rules: r.rules as u64,
            max_dq: r.max_dq,
            seconds: started.elapsed().as_secs_f64(),
        });
        observer.episode(r);
        if observer.stop_requested() {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    });
    observer.finished();
    let (summary, failure) = match result {
        Ok(summary) => (summary, None),
        Err(stopped) => (stopped.summary, Some(stopped.error)),
    };
    if let Some(error) = failure.as_ref().filter(|_| summary.episodes == 0) {
        // No episode finished: nothing learned replaces an earlier run's files.
        let note = match out {
            Some(out) => kept(out, &logs::training_log_path(out)),
            None => "no episode finished, so nothing was learned".to_owned(),
        };
        return Err(error.clone().note(None, note).into());
    }
    let mut learned = learner.rulebase(&rb);
    let config = learner.problem().config();
    provenance::annotate_training(&mut learned, seed, &changes, &summary, config, &log);
    let log_path = match out {
        Some(out) => write(&mut learned, &log, out)?,
        None => PathBuf::new(),
    };
    let mut trained = Trained {
        learned,
        summary,
        log,
        log_path,
        greedy: None,
    };
    let (episodes, log_path) = (trained.summary.episodes, trained.log_path.clone());
    let written = |what: &str| {
        out.map(|out| {
            format!(
                "what was learned in the {episodes} episodes {what} was written to {} (log {})",
                out.display(),
                log_path.display()
            )
        })
    };
    if let Some(error) = failure {
        let error = match written("before") {
            Some(note) => error.note(None, note),
            None => error,
        };
        return Err(TrainError {
            diagnostics: error.into(),
            learned: Some(Box::new(trained)),
        });
    }
    if !trained.summary.interrupted {
        let one = EvaluateOptions::new(1)?;
        let run = crate::evaluation::evaluate_learned(&trained.learned, learner, sessions, &one);
        match run {
            Ok(greedy) => trained.greedy = Some(greedy),
            Err(d) => {
                let note = written("of training");
                let diagnostics = Diagnostics(
                    d.0.into_iter()
                        .map(|e| match &note {
                            Some(n) => e.note(None, n.clone()),
                            None => e,
                        })
                        .collect(),
                );
                return Err(TrainError {
                    diagnostics,
                    learned: Some(Box::new(trained)),
                });
            }
        }
    }
    Ok(trained)
}

/// Write `learned` (relocated for `out`) and its episode log as a pair; returns the log's
/// path.
fn write(learned: &mut RuleBase, log: &TrainingLog, out: &Path) -> Result<PathBuf, Diagnostics> {
    output::relocate(learned, out);
    let text = language::print(learned);
    let log_path = logs::training_log_path(out);
    // What we write must read back: `check` accepts it and `train` can continue from it. The
    // pair is staged and synced while that is checked, and renamed only once it passed.
    let check = || crate::check::parse_str(&out.display().to_string(), &text).map(drop);
    output::write_pair_checked(out, &text, &log_path, &log.to_csv(), check)?;
    Ok(log_path)
}

/// What a run that learned nothing says about its outputs: left as they were, or not written.
fn kept(out: &Path, log: &Path) -> String {
    let existing: Vec<String> = [out, log]
        .iter()
        .filter(|p| p.exists())
        .map(|p| format!("`{}`", p.display()))
        .collect();
    match existing.len() {
        0 => "no episode finished, so nothing was learned and nothing was written".to_owned(),
        n => format!(
            "no episode finished, so nothing was learned: {} {} left as {} were",
            existing.join(" and "),
            if n == 1 { "is" } else { "are" },
            if n == 1 { "it" } else { "they" }
        ),
    }
}

/// `overrides` followed by the whole-number settings of command-line flags such as
/// `--max-episodes` and `--seed` (which win), each checked: a value the setting's range
/// refuses, or one above 2^53 that a rule file's number could not hold exactly, is an error.
///
/// ```
/// use friq::model::{SettingName, SettingValue};
///
/// let set = vec![(SettingName::Alpha, SettingValue::Number(0.5))];
/// let all = friq::workflow::overrides_with(set, &[(SettingName::Seed, Some(7)), (SettingName::MaxEpisodes, None)])?;
/// assert_eq!(all.len(), 2);
/// assert_eq!(all[1], (SettingName::Seed, SettingValue::Number(7.0)));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
/// A flag value out of its setting's range.
pub fn overrides_with(
    mut overrides: Vec<(SettingName, SettingValue)>,
    flags: &[(SettingName, Option<u64>)],
) -> Result<Vec<(SettingName, SettingValue)>, Error> {
    /// 2^53: every whole number up to it is an exact f64.
    const EXACT: u64 = 1 << 53;
    for &(name, value) in flags {
        let Some(v) = value else { continue };
        if v > EXACT {
            return Err(Error::new(
                ErrorKind::InvalidValue,
                format!("`{name}` must be at most 2^53 ({EXACT}), got {v}"),
            )
            .hint("a rule file's numbers hold whole numbers exactly only up to 2^53"));
        }
        let value = SettingValue::Number(v as f64);
        name.check(&value)
            .map_err(|m| Error::new(ErrorKind::InvalidValue, m))?;
        overrides.push((name, value));
    }
    Ok(overrides)
}

/// The warning to give before training `seed` with `overrides` when a setting it sets would
/// do nothing: `merge_every` or `merge_steps` with one agent (`agents` = 1, the default).
/// The command line prints it, Python warns it.
///
/// ```
/// use friq::model::{SettingName, SettingValue};
///
/// let seed = friq::load(std::path::Path::new("rulebases/cartpole-robust.frb"))?;
/// let steps = vec![(SettingName::MergeSteps, SettingValue::Number(4000.0))];
/// let warning = friq::workflow::idle_settings(&seed, &steps).expect("one agent");
/// assert!(warning.starts_with("`merge_steps` = 4000 does nothing with one agent"));
/// let mut team = steps.clone();
/// team.push((SettingName::Agents, SettingValue::Number(2.0)));
/// assert_eq!(friq::workflow::idle_settings(&seed, &team), None);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn idle_settings(seed: &RuleBase, overrides: &[(SettingName, SettingValue)]) -> Option<String> {
    let mut settings = seed.settings.clone();
    learn::apply_overrides(&mut settings, overrides);
    if settings.number(SettingName::Agents).unwrap_or(1.0) > 1.0 {
        return None;
    }
    let given: Vec<String> = [SettingName::MergeEvery, SettingName::MergeSteps]
        .into_iter()
        .filter_map(|name| {
            Some(format!(
                "`{name}` = {}",
                crate::number::format(settings.number(name)?)
            ))
        })
        .collect();
    let (does, them) = match given.len() {
        0 => return None,
        1 => ("does", "it"),
        _ => ("do", "them"),
    };
    Some(format!(
        "{} {does} nothing with one agent (`agents` = 1): set `agents` above 1 to merge parallel agents, or leave {them} out",
        given.join(" and ")
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flags_above_2_to_the_53_are_refused_not_rounded() {
        let seed = |v| overrides_with(Vec::new(), &[(SettingName::Seed, Some(v))]);
        let ok = seed(1 << 53).unwrap();
        assert_eq!(
            ok,
            [(SettingName::Seed, SettingValue::Number(9007199254740992.0))]
        );
        let err = seed(9007199254740993).unwrap_err();
        assert_eq!(
            err.to_string(),
            "`seed` must be at most 2^53 (9007199254740992), got 9007199254740993"
        );
        let none = overrides_with(Vec::new(), &[(SettingName::MaxEpisodes, None)]).unwrap();
        assert!(none.is_empty());
    }
}
