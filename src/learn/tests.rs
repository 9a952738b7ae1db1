//! Learning on the shipped seeds: the spec traces and cached against uncached.

use super::*;
use crate::model::RuleBase;

pub(super) fn seed(name: &str) -> RuleBase {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("rulebases")
        .join(name);
    crate::language::load(&path).unwrap_or_else(|d| panic!("{d:#}"))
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
