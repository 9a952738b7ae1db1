//! How a step of the pipeline runs: who watches it and where its episodes take place.

use std::path::Path;
use std::sync::Arc;

use super::observer::{Observer, Silent};
use super::reduce::{Reduced, reduce_in};
use super::train::{TrainError, Trained, train_in};
use crate::env::SessionFactory;
use crate::error::Diagnostics;
use crate::evaluation::{EvaluateOptions, Evaluation, evaluate_in};
use crate::learn::Problem;
use crate::model::{RuleBase, SettingName, SettingValue};
use crate::number::display_number;
use crate::reduce::{ReduceConfig, RemoteJudge, Strategy};

/// Runs the steps of the pipeline with an [`Observer`] and, instead of the rule file's
/// `environment` line, maybe sessions of an environment friq does not know by name (a Python
/// object with Gymnasium's interface, a simulator of the caller's). Built with
/// [`Runner::new`] and its setters; [`train_to_file`](super::train_to_file),
/// [`reduce_to_file`](super::reduce_to_file) and [`evaluate`](super::evaluate) are its
/// shorthands for the file's own environment.
///
/// ```
/// use friq::workflow::{EvaluateOptions, Runner, Silent};
///
/// let rb = friq::load("rulebases/mountaincar.frb".as_ref())?;
/// let runner = Runner::new().observer(&Silent);
/// let evaluation = runner.evaluate(&rb, &EvaluateOptions::new(1)?)?;
/// assert_eq!(evaluation.episodes, 1);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone)]
pub struct Runner<'a> {
    observer: &'a dyn Observer,
    sessions: Option<SessionFactory>,
    judge: Option<Arc<dyn RemoteJudge>>,
}

impl Default for Runner<'static> {
    fn default() -> Self {
        Runner::new()
    }
}

impl Runner<'static> {
    /// A runner that shows nothing, never stops and runs in the rule file's environment.
    pub fn new() -> Runner<'static> {
        Runner {
            observer: &Silent,
            sessions: None,
            judge: None,
        }
    }
}

impl<'a> Runner<'a> {
    /// Who watches the run.
    pub(super) fn watcher(&self) -> &'a dyn Observer {
        self.observer
    }

    /// The sessions to run in, if not the file's environment.
    pub(super) fn session_factory(&self) -> Option<SessionFactory> {
        self.sessions.clone()
    }

    /// Who judges a reduction's candidates, if not this process.
    pub(super) fn remote_judge(&self) -> Option<Arc<dyn RemoteJudge>> {
        self.judge.clone()
    }

    /// Report progress to `observer` and stop when it asks to (evaluation has no progress).
    pub fn observer<'b>(self, observer: &'b dyn Observer) -> Runner<'b> {
        Runner {
            observer,
            sessions: self.sessions,
            judge: self.judge,
        }
    }

    /// Run episodes in the sessions `sessions` opens, one per thread that runs episodes; the
    /// rule file's `environment` line, if any, is not used. `None` keeps the file's.
    ///
    /// ```
    /// use std::sync::Arc;
    /// use friq::env::{EnvError, Session, SessionFactory, StepOutcome};
    /// use friq::workflow::{EvaluateOptions, Runner};
    ///
    /// /// The corridor of examples/envs/corridor.py in Rust: walk right to the goal at 0.85.
    /// #[derive(Debug, Default)]
    /// struct Corridor {
    ///     x: f64,
    /// }
    ///
    /// impl Session for Corridor {
    ///     fn observation_dims(&self) -> usize {
    ///         1
    ///     }
    ///     fn reset(&mut self, _seed: Option<u64>, obs: &mut [f64]) -> Result<(), EnvError> {
    ///         self.x = 0.0;
    ///         obs[0] = self.x;
    ///         Ok(())
    ///     }
    ///     fn step(&mut self, action: f64, obs: &mut [f64]) -> Result<StepOutcome, EnvError> {
    ///         self.x = (self.x + 0.1 * action).max(-1.0);
    ///         obs[0] = self.x;
    ///         let terminated = self.x >= 0.85;
    ///         let reward = if terminated { 100.0 } else { -1.0 };
    ///         Ok(StepOutcome { reward, terminated, truncated: false })
    ///     }
    /// }
    ///
    /// // The example's rule file, without its `environment` line: the sessions are ours.
    /// let text = std::fs::read_to_string("examples/envs/corridor.frb")?
    ///     .replace("environment process \"python3 corridor.py\"", "");
    /// let rb = friq::parse_str("corridor.frb", &text)?;
    /// let sessions: SessionFactory = Arc::new(|| Ok(Box::new(Corridor::default()) as Box<dyn Session>));
    /// let runner = Runner::new().sessions(sessions);
    /// let evaluation = runner.evaluate(&rb, &EvaluateOptions::new(2)?)?;
    /// assert_eq!(evaluation.episodes, 2);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn sessions(mut self, sessions: impl Into<Option<SessionFactory>>) -> Runner<'a> {
        self.sessions = sessions.into();
        self
    }

    /// Judge a reduction's candidates by `judge` (e.g. on an executor's workers) instead of
    /// in this process. It runs the episodes the reduction would run here, so the result is
    /// the same; forward selection still judges its candidate sets by policy table here and
    /// sends the rest (see [`RemoteJudge`]).
    pub fn judge(mut self, judge: Arc<dyn RemoteJudge>) -> Runner<'a> {
        self.judge = Some(judge);
        self
    }

    /// Learn from `seed` with the settings `overrides` applied in order, then write the
    /// learned rule-base to `out` and its episode log beside it ([`super::train_to_file`]).
    ///
    /// # Errors
    /// As [`super::train_to_file`].
    pub fn train_to_file(
        &self,
        seed: &RuleBase,
        overrides: &[(SettingName, SettingValue)],
        out: &Path,
    ) -> Result<Trained, TrainError> {
        train_in(
            seed,
            overrides,
            self.sessions.clone(),
            Some(out),
            self.observer,
        )
    }

    /// [`train_to_file`](Runner::train_to_file) without files: the same learned rule-base
    /// (its provenance records the log it would have written) and log, kept in memory;
    /// [`Trained::log_path`] is empty.
    ///
    /// # Errors
    /// As [`super::train_to_file`]; an environment's failure names no file, and
    /// [`TrainError::learned`] holds what was learned before it.
    pub fn train(
        &self,
        seed: &RuleBase,
        overrides: &[(SettingName, SettingValue)],
    ) -> Result<Trained, TrainError> {
        train_in(seed, overrides, self.sessions.clone(), None, self.observer)
    }

    /// Reduce `rb` with `strategy`, then write the result to `out` and its trial log beside
    /// it ([`super::reduce_to_file`]).
    ///
    /// # Errors
    /// As [`super::reduce_to_file`].
    pub fn reduce_to_file(
        &self,
        rb: &RuleBase,
        strategy: Strategy,
        config: &ReduceConfig,
        out: &Path,
    ) -> Result<Reduced, Diagnostics> {
        reduce_in(rb, strategy, config, out, self)
    }

    /// Run greedy episodes of `rb` from seeded starts ([`super::evaluate`]).
    ///
    /// # Errors
    /// As [`super::evaluate`].
    pub fn evaluate(
        &self,
        rb: &RuleBase,
        options: &EvaluateOptions,
    ) -> Result<Evaluation, Diagnostics> {
        evaluate_in(rb, self.sessions.clone(), options, None)
    }

    /// The warning to give before reducing `rb` (`name` names it, e.g. its file) when its
    /// greedy run (`friq run`'s first episode, in the runner's environment) already fails:
    /// whatever a strategy keeps is then judged against a rule-base that does not solve the
    /// task. None when the run succeeds, or when `rb` cannot run (the reduction says why).
    ///
    /// ```
    /// use friq::workflow::Runner;
    ///
    /// let seed = friq::load("rulebases/cartpole.frb".as_ref())?; // nothing learned yet
    /// let warning = Runner::new().already_fails(&seed, "cartpole.frb").expect("it fails");
    /// assert!(warning.starts_with("`cartpole.frb` already fails: its greedy run ends after"));
    /// let table = friq::load("tests/fixtures/valid/table2.frb".as_ref())?; // it succeeds
    /// assert_eq!(Runner::new().already_fails(&table, "table2.frb"), None);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn already_fails(&self, rb: &RuleBase, name: &str) -> Option<String> {
        let run = self.evaluate(rb, &EvaluateOptions::new(1).ok()?).ok()?;
        if run.successes > 0 {
            return None;
        }
        let above = rb.settings.number(SettingName::SuccessAbove).unwrap_or(0.0);
        Some(format!(
            "`{name}` already fails: its greedy run ends after {} steps with reward {}, not above `success_above` = {above}; the reduction starts from a rule-base that does not solve the task",
            run.steps.mean,
            display_number(run.reward.mean)
        ))
    }

    /// Judge `rb` as a sweep judges a run's result ([`super::judge`]), in the runner's
    /// environment: `report_episodes` greedy episodes from the starts of `seed`, or one where
    /// every episode of the file's environment starts in the same state (sessions of the
    /// runner's own are never taken to have a fixed start).
    ///
    /// ```
    /// use friq::workflow::Runner;
    ///
    /// let random = friq::load("rulebases/cartpole-robust.frb".as_ref())?; // report_episodes 100
    /// assert_eq!(Runner::new().judge_result(&random, 7)?.episodes, 100);
    /// let fixed = friq::load("rulebases/cartpole.frb".as_ref())?;
    /// let judged = Runner::new().judge_result(&fixed, 7)?;
    /// assert_eq!((judged.episodes, judged.seed), (1, 7)); // one start says it all
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    ///
    /// # Errors
    /// As [`super::evaluate`].
    pub fn judge_result(&self, rb: &RuleBase, seed: u64) -> Result<Evaluation, Diagnostics> {
        let fixed = self.sessions.is_none() && Problem::new(rb)?.fixed_start();
        let episodes = match rb.settings.number(SettingName::ReportEpisodes) {
            Some(n) if !fixed => n as usize,
            _ => 1,
        };
        self.evaluate(rb, &EvaluateOptions::new(episodes)?.seed(seed).worst(0))
    }
}
