//! Dev-only: greedy evaluation of a learned rule-base on seeds training never saw, as
//! Gymnasium scores its tasks (mean reward over 100 episodes), until `friq evaluate` is there.
//!
//! ```text
//! cargo run --release --example gymnasium_evaluate -- LEARNED.frb [EPISODES] [SEED]
//! ```
//!
//! Episode i starts from `reset(env::episode_seed(SEED, i))` (SEED 12345 by default), the
//! seeds `friq evaluate --seed SEED` uses; prints the mean, min and max reward and the share
//! of episodes above the file's `success_above`.

use friq::env;
use friq::learn::{Backend, Evaluator, Problem};

fn main() {
    let mut args = std::env::args().skip(1);
    let Some(path) = args.next() else {
        eprintln!("usage: gymnasium_evaluate LEARNED.frb [EPISODES] [SEED]");
        std::process::exit(2);
    };
    let episodes: u64 = args.next().map_or(100, |v| v.parse().expect("EPISODES"));
    let seed: u64 = args.next().map_or(12345, |v| v.parse().expect("SEED"));
    let rb = friq::language::load(std::path::Path::new(&path)).unwrap_or_else(|d| {
        eprintln!("{d:#}");
        std::process::exit(2)
    });
    let fail = |e: friq::Error| -> ! {
        eprintln!("{e:#}");
        std::process::exit(2)
    };
    let problem = Problem::new(&rb).unwrap_or_else(|d| {
        eprintln!("{d:#}");
        std::process::exit(2)
    });
    let mut evaluator = Evaluator::new(&problem, &rb, Backend::Cached).unwrap_or_else(|e| fail(e));
    let (mut sum, mut min, mut max, mut successes) = (0.0, f64::INFINITY, f64::NEG_INFINITY, 0);
    for i in 0..episodes {
        let start = Some(env::episode_seed(seed, i));
        let o = evaluator
            .run_traced(&problem, None, start, None)
            .unwrap_or_else(|e| fail(e));
        sum += o.reward;
        min = min.min(o.reward);
        max = max.max(o.reward);
        successes += u64::from(o.success);
    }
    println!(
        "{path}: {} rules, {episodes} episodes from seed {seed}: mean reward {:.2}, min {min}, max {max}, {successes} successes",
        rb.rules.len(),
        sum / episodes as f64
    );
}
