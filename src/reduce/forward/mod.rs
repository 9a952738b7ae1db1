//! Strategy 23, forward selection (friq's own, docs/friq-spec.md 9): build a rule-base up from
//! nothing instead of tearing the input down.
//!
//! **Candidates** are rules at the grid positions: every combination of the state dimensions'
//! terms with every action value, with q the input's interpolation there, `+L` or `-L` (`L`
//! the input's largest |q|). Without the rule-base (a test's oracle) the positions are the
//! values the input's rules take per dimension and q is `±L`.
//!
//! **Rounds.** Each round tries the current rule-base plus one candidate and adds the one that
//! most improves the judged result: success rate first, then mean reward. The first round also
//! tries pairs, because every one-rule base is the same constant policy (one rule interpolates
//! to its q everywhere, so the first action wins everywhere): a pair `+L` and `-L` at the
//! highest action and two state positions pushes one way near the first and the other way
//! near the second (at most [`MAX_PAIRS`] of them). After an addition a rule is left out
//! again while that beats the best rule-base of the smaller size seen so far (floating
//! search, Pudil et al. 1994). Selection stops when the success rate reaches the target
//! (`reduction_success_rate`, else the input's rate, and above 0), when no candidate
//! improves, or at the input's rule count; then rules are pruned while the task stays
//! solved. A built rule-base with a lower success rate than the input's is not kept: the
//! result is then the input.
//!
//! **Judging.** A candidate is judged on the first [`SCREEN`] starts, and the best
//! [`CONFIRM`] of a round again on all N (`reduction_episodes`). With a built-in environment
//! the judge is [`TableJudge`]: a candidate of k rules has only a few quantised states to
//! answer (cart-pole: 108 in clean mode), so the greedy action of each state it meets is
//! computed once, O(|A|·k·m) by FIVE, and every later step of every episode is a table look-up.
//! A round of C candidates costs O(C·(V·|A|·k·m + SCREEN·T)) for V states met and T steps
//! per episode, most candidates failing within a few steps. Cart-pole: C = 108·21·3 = 6804,
//! plus 108·107 = 11,556 pairs in the first round. Candidates are judged in parallel on
//! rayon and chosen in candidate order (the first best wins), so the result is the same on
//! any thread count.

mod candidates;
mod judge;
mod race;
mod search;
mod table;

use super::report::Report;
use super::{Oracle, ReduceConfig, TrialObserver};
use crate::error::Error;
use crate::model::Rule;
use crate::model::SettingName;
use judge::{Judge, OracleJudge};
use search::{Effort, Plan, Selection};
use table::TableJudge;

/// Starts every candidate is judged on first (`reduction_screen_episodes`).
pub const QUICK: usize = 5;

/// The share of a round's candidates (1 in this many) judged on [`SCREEN`] starts after
/// [`QUICK`] ones, at least four times [`CONFIRM`].
pub const QUICK_SHARE: usize = 8;

/// Starts the best candidates of the first ones are judged on.
pub const SCREEN: usize = 20;

/// Candidates of a round judged again on all starts (`reduction_confirm`).
pub const CONFIRM: usize = 32;

/// The most swaps per rule that improve a path's first addition (`reduction_swaps`).
pub const SWAPS: usize = 4;

/// With more action values than this, additions are made at this many of them (evenly
/// spaced), and the chosen one is refined at the actions in between.
pub const COARSE: usize = 5;

/// The first depth of the search: every path grows to this many rules more than the
/// smallest first addition before any grows further (then twice as many, and so on).
pub const DEEPER: usize = 2;

/// How many of the best first additions start a path of their own (`reduction_paths`).
pub const PATHS: usize = 4;

/// The most pairs the first round tries; with more (S·(S−1) for S state positions: acrobot's
/// 225 positions give 50,400) it tries single rules only, and the second round completes the
/// first pair (`reduction_pairs_max`).
pub const MAX_PAIRS: usize = 20_000;

/// Reduce `rules` by forward selection: with a [`TableJudge`] when the oracle runs an
/// environment, else by asking the oracle.
///
/// # Errors
/// An error of the oracle or the judge.
pub(crate) fn run(
    rules: &[Rule],
    config: &ReduceConfig,
    oracle: &dyn Oracle,
    observer: Option<&dyn TrialObserver>,
) -> Result<Report, Error> {
    let table = oracle
        .judging()
        .map(|(problem, rb)| TableJudge::new(problem, rb))
        .transpose()?;
    let validation_target = oracle
        .judging()
        .and_then(|(_, rb)| rb.settings.number(SettingName::ValidationSuccessRate));
    let fallback = OracleJudge { oracle };
    let judge: &dyn Judge = match &table {
        Some(t) => t,
        None => &fallback,
    };
    let setting = |name: SettingName, default: usize| {
        oracle
            .judging()
            .and_then(|(_, rb)| rb.settings.number(name))
            .map_or(default, |v| v as usize)
    };
    let plan = Plan {
        effort: Effort {
            quick: setting(SettingName::ReductionScreenEpisodes, QUICK),
            confirm: setting(SettingName::ReductionConfirm, CONFIRM),
            swaps: setting(SettingName::ReductionSwaps, SWAPS),
            max_pairs: setting(SettingName::ReductionPairsMax, MAX_PAIRS),
        },
        target: config.criteria().success_rate,
        mean_above: config.criteria().mean_above,
        validation_target,
        lower_bound: oracle
            .judging()
            .is_some_and(|(_, rb)| rb.settings.validation_lower_bound()),
        repair: oracle
            .judging()
            .is_some_and(|(_, rb)| rb.settings.reduction_repair()),
        paths: setting(SettingName::ReductionPaths, PATHS),
        stop_met: oracle
            .judging()
            .is_some_and(|(_, rb)| rb.settings.get(SettingName::ReductionEpisodesMax).is_some()),
    };
    Selection::new(rules, judge, oracle, observer, plan)?.run()
}

#[cfg(test)]
mod tests {
    use super::judge::Judge;
    use super::*;
    use crate::model::{SettingName, SettingValue};
    use crate::reduce::{EpisodeOracle, RuleId, RuleList};

    /// The table judge's episodes are the oracle's: the same successes and mean reward, bit
    /// for bit, on a rule-base from a grid search's first rounds and on its seed.
    #[test]
    fn the_table_judge_agrees_with_the_oracle() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let mut rb = crate::check::load(&path.join("rulebases/cartpole-robust.frb")).unwrap();
        rb.settings
            .set(SettingName::ReductionEpisodes, SettingValue::Number(12.0));
        rb.settings
            .set(SettingName::ReductionHorizon, SettingValue::Number(300.0));
        let oracle = EpisodeOracle::new(&rb).unwrap();
        let (problem, template) = Oracle::judging(&oracle).unwrap();
        let judge = TableJudge::new(problem, template).unwrap();
        assert_eq!(judge.starts(), 12);
        let input = RuleList::numbered(&rb.rules);
        let pool = judge.candidates(&input);
        // 2·3·9·2 positions × 21 actions × (interpolated, +L, -L).
        assert_eq!(pool.len(), 108 * 21 * 3);
        let mut few = input.only(&[]);
        for (k, i) in [0, 2, 4000, 5001, 6803].into_iter().enumerate() {
            few.push(RuleId(100 + k), pool[i].rule.clone());
        }
        for rules in [&input, &few] {
            let o = oracle.evaluate(rules).unwrap();
            let s = judge.judge(rules, 12).unwrap();
            assert_eq!((s.successes, s.episodes), (o.successes(), o.episodes()));
            assert_eq!(s.reward.to_bits(), o.reward.to_bits());
        }
    }
}
