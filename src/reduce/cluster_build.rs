//! Strategies 18-21, building a rule-base from a k-means clustering of the input
//! (docs/friq-spec.md 5), k = 2, 3, ... until a candidate is accepted:
//!
//! - 18 BUILD_CENTROID: the k centroids, antecedents clipped to the universes, duplicates left
//!   out, in cluster order;
//! - 19 BUILD_MINANDMAXQ: per cluster all members if fewer than 3, else its largest and
//!   smallest signed q;
//! - 20 BUILD_MAXABSQ / 21 BUILD_MINABSQ: per cluster all members if fewer than 2, else the
//!   member with the largest / smallest |q|.
//!
//! Chosen members keep the input order; ties go to the first member. When k passes the
//! number of rules the framework ends on the last failing candidate; friq keeps the last
//! accepted rule-base (the input), so that the result always passed the accept test.

use super::frame::{Candidate, Context, Plan, Step};
use super::kmeans::{Clusters, kmeans};
use super::report::Change;
use super::rules::{RuleId, RuleList, clipped_rule, first_extreme, id_list};
use super::strategy::Strategy;

#[derive(Debug, Clone)]
pub(crate) struct ClusterBuild {
    strategy: Strategy,
    k: usize,
    done: bool,
    /// The input, captured at the first proposal.
    original: Option<RuleList>,
}

impl ClusterBuild {
    pub fn new(strategy: Strategy, _: &Context) -> ClusterBuild {
        ClusterBuild {
            strategy,
            k: 2,
            done: false,
            original: None,
        }
    }

    /// The rules a cluster contributes (indices into the input).
    fn chosen(&self, original: &RuleList, members: &[usize]) -> Vec<usize> {
        use Strategy::*;
        let q = |i: &usize| original.rule(*i).q;
        let pick = |keys: Vec<f64>, max: bool| {
            members[first_extreme(keys.into_iter(), max).expect("a cluster has members")]
        };
        let qs: Vec<f64> = members.iter().map(q).collect();
        let abs: Vec<f64> = qs.iter().map(|q| q.abs()).collect();
        match self.strategy {
            KmeansBuildMinAndMaxQ if members.len() >= 3 => {
                vec![pick(qs.clone(), true), pick(qs, false)]
            }
            KmeansBuildMaxAbsQ if members.len() >= 2 => vec![pick(abs, true)],
            KmeansBuildMinAbsQ if members.len() >= 2 => vec![pick(abs, false)],
            _ => members.to_vec(),
        }
    }

    fn candidate(&self, original: &RuleList, clusters: &Clusters, ctx: &Context) -> Candidate {
        if self.strategy != Strategy::KmeansBuildCentroid {
            let kept: Vec<RuleId> = clusters
                .members
                .iter()
                .flat_map(|m| self.chosen(original, m))
                .map(|i| original.id(i))
                .collect();
            return Candidate {
                rules: original.only(&kept),
                change: Change::Build {
                    kept,
                    added: vec![],
                },
            };
        }
        let mut rules = RuleList::default();
        for (c, (centroid, members)) in clusters.centroids.iter().zip(&clusters.members).enumerate()
        {
            let from = id_list(members.iter().map(|&i| original.id(i)));
            let rule = clipped_rule(
                centroid,
                &ctx.bounds,
                format!("centroid of rules {from} ({})", self.strategy),
            );
            if !rules.contains_row(&rule) {
                rules.push(RuleId(ctx.first_new_id + c), rule);
            }
        }
        let added = rules.ids().collect();
        Candidate {
            rules,
            change: Change::Build {
                kept: vec![],
                added,
            },
        }
    }
}

impl Plan for ClusterBuild {
    fn propose(&mut self, current: &RuleList, ctx: &Context) -> Step {
        let original = self.original.get_or_insert_with(|| current.clone()).clone();
        if self.done || self.k > original.len() {
            return Step::Done;
        }
        let clusters = kmeans(&original.rows(), self.k, ctx.seed);
        Step::Test(self.candidate(&original, &clusters, ctx))
    }

    fn resolve(&mut self, accepted: bool) {
        self.done = accepted;
        self.k += 1;
    }
}
