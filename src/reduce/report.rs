//! What a reduction did: every trial with its verdict, and the rule-level story of which rules
//! survived and why.

use std::collections::HashMap;
use std::fmt::Write;

use super::Outcome;
use super::antecedents::Starts;
use super::rules::{RuleId, RuleList};
use super::strategy::Strategy;
use crate::model::Rule;

/// What a trial changed, relative to the current rule-base.
///
/// ```
/// use friq::workflow::reduction::{Change, RuleId};
/// use friq::{ReduceConfig, Strategy};
///
/// let dir = tempfile::tempdir()?;
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// let config = ReduceConfig::from_rulebase(&rb)?;
/// let reduced = friq::workflow::reduce_to_file(
///     &rb,
///     Strategy::MinQ,
///     &config,
///     &dir.path().join("r.frb"),
///     &friq::workflow::Silent,
/// )?;
/// let trials = &reduced.report.trials;
/// assert_eq!(trials[0].change, Change::Baseline);
/// // MIN_Q tries the rule with the smallest |q| first: rule #2.
/// assert_eq!(
///     trials[1].change,
///     Change::Remove {
///         removed: vec![RuleId(1)],
///         added: vec![]
///     }
/// );
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub enum Change {
    /// Iteration 1: the unchanged input.
    Baseline,
    /// Rules taken out, and rules created in their place (merged means, centroids).
    Remove {
        /// The rules taken out.
        removed: Vec<RuleId>,
        /// The rules created in their place.
        added: Vec<RuleId>,
    },
    /// The antecedent of state dimension `dim` set to "don't care" in these rules.
    DontCare {
        /// The state dimension, from 0.
        dim: usize,
        /// The rules changed.
        rules: Vec<RuleId>,
    },
    /// A rule-base built from these input rules and these created ones.
    Build {
        /// The input rules kept.
        kept: Vec<RuleId>,
        /// The rules created.
        added: Vec<RuleId>,
    },
    /// The final test of a result that was reordered after its last test.
    Check,
}

/// The verdict on a trial (docs/friq-spec.md 5 "Accept").
///
/// ```
/// use friq::workflow::reduction::Verdict;
/// use friq::{ReduceConfig, Strategy};
///
/// let dir = tempfile::tempdir()?;
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// let config = ReduceConfig::from_rulebase(&rb)?;
/// let reduced = friq::workflow::reduce_to_file(
///     &rb,
///     Strategy::MinQ,
///     &config,
///     &dir.path().join("r.frb"),
///     &friq::workflow::Silent,
/// )?;
/// let verdicts: Vec<Verdict> = reduced.report.trials.iter().map(|t| t.verdict).collect();
/// assert_eq!(verdicts[..2], [Verdict::Baseline, Verdict::Failed]); // every rule is needed
/// assert_eq!(Verdict::Failed.reason(), "not successful");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// The baseline run that sets prev and steps_inc.
    Baseline,
    /// The candidate passed the accept test and became current.
    Accepted,
    /// An empty rule-base fails without an episode.
    Empty,
    /// The reward is not above R_good (strategy 22: below R_good).
    Failed,
    /// More steps than steps_inc.
    StepsExceeded,
    /// \[C\] strategies 1-2 in reference mode: steps differ from steps_inc.
    StepsChanged,
    /// |prev - reward| is above the tolerance (and the reward is not better, where that counts).
    RewardChanged,
    /// With many starts: the success rate is below the input's (or `reduction_success_rate`).
    SuccessRateFell,
    /// The mean reward is below `reduction_mean_above`.
    MeanBelow,
}

impl Verdict {
    /// Why a candidate failed, in words.
    pub fn reason(self) -> &'static str {
        match self {
            Verdict::Baseline => "the input",
            Verdict::Accepted => "accepted",
            Verdict::Empty => "no rules left",
            Verdict::Failed => "not successful",
            Verdict::StepsExceeded => "more steps than the input",
            Verdict::StepsChanged => "a different number of steps than the input",
            Verdict::RewardChanged => "the reward moved by more than the tolerance",
            Verdict::SuccessRateFell => "a lower success rate than required",
            Verdict::MeanBelow => "a lower mean reward than `reduction_mean_above`",
        }
    }
}

/// One iteration of the frame.
///
/// ```
/// use friq::{ReduceConfig, Strategy};
///
/// let dir = tempfile::tempdir()?;
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// let config = ReduceConfig::from_rulebase(&rb)?;
/// let reduced = friq::workflow::reduce_to_file(
///     &rb,
///     Strategy::MinQ,
///     &config,
///     &dir.path().join("r.frb"),
///     &friq::workflow::Silent,
/// )?;
/// let second = &reduced.report.trials[1];
/// assert_eq!(
///     (second.number, second.rules_before, second.rules_removed()),
///     (2, 5, 1)
/// );
/// assert!(!second.accepted());
/// assert_eq!(second.outcome.unwrap().steps, 18); // the pole falls without rule #2
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Trial {
    /// 1-based; trial 1 is the baseline.
    pub number: usize,
    /// What the candidate changed.
    pub change: Change,
    /// Rules in the current rule-base when the trial ran.
    pub rules_before: usize,
    /// Rules in the candidate.
    pub rules: usize,
    /// The episode; `None` for an empty rule-base.
    pub outcome: Option<Outcome>,
    /// The accept test's verdict.
    pub verdict: Verdict,
}

impl Trial {
    /// Whether the candidate became (or, for the baseline, is) the current rule-base.
    pub fn accepted(&self) -> bool {
        matches!(self.verdict, Verdict::Accepted | Verdict::Baseline)
    }

    /// How many rules the candidate has fewer than the current rule-base (negative when a
    /// build strategy's candidate is larger).
    pub fn rules_removed(&self) -> isize {
        self.rules_before as isize - self.rules as isize
    }

    /// Whether the trial tried to take this rule out or change it.
    pub fn touches(&self, id: RuleId) -> bool {
        match &self.change {
            Change::Remove { removed, .. } => removed.contains(&id),
            Change::DontCare { rules, .. } => rules.contains(&id),
            _ => false,
        }
    }

    /// The outcome ([`Outcome`]'s words) or "no episode".
    pub fn outcome_text(&self) -> String {
        self.outcome
            .map_or_else(|| "no episode".into(), |o| o.to_string())
    }
}

/// Something the frame did besides trials.
///
/// ```
/// use friq::workflow::reduction::Event;
/// use friq::{ReduceConfig, Strategy};
///
/// let dir = tempfile::tempdir()?;
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// let config = ReduceConfig::from_rulebase(&rb)?;
/// let reduced = friq::workflow::reduce_to_file(
///     &rb,
///     Strategy::MinQ,
///     &config,
///     &dir.path().join("r.frb"),
///     &friq::workflow::Silent,
/// )?;
/// for event in &reduced.report.events {
///     match event {
///         Event::Stopped => println!("stopped: the result is what was accepted so far"),
///         Event::CapReached(n) => println!("the iteration cap {n} stopped it"),
///         other => println!("{other:?}"),
///     }
/// }
/// assert!(!reduced.report.events.contains(&Event::Stopped));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    /// The iteration cap stopped the strategy.
    CapReached(usize),
    /// The current rule-base was reordered without a test.
    Reordered {
        /// The trial after which it happened.
        after_trial: usize,
        /// Why, in words.
        why: String,
    },
    /// A reordered result failed its final check; the last tested rule-base was kept.
    KeptLastTested,
    /// The observer asked to stop; the result is what was accepted so far.
    Stopped,
    /// Nothing built did as well as the input on the judging starts: the result is the
    /// input, unchanged (forward selection).
    KeptInput,
    /// The result's conditions that do not change the greedy action on the visited states
    /// were left out (minimal antecedents, the `minimal_antecedents` setting); the judged episodes
    /// are the same, step for step.
    Generalised {
        /// How many conditions became `any`.
        dropped: usize,
        /// How many distinct quantised states the episodes decided in.
        visited: usize,
        /// The state dimensions (0-based) no rule names: not used by the controller.
        unused: Vec<usize>,
    },
}

/// How a rule-base did on some [`Starts`].
///
/// ```
/// use friq::workflow::reduction::{Judged, Starts};
///
/// let judged = Judged {
///     starts: Starts {
///         seed: 11,
///         episodes: 100,
///         horizon: 1000,
///     },
///     successes: 97,
///     reward: 950.0,
/// };
/// assert_eq!(judged.success_rate(), 0.97);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Judged {
    /// The starts.
    pub starts: Starts,
    /// Episodes that succeeded.
    pub successes: usize,
    /// The mean reward.
    pub reward: f64,
}

impl Judged {
    /// `successes / episodes`.
    pub fn success_rate(&self) -> f64 {
        self.successes as f64 / self.starts.episodes.max(1) as f64
    }
}

/// How a forward selection's result did on the starts it was selected on and on held-out
/// starts it never saw (docs/friq-spec.md 9): it is final only when it holds on both.
///
/// ```
/// use friq::workflow::reduction::{Judged, Starts, Validation};
///
/// let judged = |successes| Judged {
///     starts: Starts {
///         seed: 1,
///         episodes: 100,
///         horizon: 1000,
///     },
///     successes,
///     reward: 0.0,
/// };
/// let v = Validation {
///     selection: judged(100),
///     short: judged(98),
///     long: judged(97),
///     target: 0.99,
///     lower_bound: false,
///     held: false,
/// };
/// assert!(friq::workflow::verdict(&v).starts_with("not validated"));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Validation {
    /// On the selection's starts.
    pub selection: Judged,
    /// On the held-out starts over the selection's horizon (the first steps of the long
    /// episodes).
    pub short: Judged,
    /// On the held-out starts over the validation horizon.
    pub long: Judged,
    /// `validation_success_rate`: the success rate the result must reach on both.
    pub target: f64,
    /// `validation_lower_bound`: whether the lower end of each 95% Wilson interval must reach
    /// `target`, rather than the success rate.
    pub lower_bound: bool,
    /// Whether it reached it on both (and the selection's target): when `false`, no rule-base
    /// the search built held.
    pub held: bool,
}

/// The result of a reduction run.
///
/// ```
/// use friq::{ReduceConfig, Strategy};
///
/// let dir = tempfile::tempdir()?;
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// let config = ReduceConfig::from_rulebase(&rb)?;
/// let report = friq::workflow::reduce_to_file(
///     &rb,
///     Strategy::MinQ,
///     &config,
///     &dir.path().join("r.frb"),
///     &friq::workflow::Silent,
/// )?
/// .report;
/// assert_eq!(
///     (report.strategy, report.input_rules, report.result.len()),
///     (Strategy::MinQ, 5, 5)
/// );
/// assert_eq!(report.before, report.after); // nothing removed: the same episode
/// assert!(!report.stopped() && !report.kept_input());
/// assert_eq!(report.rules(), rb.rules);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// The strategy that ran.
    pub strategy: Strategy,
    /// The strategy antecedent-redundancy handed over to.
    pub secondary: Option<Strategy>,
    /// The number of input rules.
    pub input_rules: usize,
    /// The reduced rule-base, with the identity of every rule.
    pub result: RuleList,
    /// The baseline episode (the input).
    pub before: Outcome,
    /// The episode of the result (its last accepted trial).
    pub after: Outcome,
    /// Every trial, in order.
    pub trials: Vec<Trial>,
    /// What the frame did besides trials.
    pub events: Vec<Event>,
    /// Forward selection: how the result did on held-out starts, when its judge has them.
    pub validation: Option<Validation>,
    /// Forward selection: the environment steps its judge simulated (every candidate's,
    /// record's and validation's episodes), when it runs an environment.
    pub steps: Option<u64>,
}

/// Why a rule of the result is there.
///
/// ```
/// use friq::{ReduceConfig, Strategy};
///
/// let dir = tempfile::tempdir()?;
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// let config = ReduceConfig::from_rulebase(&rb)?;
/// let report = friq::workflow::reduce_to_file(
///     &rb,
///     Strategy::MinQ,
///     &config,
///     &dir.path().join("r.frb"),
///     &friq::workflow::Silent,
/// )?
/// .report;
/// let survivors = report.survivors();
/// assert_eq!(survivors.len(), 5);
/// // Rule #1 stays because its removal was rejected (trial 4), not because it was built in.
/// assert_eq!(
///     (survivors[0].id.to_string(), survivors[0].rejected[0].number),
///     ("#1".to_string(), 4)
/// );
/// assert!(survivors[0].origin.is_none());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct Survivor<'a> {
    /// The rule's identity (its number in the input, or a created one's).
    pub id: RuleId,
    /// Its index in the result.
    pub index: usize,
    /// The rejected trials that tried to remove or change it.
    pub rejected: Vec<&'a Trial>,
    /// The accepted trial that created it or built it in, if any.
    pub origin: Option<&'a Trial>,
}

impl Report {
    /// The reduced rules (a copy). O(n).
    pub fn rules(&self) -> Vec<Rule> {
        self.result.to_rules()
    }

    /// Whether the result is the input unchanged because nothing built did as well.
    pub fn kept_input(&self) -> bool {
        self.events.contains(&Event::KeptInput)
    }

    /// What the search cost in environment steps, when it counted them ([`Report::steps`]):
    /// "simulated 1843200 environment steps, 614400 per rule of the result (3 rules)".
    pub fn simulated(&self) -> Option<String> {
        let steps = self.steps?;
        let n = self.result.len();
        let per = steps / n.max(1) as u64;
        let rules = if n == 1 { "rule" } else { "rules" };
        Some(format!(
            "simulated {steps} environment steps, {per} per rule of the result ({n} {rules})"
        ))
    }

    /// Whether the observer stopped the run before the strategy finished.
    pub fn stopped(&self) -> bool {
        self.events.contains(&Event::Stopped)
    }

    /// Every rule of the result with the trials that explain it. O(trials + the rules they
    /// name), one pass over the trials (20,000 rejected trials on 20,000 rules stay cheap).
    pub fn survivors(&self) -> Vec<Survivor<'_>> {
        let mut rejected: HashMap<RuleId, Vec<&Trial>> = HashMap::new();
        let mut origin: HashMap<RuleId, &Trial> = HashMap::new();
        for t in &self.trials {
            let (touched, created): (&[RuleId], [&[RuleId]; 2]) = match &t.change {
                Change::Remove { removed, added } => (removed, [added, &[]]),
                Change::DontCare { rules, .. } => (rules, [&[], &[]]),
                Change::Build { kept, added } => (&[], [kept, added]),
                _ => (&[], [&[], &[]]),
            };
            if !t.accepted() {
                for &id in touched {
                    let list = rejected.entry(id).or_default();
                    if list.last().is_none_or(|l| l.number != t.number) {
                        list.push(t);
                    }
                }
            }
            if t.verdict == Verdict::Accepted {
                // The last accepted trial that made or built in a rule is its origin.
                for &id in created.into_iter().flatten() {
                    origin.insert(id, t);
                }
            }
        }
        self.result
            .ids()
            .enumerate()
            .map(|(index, id)| Survivor {
                id,
                index,
                rejected: rejected.get(&id).cloned().unwrap_or_default(),
                origin: origin.get(&id).copied(),
            })
            .collect()
    }

    /// The rule-level story, one line per rule of the result; `dims` names the state
    /// dimensions.
    pub fn story(&self, dims: &[String]) -> String {
        let mut out = String::new();
        for s in self.survivors() {
            let _ = write!(out, "rule {} (now {}): ", s.id, s.index + 1);
            if let Some(t) = s.origin {
                let how = match t.change {
                    Change::Build { .. } => "built in",
                    _ => "created",
                };
                let _ = write!(out, "{how} at trial {}: {}; ", t.number, t.outcome_text());
            }
            if s.rejected.is_empty() {
                out.push_str("no trial tried to remove it");
            } else {
                let tries: Vec<String> = s
                    .rejected
                    .iter()
                    .map(|t| {
                        let what = match &t.change {
                            Change::DontCare { dim, .. } => {
                                format!("`any` for {}", dims.get(*dim).map_or("?", String::as_str))
                            }
                            _ => "removal".into(),
                        };
                        format!(
                            "{what} rejected at trial {}: {}, {}",
                            t.number,
                            t.outcome_text(),
                            t.verdict.reason()
                        )
                    })
                    .collect();
                out.push_str(&tries.join("; "));
            }
            out.push('\n');
        }
        out
    }
}
