//! The frame of docs/friq-spec.md 5: the baseline iteration, the accept test, the iteration cap,
//! and the driver that runs a strategy's plan against the evaluation oracle.
//!
//! A strategy is a [`Plan`]: a state machine that proposes the next candidate rule-base from the
//! current (last accepted) one and learns the verdict. Because a rejected candidate leaves the
//! current rule-base unchanged, the candidates that would follow a run of rejections are known
//! in advance: the driver clones the plan, lets the clone assume rejections, evaluates those
//! candidates at once on rayon, and then replays the verdicts in order, discarding everything
//! after the first accept. Decisions are therefore exactly the sequential ones, for any thread
//! count; only wasted work varies (the width starts at 1 and doubles after a batch without an
//! accept, up to twice the thread count).

use rayon::prelude::*;

use super::report::{Change, Event, Trial, Verdict};
use super::rules::RuleList;
use super::strategy::{AcceptTest, Strategy};
use super::{Criteria, Oracle, Outcome, TrialObserver};
use crate::error::Error;
use crate::learn::episode::succeeded;
use crate::model::Compat;

/// What a plan does next.
pub(crate) enum Step {
    /// Test this candidate.
    Test(Candidate),
    /// Reorder the current rule-base without a test (the |q| sorts of strategies 7, 8, 11, 12).
    Reorder(RuleList, String),
    /// The strategy has finished.
    Done,
}

/// A candidate rule-base and what it changes.
#[derive(Debug, Clone)]
pub(crate) struct Candidate {
    pub rules: RuleList,
    pub change: Change,
}

/// Read-only inputs every plan may use.
#[derive(Debug, Clone)]
pub(crate) struct Context {
    /// The k-means seed (reseeded for every clustering, docs/friq-spec.md 5 "rng(3)").
    pub seed: u64,
    /// Universe bounds of every antecedent dimension (states, then action), for clipping.
    pub bounds: Vec<(f64, f64)>,
    /// The similar-rule distance (0.1 in the framework).
    pub similar: f64,
    /// The strategy (6-13) antecedent-redundancy hands over to.
    pub secondary: Option<Strategy>,
    /// The first id free for rules a strategy creates (the input length).
    pub first_new_id: usize,
}

/// A strategy as a state machine. `propose` must be a pure function of the plan's state and
/// the current rule-base, so that a clone replays the same proposals (see the module docs).
pub(crate) trait Plan: PlanClone + Send + Sync {
    /// The next step, given the current (last accepted) rule-base.
    fn propose(&mut self, current: &RuleList, ctx: &Context) -> Step;
    /// The verdict on the candidate of the last `Step::Test`.
    fn resolve(&mut self, accepted: bool);
}

/// Cloning a boxed plan.
pub(crate) trait PlanClone {
    fn boxed(&self) -> Box<dyn Plan>;
}

impl<T: Plan + Clone + 'static> PlanClone for T {
    fn boxed(&self) -> Box<dyn Plan> {
        Box::new(self.clone())
    }
}

/// The state of one reduction run.
pub(crate) struct Frame<'a> {
    evaluator: &'a dyn Oracle,
    observer: Option<&'a dyn TrialObserver>,
    test: AcceptTest,
    equal_steps: bool,
    criteria: Criteria,
    cap: usize,
    pub current: RuleList,
    /// Whether `current` was tested as it stands (a reorder makes it untested).
    tested: bool,
    /// The last tested rule-base while `current` is an untested reorder of it.
    fallback: RuleList,
    prev: f64,
    steps_inc: usize,
    /// With many starts (docs/friq-spec.md 9), the success rate a candidate must reach:
    /// `reduction_success_rate`, else the input's. `None`: the reference test.
    required_rate: Option<f64>,
    /// `reduction_mean_above`, or the input's mean reward when that is lower: the mean reward
    /// a candidate must keep. `None`: no such test.
    required_mean: Option<f64>,
    pub before: Outcome,
    pub after: Outcome,
    pub trials: Vec<Trial>,
    pub events: Vec<Event>,
}

impl<'a> Frame<'a> {
    /// Iteration 1: run the unchanged rule-base to set prev and steps_inc (\[C\], docs/friq-spec.md 5).
    pub fn start(
        strategy: Strategy,
        criteria: Criteria,
        input: RuleList,
        evaluator: &'a dyn Oracle,
        observer: Option<&'a dyn TrialObserver>,
    ) -> Result<Frame<'a>, Error> {
        let before = evaluator.evaluate(&input)?;
        let mut frame = Frame {
            evaluator,
            observer,
            test: strategy.accept_test(),
            equal_steps: criteria.compat == Compat::Reference && strategy.c_equal_steps(),
            criteria,
            cap: strategy.iteration_cap(input.len()),
            fallback: RuleList::default(),
            current: input,
            tested: true,
            prev: before.reward,
            steps_inc: before.steps,
            required_rate: criteria
                .judges_starts(&before)
                .then(|| criteria.success_rate.unwrap_or(before.success_rate())),
            required_mean: criteria.mean_above.map(|m| m.min(before.reward)),
            before,
            after: before,
            trials: Vec::new(),
            events: Vec::new(),
        };
        let n = frame.current.len();
        frame.record(Change::Baseline, n, n, Some(before), Verdict::Baseline);
        Ok(frame)
    }

    /// Drive a plan to its end (or the iteration cap), then check an untested result.
    pub fn run(&mut self, mut plan: Box<dyn Plan>, ctx: &Context) -> Result<(), Error> {
        let max_width = match rayon::current_num_threads() {
            1 => 1,
            n => 2 * n,
        };
        let mut width = 1;
        loop {
            if self.observer.is_some_and(|o| o.stop_requested()) {
                self.events.push(Event::Stopped);
                break;
            }
            let remaining = self.cap.saturating_sub(self.trials.len());
            if remaining == 0 {
                if !matches!(plan.boxed().propose(&self.current, ctx), Step::Done) {
                    self.events.push(Event::CapReached(self.cap));
                }
                break;
            }
            let batch = self.next_batch(&mut plan, ctx, width.min(remaining));
            if batch.is_empty() {
                break;
            }
            let outcomes = self.evaluate(&batch);
            let mut accepted = false;
            for ((candidate, state), outcome) in batch.into_iter().zip(outcomes) {
                accepted = self.decide(candidate, outcome?);
                plan = state;
                plan.resolve(accepted);
                if accepted {
                    break;
                }
            }
            width = if accepted {
                1
            } else {
                (2 * width).min(max_width)
            };
        }
        self.check_untested()
    }

    /// Up to `width` candidates: the plan's next one, then those that follow if each is rejected.
    /// A reorder at the head is applied to the current rule-base and taken by the real plan.
    fn next_batch(
        &mut self,
        plan: &mut Box<dyn Plan>,
        ctx: &Context,
        width: usize,
    ) -> Vec<(Candidate, Box<dyn Plan>)> {
        let mut batch = Vec::new();
        let mut sim = plan.boxed();
        while batch.len() < width {
            match sim.propose(&self.current, ctx) {
                Step::Done => break,
                Step::Reorder(_, _) if !batch.is_empty() => break,
                Step::Reorder(list, why) => {
                    if self.tested {
                        self.fallback = std::mem::take(&mut self.current);
                    }
                    self.current = list;
                    self.tested = false;
                    self.events.push(Event::Reordered {
                        after_trial: self.trials.len(),
                        why,
                    });
                    *plan = sim.boxed();
                }
                Step::Test(candidate) => {
                    batch.push((candidate, sim.boxed()));
                    sim.resolve(false);
                }
            }
        }
        batch
    }

    /// The episodes of a batch, in parallel when there is more than one. An empty rule-base is
    /// not run: it fails (docs/friq-spec.md 5).
    fn evaluate(
        &self,
        batch: &[(Candidate, Box<dyn Plan>)],
    ) -> Vec<Result<Option<Outcome>, Error>> {
        let one = |(c, _): &(Candidate, Box<dyn Plan>)| -> Result<Option<Outcome>, Error> {
            if c.rules.is_empty() {
                Ok(None)
            } else {
                self.evaluator.evaluate(&c.rules).map(Some)
            }
        };
        if batch.len() == 1 {
            vec![one(&batch[0])]
        } else {
            batch.par_iter().map(one).collect()
        }
    }

    /// Judge one candidate, log the trial and, on accept, make it current.
    fn decide(&mut self, candidate: Candidate, outcome: Option<Outcome>) -> bool {
        let verdict = match outcome {
            None => Verdict::Empty,
            Some(o) => self.judge(o),
        };
        let before = self.current.len();
        let after = candidate.rules.len();
        let accepted = verdict == Verdict::Accepted;
        if accepted {
            let o = outcome.expect("an accepted candidate ran");
            self.current = candidate.rules;
            self.tested = true;
            self.prev = o.reward;
            self.after = o;
        }
        self.record(candidate.change, before, after, outcome, verdict);
        accepted
    }

    /// The accept test: the reference's one-episode test, or with many starts the success
    /// rate and the mean reward ([`Frame::judge_starts`]).
    fn judge(&self, o: Outcome) -> Verdict {
        match self.required_rate {
            None => self.judge_episode(o),
            Some(rate) => self.judge_starts(o, rate),
        }
    }

    /// The accept test with many starts (docs/friq-spec.md 9): a success rate of at least
    /// `rate`, a mean reward of at least `reduction_mean_above` when it is set (or of the
    /// input's, when the input misses it), and a mean reward within the tolerance of the
    /// last accepted one (or better,
    /// for the strategies that allow it). Strategy 22 asks for the success rate only, as its
    /// reference test asks for success only (Q19). Steps are not compared: over random
    /// starts their mean says little that the success rate does not.
    fn judge_starts(&self, o: Outcome, rate: f64) -> Verdict {
        if o.success_rate() < rate {
            return Verdict::SuccessRateFell;
        }
        if self.required_mean.is_some_and(|m| o.reward < m) {
            return Verdict::MeanBelow;
        }
        if self.test == AcceptTest::RewardOnly {
            return Verdict::Accepted;
        }
        self.judge_reward(o.reward)
    }

    /// The accept test of docs/friq-spec.md 5 (and Q19 for strategy 22, Q20 for \[C\]'s steps).
    fn judge_episode(&self, o: Outcome) -> Verdict {
        let c = &self.criteria;
        if self.test == AcceptTest::RewardOnly {
            return if o.reward >= c.success_above {
                Verdict::Accepted
            } else {
                Verdict::Failed
            };
        }
        if !succeeded(o.reward, c.success_above) {
            return Verdict::Failed;
        }
        if self.equal_steps && o.steps != self.steps_inc {
            return Verdict::StepsChanged;
        }
        if o.steps > self.steps_inc {
            return Verdict::StepsExceeded;
        }
        self.judge_reward(o.reward)
    }

    /// |prev - reward| <= tol, or (allow_better and prev <= reward) (docs/friq-spec.md 5).
    fn judge_reward(&self, reward: f64) -> Verdict {
        let better = self.test == AcceptTest::AllowBetter && self.prev <= reward;
        if better || (self.prev - reward).abs() <= self.criteria.tolerance {
            Verdict::Accepted
        } else {
            Verdict::RewardChanged
        }
    }

    fn record(
        &mut self,
        change: Change,
        rules_before: usize,
        rules: usize,
        outcome: Option<Outcome>,
        verdict: Verdict,
    ) {
        let trial = Trial {
            number: self.trials.len() + 1,
            change,
            rules_before,
            rules,
            outcome,
            verdict,
        };
        if let Some(o) = self.observer {
            o.trial(&trial, self.current.len());
        }
        self.trials.push(trial);
    }

    /// \[M\] runs one more test episode after saving; the port does so only when the result was
    /// reordered after its last test, and keeps the last tested rule-base if it fails.
    fn check_untested(&mut self) -> Result<(), Error> {
        if self.tested {
            return Ok(());
        }
        let candidate = Candidate {
            rules: self.current.clone(),
            change: Change::Check,
        };
        let outcome = self.evaluator.evaluate(&candidate.rules)?;
        if !self.decide(candidate, Some(outcome)) {
            self.current = std::mem::take(&mut self.fallback);
            self.events.push(Event::KeptLastTested);
        }
        Ok(())
    }
}
