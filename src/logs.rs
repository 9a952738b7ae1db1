//! Training and reduction logs: the CSV files that record a learning run, read strictly.
//!
//! A **training log** has the header `episode,steps,reward,rules,max_dq,seconds` and one line per
//! construction episode (docs/friq-spec.md 3.9): the episode number (from 1, increasing), the steps
//! it ran, its total reward, the rule count after it, the largest |Δq| of the episode and the
//! wall-clock seconds since the run started.
//!
//! A **reduction log** has the header `trial,rules_removed,accepted,steps,reward,rules` and one
//! line per reduction trial (docs/friq-spec.md 5): the trial number (from 1, increasing), how many
//! rules the trial's candidate has fewer than the rule-base before the trial (negative when it
//! adds rules, 0 for the baseline trial), whether it was accepted (`true`/`false` or `1`/`0`),
//! the steps and reward of its test episode, and the rules of the current rule-base after the
//! trial (so the log alone tells where the reduction started). A trial that ran no episode (an
//! empty candidate fails without one) has [`NO_EPISODE`] as its steps and reward.
//!
//! A reduction that judges every candidate on N > 1 starts (`reduction_episodes`,
//! docs/friq-spec.md 9) writes [`REDUCTION_STARTS_HEADER`] instead: `steps` and `reward` are
//! then the means over the N episodes (steps rounded to the nearest whole step), followed by
//! `successes` and `episodes` (N); a trial without episodes has [`NO_EPISODE`] in all four.
//!
//! This module is the one owner of both formats: the writers ([`TrainingLog::to_csv`],
//! [`ReductionLog::to_csv`]) and the readers use the same header constants, and every log
//! written reads back (tested). The readers accept exactly that: the header as given, one
//! comma-separated field per column, no blank lines except at the end. Every error points at
//! its line and field (`log.csv:3:9: ...`, with the line quoted under `{:#}`).
//!
//! A log belongs to the rule file written with it: [`TrainingLog::fingerprint`] and
//! [`ReductionLog::fingerprint`] digest what a log records deterministically (not the seconds),
//! and the rule file's provenance records that digest (see [`crate::workflow`]).

use std::path::Path;
use std::sync::Arc;

use crate::error::{Error, ErrorKind};
use crate::source::{Location, Source};

/// The header of a training log.
pub const TRAINING_HEADER: &str = "episode,steps,reward,rules,max_dq,seconds";
/// The header of a reduction log.
pub const REDUCTION_HEADER: &str = "trial,rules_removed,accepted,steps,reward,rules";
/// The header of a reduction log whose candidates were judged on many starts.
pub const REDUCTION_STARTS_HEADER: &str =
    "trial,rules_removed,accepted,steps,reward,rules,successes,episodes";
/// The `steps` and `reward` of a reduction trial that ran no episode.
pub const NO_EPISODE: &str = "none";

/// One construction episode.
///
/// ```
/// use friq::logs::{TRAINING_HEADER, TrainingLog};
///
/// let text = format!("{TRAINING_HEADER}\n1,12,-4,33,250.5,0.01\n2,1000,0,34,0,0.4\n");
/// let log = TrainingLog::parse(&friq::Source::new("train.log.csv", text))?;
/// let last = log.episodes.last().unwrap();
/// assert_eq!((last.episode, last.steps, last.rules), (2, 1000, 34));
/// assert_eq!(last.max_dq, 0.0);
/// # Ok::<(), friq::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct EpisodeRecord {
    /// The episode number, from 1.
    pub episode: u64,
    /// Steps the episode ran.
    pub steps: u64,
    /// Total reward of the episode.
    pub reward: f64,
    /// Rules in the rule-base after the episode.
    pub rules: u64,
    /// Largest |Δq| of any rule over the episode.
    pub max_dq: f64,
    /// Seconds since the run started.
    pub seconds: f64,
}

/// One reduction trial.
///
/// ```
/// use friq::logs::{REDUCTION_HEADER, ReductionLog};
///
/// let text = format!(
///     "{REDUCTION_HEADER}\n1,0,true,1000,0,5\n2,1,false,20,-1,5\n3,1,true,1000,0,4\n"
/// );
/// let log = ReductionLog::parse(&friq::Source::new("r.reduce.csv", text))?;
/// let rejected = &log.trials[1];
/// assert!(!rejected.accepted);
/// assert_eq!(
///     (rejected.rules_removed, rejected.steps, rejected.rules),
///     (1, Some(20), 5)
/// );
/// assert_eq!(rejected.episodes, None); // judged on one start
/// # Ok::<(), friq::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct TrialRecord {
    /// The trial number, from 1.
    pub trial: u64,
    /// Rules the candidate has fewer than the rule-base before the trial.
    pub rules_removed: i64,
    /// Whether the candidate was accepted.
    pub accepted: bool,
    /// Steps of the test episode; `None` when the trial ran no episode.
    pub steps: Option<u64>,
    /// Reward of the test episode; `None` when the trial ran no episode.
    pub reward: Option<f64>,
    /// Rules in the current rule-base after the trial.
    pub rules: u64,
    /// With many starts, how many of the trial's episodes succeeded; `None` with one
    /// episode, or when the trial ran none.
    pub successes: Option<u64>,
    /// With many starts, the trial's episodes N; `None` as for `successes`.
    pub episodes: Option<u64>,
}

/// The training log written next to a learned rule-base: `OUT.log.csv` for `OUT.frb`.
///
/// ```
/// use std::path::Path;
///
/// let log = friq::logs::training_log_path(Path::new("out/cartpole.frb"));
/// assert_eq!(log, Path::new("out/cartpole.log.csv"));
/// ```
pub fn training_log_path(rulebase: &Path) -> std::path::PathBuf {
    rulebase.with_extension("log.csv")
}

/// The reduction log written next to a reduced rule-base: `OUT.reduce.csv` for `OUT.frb`.
///
/// ```
/// use std::path::Path;
///
/// let log = friq::logs::reduction_log_path(Path::new("out/cartpole.frb"));
/// assert_eq!(log, Path::new("out/cartpole.reduce.csv"));
/// ```
pub fn reduction_log_path(rulebase: &Path) -> std::path::PathBuf {
    rulebase.with_extension("reduce.csv")
}

/// A training log: the construction episodes in order.
///
/// ```
/// use friq::logs::TrainingLog;
///
/// let text = "episode,steps,reward,rules,max_dq,seconds\n1,12,-4,33,250.5,0.010000\n";
/// let log = TrainingLog::parse(&friq::Source::new("train.log.csv", text))?;
/// assert_eq!(log.episodes.len(), 1);
/// assert_eq!(log.to_csv(), text); // every log written reads back
/// let broken = TrainingLog::parse(&friq::Source::new("bad.csv", "episode,steps\n"));
/// assert!(broken.unwrap_err().to_string().starts_with("bad.csv:1:"));
/// # Ok::<(), friq::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TrainingLog {
    /// The episodes, numbered from 1.
    pub episodes: Vec<EpisodeRecord>,
}

/// A reduction log: the trials in order.
///
/// ```
/// use friq::logs::ReductionLog;
///
/// let text = "trial,rules_removed,accepted,steps,reward,rules\n\
///     1,0,true,1000,0,5\n2,1,true,1000,0,4\n";
/// let log = ReductionLog::parse(&friq::Source::new("r.reduce.csv", text))?;
/// assert_eq!(log.trials.len(), 2);
/// assert!(!log.judged_on_starts());
/// assert_eq!(log.to_csv(), text);
/// # Ok::<(), friq::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ReductionLog {
    /// The trials, numbered from 1; trial 1 is the baseline.
    pub trials: Vec<TrialRecord>,
}

impl TrainingLog {
    /// The log as CSV text, header [`TRAINING_HEADER`].
    pub fn to_csv(&self) -> String {
        let mut out = format!("{TRAINING_HEADER}\n");
        for e in &self.episodes {
            out.push_str(&format!("{},{:.6}\n", e.deterministic_fields(), e.seconds));
        }
        out
    }

    /// A digest of everything but the seconds: the same run gives the same fingerprint.
    pub fn fingerprint(&self) -> u64 {
        fingerprint(
            self.episodes
                .iter()
                .map(EpisodeRecord::deterministic_fields),
        )
    }

    /// Read a training log file.
    pub fn read(path: &Path) -> Result<TrainingLog, Error> {
        TrainingLog::parse(&read_source(path)?)
    }

    /// Parse a training log; `source.name` names it in errors.
    pub fn parse(source: &Arc<Source>) -> Result<TrainingLog, Error> {
        let episodes = rows(source, TRAINING_HEADER, "episode")?
            .iter()
            .map(|row| {
                Ok(EpisodeRecord {
                    episode: row.count(0)?,
                    steps: row.count(1)?,
                    reward: row.number(2)?,
                    rules: row.count(3)?,
                    max_dq: row.number(4)?,
                    seconds: row.number(5)?,
                })
            })
            .collect::<Result<_, Error>>()?;
        Ok(TrainingLog { episodes })
    }
}

impl EpisodeRecord {
    /// `episode,steps,reward,rules,max_dq` as written.
    fn deterministic_fields(&self) -> String {
        format!(
            "{},{},{},{},{}",
            self.episode,
            self.steps,
            crate::number::format(self.reward),
            self.rules,
            crate::number::format(self.max_dq)
        )
    }
}

impl TrialRecord {
    /// The line as written, with the many-starts columns when `starts`.
    fn line(&self, starts: bool) -> String {
        let field = |v: Option<String>| v.unwrap_or_else(|| NO_EPISODE.to_string());
        let line = format!(
            "{},{},{},{},{},{}",
            self.trial,
            self.rules_removed,
            self.accepted,
            field(self.steps.map(|s| s.to_string())),
            field(self.reward.map(crate::number::format)),
            self.rules
        );
        if !starts {
            return line;
        }
        format!(
            "{line},{},{}",
            field(self.successes.map(|s| s.to_string())),
            field(self.episodes.map(|n| n.to_string()))
        )
    }
}

impl ReductionLog {
    /// The log as CSV text, header [`REDUCTION_HEADER`], or [`REDUCTION_STARTS_HEADER`]
    /// when its trials were judged on many starts.
    pub fn to_csv(&self) -> String {
        let starts = self.judged_on_starts();
        let header = if starts {
            REDUCTION_STARTS_HEADER
        } else {
            REDUCTION_HEADER
        };
        let mut out = format!("{header}\n");
        for t in &self.trials {
            out.push_str(&t.line(starts));
            out.push('\n');
        }
        out
    }

    /// Whether the trials were judged on many starts (they record success counts).
    pub fn judged_on_starts(&self) -> bool {
        self.trials.iter().any(|t| t.episodes.is_some())
    }

    /// A digest of every line.
    pub fn fingerprint(&self) -> u64 {
        let starts = self.judged_on_starts();
        fingerprint(self.trials.iter().map(|t| t.line(starts)))
    }

    /// The rules the reduction started from: those of the baseline trial.
    pub fn initial_rules(&self) -> u64 {
        self.trials.first().map_or(0, |t| t.rules)
    }

    /// How many candidates were accepted and how many rejected. Trial 1 runs the unchanged
    /// input (docs/friq-spec.md 5): it is no candidate and is counted in neither, so the two
    /// add up to one less than the trials. Every place that shows the counts uses this.
    pub fn verdict_counts(&self) -> (usize, usize) {
        let candidates = self.trials.iter().filter(|t| t.trial != 1);
        let accepted = candidates.clone().filter(|t| t.accepted).count();
        (accepted, candidates.count() - accepted)
    }

    /// Read a reduction log file.
    pub fn read(path: &Path) -> Result<ReductionLog, Error> {
        ReductionLog::parse(&read_source(path)?)
    }

    /// Parse a reduction log; `source.name` names it in errors.
    pub fn parse(source: &Arc<Source>) -> Result<ReductionLog, Error> {
        let starts = lines(&source.text)
            .next()
            .is_some_and(|(first, _)| first == REDUCTION_STARTS_HEADER);
        let header = if starts {
            REDUCTION_STARTS_HEADER
        } else {
            REDUCTION_HEADER
        };
        let trials = rows(source, header, "trial")?
            .iter()
            .map(|row| {
                let (steps, reward) = match (row.text(3), row.text(4)) {
                    (NO_EPISODE, NO_EPISODE) => (None, None),
                    _ => (Some(row.count(3)?), Some(row.number(4)?)),
                };
                let (successes, episodes) = match starts.then(|| (row.text(6), row.text(7))) {
                    None | Some((NO_EPISODE, NO_EPISODE)) => (None, None),
                    Some(_) => (Some(row.count(6)?), Some(row.count(7)?)),
                };
                Ok(TrialRecord {
                    trial: row.count(0)?,
                    rules_removed: row.integer(1)?,
                    accepted: row.flag(2)?,
                    steps,
                    reward,
                    rules: row.count(5)?,
                    successes,
                    episodes,
                })
            })
            .collect::<Result<_, Error>>()?;
        Ok(ReductionLog { trials })
    }

    /// The rule count after each trial.
    pub fn rules_left(&self) -> Vec<u64> {
        self.trials.iter().map(|t| t.rules).collect()
    }
}

/// 64-bit FNV-1a over the lines: small, stable across platforms and versions.
fn fingerprint(lines: impl Iterator<Item = String>) -> u64 {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for line in lines {
        for byte in line.bytes().chain([b'\n']) {
            hash ^= u64::from(byte);
            hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    hash
}

fn read_source(path: &Path) -> Result<Arc<Source>, Error> {
    let text = crate::input::read_text(path, crate::input::Kind::Table)?;
    Ok(Source::new(path.display().to_string(), text))
}

/// One data line: its fields with their byte spans in the source.
struct Row<'a> {
    source: &'a Arc<Source>,
    header: &'static str,
    fields: Vec<(&'a str, std::ops::Range<usize>)>,
}

impl Row<'_> {
    fn error(&self, i: usize, what: &str) -> Error {
        let (text, span) = &self.fields[i];
        let column = self.header.split(',').nth(i).unwrap_or("?");
        Error::new(
            ErrorKind::InvalidValue,
            format!("`{column}` must be {what}, got `{text}`"),
        )
        .at(Location {
            source: self.source.clone(),
            span: span.clone(),
        })
    }

    /// The field as written.
    fn text(&self, i: usize) -> &str {
        self.fields[i].0
    }

    /// A whole number from 0.
    fn count(&self, i: usize) -> Result<u64, Error> {
        self.fields[i]
            .0
            .parse()
            .map_err(|_| self.error(i, "a whole number from 0"))
    }

    /// A whole number.
    fn integer(&self, i: usize) -> Result<i64, Error> {
        self.fields[i]
            .0
            .parse()
            .map_err(|_| self.error(i, "a whole number"))
    }

    /// A finite number.
    fn number(&self, i: usize) -> Result<f64, Error> {
        crate::number::parse(self.fields[i].0)
            .filter(|v| v.is_finite())
            .ok_or_else(|| self.error(i, "a finite number"))
    }

    /// `true`/`false` or `1`/`0`.
    fn flag(&self, i: usize) -> Result<bool, Error> {
        match self.fields[i].0 {
            "true" | "1" => Ok(true),
            "false" | "0" => Ok(false),
            _ => Err(self.error(i, "`true`, `false`, `1` or `0`")),
        }
    }
}

/// The data lines of a CSV with the given header, with the first column (`key`) strictly
/// increasing from 1 or more.
fn rows<'a>(
    source: &'a Arc<Source>,
    header: &'static str,
    key: &str,
) -> Result<Vec<Row<'a>>, Error> {
    let located = |span: std::ops::Range<usize>| Location {
        source: source.clone(),
        span,
    };
    let mut lines = lines(&source.text);
    let Some((first, first_span)) = lines.next() else {
        return Err(Error::new(
            ErrorKind::Missing,
            format!("empty file, expected the header `{header}`"),
        )
        .at(located(0..0)));
    };
    if first != header {
        return Err(
            Error::new(ErrorKind::Syntax, format!("expected the header `{header}`"))
                .at(located(first_span)),
        );
    }
    let width = header.split(',').count();
    let mut rows: Vec<Row<'a>> = Vec::new();
    let mut blank: Option<std::ops::Range<usize>> = None;
    let mut previous_key = 0;
    for (line, span) in lines {
        if line.is_empty() {
            blank.get_or_insert(span);
            continue;
        }
        if let Some(b) = blank.take() {
            return Err(Error::new(ErrorKind::Syntax, "blank line inside the log").at(located(b)));
        }
        let row = Row {
            source,
            header,
            fields: fields(line, span.start),
        };
        if row.fields.len() != width {
            return Err(Error::new(
                ErrorKind::Syntax,
                format!(
                    "expected {width} fields ({header}), found {}",
                    row.fields.len()
                ),
            )
            .at(located(span)));
        }
        let k = row.count(0)?;
        if k <= previous_key {
            return Err(row.error(0, &format!("above the previous {key} ({previous_key})")));
        }
        previous_key = k;
        rows.push(row);
    }
    if rows.is_empty() {
        return Err(Error::new(
            ErrorKind::Missing,
            format!("no {key} lines after the header"),
        )
        .at(located(source.text.len()..source.text.len())));
    }
    Ok(rows)
}

/// Lines without their `\n` or `\r\n`, with their byte spans.
fn lines(text: &str) -> impl Iterator<Item = (&str, std::ops::Range<usize>)> {
    let mut start = 0;
    text.split_inclusive('\n').map(move |raw| {
        let line = raw.trim_end_matches('\n').trim_end_matches('\r');
        let span = start..start + line.len();
        start += raw.len();
        (line, span)
    })
}

/// The comma-separated fields of a line starting at byte `offset`, with their spans.
fn fields(line: &str, offset: usize) -> Vec<(&str, std::ops::Range<usize>)> {
    let mut start = offset;
    line.split(',')
        .map(|f| {
            let span = start..start + f.len();
            start += f.len() + 1;
            (f, span)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn training(text: &str) -> Result<TrainingLog, Error> {
        TrainingLog::parse(&Source::new("t.csv", text))
    }

    #[test]
    fn reads_a_training_log() {
        let log = training(&format!(
            "{TRAINING_HEADER}\n1,32,-14310.823782,33,200.5,0.01\r\n2,51,-13496.6,42,3,0.02\n\n"
        ))
        .unwrap();
        assert_eq!(log.episodes.len(), 2);
        assert_eq!(log.episodes[1].steps, 51);
        assert_eq!(log.episodes[0].reward, -14310.823782);
    }

    #[test]
    fn errors_point_at_the_field() {
        let err = training(&format!("{TRAINING_HEADER}\n1,32,abc,33,0,0\n")).unwrap_err();
        assert_eq!(
            err.to_string(),
            "t.csv:2:6: `reward` must be a finite number, got `abc`"
        );
        let err = training(&format!("{TRAINING_HEADER}\n2,1,0,1,0,0\n2,1,0,1,0,0\n")).unwrap_err();
        assert_eq!(
            err.to_string(),
            "t.csv:3:1: `episode` must be above the previous episode (2), got `2`"
        );
        let err = training("episode,steps\n").unwrap_err();
        assert!(
            err.to_string()
                .starts_with("t.csv:1:1: expected the header")
        );
        let err = training(&format!("{TRAINING_HEADER}\n1,2,3\n")).unwrap_err();
        assert!(err.to_string().starts_with("t.csv:2:1: expected 6 fields"));
        let err =
            training(&format!("{TRAINING_HEADER}\n1,1,0,1,0,0\n\n2,1,0,1,0,0\n")).unwrap_err();
        assert_eq!(err.to_string(), "t.csv:3:1: blank line inside the log");
        assert!(training(TRAINING_HEADER).is_err());
    }

    #[test]
    fn a_training_log_reads_back_as_written() {
        let log = TrainingLog {
            episodes: vec![
                EpisodeRecord {
                    episode: 1,
                    steps: 32,
                    reward: -14310.823782,
                    rules: 33,
                    max_dq: 200.5,
                    seconds: 0.25,
                },
                EpisodeRecord {
                    episode: 2,
                    steps: 51,
                    reward: 1e-7,
                    rules: 42,
                    max_dq: 0.0,
                    seconds: 1.5,
                },
            ],
        };
        let text = log.to_csv();
        assert!(text.starts_with(&format!("{TRAINING_HEADER}\n1,32,")));
        assert_eq!(training(&text).unwrap(), log);
        let mut later = log.clone();
        later.episodes[1].seconds = 9.0;
        assert_eq!(later.fingerprint(), log.fingerprint());
        later.episodes[1].reward = 2e-7;
        assert_ne!(later.fingerprint(), log.fingerprint());
    }

    #[test]
    fn a_reduction_log_reads_back_with_trials_that_ran_no_episode() {
        let trial = |trial, removed, accepted, outcome: Option<(u64, f64)>, rules| TrialRecord {
            trial,
            rules_removed: removed,
            accepted,
            steps: outcome.map(|o| o.0),
            reward: outcome.map(|o| o.1),
            rules,
            successes: None,
            episodes: None,
        };
        let log = ReductionLog {
            trials: vec![
                trial(1, 0, true, Some((1000, 5010.5)), 3),
                trial(2, 1, true, Some((990, 5010.5)), 2),
                trial(3, -1, false, Some((12, -10050.0)), 2),
                trial(4, 2, false, None, 2),
            ],
        };
        let text = log.to_csv();
        assert!(text.contains("\n4,2,false,none,none,2\n"), "{text}");
        let read = ReductionLog::parse(&Source::new("r.csv", text)).unwrap();
        assert_eq!(read, log);
        assert_eq!(read.initial_rules(), 3);
        assert_eq!(read.rules_left(), [3, 2, 2, 2]);
        assert_eq!(read.fingerprint(), log.fingerprint());
        let half = format!("{REDUCTION_HEADER}\n1,0,true,none,5,3\n");
        let err = ReductionLog::parse(&Source::new("r.csv", half)).unwrap_err();
        assert_eq!(
            err.to_string(),
            "r.csv:2:10: `steps` must be a whole number from 0, got `none`"
        );
    }

    #[test]
    fn a_reduction_log_judged_on_many_starts_reads_back_with_its_success_counts() {
        let mut log = ReductionLog {
            trials: vec![
                TrialRecord {
                    trial: 1,
                    rules_removed: 0,
                    accepted: true,
                    steps: Some(873),
                    reward: Some(873.45),
                    rules: 3,
                    successes: Some(18),
                    episodes: Some(20),
                },
                TrialRecord {
                    trial: 2,
                    rules_removed: 3,
                    accepted: false,
                    steps: None,
                    reward: None,
                    rules: 3,
                    successes: None,
                    episodes: None,
                },
            ],
        };
        let text = log.to_csv();
        assert_eq!(
            text,
            format!(
                "{REDUCTION_STARTS_HEADER}\n1,0,true,873,873.45,3,18,20\n2,3,false,none,none,3,none,none\n"
            )
        );
        let read = ReductionLog::parse(&Source::new("r.csv", text)).unwrap();
        assert_eq!(read, log);
        assert_eq!(read.fingerprint(), log.fingerprint());
        let single = log.fingerprint();
        log.trials[0].successes = Some(17);
        assert_ne!(log.fingerprint(), single, "the counts are recorded");
        let bad = format!("{REDUCTION_STARTS_HEADER}\n1,0,true,873,873.45,3,x,20\n");
        let err = ReductionLog::parse(&Source::new("r.csv", bad)).unwrap_err();
        assert!(err.to_string().starts_with("r.csv:2:"), "{err}");
    }
}
