//! What forward selection asks about a candidate: its [`Score`] on the first starts of the
//! run, from scratch or from the recorded episodes of a rule-base it extends ([`Base`]).

use super::candidates::{Candidate, grid_candidates, input_axes, large};
use super::table::Record;
use crate::error::Error;
use crate::learn::EpisodeOutcome;
use crate::reduce::{Oracle, Outcome, RuleList, Starts};

/// How a rule-base did on some starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Score {
    /// Episodes that succeeded.
    pub successes: usize,
    /// Episodes run.
    pub episodes: usize,
    /// The mean reward, summed in episode order.
    pub reward: f64,
}

impl Score {
    /// `successes / episodes`.
    pub fn rate(&self) -> f64 {
        self.successes as f64 / self.episodes.max(1) as f64
    }

    /// Whether this is better than `other`: a higher success rate, or the same rate and a
    /// higher mean reward.
    pub fn beats(&self, other: &Score) -> bool {
        self.order(other) == std::cmp::Ordering::Greater
    }

    /// Success rate, then mean reward (a total order: NaN sorts as `f64::total_cmp` says).
    pub(super) fn order(&self, other: &Score) -> std::cmp::Ordering {
        self.rate()
            .total_cmp(&other.rate())
            .then(self.reward.total_cmp(&other.reward))
    }
}

/// How a rule-base did on the held-out starts: over the selection's horizon (the start of
/// each long episode) and over the validation horizon.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Checked {
    /// The first `reduction_horizon` steps of each episode.
    pub short: Score,
    /// The whole episodes, at most `validation_horizon` steps.
    pub long: Score,
    /// Whether it stopped early, once more episodes had failed than holding allows: then
    /// the scores are of the episodes run, and it does not hold.
    pub cut: bool,
}

impl Checked {
    /// The lower of the two success rates.
    pub fn rate(&self) -> f64 {
        self.short.rate().min(self.long.rate())
    }

    /// The lower of the two 95% Wilson intervals' lower ends.
    pub fn lower(&self) -> f64 {
        let low = |s: &Score| crate::interval::wilson_interval(s.successes, s.episodes)[0];
        low(&self.short).min(low(&self.long))
    }
}

/// A judgement in progress: the episodes from starts `0..done` summed in start order.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(super) struct Tally {
    /// Episodes that succeeded.
    pub(super) successes: usize,
    /// The rewards, summed in start order from 0.
    pub(super) total: f64,
    /// The starts judged.
    pub(super) done: usize,
    /// A whole judgement of a judge that judges all starts at once.
    whole: Option<Score>,
}

impl Tally {
    /// Count one more episode.
    pub(super) fn add(&mut self, o: EpisodeOutcome) {
        self.successes += usize::from(o.success);
        self.total += o.reward;
        self.done += 1;
    }

    /// The score so far.
    pub(super) fn score(&self) -> Score {
        self.whole.unwrap_or(Score {
            successes: self.successes,
            episodes: self.done,
            reward: self.total / self.done.max(1) as f64,
        })
    }

    /// The most successes the judgement can end with on `n` starts.
    pub(super) fn best_possible(&self, n: usize) -> usize {
        match self.whole {
            Some(s) => s.successes,
            None => self.successes + n.saturating_sub(self.done),
        }
    }
}

/// The recorded episodes of a rule-base that candidates extend or shrink; empty when the
/// judge records none (then every candidate runs in full).
#[derive(Default)]
pub(super) struct Base(pub(super) Option<Record>);

/// What forward selection asks about a candidate.
pub(super) trait Judge: Sync {
    /// The starts of a full judgement (N).
    fn starts(&self) -> usize;

    /// Double the starts of a full judgement (up to the judge's most): whether they grew.
    fn widen(&self) -> bool {
        false
    }

    /// How `rules` (never empty) do on the first `starts` of the run's starts.
    ///
    /// # Errors
    /// Whatever keeps an episode from running.
    fn judge(&self, rules: &RuleList, starts: usize) -> Result<Score, Error>;

    /// The episodes of `rules` from the first `starts` starts, recorded for
    /// [`Judge::judge_from`].
    ///
    /// # Errors
    /// As [`Judge::judge`].
    fn record(&self, _rules: &RuleList, _starts: usize) -> Result<Base, Error> {
        Ok(Base::default())
    }

    /// Judge `rules` on the starts `tally.done..to` too, knowing the recorded episodes of a
    /// rule-base near them: the same tally as [`Judge::judge`] on `0..to`, usually sooner.
    /// A judge that judges all starts at once does so on the first call.
    ///
    /// # Errors
    /// As [`Judge::judge`].
    fn judge_on(
        &self,
        _base: &Base,
        rules: &RuleList,
        tally: &mut Tally,
        to: usize,
    ) -> Result<(), Error> {
        if tally.whole.is_none() {
            let s = self.judge(rules, to)?;
            *tally = Tally {
                successes: s.successes,
                total: f64::NAN,
                done: to,
                whole: Some(s),
            };
        }
        Ok(())
    }

    /// How `rules` do on the held-out validation starts at the validation horizon, stopping
    /// (cut) once more than `most` episodes failed at either horizon; `None` when the judge
    /// has none.
    ///
    /// # Errors
    /// As [`Judge::judge`].
    fn validate(&self, _rules: &RuleList, _most: Option<usize>) -> Result<Option<Checked>, Error> {
        Ok(None)
    }

    /// The starts a full judgement runs, when the judge knows their seed.
    fn selection(&self) -> Option<Starts> {
        None
    }

    /// The held-out starts of [`Judge::validate`], if the judge has them.
    fn holdout(&self) -> Option<Starts> {
        None
    }

    /// The outcome of the recorded episodes of `base` on all starts (the oracle's), when it
    /// has them.
    fn outcome(&self, _base: &Base) -> Option<Outcome> {
        None
    }

    /// The environment steps simulated so far.
    fn steps(&self) -> u64 {
        0
    }

    /// The candidate rules, in a fixed order (see the module documentation).
    fn candidates(&self, input: &RuleList) -> Vec<Candidate> {
        grid_candidates(&input_axes(input), large(input), |_| None)
    }
}

/// A judge asking the reduction's oracle, always on all its starts (it screens nothing).
pub(super) struct OracleJudge<'a> {
    pub(super) oracle: &'a dyn Oracle,
}

impl Judge for OracleJudge<'_> {
    fn starts(&self) -> usize {
        1
    }

    fn judge(&self, rules: &RuleList, _: usize) -> Result<Score, Error> {
        let o = self.oracle.evaluate(rules)?;
        Ok(Score {
            successes: o.successes(),
            episodes: o.episodes(),
            reward: o.reward,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scores_order_by_success_rate_then_mean_reward() {
        let s = |successes, reward| Score {
            successes,
            episodes: 10,
            reward,
        };
        assert!(s(3, -100.0).beats(&s(2, 50.0)));
        assert!(s(2, 51.0).beats(&s(2, 50.0)));
        assert!(!s(2, 50.0).beats(&s(2, 50.0)));
    }
}
