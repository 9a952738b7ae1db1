//! `cargo bench --bench infer`: FIVE queries per second on the 182-rule reference cart-pole
//! rule-base, general path against fast path, measured in the same run.
//!
//! Queries are best-action searches (q for all 21 actions at a state, docs/friq-spec.md 8) and
//! single-point interpolations, at states drawn from a fixed, seeded grid walk so every run
//! asks the same questions. The reference file is the shipped test fixture
//! `tests/fixtures/reference/frirl_example_cartpole.frirlrb.txt`.

#![allow(clippy::disallowed_methods)] // benchmarks read fixtures and write scratch files

use std::hint::black_box;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use friq::exchange::{Format, import};
use friq::inference::{EnginePath, Interpolator};

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let table_path = root.join("tests/fixtures/reference/frirl_example_cartpole.frirlrb.txt");
    let table = std::fs::read_to_string(&table_path)
        .unwrap_or_else(|e| panic!("{}: {e}", table_path.display()));
    let seed = friq::load(&root.join("rulebases/cartpole.frb")).expect("shipped seed parses");
    let rb = import("reference", &table, Format::Csv, Some(&seed)).expect("reference imports");
    let states = query_states(4096);
    println!(
        "FIVE on the {}-rule cart-pole rule-base, {} states",
        rb.rules.len(),
        states.len()
    );
    let mut rates = Vec::new();
    for (name, path) in [("general", EnginePath::General), ("fast", EnginePath::Fast)] {
        let fi = Interpolator::new(&rb, path).expect("engine builds");
        let mut ws = fi.workspace();
        let best = rate(|| {
            for s in &states {
                black_box(
                    fi.engine()
                        .best_action(s, fi.actions(), friq::inference::ExactHit::First, &mut ws)
                        .unwrap(),
                );
            }
        }) * states.len() as f64;
        let single = rate(|| {
            for s in &states {
                let mut p = s.clone();
                p.push(0.35);
                black_box(fi.q_at(&p, &mut ws).unwrap());
            }
        }) * states.len() as f64;
        println!("{name:>8}: {best:>10.0} best-action searches/s, {single:>10.0} single q/s");
        rates.push((best, single));
    }
    let (g, f) = (rates[0], rates[1]);
    println!(
        "fast/general: {:.2}x (best action), {:.2}x (single q)",
        f.0 / g.0,
        f.1 / g.1
    );
}

/// Runs per second of `f`: the best of several timed batches.
fn rate(mut f: impl FnMut()) -> f64 {
    f();
    let mut best = Duration::MAX;
    for _ in 0..5 {
        let t = Instant::now();
        f();
        best = best.min(t.elapsed());
    }
    1.0 / best.as_secs_f64()
}

/// Deterministic states: a linear congruential walk over the cart-pole state box.
fn query_states(n: usize) -> Vec<Vec<f64>> {
    let mut x: u64 = 0x5eed;
    let mut next = move |lo: f64, hi: f64| {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((x >> 11) as f64 / (1u64 << 53) as f64)
    };
    (0..n)
        .map(|_| {
            vec![
                next(-2.0, 2.0),
                next(-1.5, 1.5),
                next(-0.25, 0.25),
                next(-2.0, 2.0),
            ]
        })
        .collect()
}
