//! The scaling section of `friq bench`: time and memory against the number of rules and of
//! state dimensions, on synthetic rule-bases from a seeded generator, each cached path
//! against the uncached one in the same run.
//!
//! - infer: best-action searches at random grid points, `d` = 2 to 8 state dimensions, 9
//!   actions: uncached FIVE ([`Engine::action_values`]), the weight cache cold (weights
//!   computed) and warm (the same points again), and the cache's memory;
//! - episode, construction and MIN_Q: cart-pole's dimensions and settings with random rules;
//!   one greedy episode uncached and cached, one learning episode uncached and cached, MIN_Q
//!   with replay and, up to [`FULL_UP_TO`] rules, without it (every candidate simulated);
//! - the same against `d` = 2 to 8 state dimensions, [`DIMENSION_RULES`] random rules, in
//!   [`Drift`], a synthetic environment of `d` coordinates (an environment outside friq's
//!   registry, as a user's would be).
//!
//! Each row prints the cost per unit and the real peak memory of the measurement: the
//! process's peak resident set (`VmHWM`), reset before it through `/proc/self/clear_refs`
//! (Linux; `-` elsewhere), beside the cache's own estimate. Each series ends with the slope
//! `k` of a least-squares fit of `log t` against `log n` ("cost grows as n^k").

use std::fmt::Write as _;
use std::time::Instant;

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

use friq::Diagnostics;
use friq::RuleBase;
use friq::env::EnvError;
use friq::env::SessionFactory;
use friq::env::{Session, StepOutcome};
use friq::inference::ExactHit;
use friq::inference::{EnginePath, Interpolator};
use friq::unstable::five::Engine;
use friq::unstable::learn::{Backend, Evaluator, Learner, Problem, QCache, Rules};
use friq::unstable::reduce::{self, EpisodeOracle};
use friq::{ReduceConfig, Strategy};

/// Rule counts measured.
const COUNTS: [usize; 4] = [100, 1_000, 10_000, 20_000];

/// MIN_Q without replay is measured up to this many rules: every candidate is a full
/// simulation, O(n) trials of O(steps·n·N) each.
const FULL_UP_TO: usize = 1_000;

/// The uncached paths are measured up to this many rules (a learning episode on 20,000
/// rules recomputes 20,000 distances per query).
const UNCACHED_UP_TO: usize = 20_000;

/// Rules of the rule-bases measured against the number of state dimensions.
const DIMENSION_RULES: usize = 1_000;

/// Query points per infer measurement.
const QUERIES: usize = 200;

/// Print the scaling tables; `seed_text` is the cart-pole seed.
pub fn scaling(seed_text: &str) -> Result<(), Diagnostics> {
    outln!(
        "\nscaling: infer, µs per best-action search ({QUERIES} random grid points, 9 actions)"
    )?;
    outln!(
        "{:>4} {:>7} {:>12} {:>12} {:>12} {:>10} {:>10}",
        "dims",
        "rules",
        "uncached",
        "cached cold",
        "cached warm",
        "cache MB",
        "peak MB"
    )?;
    for dims in 2..=8 {
        let mut series = [Vec::new(), Vec::new(), Vec::new()];
        for &n in &COUNTS {
            let (engine, actions) = synthetic(dims, n)?;
            let (t, peak) = peak_of(|| infer(&engine, &actions, dims, n as u64));
            outln!(
                "{dims:>4} {n:>7} {:>12.2} {:>12.2} {:>12.2} {:>10.1} {:>10}",
                t[0],
                t[1],
                t[2],
                t[3],
                peak
            )?;
            for (s, &v) in series.iter_mut().zip(&t) {
                s.push((n as f64, v));
            }
        }
        outln!(
            "{:>4} {:>7} {:>12} {:>12} {:>12}",
            "",
            "n^k",
            format!("k={:.2}", slope(&series[0])),
            format!("k={:.2}", slope(&series[1])),
            format!("k={:.2}", slope(&series[2]))
        )?;
    }
    episodes(seed_text)?;
    dimensions()
}

/// The columns of the episode tables after the first (what varies).
const COSTS: [&str; 8] = [
    "steps",
    "episode",
    "uncached",
    "learn ep.",
    "uncached",
    "min-q",
    "no replay",
    "min-q MB",
];

/// One greedy episode, one learning episode and MIN_Q on cart-pole with `n` random rules.
fn episodes(seed_text: &str) -> Result<(), Diagnostics> {
    outln!("\nscaling: cart-pole with n random rules (4 state dimensions, 21 actions), seconds")?;
    outln!("{}", row(&head("rules")))?;
    let mut series: [Vec<(f64, f64)>; 6] = Default::default();
    for &n in &COUNTS {
        let rb = friq::parse_str("synthetic-cartpole", &cartpole(seed_text, n))?;
        let measured = Costs::of(&rb, None, n <= UNCACHED_UP_TO, n <= FULL_UP_TO)?;
        for (k, v) in measured.times.iter().enumerate() {
            if let Some(v) = v {
                series[k].push((n as f64, *v));
            }
        }
        outln!("{}", row(&measured.cells(n)))?;
    }
    let mut slopes = vec!["n^k".to_string(), String::new()];
    slopes.extend(series.iter().map(|s| format!("k={:.2}", slope(s))));
    outln!("{}", row(&slopes))?;
    Ok(())
}

/// One greedy episode, one learning episode and MIN_Q in [`Drift`] against the number of
/// state dimensions, [`DIMENSION_RULES`] random rules each.
fn dimensions() -> Result<(), Diagnostics> {
    outln!(
        "\nscaling: {DIMENSION_RULES} random rules in a {STEPS}-step synthetic environment of d coordinates (9 actions), seconds"
    )?;
    outln!("{}", row(&head("dims")))?;
    // Cart-pole's learning settings, clean mode without exploration, every episode a success.
    let settings = format!(
        "settings {{\n    alpha = 0.3\n    gamma = 1\n    epsilon = 0\n    dq_insert_above = 1\n    dq_insert_below = -200\n    stop_tolerance = 250\n    success_above = -1000000\n    max_steps = {STEPS}\n    max_episodes = 1\n    shepard_power = 5\n    seed = 0\n    compat = clean\n    reduction_strategy = min-q\n    reduction_tolerance = 0\n}}\n"
    );
    for dims in 2..=8 {
        let text = synthetic_text(dims, DIMENSION_RULES, &settings);
        let rb = friq::parse_str("synthetic", &text)?;
        let sessions: SessionFactory =
            std::sync::Arc::new(move || Ok(Box::new(Drift::new(dims)) as Box<dyn Session>));
        let measured = Costs::of(&rb, Some(sessions), true, true)?;
        outln!("{}", row(&measured.cells(dims)))?;
    }
    Ok(())
}

/// The header of an episode table whose first column is `first`.
fn head(first: &str) -> Vec<String> {
    std::iter::once(first)
        .chain(COSTS)
        .map(String::from)
        .collect()
}

/// One row of an episode table: the greedy episode's steps, the seconds of a greedy episode
/// cached and uncached, of a learning episode cached and uncached, of MIN_Q with replay and
/// without (`None` where not measured), and MIN_Q's peak memory.
struct Costs {
    steps: usize,
    times: [Option<f64>; 6],
    peak: String,
}

impl Costs {
    /// The costs of `rb` in its environment, or in `sessions` (an environment outside the
    /// registry); the uncached paths when `uncached`, MIN_Q without replay when `full`.
    fn of(
        rb: &RuleBase,
        sessions: Option<SessionFactory>,
        uncached: bool,
        full: bool,
    ) -> Result<Costs, Diagnostics> {
        let builder = Problem::builder(rb).sessions(sessions);
        let problem = builder.build()?;
        let greedy = |backend| -> Result<(f64, usize), Diagnostics> {
            let start = Instant::now();
            let o = Evaluator::new(&problem, rb, backend)?.run(&problem)?;
            Ok((start.elapsed().as_secs_f64(), o.steps))
        };
        let learn = |backend| -> Result<f64, Diagnostics> {
            let mut learner = Learner::build(&builder, backend)?;
            let start = Instant::now();
            learner.episode()?;
            Ok(start.elapsed().as_secs_f64())
        };
        let oracle = || EpisodeOracle::build(&builder, Backend::Cached);
        let setup = ReduceConfig::from_rulebase(rb)?;
        let min_q = |oracle: EpisodeOracle| -> Result<f64, Diagnostics> {
            let start = Instant::now();
            reduce::run(&rb.rules, Strategy::MinQ, &setup, &oracle, None)?;
            Ok(start.elapsed().as_secs_f64())
        };
        let (cached, steps) = greedy(Backend::Cached)?;
        let mut times = [
            Some(cached),
            None,
            Some(learn(Backend::Cached)?),
            None,
            None,
            None,
        ];
        if uncached {
            times[1] = Some(greedy(Backend::Direct)?.0);
            times[3] = Some(learn(Backend::Direct)?);
        }
        let (replay, peak) = peak_of(|| min_q(oracle()?));
        times[4] = Some(replay?);
        if full {
            times[5] = Some(min_q(oracle()?.without_replay())?);
        }
        Ok(Costs { steps, times, peak })
    }

    /// The row's cells after `first`.
    fn cells(&self, first: usize) -> Vec<String> {
        let mut cells = vec![first.to_string(), self.steps.to_string()];
        cells.extend(
            self.times
                .iter()
                .map(|v| v.map_or("-".into(), |v| format!("{v:.4}"))),
        );
        cells.push(self.peak.clone());
        cells
    }
}

/// Steps of a [`Drift`] episode (`max_steps`).
const STEPS: usize = 200;

/// A synthetic environment of `d` coordinates in [-1, 1]: each step every coordinate decays
/// by 5% and moves by a tenth of the action, even coordinates one way and odd ones the other;
/// the reward is minus the squared distance from the origin. A seeded start, restorable.
#[derive(Debug, Clone)]
struct Drift {
    x: Vec<f64>,
}

impl Drift {
    fn new(dims: usize) -> Drift {
        Drift { x: vec![0.0; dims] }
    }
}

impl Session for Drift {
    fn observation_dims(&self) -> usize {
        self.x.len()
    }

    fn reset(&mut self, seed: Option<u64>, obs: &mut [f64]) -> Result<(), EnvError> {
        let mut rng = Pcg64::seed_from_u64(seed.unwrap_or(0));
        self.x.iter_mut().for_each(|v| *v = grid_value(&mut rng));
        obs.copy_from_slice(&self.x);
        Ok(())
    }

    fn step(&mut self, action: f64, obs: &mut [f64]) -> Result<StepOutcome, EnvError> {
        for (k, v) in self.x.iter_mut().enumerate() {
            let way = if k % 2 == 0 { 1.0 } else { -1.0 };
            *v = (0.95 * *v + 0.1 * action * way).clamp(-1.0, 1.0);
        }
        obs.copy_from_slice(&self.x);
        Ok(StepOutcome {
            reward: -self.x.iter().map(|v| v * v).sum::<f64>(),
            terminated: false,
            truncated: false,
        })
    }

    fn snapshot(&self, out: &mut Vec<f64>) -> bool {
        out.clear();
        out.extend_from_slice(&self.x);
        true
    }

    fn restore(&mut self, snapshot: &[f64]) -> bool {
        if snapshot.len() != self.x.len() {
            return false;
        }
        self.x.copy_from_slice(snapshot);
        true
    }
}

/// Cells right-aligned in columns of 10 (the first two narrower).
fn row(cells: &[String]) -> String {
    let mut line = String::new();
    for (i, c) in cells.iter().enumerate() {
        let width = if i < 2 { 7 } else { 10 };
        let _ = write!(line, "{c:>width$} ");
    }
    line.trim_end().to_string()
}

/// `f`'s result and the process's peak resident set while it ran, in MB (`-` where the
/// peak cannot be reset and read: not Linux).
#[allow(clippy::disallowed_methods)] // `/proc/self`, no input or output of a command
fn peak_of<T>(f: impl FnOnce() -> T) -> (T, String) {
    // Writing 5 to clear_refs resets VmHWM to the current resident set (proc(5)).
    let reset = std::fs::write("/proc/self/clear_refs", "5").is_ok();
    let out = f();
    let peak = reset
        .then(|| {
            let status = std::fs::read_to_string("/proc/self/status").ok()?;
            let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
            line.split_whitespace().nth(1)?.parse::<f64>().ok()
        })
        .flatten();
    (
        out,
        peak.map_or("-".into(), |kb| format!("{:.0}", kb / 1024.0)),
    )
}

/// µs per query uncached, cached cold, cached warm, and the cache's MB.
fn infer(
    engine: &Engine,
    actions: &friq::unstable::five::ActionSet,
    dims: usize,
    seed: u64,
) -> [f64; 4] {
    let mut rng = Pcg64::seed_from_u64(seed ^ 0x5ca1e);
    let points: Vec<Vec<f64>> = (0..QUERIES)
        .map(|_| (0..dims).map(|_| grid_value(&mut rng)).collect())
        .collect();
    let mut ws = engine.workspace();
    let per = |start: Instant| start.elapsed().as_secs_f64() * 1e6 / QUERIES as f64;
    let start = Instant::now();
    let mut check = Vec::new();
    for p in &points {
        let v = engine
            .action_values(p, actions, ExactHit::First, &mut ws)
            .expect("a point of the engine's dimensions");
        check.push(v.iter().map(|x| x.to_bits()).collect::<Vec<_>>());
    }
    let direct = per(start);
    let mut cache = QCache::new(engine, actions);
    let mut pass = |check: &[Vec<u64>]| {
        let start = Instant::now();
        for (p, expected) in points.iter().zip(check) {
            let v = cache.action_values(engine, actions, p, Rules::All);
            assert!(
                v.iter().map(|x| x.to_bits()).eq(expected.iter().copied()),
                "the cache answers as FIVE"
            );
        }
        per(start)
    };
    let cold = pass(&check);
    let warm = pass(&check);
    [direct, cold, warm, cache.memory() as f64 / (1 << 20) as f64]
}

/// A multiple of 0.05 in [-1, 1].
fn grid_value(rng: &mut Pcg64) -> f64 {
    f64::from(rng.random_range(-20i32..=20)) * 0.05
}

/// A rule-base of `dims` state dimensions on [-1, 1], 9 actions and `n` random rules.
fn synthetic(
    dims: usize,
    n: usize,
) -> Result<(Engine, friq::unstable::five::ActionSet), Diagnostics> {
    let rb = friq::parse_str("synthetic", &synthetic_text(dims, n, ""))?;
    Ok(Interpolator::new(&rb, EnginePath::Auto)?.into_parts())
}

/// The text of [`synthetic`]'s rule-base, with `settings` (a settings block or nothing).
fn synthetic_text(dims: usize, n: usize, settings: &str) -> String {
    let mut text = format!("rulebase \"synthetic-{dims}-{n}\"\n{settings}");
    for k in 0..dims {
        let _ = writeln!(
            text,
            "state s{k} {{\n    universe -1 .. 1 step 0.01\n    scaling 1\n    term lo = -1\n    term mid = 0\n    term hi = 1\n}}"
        );
    }
    text.push_str("action a {\n    universe -1 .. 1 step 0.01\n    scaling 1\n");
    for i in 0..9 {
        let _ = writeln!(text, "    term a{i} = {}", -1.0 + 0.25 * f64::from(i));
    }
    text.push_str("}\n");
    let mut rng = Pcg64::seed_from_u64((dims * 1_000_003 + n) as u64);
    for _ in 0..n {
        let conds: Vec<String> = (0..dims)
            .map(|k| format!("s{k} is {}", grid_value(&mut rng)))
            .collect();
        let _ = writeln!(
            text,
            "if {} then a{} (q = {})",
            conds.join(" and "),
            rng.random_range(0..9),
            rng.random_range(-1000..1000)
        );
    }
    text
}

/// The cart-pole seed's header with `n` random rules on its grid.
fn cartpole(seed_text: &str, n: usize) -> String {
    let head = &seed_text[..seed_text.find("\nif ").map_or(seed_text.len(), |i| i + 1)];
    let mut text = head.to_string();
    let mut rng = Pcg64::seed_from_u64(n as u64);
    for _ in 0..n {
        let mut v = |steps: i32, step: f64| f64::from(rng.random_range(-steps..=steps)) * step;
        let (shift, speed, pole, fall) = (v(2, 1.0), v(2, 1.0), v(3, 0.05), v(2, 1.0));
        let action = rng.random_range(0..21);
        let q = rng.random_range(-1000..1000);
        let act = match action {
            10 => "stop".to_string(),
            a if a < 10 => format!("left{}", 10 - a),
            a => format!("right{}", a - 10),
        };
        let _ = writeln!(
            text,
            "if shift is {shift} and speed is {speed} and pole is {pole} and fall is {fall} then {act} (q = {q})"
        );
    }
    text
}

/// The least-squares slope of `log t` against `log n`.
fn slope(points: &[(f64, f64)]) -> f64 {
    let pts: Vec<(f64, f64)> = points
        .iter()
        .filter(|(_, t)| *t > 0.0)
        .map(|&(n, t)| (n.ln(), t.ln()))
        .collect();
    let m = pts.len() as f64;
    let (sx, sy) = pts
        .iter()
        .fold((0.0, 0.0), |(a, b), &(x, y)| (a + x, b + y));
    let (mx, my) = (sx / m, sy / m);
    let (num, den) = pts.iter().fold((0.0, 0.0), |(a, b), &(x, y)| {
        (a + (x - mx) * (y - my), b + (x - mx) * (x - mx))
    });
    num / den
}
