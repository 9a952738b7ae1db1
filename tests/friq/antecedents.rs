//! Minimal antecedents (issue 21, item 3): after a reduction the rules name only the inputs
//! that matter, and that is checked mechanically: resampling a named coordinate from other
//! visited states changes the greedy action in at least 0.5% of them, while the judged
//! episodes stay exactly what they were.

use std::collections::HashSet;
use std::path::Path;

use friq::RuleBase;
use friq::inference::{EnginePath, Interpolator};
use friq::unstable::learn::{Backend, Evaluator, Problem};

use crate::cli::{friq, stderr};
use crate::common::{load, root};

/// The share of changed greedy actions a named dimension must cause when resampled.
pub const MATTERS: f64 = 0.005;

/// `friq extract rulebases/SEED -o DIR --quiet` with `extra` flags: the reduced rule-base.
/// Exit 1 is a verdict; the folder is written either way.
pub fn extract(seed: &str, dir: &Path, extra: &[&str]) -> RuleBase {
    let seed = root().join("rulebases").join(seed);
    let mut args = vec![
        "extract",
        seed.to_str().unwrap(),
        "-o",
        dir.to_str().unwrap(),
        "--quiet",
    ];
    args.extend_from_slice(extra);
    let o = friq(&args);
    assert!(matches!(o.status.code(), Some(0 | 1)), "{}", stderr(&o));
    load(&dir.join("reduced.frb"))
}

/// The distinct quantised states the greedy episodes of `rb` decide in, from the first
/// `episodes` starts of its seed, in the order first met.
pub fn visited(rb: &RuleBase, episodes: u64) -> Vec<Vec<f64>> {
    let problem = Problem::new(rb).unwrap_or_else(|d| panic!("{d:#}"));
    let mut evaluator = Evaluator::new(&problem, rb, Backend::Cached).unwrap();
    let mut seen = HashSet::new();
    let mut states = Vec::new();
    for i in 0..episodes {
        let seed = Some(friq::env::episode_seed(0, i));
        let mut record = |r: &friq::unstable::learn::StepRecord<'_>| {
            let key: Vec<u64> = r.quantised.iter().map(|v| v.to_bits()).collect();
            if seen.insert(key) {
                states.push(r.quantised.to_vec());
            }
        };
        evaluator
            .run_traced(&problem, None, seed, Some(&mut record))
            .unwrap();
    }
    states
}

/// For every state dimension some rule names, the share of (state, other state) pairs where
/// giving the state the other's coordinate changes the greedy action.
pub fn resampled_changes(rb: &RuleBase, states: &[Vec<f64>]) -> Vec<(usize, f64)> {
    let interp = Interpolator::new(rb, EnginePath::Auto).unwrap();
    let mut ws = interp.workspace();
    let mut best = |s: &[f64]| interp.at_state(s, 0, &mut ws).unwrap().best;
    let actions: Vec<usize> = states.iter().map(|s| best(s)).collect();
    let named = (0..rb.states.len()).filter(|&k| rb.rules.iter().any(|r| !r.states[k].is_nan()));
    named
        .map(|k| {
            let (mut changed, mut pairs) = (0usize, 0usize);
            for (j, s) in states.iter().enumerate() {
                for (i, other) in states.iter().enumerate() {
                    if i == j || other[k] == s[k] {
                        pairs += usize::from(i != j);
                        continue;
                    }
                    let mut t = s.clone();
                    t[k] = other[k];
                    pairs += 1;
                    changed += usize::from(best(&t) != actions[j]);
                }
            }
            (k, changed as f64 / pairs as f64)
        })
        .collect()
}

/// On CartPole-v1 (the shipped seed: forward selection on 100 starts): the reduced rules
/// leave the cart out, every input they still name matters by the resampling test, the
/// report lists the others as not used, and the greedy episodes are those of the rules before
/// (`minimal_antecedents = off`), figure for figure. The other presets are checked the same
/// way by `gymnasium::gymnasium_presets_meet_their_thresholds_with_few_rules`.
#[test]
fn minimal_antecedents_name_only_the_inputs_that_matter() {
    let (seed, unused) = ("CartPole-v1.frb", "`x`, `x_dot`");
    let tmp = tempfile::tempdir().unwrap();
    let minimal = extract(seed, &tmp.path().join("on"), &[]);
    let full = extract(
        seed,
        &tmp.path().join("off"),
        &["--set", "minimal_antecedents=off"],
    );
    assert_eq!(minimal.rules.len(), full.rules.len());
    let conditions = |rb: &RuleBase| -> usize {
        rb.rules
            .iter()
            .map(|r| r.states.iter().filter(|v| !v.is_nan()).count())
            .sum()
    };
    assert!(conditions(&minimal) < conditions(&full));
    assert_eq!(conditions(&full), full.rules.len() * full.states.len());
    for (a, b) in minimal.rules.iter().zip(&full.rules) {
        assert_eq!((a.action, a.q), (b.action, b.q));
        for (x, y) in a.states.iter().zip(&b.states) {
            assert!(x.is_nan() || x == y, "{a:?} against {b:?}");
        }
    }
    let provenance = minimal.comments.join("\n");
    assert!(
        provenance.contains(&format!("not used by the controller: {unused}.")),
        "{provenance}"
    );
    let report = std::fs::read_to_string(tmp.path().join("on/report.md")).unwrap();
    let listed = unused.replace('`', "");
    assert!(
        report.contains(&format!("- Not used by the controller: {listed}")),
        "{report}"
    );
    // The report's figures are the same: the same episodes, step for step.
    let summary = |dir: &str| {
        let text = std::fs::read_to_string(tmp.path().join(dir).join("report.md")).unwrap();
        text.lines()
            .find(|l| l.starts_with("**"))
            .unwrap()
            .to_owned()
    };
    assert_eq!(summary("on"), summary("off"));
    assert_named_inputs_matter(seed, &minimal);
}

/// Every dimension `rb` names changes the greedy action in at least [`MATTERS`] of the
/// resampled visited states (the first 100 starts of its seed).
pub fn assert_named_inputs_matter(what: &str, rb: &RuleBase) {
    let states = visited(rb, 100);
    assert!(states.len() > 10, "{what}: {} states", states.len());
    for (k, share) in resampled_changes(rb, &states) {
        eprintln!(
            "{what}: dimension {k} changes {:.2}% of the actions",
            100.0 * share
        );
        assert!(
            share >= MATTERS,
            "{what}: dimension {k} is named but changes only {share} of the actions"
        );
    }
}
