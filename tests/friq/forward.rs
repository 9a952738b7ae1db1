//! Forward selection (strategy 23, docs/friq-spec.md 9): with a fake oracle it adds the rule
//! that improves most and stops when the task is solved; on cart-pole it meets the goal of
//! issue 21 (at most 4 rules, validated on held-out starts, at least 97% of 500 fresh starts at
//! 1000 steps and 95% at 10,000).

use friq::model::{Compat, Rule};
use friq::unstable::reduce;
use friq::workflow::EpisodeOutcome;
use friq::workflow::reduction::{Criteria, Outcome, Progress, Stage};
use friq::{ReduceConfig, Strategy};

use crate::cli::friq_ok;

/// One state dimension x in {0, 1, 2}, actions {0, 1}: a rule at every position, q = ±5
/// (negative at x = 1, and at `negative` too).
fn input(negative: Option<(f64, f64)>) -> Vec<Rule> {
    let mut rules = Vec::new();
    for x in [0.0, 1.0, 2.0] {
        for a in [0.0, 1.0] {
            let q = if x == 1.0 || negative == Some((x, a)) {
                -5.0
            } else {
                5.0
            };
            rules.push(Rule::new(vec![x], a, q));
        }
    }
    rules
}

/// The fake task: three "episodes", episode i succeeds when the rule `GOOD[i]` (position and
/// sign of q) is in the rule-base; the reward adds `WEIGHT[i]` per good rule and 0.5 for the
/// bonus rule, which solves nothing.
const GOOD: [(f64, f64, f64); 3] = [(1.0, 0.0, -1.0), (0.0, 0.0, 1.0), (2.0, 0.0, 1.0)];
const WEIGHT: [f64; 3] = [3.0, 2.0, 1.0];
const BONUS: (f64, f64, f64) = (2.0, 1.0, -1.0);

fn has(rules: &[Rule], (x, a, sign): (f64, f64, f64)) -> bool {
    rules
        .iter()
        .any(|r| r.states[0] == x && r.action == a && r.q.signum() == sign)
}

fn fake(rules: &[Rule]) -> Outcome {
    let bonus = if has(rules, BONUS) { 0.5 } else { 0.0 };
    let reward: f64 = GOOD
        .iter()
        .zip(WEIGHT)
        .filter(|(g, _)| has(rules, **g))
        .map(|(_, w)| w)
        .sum::<f64>()
        + bonus;
    let episodes: Vec<EpisodeOutcome> = GOOD
        .iter()
        .map(|&g| EpisodeOutcome {
            steps: 10,
            reward,
            success: has(rules, g),
        })
        .collect();
    Outcome::over(&episodes).expect("three episodes")
}

fn config(success_rate: Option<f64>) -> ReduceConfig {
    let criteria = Criteria {
        success_above: 0.0,
        tolerance: 0.0,
        compat: Compat::Clean,
        success_rate,
        mean_above: None,
    };
    ReduceConfig::new(criteria, vec![(0.0, 2.0), (0.0, 1.0)]).unwrap()
}

#[test]
fn forward_selection_adds_the_best_rule_each_round_and_stops_when_solved() {
    let oracle = fake;
    let report = reduce::run(
        &input(None),
        Strategy::ForwardSelection,
        &config(Some(1.0)),
        &oracle,
        None,
    )
    .unwrap();
    let rules = report.result.to_rules();
    // The most improving first (weights 3, 2, 1); solved after the third, so the bonus rule
    // that would still raise the reward is not added.
    let found: Vec<(f64, f64, f64)> = rules
        .iter()
        .map(|r| (r.states[0], r.action, r.q.signum()))
        .collect();
    assert_eq!(found, GOOD.to_vec());
    assert_eq!(report.after.successes(), 3);
    // q is ±L, L the input's largest |q|.
    assert!(rules.iter().all(|r| r.q.abs() == 5.0), "{rules:?}");
    // The baseline, then trials that never shrink the selection (from no rules the search
    // judges pairs, then swaps while they score better), ending at the three rules.
    let sizes: Vec<usize> = report.trials.iter().map(|t| t.rules).collect();
    assert_eq!(sizes.first(), Some(&6), "{sizes:?}");
    assert_eq!(sizes.last(), Some(&3), "{sizes:?}");
    assert!(sizes[1..].windows(2).all(|w| w[0] <= w[1]), "{sizes:?}");
    assert!(sizes[1..].iter().all(|n| (1..=3).contains(n)), "{sizes:?}");
}

/// With `reduction_mean_above` a rule-base is solved only when its mean reward reaches it
/// too: the three good rules score 6, so the bonus rule (6.5) is added and kept by pruning.
#[test]
fn forward_selection_goes_on_until_the_mean_reward_reaches_reduction_mean_above() {
    let mut config = config(Some(1.0));
    let criteria = Criteria {
        mean_above: Some(6.5),
        ..config.criteria()
    };
    config = ReduceConfig::new(criteria, vec![(0.0, 2.0), (0.0, 1.0)]).unwrap();
    let report = reduce::run(
        &input(None),
        Strategy::ForwardSelection,
        &config,
        &fake,
        None,
    )
    .unwrap();
    let rules = report.result.to_rules();
    assert_eq!(rules.len(), 4, "{rules:?}");
    assert!(has(&rules, BONUS));
    assert_eq!(report.after.reward, 6.5);
}

#[test]
fn without_a_target_the_inputs_success_rate_counts_as_solved() {
    // The input lacks the third good rule: it succeeds in 2 of 3 episodes.
    let rules = input(Some((2.0, 0.0)));
    assert_eq!(fake(&rules).successes(), 2);
    let report = forward(&rules, &config(None), fake, None);
    let found: Vec<(f64, f64, f64)> = report
        .result
        .rules()
        .map(|r| (r.states[0], r.action, r.q.signum()))
        .collect();
    assert_eq!(found, GOOD[..2].to_vec());
    assert_eq!(report.after.successes(), 2);
}

/// Forward selection of `rules` with `config`, judged by `oracle`, told to `observer`.
fn forward(
    rules: &[Rule],
    config: &ReduceConfig,
    oracle: fn(&[Rule]) -> Outcome,
    observer: Option<&dyn reduce::TrialObserver>,
) -> friq::workflow::reduction::Report {
    reduce::run(rules, Strategy::ForwardSelection, config, &oracle, observer).unwrap()
}

/// The fake task of [`input`] where only a rule of q 3 succeeds: forward selection builds its
/// rules with q = ±L (5), so nothing it builds does as well as an input holding one.
fn needs_q_three(rules: &[Rule]) -> Outcome {
    let ok = rules.iter().any(|r| r.q == 3.0);
    let reward = if ok { 1.0 } else { -1.0 };
    let episode = EpisodeOutcome {
        steps: 10,
        reward,
        success: ok,
    };
    Outcome::over(&[episode; 3]).expect("three episodes")
}

/// Issue 24 item 7: when nothing built does as well, the result is the input, the report says
/// so (`kept_input`, which the command line and Python turn into words), and the trial log
/// ends on the result: its last row is the input's size and outcome.
#[test]
fn when_nothing_built_does_as_well_the_input_is_kept_and_the_log_ends_on_it() {
    let mut rules = input(None);
    rules[0].q = 3.0;
    let report = forward(&rules, &config(None), needs_q_three, None);
    assert!(report.kept_input());
    assert_eq!(report.result.to_rules(), rules);
    assert_eq!(report.after, report.before);
    let last = report.trials.last().unwrap();
    assert!(report.trials.len() > 1, "{:?}", report.trials);
    assert_eq!(
        (last.rules, last.outcome),
        (rules.len(), Some(report.after))
    );
}

/// Tells of progress and stops once it has been told `after` times.
struct StopAfter {
    after: usize,
    seen: std::sync::Mutex<Vec<Progress>>,
}

impl reduce::TrialObserver for StopAfter {
    fn progress(&self, p: &Progress) {
        self.seen.lock().unwrap().push(*p);
    }
    fn stop_requested(&self) -> bool {
        self.seen.lock().unwrap().len() >= self.after
    }
}

fn observed(after: usize) -> (friq::workflow::reduction::Report, Vec<Progress>) {
    let observer = StopAfter {
        after,
        seen: Default::default(),
    };
    let report = forward(&input(None), &config(Some(1.0)), fake, Some(&observer));
    (report, observer.seen.into_inner().unwrap())
}

/// Issue 24 item 7: forward selection tells its observer how far it got after every candidate
/// (round, candidates, judgements, the best so far), and a stop request ends it within one
/// candidate per worker thread.
#[test]
fn forward_selection_tells_its_progress_and_stops_within_a_candidate() {
    let (report, seen) = observed(usize::MAX);
    assert!(!report.stopped());
    let judging = |p: &&Progress| p.stage != Stage::Validating;
    assert!(
        seen.iter().filter(judging).all(|p| p.judged >= 1),
        "{seen:?}"
    );
    assert!(seen.iter().all(|p| p.candidates >= 1), "{seen:?}");
    assert!(
        seen.windows(2).all(|w| w[0].round <= w[1].round),
        "{seen:?}"
    );
    let best = seen
        .iter()
        .filter_map(|p| p.best)
        .next_back()
        .expect("a best so far");
    assert!(best.successes() >= 1, "{best:?}");
    let total = seen.len();
    let (stopped, told) = observed(2);
    assert!(stopped.stopped());
    let threads = rayon::current_num_threads();
    assert!(
        told.len() <= 2 + threads && told.len() < total,
        "{} of {total}",
        told.len()
    );
}

#[test]
fn forward_selection_is_listed_and_parsed_but_not_in_all() {
    assert_eq!(
        "forward-selection".parse::<Strategy>().unwrap(),
        Strategy::ForwardSelection
    );
    assert!(!Strategy::ALL.contains(&Strategy::ForwardSelection));
    let o = friq_ok(&["list", "strategies"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("\n23  forward-selection "), "{text}");
}

/// The success rate and the smallest steps `friq evaluate --format json` reports.
fn evaluate(file: &str, steps: &str) -> f64 {
    let o = friq_ok(&[
        "evaluate",
        file,
        "--episodes",
        "500",
        "--seed",
        "2026",
        "--max-steps",
        steps,
        "--format",
        "json",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    v["success_rate"].as_f64().unwrap()
}

/// `friq extract rulebases/cartpole-robust.frb` with `args` (quiet) into a temporary folder:
/// the reduced rule-base, its text and path, and the folder.
fn extract_robust(args: &[&str]) -> (friq::RuleBase, String, String, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("robust");
    let out = out.to_str().unwrap();
    let mut all = vec!["extract", "rulebases/cartpole-robust.frb"];
    all.extend(args);
    all.extend(["-o", out, "--quiet"]);
    friq_ok(&all);
    let reduced = format!("{out}/reduced.frb");
    let rb = crate::common::load(std::path::Path::new(&reduced));
    let text = std::fs::read_to_string(&reduced).unwrap();
    (rb, text, reduced, dir)
}

/// Issue 21's goal: `friq extract` on the shipped seed, validated on held-out starts at 1000
/// and 10,000 steps, then 500 starts training, selection and validation never used (seed 2026).
#[test]
fn the_cartpole_robust_seed_meets_the_goal() {
    let (rb, text, reduced, dir) = extract_robust(&[]);
    let report = std::fs::read_to_string(dir.path().join("robust/report.md")).unwrap();
    for part in [
        "### Validation",
        "| selection | 100 | 11 | 1000 | ",
        "| held out | 500 | ",
        "| 10000 | ",
        "Validation holds",
    ] {
        assert!(report.contains(part), "no `{part}` in\n{report}");
    }
    assert!(rb.rules.len() <= 4, "{} rules", rb.rules.len());
    assert!(
        text.contains("over 10000 steps") && text.contains("; it holds"),
        "no validation that holds in {reduced}"
    );
    let short = evaluate(&reduced, "1000");
    assert!(short >= 0.97, "success rate at 1000 steps {short}");
    let long = evaluate(&reduced, "10000");
    assert!(long >= 0.95, "success rate at 10,000 steps {long}");
}

/// `reduction_repair` (issue 21; the shipped seed sets it on): without it, training seed 17
/// ends on 5 rules, because its 4-rule base solved on the selection's 100 starts does not hold
/// on the held-out ones and the search grows it. With the repair, that base's rules are
/// swapped first and a smaller one holds.
#[test]
fn the_repair_finds_a_smaller_rule_base_that_holds() {
    let (rb, text, reduced, _dir) =
        extract_robust(&["--seed", "17", "--set", "reduction_repair=on"]);
    assert!(rb.rules.len() <= 4, "{} rules", rb.rules.len());
    assert!(
        text.contains("; it holds"),
        "no validation that holds in {reduced}"
    );
}

/// The repair as the last solved rule-base (issue 21): with training seed 79 the 3-rule base
/// repaired on the 100 selection starts succeeds from all of them but does not hold, and no
/// addition scores better. The starts widen from that repaired base and the search goes on,
/// to a 4-rule base that holds once its rules are swapped. When the path's last solved
/// rule-base was the one before the repair, the path stopped there and nothing held (exit 1).
#[test]
fn the_starts_widen_from_a_repaired_rule_base_that_does_not_hold() {
    let (rb, text, reduced, _dir) = extract_robust(&["--seed", "79"]);
    assert!(rb.rules.len() <= 4, "{} rules", rb.rules.len());
    assert!(
        text.contains("; it holds") && text.contains("against 200/200 on the selection's starts"),
        "no validation that holds after the starts widened in {reduced}"
    );
    // The provenance gives each success count with its own starts.
    assert!(text.contains(" of 100 starts -> 200 of 200."), "{text}");
}

/// `friq extract` of cartpole-robust after 3 episodes, selected on 4 starts of 30 steps (at
/// most `episodes_max`) that are easy to pass, validated on 30 held-out starts at 30 and 300
/// steps that need 100%, which no rule-base built from 3 episodes reaches. Its output, its
/// error output, its exit code and the folder it wrote.
fn hard_to_hold(episodes_max: usize) -> (String, String, Option<i32>, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("nohold");
    let out = out.to_str().unwrap();
    let max = format!("reduction_episodes_max={episodes_max}");
    let sets = [
        "reduction_episodes=4",
        "reduction_horizon=30",
        "reduction_success_rate=0.25",
        &max,
        "validation_episodes=30",
        "validation_success_rate=1",
        "validation_lower_bound=off",
    ];
    let mut args = vec![
        "extract",
        "rulebases/cartpole-robust.frb",
        "--max-episodes",
        "3",
    ];
    for s in &sets {
        args.extend(["--set", s]);
    }
    args.extend(["-o", out, "--quiet"]);
    let o = crate::cli::friq(&args);
    let (text, err) = (crate::cli::stdout(&o), crate::cli::stderr(&o));
    (text, err, o.status.code(), dir)
}

/// Validation inside selection (issue 21): the result says that it does not hold with both
/// figures side by side, and the exit code is 1.
#[test]
fn a_result_that_does_not_hold_on_the_held_out_starts_is_verdict_no() {
    let (text, err, code, dir) = hard_to_hold(4);
    assert_eq!(code, Some(1), "{text}\n{err}");
    assert!(
        err.contains("not validated: reduced.frb holds the best rule-base"),
        "{err}"
    );
    for row in ["selection       4  11", "held out       30", "  300  "] {
        assert!(text.contains(row), "no `{row}` in\n{text}");
    }
    let reduced = std::fs::read_to_string(dir.path().join("nohold/reduced.frb")).unwrap();
    assert!(reduced.contains("; it does not hold"), "{reduced}");
    // The report says so too, with the figures side by side, instead of "solved".
    let report = std::fs::read_to_string(dir.path().join("nohold/report.md")).unwrap();
    assert!(
        report.contains("**Not validated**: the result does not hold on the held-out starts"),
        "{report}"
    );
    for row in [
        "| selection | 4 | 11 | 30 | ",
        "| held out | 30 | ",
        "| 300 | ",
    ] {
        assert!(report.contains(row), "no `{row}` in\n{report}");
    }
    assert!(!report.contains("**Solved**"), "{report}");
    // `friq report` of the reduced file alone reads the validation from its provenance.
    let again = dir.path().join("again");
    let reduced = dir.path().join("nohold/reduced.frb");
    friq_ok(&[
        "report",
        reduced.to_str().unwrap(),
        "-o",
        again.to_str().unwrap(),
    ]);
    let alone = std::fs::read_to_string(again.join("report.md")).unwrap();
    let section = |r: &str| {
        let (_, v) = r.split_once("### Validation")?;
        Some(v.split_once("## Rules")?.0.to_string())
    };
    assert_eq!(section(&alone), section(&report), "{alone}");
    assert!(alone.contains("**Not validated**"), "{alone}");
}

/// When a rule-base solved on the selection's starts does not hold and no addition scores
/// better, the starts widen (`reduction_episodes_max`): the trial log goes on from 4 starts to
/// more, up to 16, and the selection's figures are on all of them.
#[test]
fn a_result_that_does_not_hold_widens_the_selection_s_starts() {
    let (text, err, code, dir) = hard_to_hold(16);
    assert_eq!(code, Some(1), "{text}\n{err}");
    assert!(text.contains("selection      16  11"), "{text}");
    let log = std::fs::read_to_string(dir.path().join("nohold/reduced.reduce.csv")).unwrap();
    let starts: Vec<usize> = log
        .lines()
        .skip(1)
        .map(|l| l.rsplit(',').next().unwrap().parse().unwrap())
        .collect();
    let wide = starts
        .iter()
        .position(|&n| n != 4)
        .expect("the starts widened");
    assert!(wide > 0, "{starts:?}");
    assert!(
        starts[wide..].windows(2).all(|w| w[0] <= w[1]),
        "{starts:?}"
    );
    assert_eq!(starts.last(), Some(&16), "{starts:?}");
}
