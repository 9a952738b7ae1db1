//! Reduce to a file: shrink a rule-base and write it with its provenance and its trial log as
//! a pair (docs/friq-spec.md 5).

use std::path::{Path, PathBuf};
use std::time::Duration;

use super::observer::{Observer, Trials};
use super::{Runner, output, provenance};
use crate::error::{Diagnostics, Error, ErrorKind};
use crate::language;
use crate::learn::{Backend, Problem};
use crate::logs::{self, ReductionLog};
use crate::model::{RuleBase, SettingName};
use crate::reduce::{self, EpisodeOracle, ReduceConfig, Report, Strategy};

/// What [`reduce_to_file`] wrote.
///
/// ```
/// use friq::{ReduceConfig, Strategy};
/// use friq::workflow::{self, Silent};
///
/// let dir = tempfile::tempdir()?;
/// let seed = friq::load("rulebases/pong.frb".as_ref())?;
/// let trained = workflow::train_to_file(&seed, &[], &dir.path().join("learned.frb"), &Silent)?;
/// let config = ReduceConfig::from_rulebase(&trained.learned)?;
/// let out = dir.path().join("reduced.frb");
/// let reduced = workflow::reduce_to_file(&trained.learned, Strategy::MinQ, &config, &out, &Silent)?;
/// for survivor in reduced.report.survivors() {
///     println!("rule {} stays: {} trials failed without it", survivor.id.0, survivor.rejected.len());
/// }
/// assert_eq!(reduced.report.survivors().len(), reduced.rulebase.rules.len());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct Reduced {
    /// The reduced rule-base, as written.
    pub rulebase: RuleBase,
    /// Every trial and the survivors; `report.stopped()` when the observer stopped it.
    pub report: Report,
    /// The trial log's path (`OUT.reduce.csv`).
    pub log_path: PathBuf,
}

/// What a reduction that kept its input says ([`Event::KeptInput`](crate::workflow::reduction::Event::KeptInput)):
/// the command line's line and Python's warning.
pub const KEPT_INPUT: &str =
    "no rule-base it built did as well as the input: the result is the input, unchanged";

impl Reduced {
    /// Why the result is not a finished reduction that holds, if it is not: nothing built
    /// did as well as the input (the result is the input), or the result does not hold on
    /// the held-out starts ([`Report::validation`]). `friq reduce` and `extract` exit 1 on
    /// the second; Python warns on both.
    ///
    /// ```
    /// # use friq::{ReduceConfig, Strategy};
    /// # use friq::workflow::{self, Silent};
    /// # let dir = tempfile::tempdir()?;
    /// let rb = friq::load("rulebases/cartpole.frb".as_ref())?;
    /// let config = ReduceConfig::from_rulebase(&rb)?;
    /// let out = dir.path().join("reduced.frb");
    /// let reduced = workflow::reduce_to_file(&rb, Strategy::MinQ, &config, &out, &Silent)?;
    /// assert_eq!(reduced.shortfall(), None);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn shortfall(&self) -> Option<String> {
        if self.report.kept_input() {
            return Some(KEPT_INPUT.into());
        }
        let v = self.report.validation.as_ref().filter(|v| !v.held)?;
        Some(super::validation::verdict(v))
    }
}

/// Reduce `rb` with `strategy`, running greedy episodes of its environment, then write the
/// result to `out` and its trial log to `OUT.reduce.csv` ([`logs::reduction_log_path`]).
///
/// `out`'s folder is created and checked before the reduction starts. When `observer` asks to
/// stop, the reduction ends after the current trials and what was accepted is written.
///
/// ```
/// use friq::{ReduceConfig, Strategy};
/// use friq::workflow::{self, Silent};
///
/// let dir = tempfile::tempdir()?;
/// let seed = friq::load("rulebases/pong.frb".as_ref())?;
/// let trained = workflow::train_to_file(&seed, &[], &dir.path().join("learned.frb"), &Silent)?;
/// let config = ReduceConfig::from_rulebase(&trained.learned)?;
/// let strategy: Strategy = "half-group-removal".parse()?;
/// let out = dir.path().join("reduced.frb");
/// let reduced = workflow::reduce_to_file(&trained.learned, strategy, &config, &out, &Silent)?;
/// assert!(reduced.rulebase.rules.len() <= trained.learned.rules.len());
/// assert!(reduced.log_path.ends_with("reduced.reduce.csv"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
/// An output that cannot be written, a rule-base without rules or environment, an episode
/// error, or a result that does not read back.
pub fn reduce_to_file(
    rb: &RuleBase,
    strategy: Strategy,
    config: &ReduceConfig,
    out: &Path,
    observer: &dyn Observer,
) -> Result<Reduced, Diagnostics> {
    Runner::new()
        .observer(observer)
        .reduce_to_file(rb, strategy, config, out)
}

/// [`reduce_to_file`] for a [`Runner`] (which may name sessions of its own, candidates judged
/// in parallel opening one session each, or a judge elsewhere).
pub(super) fn reduce_in(
    rb: &RuleBase,
    strategy: Strategy,
    config: &ReduceConfig,
    out: &Path,
    runner: &Runner<'_>,
) -> Result<Reduced, Diagnostics> {
    output::prepare_pair(out, &logs::reduction_log_path(out))?;
    let report = run(rb, strategy, config, runner)?;
    write(rb, report, config, out)
}

/// The reduction itself, its progress shown by the runner's observer, then minimal
/// antecedents when the file asks for them.
fn run(
    rb: &RuleBase,
    strategy: Strategy,
    config: &ReduceConfig,
    runner: &Runner<'_>,
) -> Result<Report, Diagnostics> {
    let observer = runner.watcher();
    let problem = Problem::builder(rb).sessions(runner.session_factory());
    let oracle: Box<dyn reduce::Oracle> = match runner.remote_judge() {
        None => Box::new(EpisodeOracle::build(&problem, Backend::Cached)?),
        Some(judge) => {
            let template = reduce::judged(rb).into_owned();
            let judging = problem.with_rulebase(&template).build()?;
            let episodes = reduction_starts(rb).episodes;
            Box::new(reduce::RemoteOracle::new(
                judge, judging, template, episodes,
            ))
        }
    };
    observer.reduction_started();
    let report = reduce::run(
        &rb.rules,
        strategy,
        config,
        &*oracle,
        Some(&Trials(observer)),
    );
    observer.finished();
    let mut report = report?;
    if rb.settings.minimal_antecedents() && !report.stopped() {
        reduce::minimise_report(&problem, &mut report, &judged_starts(rb))?;
    }
    Ok(report)
}

/// [`reduce_to_file`] up to the writing: the reduced rule-base, checked to read back, and its
/// files (the log, then the rule file) as one set to write, with others if the caller adds
/// them (`reduce --remove-unused`, the report of `extract`).
///
/// # Errors
/// As [`reduce_to_file`], but nothing is written.
pub fn reduce_unwritten(
    rb: &RuleBase,
    strategy: Strategy,
    config: &ReduceConfig,
    out: &Path,
    observer: &dyn Observer,
) -> Result<(Reduced, crate::output::Outputs), Diagnostics> {
    output::prepare_pair(out, &logs::reduction_log_path(out))?;
    let report = run(rb, strategy, config, &Runner::new().observer(observer))?;
    let (reduced, text, log) = written_form(rb, report, config, out);
    check_reads_back(out, &text, reduced.report.strategy)?;
    let mut set = crate::output::Outputs::new();
    set.add(&reduced.log_path, log);
    set.add(out, text);
    Ok((reduced, set))
}

/// The episodes whose decisions minimal antecedents keep ([`reduce::minimise_report`]): the
/// reduction's judging starts (`reduction_episodes` of at most `reduction_horizon` steps) and
/// the report's (`report_episodes` of at most `max_steps`), both from the file's seed. Their
/// figures are then the same before and after.
pub(super) fn judged_starts(rb: &RuleBase) -> Vec<reduce::Starts> {
    let report = reduce::Starts {
        episodes: count(rb, SettingName::ReportEpisodes, 100),
        horizon: count(rb, SettingName::MaxSteps, 1000),
        ..reduction_starts(rb)
    };
    vec![reduction_starts(rb), report]
}

/// The reduction's judging starts: `reduction_episodes` (default 1) from the file's seed, of
/// at most `reduction_horizon` steps (default `max_steps`).
fn reduction_starts(rb: &RuleBase) -> reduce::Starts {
    let max_steps = count(rb, SettingName::MaxSteps, 1000);
    reduce::Starts {
        seed: rb.settings.number(SettingName::Seed).unwrap_or(0.0) as u64,
        episodes: count(rb, SettingName::ReductionEpisodes, 1),
        horizon: count(rb, SettingName::ReductionHorizon, max_steps),
    }
}

/// A whole-number setting of `rb`, or `default` (checked settings: exact as casts).
fn count(rb: &RuleBase, name: SettingName, default: usize) -> usize {
    rb.settings.number(name).map_or(default, |v| v as usize)
}

/// The line that says what minimal antecedents did: "minimal antecedents: 4 conditions left
/// out, the same greedy actions on 153 visited states; not used by the controller: `x`,
/// `x_dot`". `names` are the state dimensions' names.
///
/// ```
/// let text = friq::workflow::generalised_text(4, 153, &[0], &["x", "x_dot"]);
/// assert_eq!(
///     text,
///     "minimal antecedents: 4 conditions left out, the same greedy actions on 153 visited \
///      states; not used by the controller: `x`"
/// );
/// ```
pub fn generalised_text(
    dropped: usize,
    visited: usize,
    unused: &[usize],
    names: &[&str],
) -> String {
    let conditions = if dropped == 1 {
        "condition"
    } else {
        "conditions"
    };
    let mut text = format!(
        "minimal antecedents: {dropped} {conditions} left out, the same greedy actions on {visited} visited states"
    );
    if !unused.is_empty() {
        let list: Vec<String> = unused
            .iter()
            .map(|&k| format!("`{}`", names.get(k).copied().unwrap_or("?")))
            .collect();
        text.push_str(&format!(
            "; not used by the controller: {}",
            list.join(", ")
        ));
    }
    text
}

/// Every strategy on `rb` in parallel, with the wall time of each; with `dir`, each result
/// is written there as `NN-NAME.frb` with its log ([`reduce_to_file`]'s files).
///
/// ```
/// let dir = tempfile::tempdir()?;
/// let seed = friq::load("rulebases/pong.frb".as_ref())?;
/// let trained = friq::workflow::train_to_file(&seed, &[], &dir.path().join("learned.frb"), &friq::workflow::Silent)?;
/// let config = friq::ReduceConfig::from_rulebase(&trained.learned)?;
/// let rows = friq::workflow::reduce_all(&trained.learned, &config, None)?;
/// assert_eq!(rows.len(), friq::Strategy::ALL.len());
/// for (strategy, result, time) in rows {
///     if let Ok(reduced) = result {
///         println!("{strategy}: {} rules in {time:?}", reduced.rulebase.rules.len());
///     }
/// }
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
/// The environment cannot be loaded, or `dir` cannot be written; a strategy that fails has
/// its error in its row.
#[allow(clippy::type_complexity)]
pub fn reduce_all(
    rb: &RuleBase,
    config: &ReduceConfig,
    dir: Option<&Path>,
) -> Result<Vec<(Strategy, Result<Reduced, Diagnostics>, Duration)>, Diagnostics> {
    let out = |d: &Path, s: Strategy| d.join(format!("{:02}-{}.frb", s.number(), s.name()));
    if let Some(d) = dir {
        output::prepare_folder(d)?;
        let files: Vec<_> = (Strategy::ALL.iter())
            .map(|&s| out(d, s))
            .flat_map(|f| [logs::reduction_log_path(&f), f])
            .collect();
        crate::output::refuse_inputs(&files)?;
    }
    let oracle = EpisodeOracle::new(rb)?;
    Ok(reduce::run_all(&rb.rules, config, &oracle)
        .into_iter()
        .map(|(s, report, time)| {
            let result = report.map_err(Diagnostics::from).and_then(|r| match dir {
                Some(d) => write(rb, r, config, &out(d, s)),
                None => Ok(unwritten(rb, r, config)),
            });
            (s, result, time)
        })
        .collect())
}

/// The result of a run, not written.
fn unwritten(rb: &RuleBase, report: Report, config: &ReduceConfig) -> Reduced {
    let log = ReductionLog::from_report(&report);
    Reduced {
        rulebase: provenance::reduced_rulebase(rb, &report, config, &log),
        report,
        log_path: PathBuf::new(),
    }
}

/// Write the result of a run to `out` and its log beside it.
fn write(
    rb: &RuleBase,
    report: Report,
    config: &ReduceConfig,
    out: &Path,
) -> Result<Reduced, Diagnostics> {
    let (reduced, text, log) = written_form(rb, report, config, out);
    // Same input, same bytes: the file holds no time. It must read back, too (checked while
    // the pair is staged and synced; renamed only once it passed).
    let check = || check_reads_back(out, &text, reduced.report.strategy);
    output::write_pair_checked(out, &text, &reduced.log_path, &log, check)?;
    Ok(reduced)
}

/// The result of a run as written to `out`: the reduced rule-base, its text and its log's.
fn written_form(
    rb: &RuleBase,
    report: Report,
    config: &ReduceConfig,
    out: &Path,
) -> (Reduced, String, String) {
    let log = ReductionLog::from_report(&report);
    let mut rulebase = provenance::reduced_rulebase(rb, &report, config, &log);
    output::relocate(&mut rulebase, out);
    let text = language::print(&rulebase);
    let reduced = Reduced {
        rulebase,
        report,
        log_path: logs::reduction_log_path(out),
    };
    (reduced, text, log.to_csv())
}

/// That the text written to `out` reads back as a rule file.
fn check_reads_back(out: &Path, text: &str, strategy: Strategy) -> Result<(), Error> {
    crate::check::parse_str(&out.display().to_string(), text)
        .map(drop)
        .map_err(|d| unwritable(&d, strategy))
}

/// A reduced rule-base that does not read back as a rule file: a bug, reported with the
/// first error.
fn unwritable(d: &Diagnostics, strategy: Strategy) -> Error {
    let first = d.errors().first().map_or(String::new(), |e| e.to_string());
    Error::new(
        ErrorKind::InvalidValue,
        format!("the rule-base reduced by `{strategy}` does not read back as a rule file"),
    )
    .note(None, format!("first: {first}"))
    .hint("please report this with the input file")
}
