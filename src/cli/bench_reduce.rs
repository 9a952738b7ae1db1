//! The reduction section of `friq bench`: every strategy on every benchmark, timed as a ratio
//! to a baseline measured in the same run.
//!
//! The baseline is MIN_Q with uncached FIVE queries ([`Backend::Direct`]), which does the work
//! of the reference C port's MIN_Q (about 5 s for cart-pole there); friq's target is at most a
//! tenth of it, a cart-pole MIN_Q ratio of 0.1 or less. MIN_Q is also timed with the cache
//! but without replay (every candidate simulated in full), the baseline of reduction by
//! replay. All MIN_Q runs must leave the same rules and trials.
//!
//! The judging table times judging on many starts (`reduction_episodes`, docs/friq-spec.md 9):
//! cart-pole's MIN_Q with any reward change from starts drawn near (1, 0, 0, 0), judged on
//! N = 1 and on N = 20 starts in the same run, with and without replay, per trial in units
//! of one simulated episode. Its target: N = 20 costs at most about 20 episodes per
//! candidate.

use std::time::{Duration, Instant};

use friq::RuleBase;
use friq::unstable::learn::{self, Backend};
use friq::unstable::reduce::{self, EpisodeOracle};
use friq::workflow::reduction::Report;
use friq::{Diagnostics, Error, ErrorKind};
use friq::{ReduceConfig, Strategy};

/// Print the reduction table for the benchmark seeds `(name, text)`.
pub fn reduction(seeds: &[(&str, &str)], repeat: u32) -> Result<(), Diagnostics> {
    let mut columns = Vec::new();
    for (name, text) in seeds {
        let (rb, _) = learn::train(&friq::parse_str(name, text)?, Backend::Cached)?;
        columns.push(benchmark(name, &rb, repeat)?);
    }
    outln!(
        "\nreduction: seconds of the baseline (MIN_Q, uncached), then each strategy's time as a ratio to it (rules left)"
    )?;
    let mut header = format!("{:<36}", "strategy");
    let mut base = format!("{:<36}", "baseline s");
    let mut full = format!("{:<36}", "min-q s, cached, no replay");
    let mut replay = format!("{:<36}", "min-q s, cached, replay");
    for (name, baseline, cells) in &columns {
        header.push_str(&format!(" {name:>14}"));
        base.push_str(&format!(" {:>14.4}", baseline.as_secs_f64()));
        full.push_str(&format!(" {:>14.4}", cells.no_replay.as_secs_f64()));
        replay.push_str(&format!(" {:>14.4}", cells.strategies[0].0.as_secs_f64()));
    }
    outln!("{header}\n{base}\n{full}\n{replay}")?;
    for (i, s) in Strategy::ALL.iter().enumerate() {
        let mut line = format!("{:>2}  {:<32}", s.number(), s.name());
        for (_, baseline, cells) in &columns {
            let (time, rules) = cells.strategies[i];
            let ratio = time.as_secs_f64() / baseline.as_secs_f64();
            line.push_str(&format!(" {:>14}", format!("{ratio:.4} ({rules})")));
        }
        outln!("{line}")?;
    }
    Ok(())
}

/// The start ranges of the judging table, per cart-pole state: near (1, 0, 0, 0).
const NEAR_START: [(f64, f64); 4] = [(0.5, 1.5), (-0.2, 0.2), (-0.05, 0.05), (-0.2, 0.2)];

/// The seed of the judging table's starts: the first start balances with the learned 182
/// rules, so MIN_Q judged on that one start reduces too.
const JUDGING_SEED: f64 = 1.0;

/// Print the judging table: MIN_Q on the rule-base learned from the cart-pole seed `seed`,
/// judged on 1 and on 20 starts, with and without replay. The unit is the cost of one
/// simulated episode per candidate (N = 1 without replay, measured in the same run).
pub fn judging(seed: &str, repeat: u32) -> Result<(), Diagnostics> {
    use friq::model::{SettingName, SettingValue, Start};
    let (cartpole, _) = learn::train(&friq::parse_str("cartpole.frb", seed)?, Backend::Cached)?;
    let judged = |episodes: usize| {
        let mut rb = cartpole.clone();
        let mut set = |name, v| rb.settings.set(name, SettingValue::Number(v));
        set(SettingName::ReductionTolerance, f64::INFINITY);
        set(SettingName::ReductionEpisodes, episodes as f64);
        set(SettingName::Seed, JUDGING_SEED);
        for (d, (low, high)) in rb.states.iter_mut().zip(NEAR_START) {
            d.start = Some(Start::Uniform { low, high });
        }
        rb
    };
    outln!(
        "judging on N starts (cart-pole MIN_Q, any reward change, starts near (1, 0, 0, 0), \
         seed {JUDGING_SEED}): seconds, trials, ms per trial, and the cost per trial in simulated \
         episodes (the first row's ms/trial)"
    )?;
    outln!(
        "{:<20} {:>9} {:>7} {:>9} {:>14} {:>12}",
        "judging",
        "seconds",
        "trials",
        "ms/trial",
        "episodes/trial",
        "rules, rate"
    )?;
    let mut unit = None;
    for (episodes, mode, what) in [
        (1, Mode::NoReplay, "N = 1, no replay"),
        (1, Mode::Replay, "N = 1, replay"),
        (20, Mode::NoReplay, "N = 20, no replay"),
        (20, Mode::Replay, "N = 20, replay"),
    ] {
        let rb = judged(episodes);
        let setup = ReduceConfig::from_rulebase(&rb)?;
        let (time, report) = best_of(&rb, Strategy::MinQ, &setup, mode, repeat)?;
        let per_trial = time.as_secs_f64() / report.trials.len() as f64;
        let unit = *unit.get_or_insert(per_trial);
        let after = report.after;
        outln!(
            "{:<20} {:>9.4} {:>7} {:>9.3} {:>14.2} {:>12}",
            what,
            time.as_secs_f64(),
            report.trials.len(),
            per_trial * 1e3,
            per_trial / unit,
            format!(
                "{}, {}/{}",
                report.rules().len(),
                after.successes(),
                after.episodes()
            )
        )?;
    }
    Ok(())
}

/// The timings of one benchmark.
struct Cells {
    /// Cached MIN_Q simulating every candidate in full.
    no_replay: Duration,
    /// Per strategy (cached, replay): the best time and the rules left.
    strategies: Vec<(Duration, usize)>,
}

/// The baseline time and the other timings of one benchmark.
fn benchmark<'a>(
    name: &'a str,
    rb: &RuleBase,
    repeat: u32,
) -> Result<(&'a str, Duration, Cells), Diagnostics> {
    let setup = ReduceConfig::from_rulebase(rb)?;
    let (baseline, reference) = best_of(rb, Strategy::MinQ, &setup, Mode::Uncached, repeat)?;
    let (no_replay, full) = best_of(rb, Strategy::MinQ, &setup, Mode::NoReplay, repeat)?;
    let mut strategies = Vec::new();
    for s in Strategy::ALL {
        let (time, report) = best_of(rb, s, &setup, Mode::Replay, repeat)?;
        if s == Strategy::MinQ && (report != reference || report != full) {
            let message = format!("{name}: MIN_Q with and without replay or cache differs");
            return Err(Error::new(ErrorKind::InvalidValue, message).into());
        }
        strategies.push((time, report.rules().len()));
    }
    Ok((
        name,
        baseline,
        Cells {
            no_replay,
            strategies,
        },
    ))
}

/// The oracles timed.
#[derive(Clone, Copy)]
enum Mode {
    Uncached,
    NoReplay,
    Replay,
}

/// The fastest of `repeat` runs, each from a fresh oracle (cold caches, as `friq reduce`
/// starts), with its report.
fn best_of(
    rb: &RuleBase,
    s: Strategy,
    setup: &ReduceConfig,
    mode: Mode,
    repeat: u32,
) -> Result<(Duration, Report), Diagnostics> {
    let mut best: Option<(Duration, Report)> = None;
    for _ in 0..repeat {
        let start = Instant::now();
        let oracle = match mode {
            Mode::Uncached => EpisodeOracle::with_backend(rb, Backend::Direct)?,
            Mode::NoReplay => EpisodeOracle::new(rb)?.without_replay(),
            Mode::Replay => EpisodeOracle::new(rb)?,
        };
        let report = reduce::run(&rb.rules, s, setup, &oracle, None)?;
        let took = start.elapsed();
        if best.as_ref().is_none_or(|b| took < b.0) {
            best = Some((took, report));
        }
    }
    Ok(best.expect("at least one run"))
}
