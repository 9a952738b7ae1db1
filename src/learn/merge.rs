//! The merge of parallel agents' rule-bases (docs/friq-spec.md 9).
//!
//! Every agent of a round starts from the same merged base of `m` rules and only appends, so
//! its first `m` rules are the base's positions (with its own q) and the rest are the rules it
//! inserted, in insertion order. The merged base is:
//!
//! ```text
//! rules 0..m: the base's positions
//! then, agent by agent and in each agent's insertion order, every appended rule whose
//!     position no rule of the merged base so far hits (FIVE distance 0, the test of 3.6)
//! q of every merged rule: the mean of the agents' q there, weighted by their writes,
//!     over the agents with v_i > 0 in agent order: q = q_a + Σ v_i·(q_i − q_a) / Σ v_i,
//!     q_a the first of them's q (= Σ v_i·q_i / Σ v_i, and exactly q_a when all of them
//!     hold q_a); the base's q when no agent wrote it
//! ```
//!
//! where `v_i` counts how often agent `i` wrote the rule in the round (an update that set its
//! q, or its insertion). An appended rule that another agent's appended rule hits is combined
//! with it by the same mean.

use std::collections::HashMap;

use crate::five::{DONT_CARE, Engine, Workspace};

use super::hasher::BuildKeyHasher;

/// One agent's rules after a round: its engine and its writes per rule (rules past the end
/// of `writes` were not written).
#[derive(Debug, Clone, Copy)]
pub(crate) struct AgentRules<'a> {
    /// The agent's rule-base: the base's `m` rules, then the ones it appended.
    pub engine: &'a Engine,
    /// How often each rule was written in the round.
    pub writes: &'a [u64],
}

/// The write-weighted mean of one merged rule's q, accumulated in agent order as
/// `q_a + Σ v_i·(q_i − q_a) / Σ v_i`, `q_a` the first writer's q: algebraically
/// `Σ v_i·q_i / Σ v_i`, and exactly `q_a` when every writer holds it (one writer, or agents
/// that learned alike).
#[derive(Debug, Clone, Copy, Default)]
struct Mean {
    first: Option<f64>,
    weighted: f64,
    weight: f64,
}

impl Mean {
    fn add(&mut self, writes: u64, q: f64) {
        if writes == 0 {
            return;
        }
        let first = *self.first.get_or_insert(q);
        let v = writes as f64;
        self.weighted += v * (q - first);
        self.weight += v;
    }

    /// The mean, or `unwritten` when no agent wrote the rule.
    fn value(&self, unwritten: f64) -> f64 {
        match self.first {
            None => unwritten,
            Some(first) if self.weighted == 0.0 => first,
            Some(first) => first + self.weighted / self.weight,
        }
    }
}

/// A merged rule-base and where its appended rules come from.
#[derive(Debug, Clone)]
pub(crate) struct Merged {
    /// The merged rule-base.
    pub engine: Engine,
    /// For each merged rule from `base_len` on, the agent that contributed it first and its
    /// index in that agent's rule-base.
    pub origins: Vec<(usize, usize)>,
}

/// The merged rule-base of `agents`, which all started the round from the same `base_len`
/// rules (see the module documentation). O(Σ rules·m) where a hit is one of equal universe
/// indices (uniform and most other scalings: [`Hits`]); otherwise plus a FIVE distance pass
/// over the merged rules per appended rule that is not bit-equal to one already merged.
///
/// # Panics
/// If `agents` is empty or an agent has fewer than `base_len` rules.
pub(crate) fn merge(base_len: usize, agents: &[AgentRules<'_>]) -> Merged {
    let mut merged = agents[0].engine.clone();
    merged.truncate(base_len);
    let base_q = merged.qs().to_vec();
    let mut means = vec![Mean::default(); base_len];
    let mut hits = Hits::new(&merged);
    let mut origins = Vec::new();
    for (i, agent) in agents.iter().enumerate() {
        let (engine, qs) = (agent.engine, agent.engine.qs());
        let writes = |r: usize| agent.writes.get(r).copied().unwrap_or(0);
        for (r, mean) in means.iter_mut().enumerate().take(base_len) {
            mean.add(writes(r), qs[r]);
        }
        for (r, &q) in qs.iter().enumerate().take(engine.len()).skip(base_len) {
            let point = engine.antecedents(r).expect("a rule index");
            let indices = indices(engine, r);
            let k = match hits.find(&merged, &point, &indices) {
                Some(k) => k,
                None => {
                    hits.insert(&point, indices, merged.len());
                    means.push(Mean::default());
                    origins.push((i, r));
                    merged
                        .push_rule(&point, q)
                        .expect("an agent's rule is finite")
                }
            };
            means[k].add(writes(r), q);
        }
    }
    for (k, (q, mean)) in merged.qs_mut().iter_mut().zip(&means).enumerate() {
        *q = mean.value(base_q.get(k).copied().unwrap_or(*q));
    }
    Merged {
        engine: merged,
        origins,
    }
}

/// Where the merged rules are, to find the one an appended rule hits (FIVE distance 0).
///
/// Where a hit is one of equal universe indices ([`Engine::hits_are_equal_indices`], and no
/// rule with a "don't care"), the first merged rule with the appended rule's indices: O(m)
/// instead of a distance pass over every merged rule. Otherwise bit-equal antecedents, else
/// that pass.
struct Hits {
    /// The first merged rule with each tuple of universe indices, while they decide hits.
    by_indices: Option<HashMap<Box<[usize]>, usize, BuildKeyHasher>>,
    /// The merged rules appended since the indices stopped deciding, by the bits of their
    /// antecedents.
    by_bits: HashMap<Box<[u64]>, usize, BuildKeyHasher>,
    ws: Workspace,
}

impl Hits {
    fn new(merged: &Engine) -> Hits {
        let keys: Vec<Box<[usize]>> = (0..merged.len()).map(|r| indices(merged, r)).collect();
        let decide =
            merged.hits_are_equal_indices() && !keys.iter().any(|k| k.contains(&DONT_CARE));
        let by_indices = decide.then(|| {
            let mut map = HashMap::<Box<[usize]>, usize, BuildKeyHasher>::default();
            for (r, key) in keys.into_iter().enumerate() {
                map.entry(key).or_insert(r);
            }
            map
        });
        Hits {
            by_indices,
            by_bits: HashMap::default(),
            ws: merged.workspace(),
        }
    }

    /// The merged rule that the rule at `point` (universe `indices`) hits.
    fn find(&mut self, merged: &Engine, point: &[f64], indices: &[usize]) -> Option<usize> {
        if let Some(map) = &self.by_indices
            && !indices.contains(&DONT_CARE)
        {
            return map.get(indices).copied();
        }
        self.by_bits.get(&key(point)[..]).copied().or_else(|| {
            merged
                .first_exact_hit(point, &mut self.ws)
                .expect("the point has the engine's dimensions")
        })
    }

    /// Rule `k` of the merged base is now at `point` (universe `indices`). While the indices
    /// decide hits, only they are kept; the bits only speed up the distance pass, which
    /// finds every hit without them.
    fn insert(&mut self, point: &[f64], indices: Box<[usize]>, k: usize) {
        match &mut self.by_indices {
            Some(map) if !indices.contains(&DONT_CARE) => {
                map.insert(indices, k);
            }
            _ => {
                self.by_indices = None;
                self.by_bits.insert(key(point), k);
            }
        }
    }
}

/// Rule `r`'s universe index in every dimension.
fn indices(engine: &Engine, r: usize) -> Box<[usize]> {
    (0..engine.dims())
        .map(|d| engine.snapped_column(d).expect("a dimension")[r])
        .collect()
}

fn key(point: &[f64]) -> Box<[u64]> {
    point.iter().map(|v| v.to_bits()).collect()
}

/// How many leading rules `a` and `b` share, position for position (bit-equal antecedents),
/// counting from `from` (rules before it are known to be shared). O(shared·m).
pub(crate) fn shared_prefix(a: &Engine, b: &Engine, from: usize) -> usize {
    let same = |r: usize| {
        (0..a.dims())
            .all(|d| a.antecedent(r, d).map(f64::to_bits) == b.antecedent(r, d).map(f64::to_bits))
    };
    (from..a.len().min(b.len()))
        .find(|&r| !same(r))
        .unwrap_or(a.len().min(b.len()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::inference::{EnginePath, Interpolator};

    /// Mountain car's seed: 8 corner rules, q = 0, positions -1.2 / 0.6, speeds ±0.07,
    /// actions ±1 (docs/friq-spec.md 4.2).
    fn base() -> Engine {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("rulebases/mountaincar.frb");
        let rb = crate::check::load(&path).unwrap();
        Interpolator::new(&rb, EnginePath::Auto)
            .unwrap()
            .into_parts()
            .0
    }

    /// `base` with q set at some rules and `rules` appended.
    fn agent(qs: &[(usize, f64)], rules: &[([f64; 3], f64)]) -> Engine {
        let mut e = base();
        for &(r, q) in qs {
            e.qs_mut()[r] = q;
        }
        for (p, q) in rules {
            e.push_rule(p, *q).unwrap();
        }
        e
    }

    fn rules(e: &Engine) -> Vec<(Vec<f64>, f64)> {
        (0..e.len())
            .map(|r| (e.antecedents(r).unwrap(), e.qs()[r]))
            .collect()
    }

    const P: [f64; 3] = [-0.475, 0.014, -1.0];
    const R: [f64; 3] = [-0.27, -0.014, 1.0];
    const S: [f64; 3] = [0.135, 0.042, 0.0];

    #[test]
    fn base_rules_take_the_write_weighted_mean_of_q() {
        // Rule 0: agent A wrote it 3 times (q = 2), B once (q = 6): (3·2 + 1·6)/4 = 3.
        // Rule 1: only B wrote it: B's q, whatever A holds there. Rule 2: nobody: the base's 0.
        let a = agent(&[(0, 2.0), (1, 100.0)], &[]);
        let b = agent(&[(0, 6.0), (1, -1.5)], &[]);
        let merged = merge(
            8,
            &[
                AgentRules {
                    engine: &a,
                    writes: &[3, 0],
                },
                AgentRules {
                    engine: &b,
                    writes: &[1, 2],
                },
            ],
        )
        .engine;
        assert_eq!(merged.len(), 8);
        assert_eq!(&merged.qs()[..3], [3.0, -1.5, 0.0]);
        // A single writer's q passes unchanged, bit for bit (no v·q/v rounding).
        let c = agent(&[(4, 0.1)], &[]);
        let one = merge(
            8,
            &[
                AgentRules {
                    engine: &c,
                    writes: &[0, 0, 0, 0, 3],
                },
                AgentRules {
                    engine: &base(),
                    writes: &[],
                },
            ],
        )
        .engine;
        assert_eq!(one.qs()[4].to_bits(), 0.1f64.to_bits());
    }

    #[test]
    fn appended_rules_are_inserted_in_agent_order_and_shared_ones_combined() {
        // A appended P (q -5, written twice) and R (q 1, once); B appended S (q 7, once) and
        // P (q -2, four times). Merged: the base, P, R (A's order), then S; P's q is
        // (2·-5 + 4·-2)/6 = -3.
        let a = agent(&[], &[(P, -5.0), (R, 1.0)]);
        let b = agent(&[], &[(S, 7.0), (P, -2.0)]);
        let mut writes_a = vec![0; 8];
        writes_a.extend([2, 1]);
        let mut writes_b = vec![0; 8];
        writes_b.extend([1, 4]);
        let Merged {
            engine: merged,
            origins,
        } = merge(
            8,
            &[
                AgentRules {
                    engine: &a,
                    writes: &writes_a,
                },
                AgentRules {
                    engine: &b,
                    writes: &writes_b,
                },
            ],
        );
        let got = rules(&merged);
        assert_eq!(got.len(), 11);
        assert_eq!(got[..8], rules(&base())[..]);
        assert_eq!(got[8], (P.to_vec(), -3.0));
        assert_eq!(got[9], (R.to_vec(), 1.0));
        assert_eq!(got[10], (S.to_vec(), 7.0));
        // A keeps its first 10 rules (the base, P, R) in place; B only the base. S is B's
        // rule 8, the others' first contributor is A.
        assert_eq!(shared_prefix(&a, &merged, 8), 10);
        assert_eq!(shared_prefix(&b, &merged, 8), 8);
        assert_eq!(origins, [(0, 8), (0, 9), (1, 8)]);
    }

    #[test]
    fn a_rule_at_distance_zero_of_a_merged_one_is_not_inserted_again() {
        // P and P moved within its cell (mountain car's position universe has a step of
        // 0.1): bit-different, FIVE distance 0, so one rule: (1·4 + 1·8)/2 = 6.
        let near = [P[0] + 1e-9, P[1], P[2]];
        let a = agent(&[], &[(P, 4.0)]);
        let b = agent(&[], &[(near, 8.0)]);
        let mut writes = vec![0; 8];
        writes.push(1);
        let merged = merge(
            8,
            &[
                AgentRules {
                    engine: &a,
                    writes: &writes,
                },
                AgentRules {
                    engine: &b,
                    writes: &writes,
                },
            ],
        )
        .engine;
        assert_eq!(rules(&merged)[8..], [(P.to_vec(), 6.0)]);
    }

    #[test]
    fn hits_by_indices_are_the_hits_by_distance() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_pcg::Pcg64::seed_from_u64(5);
        let point = |rng: &mut rand_pcg::Pcg64| {
            [
                rng.random_range(-2.0..2.0),
                rng.random_range(-0.1..0.1),
                [-1.0, 0.0, 1.0][rng.random_range(0..3)],
            ]
        };
        let mut merged = base();
        for _ in 0..300 {
            merged.push_rule(&point(&mut rng), 0.0).unwrap();
        }
        let mut hits = Hits::new(&merged);
        assert!(
            hits.by_indices.is_some(),
            "uniform scaling: a hit is equal indices"
        );
        let mut ws = merged.workspace();
        let (mut hit, mut missed) = (0, 0);
        for _ in 0..20_000 {
            let p = point(&mut rng);
            let want = merged.first_exact_hit(&p, &mut ws).unwrap();
            let snapped: Box<[usize]> = {
                let mut e = merged.clone();
                e.push_rule(&p, 0.0).unwrap();
                indices(&e, e.len() - 1)
            };
            assert_eq!(hits.find(&merged, &p, &snapped), want, "{p:?}");
            if want.is_some() {
                hit += 1
            } else {
                missed += 1
            }
        }
        assert!(
            hit > 1000 && missed > 1000,
            "both kinds tried: {hit} hits, {missed} misses"
        );
    }

    #[test]
    fn a_dont_care_rule_finds_hits_by_distance() {
        let mut with_any = base();
        with_any.push_rule(&[f64::NAN, 0.014, 1.0], 0.0).unwrap();
        assert!(Hits::new(&with_any).by_indices.is_none());
        let mut hits = Hits::new(&base());
        hits.insert(&[f64::NAN, 0.0, 1.0], vec![DONT_CARE, 20, 30].into(), 8);
        assert!(
            hits.by_indices.is_none(),
            "a merged rule with a \"don't care\""
        );
    }
}
