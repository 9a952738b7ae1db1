//! What a written rule file says about where it came from: deterministic comments (no times,
//! no paths), and the fingerprint of the log that belongs to it.

use std::path::Path;

use crate::error::{Error, ErrorKind};
use crate::language;
use crate::learn::{AppliedOverride, LearnConfig, TrainSummary};
use crate::logs::{ReductionLog, TrainingLog};
use crate::model::RuleBase;
use crate::number::format as num;
use crate::reduce::{ReduceConfig, Report};

/// The kind of log a provenance line pairs a rule file with.
#[derive(Clone, Copy)]
enum LogKind {
    Training,
    Reduction,
}

impl LogKind {
    /// The start of the comment that records the log's fingerprint.
    fn prefix(self) -> &'static str {
        match self {
            LogKind::Training => "Training log: ",
            LogKind::Reduction => "Reduction log: ",
        }
    }
}

/// The comment that pairs a rule file with its log.
fn pairing_line(kind: LogKind, entries: usize, what: &str, fingerprint: u64) -> String {
    format!(
        "{}{entries} {what}, fingerprint {fingerprint:016x}.",
        kind.prefix()
    )
}

/// Drop the pairing lines of `kind` a rule file inherited from its input.
fn drop_pairing(comments: &mut Vec<String>, kind: LogKind) {
    comments.retain(|c| !c.starts_with(kind.prefix()));
}

/// The fingerprint a rule file records for its log of `kind`, if it records one.
fn recorded(rb: &RuleBase, kind: LogKind) -> Option<u64> {
    let line = rb.comments.iter().find(|c| c.starts_with(kind.prefix()))?;
    let hex = line.rsplit_once("fingerprint ")?.1.trim_end_matches('.');
    u64::from_str_radix(hex, 16).ok()
}

/// Check that the training log and the reduction log read for `rb` (from `rb_path`) belong to
/// it. A rule file that records no fingerprint (hand-written, or from an older friq) accepts
/// any log.
///
/// # Errors
/// A log whose fingerprint is not the one the rule file records: it was left by another run.
pub fn check_log(
    rb: &RuleBase,
    rb_path: &Path,
    training: Option<(&Path, &TrainingLog)>,
    reduction: Option<(&Path, &ReductionLog)>,
) -> Result<(), Error> {
    let checks = [
        training.map(|(p, l)| (LogKind::Training, p, l.fingerprint())),
        reduction.map(|(p, l)| (LogKind::Reduction, p, l.fingerprint())),
    ];
    for (kind, path, found) in checks.into_iter().flatten() {
        if let Some(expected) = recorded(rb, kind) {
            if expected != found {
                return Err(Error::new(
                    ErrorKind::InvalidValue,
                    format!(
                        "the log `{}` does not belong to `{}`: its fingerprint is {found:016x}, the rule file records {expected:016x}",
                        path.display(),
                        rb_path.display()
                    ),
                )
                .hint("it is left from another run; run `friq train` or `friq reduce` again, or name the right log"));
            }
        }
    }
    Ok(())
}

/// Add the provenance block of `friq train` at the top and a comment above the first learned
/// rule.
pub(super) fn annotate_training(
    rb: &mut RuleBase,
    seed: &RuleBase,
    changes: &[AppliedOverride],
    summary: &TrainSummary,
    config: &LearnConfig,
    log: &TrainingLog,
) {
    // A rule file trained again belongs to neither of its input's logs.
    drop_pairing(&mut rb.comments, LogKind::Training);
    drop_pairing(&mut rb.comments, LogKind::Reduction);
    let mut block = training_lines(seed, changes, summary, config);
    let lines = if config.agents() > 1 {
        "merges"
    } else {
        "episodes"
    };
    block.push(pairing_line(
        LogKind::Training,
        log.episodes.len(),
        lines,
        log.fingerprint(),
    ));
    block.push(String::new());
    block.append(&mut rb.comments);
    rb.comments = block;
    if let Some(first) = rb.rules.get_mut(seed.rules.len()) {
        first
            .comments
            .push("Rules learned by `friq train`, in insertion order.".into());
    }
}

/// The start of the provenance line that says how construction ended, and its ending when
/// the stop test held.
const EPISODES: &str = "Episodes: ";
const STOP_MET: &str = "the stop test was met";

/// How construction ended, as a rule file's `friq train` provenance records it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TrainingEnd {
    /// Construction episodes run.
    pub episodes: u64,
    /// `max_episodes` of the run.
    pub max_episodes: u64,
    /// Whether the stop test held after the last episode.
    pub stop_met: bool,
}

/// How construction ended, if `rb` records it (a file `friq train` wrote, or one reduced from
/// it: reduction keeps the training lines).
pub fn recorded_training(rb: &RuleBase) -> Option<TrainingEnd> {
    let line = rb.comments.iter().find_map(|c| c.strip_prefix(EPISODES))?;
    let (episodes, rest) = line.split_once(" of at most ")?;
    let (max, ending) = rest.split_once("; ")?;
    Some(TrainingEnd {
        episodes: episodes.parse().ok()?,
        max_episodes: max.parse().ok()?,
        stop_met: ending.trim_end_matches('.') == STOP_MET,
    })
}

/// The start of the provenance line of a reduction, up to the strategy.
const REDUCED: &str = "Reduced by `friq reduce --strategy ";

/// The strategy that reduced `rb` (with its `--then` hand-over), if its provenance records a
/// reduction; the last one when it was reduced more than once.
pub fn recorded_strategy(rb: &RuleBase) -> Option<String> {
    let line = recorded_reduction(rb)?;
    Some(line.split_once('`')?.0.to_string())
}

/// The provenance line of the last reduction of `rb`, after [`REDUCED`].
pub(super) fn recorded_reduction(rb: &RuleBase) -> Option<&str> {
    rb.comments
        .iter()
        .rev()
        .find_map(|c| c.strip_prefix(REDUCED))
}

fn training_lines(
    seed: &RuleBase,
    changes: &[AppliedOverride],
    summary: &TrainSummary,
    config: &LearnConfig,
) -> Vec<String> {
    let changed = if changes.is_empty() {
        "none".to_string()
    } else {
        let list: Vec<String> = changes
            .iter()
            .map(|c| match &c.old {
                Some(old) => format!("{} = {} (was {old})", c.name, c.new),
                None => format!("{} = {}", c.name, c.new),
            })
            .collect();
        list.join(", ")
    };
    let ending = match (summary.stop_met, summary.interrupted) {
        (true, _) => STOP_MET,
        (false, true) => "interrupted, the stop test was not met",
        (false, false) => "the stop test was not met",
    };
    let mut lines = vec![
        format!(
            "Learned by friq {} (`friq train`, docs/friq-spec.md 3) from the {} rules of {}.",
            env!("CARGO_PKG_VERSION"),
            seed.rules.len(),
            language::quote_string(&seed.name)
        ),
        format!("Settings changed: {changed}."),
        format!(
            "compat = {}, random seed {}.",
            config.compat().as_str(),
            config.seed()
        ),
        format!(
            "{EPISODES}{} of at most {}; {ending}.",
            summary.episodes,
            config.max_episodes()
        ),
    ];
    if config.agents() > 1 {
        let (every, line) = match config.merge_steps() {
            Some(s) => (
                format!("{s} steps of each, an episode under way going on past a merge"),
                "a line per merge, except for merges no episode ended before",
            ),
            None => (
                format!("{} episodes of each", config.merge_every()),
                "a line per merge",
            ),
        };
        lines.push(format!(
            "Agents: {} side by side, merged every {every} (docs/friq-spec.md 9); the log has {line}.",
            config.agents(),
        ));
    }
    if let Some(last) = &summary.last {
        let (what, means) = match config.agents() {
            1 => ("episode", ""),
            _ => ("round", "mean "),
        };
        lines.push(format!(
            "Final {what}: {means}{} steps, {means}reward {} ({}); {} rules.",
            last.outcome.steps,
            num(last.outcome.reward),
            if last.outcome.success {
                "success"
            } else {
                "no success"
            },
            last.rules
        ));
    }
    lines
}

/// The input rule-base with the reduced rules, the strategy used and a provenance comment.
pub(super) fn reduced_rulebase(
    rb: &RuleBase,
    report: &Report,
    config: &ReduceConfig,
    log: &ReductionLog,
) -> RuleBase {
    use crate::model::{SettingName, SettingValue};
    let mut out = rb.clone();
    out.rules = report.rules().to_vec();
    out.settings.set(
        SettingName::ReductionStrategy,
        SettingValue::Word(report.strategy.name().into()),
    );
    let then = report
        .secondary
        .map_or(String::new(), |s| format!(" --then {s}"));
    let (before, after) = (&report.before, &report.after);
    // Judged on many starts (docs/friq-spec.md 9): the means, and the success counts.
    let starts = if before.episodes() > 1 && after.episodes() != before.episodes() {
        // The selection's starts widened (docs/friq-spec.md 9): each count with its starts.
        format!(
            " Success {} of {} starts -> {} of {}.",
            before.successes(),
            before.episodes(),
            after.successes(),
            after.episodes()
        )
    } else if before.episodes() > 1 {
        format!(
            " Over {} starts: success {} -> {}.",
            before.episodes(),
            before.successes(),
            after.successes()
        )
    } else {
        String::new()
    };
    let stopped = if report.stopped() {
        " Interrupted: the result is what was accepted so far."
    } else {
        ""
    };
    let kept = if report.kept_input() {
        " Nothing it built did as well as the input: the result is the input, unchanged."
    } else {
        ""
    };
    let validated = super::validation::provenance_sentence(report);
    let names: Vec<&str> = rb.states.iter().map(|d| d.name.as_str()).collect();
    let minimal: String = report
        .events
        .iter()
        .filter_map(|e| match e {
            crate::reduce::Event::Generalised {
                dropped,
                visited,
                unused,
            } => {
                let text = super::reduce::generalised_text(*dropped, *visited, unused, &names);
                Some(format!(" M{}.", &text[1..]))
            }
            _ => None,
        })
        .collect();
    drop_pairing(&mut out.comments, LogKind::Reduction);
    out.comments.push(format!(
        "{REDUCED}{}{then}` (docs/friq-spec.md 5, strategy {}): {} -> {} \
         rules; compat {}, reduction_tolerance {}; steps {} -> {}, reward {} -> {}.{starts}{validated}{minimal}{kept}{stopped}",
        report.strategy,
        report.strategy.number(),
        report.input_rules,
        report.rules().len(),
        config.criteria().compat.as_str(),
        num(config.criteria().tolerance),
        report.before.steps,
        report.after.steps,
        num(report.before.reward),
        num(report.after.reward),
    ));
    out.comments.push(pairing_line(
        LogKind::Reduction,
        log.trials.len(),
        "trials",
        log.fingerprint(),
    ));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::logs::EpisodeRecord;

    fn log(reward: f64) -> TrainingLog {
        TrainingLog {
            episodes: vec![EpisodeRecord {
                episode: 1,
                steps: 10,
                reward,
                rules: 3,
                max_dq: 1.0,
                seconds: 0.5,
            }],
        }
    }

    #[test]
    fn a_rule_file_pairs_with_the_log_whose_fingerprint_it_records() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("rulebases/mountaincar.frb");
        let mut rb = crate::check::load(&path).unwrap();
        let (ours, other) = (log(-5.0), log(-6.0));
        let check = |rb: &RuleBase, l: &TrainingLog| {
            check_log(rb, &path, Some((Path::new("l.csv"), l)), None)
        };
        assert!(check(&rb, &other).is_ok(), "no record, any log");
        rb.comments
            .push("Training log: 9 episodes, fingerprint 0000000000000001.".into());
        drop_pairing(&mut rb.comments, LogKind::Training);
        rb.comments.push(pairing_line(
            LogKind::Training,
            1,
            "episodes",
            ours.fingerprint(),
        ));
        assert_eq!(recorded(&rb, LogKind::Training), Some(ours.fingerprint()));
        assert!(check(&rb, &ours).is_ok());
        let err = check(&rb, &other).unwrap_err();
        assert!(
            err.to_string().contains("`l.csv` does not belong to"),
            "{err}"
        );
        assert_eq!(recorded(&rb, LogKind::Reduction), None);
    }
}
