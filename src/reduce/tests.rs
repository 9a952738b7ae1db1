//! The strategies against fake oracles: exact results on constructed cases, the accept test
//! held by every result, k-means reproducibility and thread-count independence.

use super::*;
use crate::model::Compat;

/// One state (values in [-1, 1]) and the action.
fn rule(s: f64, a: f64, q: f64) -> Rule {
    Rule::new(vec![s], a, q)
}

/// Eight rules with distinct q.
fn eight() -> Vec<Rule> {
    let qs = [5.0, -80.0, 20.0, 60.0, -3.0, 90.0, -40.0, 1.0];
    let states = [0.0, 0.05, 0.5, 1.0];
    (0..8)
        .map(|i| rule(states[i / 2], if i % 2 == 0 { -1.0 } else { 1.0 }, qs[i]))
        .collect()
}

fn setup(compat: Compat, tolerance: f64) -> ReduceConfig {
    let criteria = Criteria {
        success_above: 0.0,
        tolerance,
        compat,
        success_rate: None,
        mean_above: None,
    };
    ReduceConfig::new(criteria, vec![(-1.0, 1.0); 3])
        .unwrap()
        .with_seed(3)
}

/// One episode of `steps` and `reward`, successful when the reward is above 0 (the
/// `success_above` of these tests).
fn ep(steps: usize, reward: f64) -> Outcome {
    Outcome::episode(steps, reward, reward > 0.0)
}

/// Succeeds (reward 100, 10 steps) while some rule has q > 50 and some q < -50.
fn needs_extremes(rules: &[Rule]) -> Outcome {
    let ok = rules.iter().any(|r| r.q > 50.0) && rules.iter().any(|r| r.q < -50.0);
    if ok { ep(10, 100.0) } else { ep(3, -100.0) }
}

fn qs(report: &Report) -> Vec<f64> {
    report.rules().iter().map(|r| r.q).collect()
}

fn reduce(rules: &[Rule], s: Strategy, setup: &ReduceConfig, oracle: &dyn Oracle) -> Report {
    run(rules, s, setup, oracle, None).unwrap()
}

/// The accept rule held for the result: rerunning it gives the reported outcome, which
/// passes the strategy's test against the baseline (tolerance 0: strict keeps the reward,
/// allow-better never lowers it).
fn assert_accept_held(report: &Report, setup: &ReduceConfig, oracle: &dyn Oracle) {
    let again = oracle.evaluate(&report.result).unwrap();
    let s = report.strategy;
    assert_eq!(again, report.after, "{s}: the result reruns as reported");
    let (before, c) = (report.before, setup.criteria);
    match s.accept_test() {
        AcceptTest::RewardOnly => assert!(again.reward >= c.success_above, "{s}"),
        test => {
            assert!(again.reward > c.success_above, "{s}: success");
            assert!(again.steps <= before.steps, "{s}: steps");
            if c.tolerance == 0.0 && test == AcceptTest::Strict {
                assert_eq!(again.reward, before.reward, "{s}: reward");
            }
            if c.tolerance == 0.0 {
                assert!(again.reward >= before.reward, "{s}: reward");
            }
        }
    }
    assert!(!report.rules().is_empty(), "{s}");
}

#[test]
fn min_q_removes_by_ascending_abs_q_and_keeps_what_fails() {
    let s = setup(Compat::Reference, 0.0);
    let r = reduce(&eight(), Strategy::MinQ, &s, &needs_extremes);
    assert_eq!(qs(&r), [-80.0, 90.0]);
    assert_eq!(r.trials.len(), 9, "baseline + one trial per rule");
    let order: Vec<RuleId> = r.trials[1..]
        .iter()
        .map(|t| match &t.change {
            Change::Remove { removed, .. } => removed[0],
            c => panic!("{c:?}"),
        })
        .collect();
    let expected = [7, 4, 0, 2, 6, 3, 1, 5].map(RuleId);
    assert_eq!(order, expected);
    assert_accept_held(&r, &s, &needs_extremes);
    let story = r.story(&["s".into()]);
    assert!(
        story.contains("rule #2 (now 1): removal rejected at trial 8"),
        "{story}"
    );
    assert!(story.contains("not successful"), "{story}");
    assert_eq!(
        crate::logs::ReductionLog::from_report(&r)
            .to_csv()
            .lines()
            .take(3)
            .collect::<Vec<_>>(),
        [
            "trial,rules_removed,accepted,steps,reward,rules",
            "1,0,true,10,100,8",
            "2,1,true,10,100,7"
        ]
    );
}

#[test]
fn max_q_starts_from_the_largest() {
    let s = setup(Compat::Reference, 0.0);
    let r = reduce(&eight(), Strategy::MaxQ, &s, &needs_extremes);
    assert_eq!(qs(&r), [-80.0, 60.0]);
    assert_eq!(r.trials.len(), 9);
    assert_accept_held(&r, &s, &needs_extremes);
}

#[test]
fn reference_mode_needs_equal_steps_for_min_q_clean_mode_fewer_is_enough() {
    // Removing rule q = 1 shortens the episode but keeps the reward.
    let oracle = |rules: &[Rule]| {
        let mut o = needs_extremes(rules);
        if o.reward > 0.0 && !rules.iter().any(|r| r.q == 1.0) {
            o.steps = 9;
        }
        o
    };
    let r = reduce(
        &eight(),
        Strategy::MinQ,
        &setup(Compat::Reference, 0.0),
        &oracle,
    );
    assert_eq!(r.trials[1].verdict, Verdict::StepsChanged);
    assert_eq!(qs(&r), [-80.0, 90.0, 1.0]);
    let r = reduce(
        &eight(),
        Strategy::MinQ,
        &setup(Compat::Clean, 0.0),
        &oracle,
    );
    assert_eq!(r.trials[1].verdict, Verdict::Accepted);
    assert_eq!(qs(&r), [-80.0, 90.0]);
    // Strategy 3 never needs equal steps.
    let r = reduce(
        &eight(),
        Strategy::HalfGroupRemoval,
        &setup(Compat::Reference, 0.0),
        &oracle,
    );
    assert_eq!(qs(&r), [-80.0, 90.0]);
}

#[test]
fn tolerance_decides_how_far_the_reward_may_move_and_prev_follows_accepts() {
    // Every removed rule costs 1 reward.
    let oracle = |rules: &[Rule]| {
        let mut o = needs_extremes(rules);
        o.reward -= (8 - rules.len()) as f64;
        o
    };
    let r = reduce(
        &eight(),
        Strategy::MinQ,
        &setup(Compat::Clean, 0.0),
        &oracle,
    );
    assert_eq!(r.rules().len(), 8);
    assert!(
        r.trials[1..]
            .iter()
            .all(|t| matches!(t.verdict, Verdict::RewardChanged | Verdict::Failed))
    );
    // Tolerance 1: each step moves by 1 from the previous accept, so all six go.
    let r = reduce(
        &eight(),
        Strategy::MinQ,
        &setup(Compat::Clean, 1.0),
        &oracle,
    );
    assert_eq!(qs(&r), [-80.0, 90.0]);
    assert_eq!(r.after.reward, 94.0);
    let r = reduce(
        &eight(),
        Strategy::MinQ,
        &setup(Compat::Clean, f64::INFINITY),
        &oracle,
    );
    assert_eq!(qs(&r), [-80.0, 90.0]);
}

#[test]
fn half_group_removes_the_low_group_then_singles_then_falls_back_to_min_q() {
    let s = setup(Compat::Reference, 0.0);
    let r = reduce(&eight(), Strategy::HalfGroupRemoval, &s, &needs_extremes);
    assert_eq!(qs(&r), [-80.0, 90.0]);
    let removed: Vec<usize> = r.trials[1..]
        .iter()
        .map(|t| t.rules_removed() as usize)
        .collect();
    // {5, 20, 3, 40, 1}; {60}; {-80} and {90} fail as singles; MIN_Q retries both.
    assert_eq!(removed, [5, 1, 1, 1, 1, 1]);
    assert_eq!(
        r.trials[1].change,
        Change::Remove {
            removed: [7, 6, 4, 2, 0].map(RuleId).to_vec(),
            added: vec![]
        },
        "scanned from the last index"
    );
    assert_accept_held(&r, &s, &needs_extremes);
}

#[test]
fn build_min_and_max_q_adds_extremes_until_it_passes() {
    let s = setup(Compat::Reference, 0.0);
    let r = reduce(&eight(), Strategy::BuildMinAndMaxQ, &s, &needs_extremes);
    assert_eq!(qs(&r), [-80.0, 90.0], "input order");
    assert_eq!(r.trials.len(), 2);
    // Needs the two rules nearest 0: two more rounds.
    let oracle = |rules: &[Rule]| {
        let ok = rules.iter().any(|r| r.q == 1.0);
        ep(10, if ok { 100.0 } else { -1.0 })
    };
    let r = reduce(&eight(), Strategy::BuildMinAndMaxQ, &s, &oracle);
    assert_eq!(r.rules().len(), 8);
    assert_eq!(r.trials.len(), 5);
    assert_eq!(r.trials[4].verdict, Verdict::Accepted);
}

#[test]
fn a_strategy_that_finds_nothing_keeps_the_input() {
    let oracle = |rules: &[Rule]| ep(10, if rules == eight() { 1.0 } else { -1.0 });
    let s = setup(Compat::Clean, 0.0);
    for strategy in Strategy::ALL {
        let r = reduce(&eight(), strategy, &s, &oracle);
        assert_eq!(r.rules(), &eight()[..], "{strategy}");
        assert_eq!(r.after, r.before, "{strategy}");
    }
}

#[test]
fn empty_candidates_fail_without_an_episode() {
    let counter = std::sync::atomic::AtomicUsize::new(0);
    let calls = &counter;
    let oracle = move |rules: &[Rule]| {
        assert!(!rules.is_empty());
        calls.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        ep(1, 1.0)
    };
    let r = reduce(
        &eight(),
        Strategy::MinQ,
        &setup(Compat::Clean, 0.0),
        &oracle,
    );
    assert_eq!(r.rules().len(), 1);
    let last = r.trials.last().unwrap();
    assert_eq!((last.verdict, last.outcome), (Verdict::Empty, None));
    assert_eq!(counter.load(std::sync::atomic::Ordering::Relaxed), 8);
    assert!(
        run(
            &[],
            Strategy::MinQ,
            &setup(Compat::Clean, 0.0),
            &oracle,
            None
        )
        .is_err()
    );
}

/// Two states; rules 0-3 have duplicates of their positions among 4-7, 8-9 are unique.
fn with_duplicates() -> Vec<Rule> {
    let p = |i: usize| vec![i as f64 * 0.2 - 0.9, 0.0];
    let mut v: Vec<Rule> = (0..4)
        .map(|i| Rule::new(p(i), 1.0, 10.0 * (i + 1) as f64))
        .collect();
    v.extend((0..4).map(|i| Rule::new(p(i), 1.0, -(i as f64) - 1.0)));
    v.push(Rule::new(vec![0.9, 0.9], -1.0, 70.0));
    v.push(Rule::new(vec![0.9, -0.9], -1.0, -70.0));
    v
}

fn setup2(compat: Compat) -> ReduceConfig {
    setup(compat, 0.0)
}

/// Succeeds while the rules cover every position of the input (antecedent-wise).
fn covers(input: Vec<Rule>) -> impl Fn(&[Rule]) -> Outcome + Sync {
    move |rules: &[Rule]| {
        let ok = input
            .iter()
            .all(|x| rules.iter().any(|r| r.same_position(x)));
        ep(5, if ok { 1.0 } else { -1.0 })
    }
}

#[test]
fn eliminate_duplicated_keeps_one_rule_per_position() {
    let input = with_duplicates();
    let oracle = covers(input.clone());
    let s = setup2(Compat::Clean);
    let first = reduce(&input, Strategy::EliminateDuplicatedFirst, &s, &oracle);
    assert_eq!(qs(&first), [10.0, 20.0, 30.0, 40.0, 70.0, -70.0]);
    let min = reduce(&input, Strategy::EliminateDuplicatedMinQ, &s, &oracle);
    assert_eq!(qs(&min), [-1.0, -2.0, -3.0, -4.0, 70.0, -70.0]);
    assert!(matches!(
        min.events[0],
        Event::Reordered { after_trial: 1, .. }
    ));
    let max = reduce(&input, Strategy::EliminateDuplicatedMaxQ, &s, &oracle);
    assert_eq!(qs(&max), [70.0, -70.0, 40.0, 30.0, 20.0, 10.0]);
    let mean = reduce(&input, Strategy::EliminateDuplicatedMergeMean, &s, &oracle);
    assert_eq!(qs(&mean), [70.0, -70.0, 4.5, 9.0, 13.5, 18.0]);
    assert_eq!(
        mean.rules()[2].comments,
        ["mean of rules #1, #5 (eliminate-duplicated-merge-mean)"]
    );
    for r in [&first, &min, &max, &mean] {
        assert_accept_held(r, &s, &oracle);
    }
}

#[test]
fn eliminate_similar_removes_neighbours_within_the_distance() {
    // States 0.06 apart in a row; success while every input state has a rule within 0.07.
    let input: Vec<Rule> = (0..6)
        .map(|i| Rule::new(vec![i as f64 * 0.06, 0.0], 1.0, i as f64 + 1.0))
        .collect();
    let points = input.clone();
    let oracle = move |rules: &[Rule]| {
        let ok = points
            .iter()
            .all(|x| rules.iter().any(|r| rules::state_distance(r, x) <= 0.07));
        ep(1, if ok { 1.0 } else { -1.0 })
    };
    let s = setup2(Compat::Clean);
    // Each kept rule takes its right neighbour with it.
    let r = reduce(&input, Strategy::EliminateSimilarFirst, &s, &oracle);
    assert_eq!(qs(&r), [1.0, 3.0, 5.0]);
    assert_accept_held(&r, &s, &oracle);
    // {0, 0.06} merge into 0.03; {0.12, 0.18, 0.03} fails; {0.12, 0.18, 0.24} merges.
    let mean = reduce(&input, Strategy::EliminateSimilarMergeMean, &s, &oracle);
    assert_eq!(qs(&mean), [6.0, 1.5, 4.0]);
    assert_accept_held(&mean, &s, &oracle);
}

#[test]
fn antecedent_redundancy_sets_dont_care_and_can_hand_over() {
    // Success while the rule with q = 90 still cares about the state.
    let oracle = |rules: &[Rule]| {
        let ok = rules.iter().any(|r| r.q == 90.0 && !r.states[0].is_nan());
        ep(2, if ok { 1.0 } else { -1.0 })
    };
    let s = setup(Compat::Clean, 0.0);
    let r = reduce(&eight(), Strategy::AntecedentRedundancy, &s, &oracle);
    let nan: Vec<bool> = r.rules().iter().map(|r| r.states[0].is_nan()).collect();
    // Rules 0-1 (state 0) and 2-3 (0.05) are within 0.1 of each other and go together; 4-5
    // (0.5) hold the q = 90 rule and are rejected; 6-7 (1.0) go.
    assert_eq!(nan, [true, true, true, true, false, false, true, true]);
    assert_eq!(
        r.trials.len(),
        1 + 4,
        "NaN pairs are skipped without an episode"
    );
    let then = s
        .clone()
        .with_then(Strategy::EliminateDuplicatedFirst)
        .unwrap();
    let r2 = reduce(&eight(), Strategy::AntecedentRedundancy, &then, &oracle);
    assert_eq!(r2.secondary, Some(Strategy::EliminateDuplicatedFirst));
    assert!(r2.rules().len() < 8);
    assert_accept_held(&r2, &then, &oracle);
    assert!(s.with_then(Strategy::MinQ).is_err());
}

#[test]
fn the_configuration_refuses_what_no_reduction_can_use() {
    let criteria = |success_above, tolerance| Criteria {
        success_above,
        tolerance,
        compat: Compat::Clean,
        success_rate: None,
        mean_above: None,
    };
    let bounds = || vec![(-1.0, 1.0)];
    assert!(ReduceConfig::new(criteria(0.0, f64::INFINITY), bounds()).is_ok());
    assert!(ReduceConfig::new(criteria(f64::NAN, 0.0), bounds()).is_err());
    assert!(ReduceConfig::new(criteria(0.0, -1.0), bounds()).is_err());
    assert!(ReduceConfig::new(criteria(0.0, 0.0), vec![(1.0, -1.0)]).is_err());
    let c = ReduceConfig::new(criteria(0.0, 0.0), bounds()).unwrap();
    assert_eq!(c.similar_distance(), ReduceConfig::DEFAULT_SIMILAR_DISTANCE);
    assert!(c.clone().with_similar_distance(0.0).is_err());
    assert_eq!(
        c.with_similar_distance(0.5).unwrap().similar_distance(),
        0.5
    );
}

#[test]
fn an_observer_can_stop_a_reduction_after_the_trials_that_ran() {
    struct StopAfter(std::sync::atomic::AtomicUsize);
    impl TrialObserver for StopAfter {
        fn trial(&self, _: &Trial, _: usize) {
            self.0.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
        }
        fn stop_requested(&self) -> bool {
            self.0.load(std::sync::atomic::Ordering::SeqCst) >= 3
        }
    }
    let s = setup(Compat::Reference, 0.0);
    let full = reduce(&eight(), Strategy::MinQ, &s, &needs_extremes);
    let stop = StopAfter(0.into());
    let r = run(&eight(), Strategy::MinQ, &s, &needs_extremes, Some(&stop)).unwrap();
    assert!(r.stopped() && !full.stopped());
    let n = r.trials.len();
    assert!((3..full.trials.len()).contains(&n), "{n} trials");
    assert_eq!(
        r.trials[..],
        full.trials[..n],
        "the same trials, in the same order"
    );
}

/// 24 rules over two states with q spread out.
fn many() -> Vec<Rule> {
    (0..24)
        .map(|i| {
            let s1 = (i % 4) as f64 * 0.5 - 0.75;
            let s2 = (i / 4 % 3) as f64 * 0.8 - 0.8;
            let a = if i < 12 { -1.0 } else { 1.0 };
            let q = ((i * 37) % 23) as f64 * 10.0 - 110.0;
            Rule::new(vec![s1, s2], a, q)
        })
        .collect()
}

#[test]
fn every_strategy_passes_its_accept_test() {
    let s = setup2(Compat::Reference);
    for strategy in Strategy::ALL {
        let r = reduce(&many(), strategy, &s, &needs_extremes);
        assert_accept_held(&r, &s, &needs_extremes);
        let dont_care = r
            .rules()
            .iter()
            .any(|x| x.states.iter().any(|v| v.is_nan()));
        assert!(
            r.rules().len() < 24 || dont_care,
            "{strategy} reduced nothing"
        );
    }
}

#[test]
fn kmeans_strategies_are_reproducible_for_a_seed() {
    let s = setup2(Compat::Clean);
    for strategy in Strategy::ALL.into_iter().filter(|s| !s.deterministic()) {
        let a = reduce(&many(), strategy, &s, &needs_extremes);
        let b = reduce(&many(), strategy, &s, &needs_extremes);
        assert_eq!(format!("{a:?}"), format!("{b:?}"), "{strategy}");
    }
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let s = setup2(Compat::Clean);
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    let (one, two) = (pool(1), pool(2));
    for strategy in Strategy::ALL {
        for oracle in [&needs_extremes as &dyn Oracle, &covers(many())] {
            let a = one.install(|| reduce(&many(), strategy, &s, oracle));
            let b = two.install(|| reduce(&many(), strategy, &s, oracle));
            assert_eq!(format!("{a:?}"), format!("{b:?}"), "{strategy}");
        }
    }
    let all1 = one.install(|| run_all(&many(), &s, &needs_extremes));
    let all2 = two.install(|| run_all(&many(), &s, &needs_extremes));
    for ((s1, r1, _), (s2, r2, _)) in all1.iter().zip(&all2) {
        assert_eq!(s1, s2);
        assert_eq!(format!("{r1:?}"), format!("{r2:?}"));
    }
}

#[test]
fn hierarchical_collects_extremes_until_the_reward_is_good() {
    let s = setup2(Compat::Clean);
    let r = reduce(&many(), Strategy::ClusterHierarchical, &s, &needs_extremes);
    assert_accept_held(&r, &s, &needs_extremes);
    assert!(r.rules().iter().any(|x| x.q > 50.0));
    assert!(
        r.trials
            .iter()
            .skip(1)
            .all(|t| matches!(t.change, Change::Build { .. }))
    );
}

#[test]
fn min_q_ends_exactly_at_its_iteration_cap() {
    // |RB| + 1 iterations are exactly enough: the cap is not what stopped it.
    let oracle = |_: &[Rule]| ep(1, 1.0);
    let r = reduce(
        &eight(),
        Strategy::MinQ,
        &setup(Compat::Clean, 0.0),
        &oracle,
    );
    assert_eq!(r.trials.len(), 9);
    assert_eq!(r.rules().len(), 1);
    assert!(r.events.is_empty(), "{:?}", r.events);
}

/// Four episodes: one per rule among the four largest |q| that is left (each "holds" one
/// start), reward 10 per success and -10 per failure, 5 steps each; `extra` steps per
/// episode for every rule left (more rules, longer episodes: steps are not judged).
fn four_starts(rules: &[Rule]) -> Outcome {
    let holds = |q: f64| rules.iter().any(|r| r.q == q);
    let episodes: Vec<crate::learn::EpisodeOutcome> = [90.0, -80.0, 60.0, -40.0]
        .into_iter()
        .map(|q| {
            let success = holds(q);
            crate::learn::EpisodeOutcome {
                steps: 5 + rules.len(),
                reward: if success { 10.0 } else { -10.0 },
                success,
            }
        })
        .collect();
    Outcome::over(&episodes).unwrap()
}

fn starts_setup(tolerance: f64, success_rate: Option<f64>) -> ReduceConfig {
    let criteria = Criteria {
        success_above: 0.0,
        tolerance,
        compat: Compat::Reference,
        success_rate,
        mean_above: None,
    };
    ReduceConfig::new(criteria, vec![(-1.0, 1.0); 3]).unwrap()
}

#[test]
fn many_starts_accept_a_candidate_while_its_success_rate_holds() {
    let r = reduce(
        &eight(),
        Strategy::MinQ,
        &starts_setup(f64::INFINITY, None),
        &four_starts,
    );
    assert_eq!((r.before.episodes(), r.before.successes()), (4, 4));
    assert_eq!(qs(&r), [-80.0, 60.0, 90.0, -40.0]);
    // The four needed rules were refused for the rate alone; fewer steps or more do not
    // matter (the reference's steps tests do not apply).
    let refused = r
        .trials
        .iter()
        .filter(|t| t.verdict == Verdict::SuccessRateFell)
        .count();
    assert_eq!(refused, 4);
    assert_eq!(r.after.successes(), 4);
    assert_eq!(r.after.mean_steps(), 9.0);
    assert!(r.story(&["s".into()]).contains(
        "removal rejected at trial 9: success 3/4, mean 8 steps, mean reward 5, a lower success rate than required"
    ));
    let csv = crate::logs::ReductionLog::from_report(&r).to_csv();
    assert!(
        csv.starts_with(&format!(
            "{}\n1,0,true,13,10,8,4,4\n",
            crate::logs::REDUCTION_STARTS_HEADER
        )),
        "{csv}"
    );
    // A rate set by hand: half the starts may go; a tolerance of 0 then refuses the lower
    // mean reward.
    let half = reduce(
        &eight(),
        Strategy::MinQ,
        &starts_setup(f64::INFINITY, Some(0.5)),
        &four_starts,
    );
    assert_eq!(half.rules().len(), 2);
    assert_eq!(half.after.success_rate(), 0.5);
    let exact = reduce(
        &eight(),
        Strategy::MinQ,
        &starts_setup(0.0, Some(0.5)),
        &four_starts,
    );
    assert_eq!(exact.rules().len(), 4);
    assert!(
        exact
            .trials
            .iter()
            .any(|t| t.verdict == Verdict::RewardChanged)
    );
}

/// `reduction_mean_above` refuses a candidate whose mean reward falls below it, even where
/// the success rate would allow it: with the rate 0.5 two of the four rules could go, but
/// two successes of four have the mean reward 0.
#[test]
fn many_starts_refuse_a_mean_reward_below_reduction_mean_above() {
    let mut config = starts_setup(f64::INFINITY, Some(0.5));
    config.criteria.mean_above = Some(5.0);
    let r = reduce(&eight(), Strategy::MinQ, &config, &four_starts);
    assert_eq!(r.rules().len(), 3);
    assert_eq!(r.after.successes(), 3);
    assert_eq!(r.after.reward, 5.0);
    let refused: Vec<&Trial> = r
        .trials
        .iter()
        .filter(|t| t.verdict == Verdict::MeanBelow)
        .collect();
    assert!(!refused.is_empty());
    assert!(refused.iter().all(|t| t.outcome.unwrap().reward < 5.0));
    // Above what the input reaches (a mean of 10), the input's mean is kept instead: the
    // four rules that hold a start each stay, the others go.
    config.criteria.mean_above = Some(20.0);
    let kept = reduce(&eight(), Strategy::MinQ, &config, &four_starts);
    assert_eq!(qs(&kept), [-80.0, 60.0, 90.0, -40.0]);
    assert_eq!(kept.after.reward, 10.0);
    // A mean that is not finite is refused when the configuration is built.
    let mut bad = starts_setup(0.0, None).criteria();
    bad.mean_above = Some(f64::NAN);
    let err = ReduceConfig::new(bad, vec![(-1.0, 1.0); 3]).unwrap_err();
    assert_eq!(
        err.message(),
        "`reduction_mean_above` must be a finite number, got nan"
    );
}

#[test]
fn one_episode_outcomes_are_the_episode_bit_for_bit() {
    let e = crate::learn::EpisodeOutcome {
        steps: 412,
        reward: -0.0,
        success: false,
    };
    let one = Outcome::over(&[e]).unwrap();
    assert_eq!(one, Outcome::from(e));
    assert_eq!(one.reward.to_bits(), (-0.0f64).to_bits());
    assert_eq!(one.to_string(), "412 steps, reward -0");
    assert!(Outcome::over(&[]).is_none());
    let f = crate::learn::EpisodeOutcome {
        steps: 3,
        reward: 1.5,
        success: true,
    };
    let two = Outcome::over(&[e, f, f]).unwrap();
    assert_eq!(
        (two.episodes(), two.successes(), two.total_steps()),
        (3, 2, 418)
    );
    assert_eq!((two.steps, two.mean_reward()), (139, 1.0));
    assert!(
        ReduceConfig::new(
            Criteria {
                success_rate: Some(1.5),
                mean_above: None,
                ..starts_setup(0.0, None).criteria()
            },
            vec![]
        )
        .is_err()
    );
}
