//! Racing: judge many candidates on the same starts in stages and stop judging those that can
//! no longer matter, without changing which ones come out best.
//!
//! After each stage every candidate has a tally of its first starts. One that would need more
//! successes than its remaining starts can give to reach the `keep`-th best lower bound (the
//! successes so far, which only grow) ranks strictly below at least `keep` others whatever its
//! remaining episodes do, because scores order by the success rate first; it is dropped. So the
//! best `keep` after the last stage are those of judging everyone in full, in the same order,
//! on any thread count. The same holds for a floor of successes (`need`) a candidate must reach
//! to count at all.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use rayon::prelude::*;

use super::judge::{Base, Judge, Tally};
use crate::error::Error;
use crate::reduce::RuleList;

/// One race: the candidates with their tallies, and which are still in it.
pub(super) struct Race {
    /// Per candidate, its tally so far.
    pub(super) tallies: Vec<Tally>,
    /// The candidates still in the race, ascending.
    pub(super) alive: Vec<usize>,
    /// Candidate stages judged so far.
    judged: usize,
}

/// What a race asks besides the candidates: when to stop, and whom to tell of progress.
pub(super) struct Pace<'a> {
    /// Asked before every candidate's stage; `true` ends the race unfinished.
    pub(super) stop: Box<dyn Fn() -> bool + Sync + 'a>,
    /// Told after every candidate's stage: the candidate stages judged so far in this race.
    pub(super) judged: Box<dyn Fn(usize) + Sync + 'a>,
}

impl Race {
    /// A race of `count` candidates, none judged yet.
    pub(super) fn new(count: usize) -> Race {
        Race {
            tallies: vec![Tally::default(); count],
            alive: (0..count).collect(),
            judged: 0,
        }
    }

    /// Judge the candidates still in the race up to each stage end of `stages` (ascending;
    /// the last is the starts the race is decided on), dropping after each stage those that
    /// cannot reach the `keep` best or `need` successes. `false` when `pace.stop` ended it.
    /// O(Σ candidates alive per stage) judgements, in parallel.
    ///
    /// # Errors
    /// An error of the judge.
    pub(super) fn run(
        &mut self,
        judge: &dyn Judge,
        base: &Base,
        lists: &(dyn Fn(usize) -> RuleList + Sync),
        stages: &[usize],
        (keep, need): (usize, usize),
        pace: &Pace<'_>,
    ) -> Result<bool, Error> {
        let n = *stages.last().expect("a stage");
        let stopped = AtomicBool::new(false);
        let judged = AtomicUsize::new(self.judged);
        for &to in stages {
            let tallies = &self.tallies;
            let results: Vec<Option<Tally>> = self
                .alive
                .par_iter()
                .map(|&c| {
                    if stopped.load(Ordering::Relaxed) || (pace.stop)() {
                        stopped.store(true, Ordering::Relaxed);
                        return Ok(None);
                    }
                    let mut t = tallies[c];
                    judge.judge_on(base, &lists(c), &mut t, to)?;
                    (pace.judged)(judged.fetch_add(1, Ordering::Relaxed) + 1);
                    Ok(Some(t))
                })
                .collect::<Result<_, Error>>()?;
            self.judged = judged.load(Ordering::Relaxed);
            if stopped.load(Ordering::Relaxed) {
                return Ok(false);
            }
            for (&c, t) in self.alive.iter().zip(results) {
                self.tallies[c] = t.expect("judged");
            }
            self.cut(keep, need, n);
        }
        Ok(true)
    }

    /// The best `k` candidates still in the race by their scores so far, best first
    /// (candidate order on ties).
    pub(super) fn best(&self, k: usize) -> Vec<usize> {
        let mut order = self.alive.clone();
        order.sort_unstable();
        let tallies = &self.tallies;
        // Stable: equal scores keep candidate order.
        order.sort_by(|&a, &b| tallies[b].score().order(&tallies[a].score()));
        order.truncate(k);
        order
    }

    /// Drop the candidates that cannot reach the `keep`-th best lower bound or `need`
    /// successes on `n` starts. O(alive).
    fn cut(&mut self, keep: usize, need: usize, n: usize) {
        let mut lower: Vec<usize> = self
            .alive
            .iter()
            .map(|&c| self.tallies[c].successes)
            .collect();
        let bar = if keep > 0 && lower.len() > keep {
            let (_, &mut kth, _) = lower.select_nth_unstable_by(keep - 1, |a, b| b.cmp(a));
            kth
        } else {
            0
        };
        let bar = bar.max(need);
        let tallies = &self.tallies;
        self.alive.retain(|&c| tallies[c].best_possible(n) >= bar);
    }
}
