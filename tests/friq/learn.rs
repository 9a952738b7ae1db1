//! FRIQ-learning: the reference rule-bases and traces (docs/friq-spec.md 4), cached against
//! uncached, greedy evaluation, and the `train`/`run` commands.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use approx::assert_abs_diff_eq;
use friq::RuleBase;
use friq::unstable::learn::{Backend, Evaluator, Learner, Problem, evaluate};
use friq::workflow::{EpisodeReport, TrainSummary};

use crate::cli::{friq, stderr, stdout};
use crate::common::{load, reference_dir, root};

// ----- allocation counting (this test binary's allocator) -----

/// Counts the allocations of the current thread, so that a test can check that a warm
/// episode allocates nothing.
struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: forwards every call to the system allocator unchanged.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        // SAFETY: the caller's contract is passed on.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: the caller's contract is passed on.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        // SAFETY: the caller's contract is passed on.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

fn allocations_during(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

// ----- construction -----

fn seed(file: &str) -> RuleBase {
    load(&root().join("rulebases").join(file))
}

struct Run {
    rb: RuleBase,
    reports: Vec<EpisodeReport>,
    summary: TrainSummary,
}

fn construct(rb: &RuleBase, backend: Backend) -> Run {
    let mut learner = Learner::new(rb, backend).unwrap_or_else(|d| panic!("{d:#}"));
    let mut reports = Vec::new();
    let summary = learner
        .train(|r| {
            reports.push(*r);
            ControlFlow::Continue(())
        })
        .unwrap_or_else(|s| panic!("{:#}", s.error));
    Run {
        rb: learner.rulebase(rb),
        reports,
        summary,
    }
}

/// What docs/friq-spec.md 4 expects of a benchmark.
struct Expected {
    seed: &'static str,
    episodes: usize,
    rules: usize,
    steps: usize,
    reward: f64,
    /// steps, reward (when the spec gives it, to 6 decimals) and rules of the first episodes.
    trace: &'static [(usize, Option<f64>, usize)],
    reference: Option<&'static str>,
}

fn check_benchmark(e: &Expected) -> Run {
    let run = construct(&seed(e.seed), Backend::Cached);
    let s = &run.summary;
    assert!(s.stop_met && !s.interrupted, "{}: {s:?}", e.seed);
    assert_eq!(s.episodes, e.episodes, "{}: episodes", e.seed);
    assert_eq!(run.rb.rules.len(), e.rules, "{}: rules", e.seed);
    let last = s.last.unwrap().outcome;
    assert_eq!(last.steps, e.steps, "{}: steps of the last episode", e.seed);
    assert_abs_diff_eq!(last.reward, e.reward, epsilon = 1e-6);
    for (i, (&(steps, reward, rules), r)) in e.trace.iter().zip(&run.reports).enumerate() {
        let ep = i + 1;
        assert_eq!(
            (r.outcome.steps, r.rules),
            (steps, rules),
            "{} ep {ep}",
            e.seed
        );
        if let Some(reward) = reward {
            assert!(
                (r.outcome.reward - reward).abs() <= 5e-7,
                "{} episode {ep}: reward {} != {reward}",
                e.seed,
                r.outcome.reward
            );
        }
    }
    if let Some(file) = e.reference {
        assert_matches_reference(&run.rb, &reference_dir().join(file));
    }
    run
}

/// docs/friq-spec.md reference README: same rules in the same order, antecedents equal, each q
/// within 1e-9·max(|q_ref|, 1); and, as the spec's bit-exact claim, the same `%.18f` table.
fn assert_matches_reference(rb: &RuleBase, file: &Path) {
    let text = std::fs::read_to_string(file).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .map(|l| l.split_whitespace().map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(
        rb.rules.len(),
        rows.len(),
        "rule count of {}",
        file.display()
    );
    for (i, (rule, row)) in rb.rules.iter().zip(&rows).enumerate() {
        let (ante, q_ref) = row.split_at(row.len() - 1);
        let got: Vec<f64> = rule.antecedents().collect();
        assert_eq!(got, ante, "antecedents of rule {i}");
        let q_ref = q_ref[0];
        assert!(
            (rule.q - q_ref).abs() <= 1e-9 * q_ref.abs().max(1.0),
            "q of rule {i}: {} vs {q_ref}",
            rule.q
        );
    }
    let table = friq::exchange::export(rb, friq::exchange::Format::Csv);
    assert!(
        table == text,
        "{} is not reproduced to %.18f",
        file.display()
    );
}

#[test]
fn cartpole_reproduces_the_reference_rule_base() {
    check_benchmark(&Expected {
        seed: "cartpole.frb",
        episodes: 58,
        rules: 182,
        steps: 1000,
        reward: 5010.575158,
        trace: &[
            (32, Some(-14310.823782), 33),
            (51, Some(-13496.629162), 42),
            (251, Some(-12918.566569), 53),
            (28, Some(-14598.306861), 55),
            (18, Some(-12006.403774), 57),
        ],
        reference: Some("frirl_example_cartpole.frirlrb.txt"),
    });
}

#[test]
fn mountaincar_reproduces_the_reference_rule_base() {
    check_benchmark(&Expected {
        seed: "mountaincar.frb",
        episodes: 29,
        rules: 110,
        steps: 472,
        reward: -3710.0,
        trace: &[
            (1000, None, 20),
            (1000, None, 29),
            (1000, None, 29),
            (1000, None, 42),
            (1000, None, 69),
            (664, None, 84),
            (779, None, 88),
            (291, None, 89),
        ],
        reference: Some("frirl_example_mountaincar.frirlrb.txt"),
    });
}

#[test]
fn acrobot_reproduces_the_reference_run() {
    check_benchmark(&Expected {
        seed: "acrobot.frb",
        episodes: 110,
        rules: 367,
        steps: 57,
        reward: 440.0,
        trace: &[
            (69, Some(320.0), 33),
            (375, Some(-2740.0), 39),
            (71, Some(300.0), 42),
            (130, Some(-290.0), 51),
            (227, Some(-1260.0), 54),
        ],
        reference: None,
    });
}

fn rule_bits(rb: &RuleBase) -> Vec<Vec<u64>> {
    rb.rules
        .iter()
        .map(|r| r.antecedents().chain([r.q]).map(f64::to_bits).collect())
        .collect()
}

/// The same rules bit for bit; otherwise names the first rule that differs.
fn assert_same_rules(a: &RuleBase, b: &RuleBase, what: &str) {
    let (a, b) = (rule_bits(a), rule_bits(b));
    if let Some(i) = (0..a.len().min(b.len())).find(|&i| a[i] != b[i]) {
        panic!("{what}: rule {i} differs: {:?} vs {:?}", a[i], b[i]);
    }
    assert_eq!(a.len(), b.len(), "{what}: rule counts");
}

#[test]
fn cached_and_uncached_learn_identical_rule_bases() {
    for file in ["cartpole.frb", "mountaincar.frb", "acrobot.frb"] {
        let rb = seed(file);
        let cached = construct(&rb, Backend::Cached);
        let direct = construct(&rb, Backend::Direct);
        assert_same_rules(&cached.rb, &direct.rb, file);
        assert_eq!(cached.reports, direct.reports, "{file}");
    }
}

#[test]
fn max_episodes_is_honoured_exactly() {
    let mut rb = seed("cartpole.frb");
    rb.settings.set(
        friq::model::SettingName::MaxEpisodes,
        friq::model::SettingValue::Number(5.0),
    );
    let run = construct(&rb, Backend::Cached);
    assert_eq!(run.summary.episodes, 5);
    assert!(!run.summary.stop_met && !run.summary.interrupted);
    assert_eq!(run.rb.rules.len(), 57);
}

#[test]
fn clean_mode_explores_reproducibly_with_its_seed() {
    let with = |seed_value: f64| {
        let mut rb = seed("mountaincar.frb");
        let s = &mut rb.settings;
        use friq::model::{SettingName as N, SettingValue as V};
        s.set(N::CompatMode, V::Word("clean".into()));
        s.set(N::Epsilon, V::Number(0.2));
        s.set(N::MaxEpisodes, V::Number(20.0));
        s.set(N::Seed, V::Number(seed_value));
        construct(&rb, Backend::Cached)
    };
    let (a, b, c) = (with(1.0), with(1.0), with(2.0));
    assert_same_rules(&a.rb, &b.rb, "the same seed");
    assert_ne!(rule_bits(&a.rb), rule_bits(&c.rb));
    let reference = construct(&seed("mountaincar.frb"), Backend::Cached);
    assert_ne!(a.reports[..3], reference.reports[..3]);
}

#[test]
fn a_fine_resolution_refines_the_grid_with_midpoints() {
    // docs/friq-spec.md 3.7 with [M] semantics: ε = 0.007 is at most half the velocity gaps, so
    // observations in the middle of a gap insert its midpoint.
    let mut rb = seed("mountaincar.frb");
    rb.states[1].resolution = Some(0.007);
    rb.settings.set(
        friq::model::SettingName::MaxEpisodes,
        friq::model::SettingValue::Number(3.0),
    );
    let mut learner = Learner::new(&rb, Backend::Cached).unwrap();
    learner.train(|_| ControlFlow::Continue(())).unwrap();
    let grid = &learner.insertion_grids().grids()[1].values;
    assert!(grid.len() > 6, "the velocity grid grew: {grid:?}");
    assert!(grid.windows(2).all(|w| w[0] < w[1]), "{grid:?}");
    let learned = learner.rulebase(&rb);
    let terms = rb.states[1].grid();
    assert!(learned.rules.iter().any(|r| !terms.contains(&r.states[1])));
    let text = friq::print(&learned);
    friq::parse_str("refined", &text).unwrap_or_else(|d| panic!("{d:#}"));
}

/// Mountain car with crisp action sets: infinite steepness puts the action dimension in
/// per-interval VE mode (docs/friq-spec.md 2.5), which the weight cache does not serve.
fn crisp_actions() -> RuleBase {
    use friq::model::{FuzzySet, Scaling};
    let mut rb = seed("mountaincar.frb");
    rb.action.scaling = Scaling::Terms;
    let sets = [[-1.0, -1.0, 0.0], [-1.0, 0.0, 1.0], [0.0, 1.0, 1.0]];
    for (t, set) in rb.action.terms.iter_mut().zip(sets) {
        t.set = Some(FuzzySet::Triangle(set));
    }
    rb.settings.set(
        friq::model::SettingName::MaxEpisodes,
        friq::model::SettingValue::Number(5.0),
    );
    rb
}

#[test]
fn per_interval_dimensions_fall_back_to_direct_queries() {
    let rb = crisp_actions();
    let learner = Learner::new(&rb, Backend::Cached).unwrap();
    assert_eq!(learner.backend(), Backend::Direct);
    let a = construct(&rb, Backend::Cached);
    let b = construct(&rb, Backend::Direct);
    assert_same_rules(&a.rb, &b.rb, "crisp actions");
    let problem = Problem::new(&a.rb).unwrap();
    let mut evaluator = Evaluator::new(&problem, &a.rb, Backend::Cached).unwrap();
    let keep: Vec<bool> = (0..a.rb.rules.len()).map(|r| r % 2 == 0).collect();
    let smaller = keep_rules(&a.rb, &keep);
    let got = evaluator.run_subset(&problem, &keep).unwrap();
    let expected = evaluate(&problem, &smaller, Backend::Direct).unwrap();
    assert_eq!(
        (got.steps, got.reward.to_bits()),
        (expected.steps, expected.reward.to_bits())
    );
}

// ----- greedy evaluation -----

/// `rb` with only the rules whose flag is set, in order.
fn keep_rules(rb: &RuleBase, keep: &[bool]) -> RuleBase {
    let mut smaller = rb.clone();
    smaller.rules = (rb.rules.iter().zip(keep))
        .filter(|(_, k)| **k)
        .map(|(r, _)| r.clone())
        .collect();
    smaller
}

#[test]
fn evaluation_replays_the_last_episode_and_subsets_match_smaller_rule_bases() {
    let trained = construct(&seed("cartpole.frb"), Backend::Cached).rb;
    let problem = Problem::new(&trained).unwrap();
    let mut evaluator = Evaluator::new(&problem, &trained, Backend::Cached).unwrap();
    let full = evaluator.run(&problem).unwrap();
    assert_eq!((full.steps, full.success), (1000, true));
    assert_abs_diff_eq!(full.reward, 5010.575158, epsilon = 1e-6);
    assert_eq!(evaluator.run_subset(&problem, &[true; 182]).unwrap(), full);
    // Drop every third rule: the same bits as a rule-base without them.
    let keep: Vec<bool> = (0..trained.rules.len()).map(|r| r % 3 != 1).collect();
    let smaller = keep_rules(&trained, &keep);
    let got = evaluator.run_subset(&problem, &keep).unwrap();
    let expected = evaluate(&problem, &smaller, Backend::Direct).unwrap();
    assert_eq!(got.steps, expected.steps);
    assert_eq!(got.reward.to_bits(), expected.reward.to_bits());
    assert_ne!(got, full, "the subset must make a difference to be a test");
}

#[test]
fn warm_episodes_do_not_allocate() {
    let rb = seed("cartpole.frb");
    let mut learner = Learner::new(&rb, Backend::Cached).unwrap();
    learner.train(|_| ControlFlow::Continue(())).unwrap();
    learner.episode().unwrap();
    let mut report = None;
    let n = allocations_during(|| report = Some(learner.episode().unwrap()));
    let report = report.unwrap();
    assert_eq!(report.rules, report.rules_before, "a steady episode");
    assert_eq!(n, 0, "allocations in a steady learning episode");

    let trained = learner.rulebase(&rb);
    let problem = Problem::new(&trained).unwrap();
    let mut evaluator = Evaluator::new(&problem, &trained, Backend::Cached).unwrap();
    let keep: Vec<bool> = (0..trained.rules.len()).map(|r| r % 5 != 0).collect();
    evaluator.run_subset(&problem, &keep).unwrap();
    let n = allocations_during(|| {
        evaluator.run_subset(&problem, &keep).unwrap();
    });
    assert_eq!(n, 0, "allocations in a warm evaluation episode");
}

// ----- the command line -----

fn seed_path(file: &str) -> String {
    root().join("rulebases").join(file).display().to_string()
}

/// `friq train SEED -o DIR/out.frb EXTRA...`: the output path, its text and its log.
fn train_cli(dir: &Path, seed_file: &str, extra: &[&str]) -> (PathBuf, String, String) {
    let out = dir.join("out.frb");
    let mut args = vec!["train", seed_file, "-o", out.to_str().unwrap(), "--quiet"];
    args.extend(extra);
    let o = friq(&args);
    // A run whose stop test never held still writes both files, exits 1 and says only that.
    let unsolved = o.status.code() == Some(1) && stderr(&o).starts_with("not solved: ");
    assert!(
        o.status.success() || unsolved,
        "friq {args:?}: {}",
        stderr(&o)
    );
    assert!(
        o.stdout.is_empty() && (o.stderr.is_empty() || unsolved),
        "--quiet prints nothing but the verdict"
    );
    let text = std::fs::read_to_string(&out).unwrap();
    let log = std::fs::read_to_string(dir.join("out.log.csv")).unwrap();
    (out, text, log)
}

/// The log without its `seconds` column, checked for its header and episode count.
fn log_rows(log: &str, episodes: usize) -> Vec<String> {
    let mut lines = log.lines();
    assert_eq!(
        lines.next(),
        Some("episode,steps,reward,rules,max_dq,seconds")
    );
    let rows: Vec<String> = lines
        .map(|l| l.rsplit_once(',').unwrap().0.to_string())
        .collect();
    assert_eq!(rows.len(), episodes);
    rows
}

#[test]
fn the_same_input_and_seed_give_byte_identical_outputs() {
    let cases: [(&str, &[&str]); 2] = [
        ("cartpole.frb", &[]),
        (
            "mountaincar.frb",
            &[
                "--set",
                "compat=clean",
                "--set",
                "epsilon=0.3",
                "--seed",
                "11",
            ],
        ),
    ];
    for (file, extra) in cases {
        let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
        let (_, text_a, log_a) = train_cli(a.path(), &seed_path(file), extra);
        let (_, text_b, log_b) = train_cli(b.path(), &seed_path(file), extra);
        assert!(text_a == text_b, "{file}: the .frb differs");
        let episodes = log_a.lines().count() - 1;
        assert_eq!(
            log_rows(&log_a, episodes),
            log_rows(&log_b, episodes),
            "{file}"
        );
    }
}

#[test]
fn trained_files_check_replay_and_train_on() {
    for (file, steps, reward) in [
        ("cartpole.frb", 1000, "5010.575158"),
        ("mountaincar.frb", 472, "-3710.000000"),
        ("acrobot.frb", 57, "440.000000"),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let (out, text, log) = train_cli(dir.path(), &seed_path(file), &[]);
        let out = out.to_str().unwrap();
        friq::parse_str("out", &text).unwrap_or_else(|d| panic!("{d:#}"));
        assert!(text.starts_with("# Learned by friq "), "{file}: provenance");
        assert!(text.contains("the stop test was met"), "{file}");
        assert!(log.lines().count() > 2);
        assert!(friq(&["check", out]).status.success(), "{file}: check");
        let run = friq(&["run", out, "--episodes", "2"]);
        assert!(run.status.success(), "{file}: {}", stderr(&run));
        let line = format!("{steps} steps, reward {reward}, success");
        assert_eq!(
            stdout(&run).matches(&line).count(),
            2,
            "{file}: {}",
            stdout(&run)
        );
        // Training on from the result: it still meets the stop test, with a second block.
        let again = dir.path().join("again.frb");
        let o = friq(&["train", out, "-o", again.to_str().unwrap(), "-q"]);
        assert!(o.status.success(), "{}", stderr(&o));
        let text = std::fs::read_to_string(&again).unwrap();
        assert_eq!(text.matches("# Learned by friq ").count(), 2);
    }
}

#[test]
fn train_creates_the_output_folder_and_names_the_log_after_the_output() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("new/folder/mc.frb");
    let seed = seed_path("mountaincar.frb");
    let o = friq(&[
        "train",
        &seed,
        "-o",
        out.to_str().unwrap(),
        "--max-episodes",
        "1",
    ]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "one episode cannot stop: {}",
        stderr(&o)
    );
    assert!(out.is_file());
    let log = std::fs::read_to_string(dir.path().join("new/folder/mc.log.csv")).unwrap();
    assert_eq!(log_rows(&log, 1), ["1,1000,-10000,20,0"]);
    assert!(stdout(&o).contains("1 episode (stop test not met), 20 rules (12 learned)"));
    assert!(stderr(&o).starts_with("episode 1: 20 rules, 1000 steps, reward -10000.000000\n"));
}

#[test]
fn run_writes_one_trace_row_per_step() {
    let dir = tempfile::tempdir().unwrap();
    let trace = dir.path().join("trace.csv");
    let seed = seed_path("mountaincar.frb");
    let o = friq(&["run", &seed, "--trace", trace.to_str().unwrap()]);
    // The seed's corner rules do not get the car up the hill.
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stdout(&o).contains("1000 steps, reward -10000.000000, no success"));
    let text = std::fs::read_to_string(&trace).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("episode,step,position,velocity,position_quantized,velocity_quantized,push,reward")
    );
    let first: Vec<&str> = lines.next().unwrap().split(',').collect();
    // The reference chooses the first action in the unquantised s0 (Q6).
    assert_eq!(first, ["1", "1", "-0.5", "0", "-0.5", "0", "-1", "-10"]);
    assert_eq!(lines.count(), 999);
}

#[test]
fn other_settings_give_valid_rule_bases_and_logs() {
    let cases: [(&[&str], &str); 3] = [
        (&["--set", "alpha=0.5"], "alpha = 0.5 (was 0.3)"),
        (
            &["--set", "dq_insert_below=-100"],
            "dq_insert_below = -100 (was -200)",
        ),
        (&["--max-episodes", "7"], "max_episodes = 7 (was 1000)"),
    ];
    for (extra, change) in cases {
        let dir = tempfile::tempdir().unwrap();
        let (_, text, log) = train_cli(dir.path(), &seed_path("cartpole.frb"), extra);
        let rb = friq::parse_str("out", &text).unwrap_or_else(|d| panic!("{d:#}"));
        assert!(text.contains(change), "{extra:?}: {}", &text[..400]);
        let episodes = log.lines().count() - 1;
        let rows = log_rows(&log, episodes);
        let last_rules: usize = rows
            .last()
            .unwrap()
            .split(',')
            .nth(3)
            .unwrap()
            .parse()
            .unwrap();
        assert_eq!(last_rules, rb.rules.len(), "{extra:?}");
        assert!(rb.rules.len() > 32, "{extra:?}");
        if extra.contains(&"7") {
            assert_eq!(episodes, 7);
            assert!(text.contains("Episodes: 7 of at most 7; the stop test was not met."));
        }
    }
}

#[test]
fn bad_settings_are_refused_with_the_shared_messages() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.frb");
    let cases: [(&[&str], &str); 4] = [
        (
            &["--set", "alpha=1.5"],
            "`alpha` must be in (0, 1], got 1.5",
        ),
        (
            &["--set", "dq_insert_below=5"],
            "`dq_insert_below` must be below `dq_insert_above`, got 5 and 1",
        ),
        (
            &["--max-episodes", "0"],
            "`max_episodes` must be a whole number from 1, got 0",
        ),
        (&["--set", "alfa=0.5"], "unknown setting `alfa`"),
    ];
    let seed = seed_path("cartpole.frb");
    for (extra, message) in cases {
        let mut args = vec!["train", &seed, "-o", out.to_str().unwrap()];
        args.extend(extra);
        let o = friq(&args);
        assert_eq!(o.status.code(), Some(2), "{extra:?}");
        assert!(stderr(&o).contains(message), "{extra:?}: {}", stderr(&o));
        assert!(!out.exists());
    }
}

#[test]
fn bench_times_all_three_benchmarks_against_the_uncached_baseline() {
    let o = friq(&["bench", "--repeat", "1"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    for name in ["cartpole", "mountaincar", "acrobot"] {
        let row = out.lines().find(|l| l.starts_with(name)).expect(name);
        assert!(row.ends_with('x'), "{row}");
    }
    // The agents section: every count of both seeds, the learners apart running twice the
    // episodes, and the two lines under each seed.
    for seed in ["cartpole-robust", "acrobot-robust"] {
        let rows: Vec<Vec<&str>> = (out.lines())
            .filter(|l| l.starts_with(&format!("{seed} ")))
            .map(|l| l.split_whitespace().collect())
            .collect();
        assert_eq!(rows.len(), 7, "{out}");
        // Episodes are the eighth column from the right (a merge may take two words).
        let episodes: Vec<&str> = rows.iter().map(|r| r[r.len() - 8]).collect();
        assert_eq!(episodes, ["200", "200", "200", "200", "200", "200", "400"]);
        assert_eq!(rows.last().unwrap()[2], "never", "{rows:?}");
        let said = |what: &str| {
            out.lines()
                .any(|l| l.starts_with(&format!("{seed}: ")) && l.contains(what))
        };
        assert!(said("the same agents on 1 thread"), "{out}");
        assert!(said("2 single learners side by side reach"), "{out}");
    }
}

#[test]
fn ctrl_c_stops_after_the_episode_writes_the_outputs_and_exits_130() {
    let run = crate::common::train_until_ctrl_c(Path::new(&seed_path("cartpole.frb")), false);
    run.assert_stopped_and_written();
    let log = std::fs::read_to_string(run.dir.path().join("out.log.csv")).unwrap();
    assert!(log.lines().count() > 1);
}
