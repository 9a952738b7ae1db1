//! Learning on the shipped seeds: the spec traces and cached against uncached.

use super::*;
use crate::model::RuleBase;

pub(super) fn seed(name: &str) -> RuleBase {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("rulebases")
        .join(name);
    crate::check::load(&path).unwrap_or_else(|d| panic!("{d:#}"))
}

fn reports(rb: &RuleBase, backend: Backend, episodes: usize) -> Vec<EpisodeReport> {
    let mut learner = Learner::new(rb, backend).unwrap();
    (0..episodes).map(|_| learner.episode().unwrap()).collect()
}

#[test]
fn mountaincar_follows_the_spec_trace() {
    // docs/friq-spec.md 4.2: steps/rules of episodes 1-8.
    let expected = [
        (1000, 20),
        (1000, 29),
        (1000, 29),
        (1000, 42),
        (1000, 69),
        (664, 84),
        (779, 88),
        (291, 89),
    ];
    let got: Vec<(usize, usize)> = reports(&seed("mountaincar.frb"), Backend::Cached, 8)
        .iter()
        .map(|r| (r.outcome.steps, r.rules))
        .collect();
    assert_eq!(got, expected);
}

#[test]
fn a_tiny_cache_limit_changes_no_result() {
    // Mountain car with room for about three states in the weight cache (an entry is about
    // 7 KB at 110 rules): most states are answered uncached or evicted, and construction and
    // MIN_Q come out exactly as with the default limit (docs/friq-spec.md 9).
    use crate::model::{SettingName, SettingValue};
    use crate::reduce::{self, EpisodeOracle, ReduceConfig, Strategy};
    let rb = seed("mountaincar.frb");
    let mut tiny = rb.clone();
    tiny.settings
        .set(SettingName::CacheLimit, SettingValue::Number(0.02));
    let (learned, summary) = train(&rb, Backend::Cached).unwrap();
    let (small, small_summary) = train(&tiny, Backend::Cached).unwrap();
    assert_eq!(small.rules, learned.rules);
    assert_eq!(
        (small_summary.episodes, small_summary.steps),
        (summary.episodes, summary.steps)
    );
    let min_q = |rb: &RuleBase| {
        let config = ReduceConfig::from_rulebase(rb).unwrap();
        let oracle = EpisodeOracle::new(rb).unwrap();
        reduce::run(&rb.rules, Strategy::MinQ, &config, &oracle, None).unwrap()
    };
    let (a, b) = (min_q(&learned), min_q(&small));
    assert_eq!((b.rules(), &b.trials), (a.rules(), &a.trials));
    assert!(a.result.len() < learned.rules.len(), "MIN_Q removed rules");
}
