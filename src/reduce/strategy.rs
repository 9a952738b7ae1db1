//! The 22 reduction strategies of docs/friq-spec.md 5 and friq's forward selection (23,
//! docs/friq-spec.md 9): names, numbers, descriptions and the frame parameters each one runs
//! with (accept test, iteration cap).

use std::fmt;

use crate::model::STRATEGY_WORDS;

/// A reduction strategy, numbered as in the framework (docs/friq-spec.md 5). The kebab-case names
/// ([`Strategy::name`]) are the words of the `reduction_strategy` setting.
///
/// ```
/// use friq::Strategy;
/// let s = Strategy::parse("min-q").unwrap();
/// assert_eq!((s, s.number(), s.name()), (Strategy::MinQ, 1, "min-q"));
/// assert_eq!(Strategy::ALL.len(), 22);
/// assert_eq!(Strategy::parse("min_q"), None);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Strategy {
    /// Strategy 1, MIN_Q: remove rules in ascending order of |q|.
    MinQ,
    /// Strategy 2, MAX_Q: remove rules in descending order of |q|.
    MaxQ,
    /// Strategy 3: remove the lower half of a group, then single rules.
    HalfGroupRemoval,
    /// Strategy 4: build up from the rules of smallest and largest q.
    BuildMinAndMaxQ,
    /// Strategy 5: set antecedents to `any` where the result still passes.
    AntecedentRedundancy,
    /// Strategy 6: one rule per duplicated position: the first.
    EliminateDuplicatedFirst,
    /// Strategy 7: one rule per duplicated position: the smallest q.
    EliminateDuplicatedMinQ,
    /// Strategy 8: one rule per duplicated position: the largest q.
    EliminateDuplicatedMaxQ,
    /// Strategy 9: one rule per duplicated position: their mean.
    EliminateDuplicatedMergeMean,
    /// Strategy 10: one rule per group of similar rules: the first.
    EliminateSimilarFirst,
    /// Strategy 11: one rule per group of similar rules: the smallest q.
    EliminateSimilarMinQ,
    /// Strategy 12: one rule per group of similar rules: the largest q.
    EliminateSimilarMaxQ,
    /// Strategy 13: one rule per group of similar rules: their mean.
    EliminateSimilarMergeMean,
    /// Strategy 14: k-means, remove one cluster at a time.
    KmeansRemoveOne,
    /// Strategy 15: k-means, remove many clusters at a time.
    KmeansRemoveMany,
    /// Strategy 16: k-means, replace one cluster by its centroid.
    KmeansReplaceOne,
    /// Strategy 17: k-means, replace many clusters by their centroids.
    KmeansReplaceMany,
    /// Strategy 18: k-means, build from the centroids.
    KmeansBuildCentroid,
    /// Strategy 19: k-means, build from each cluster's smallest and largest q.
    KmeansBuildMinAndMaxQ,
    /// Strategy 20: k-means, build from each cluster's largest |q|.
    KmeansBuildMaxAbsQ,
    /// Strategy 21: k-means, build from each cluster's smallest |q|.
    KmeansBuildMinAbsQ,
    /// Strategy 22: hierarchical clustering.
    ClusterHierarchical,
    /// Strategy 23 (friq's, not the framework's): build up from nothing, adding the grid rule
    /// that most improves the success rate on many starts (docs/friq-spec.md 9).
    ForwardSelection,
}

/// How a candidate's episode is judged (docs/friq-spec.md 5 "Accept").
///
/// ```
/// use friq::Strategy;
/// use friq::workflow::reduction::AcceptTest;
///
/// assert_eq!(Strategy::MinQ.accept_test(), AcceptTest::Strict);
/// assert_eq!(
///     Strategy::BuildMinAndMaxQ.accept_test(),
///     AcceptTest::AllowBetter
/// );
/// assert_eq!(
///     Strategy::ClusterHierarchical.accept_test(),
///     AcceptTest::RewardOnly
/// );
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AcceptTest {
    /// Strategies 1-3: reward > R_good, steps <= steps_inc, |prev - reward| <= tol.
    Strict,
    /// Strategies 4-21: as strict, but a reward at least prev also passes (allow_better).
    AllowBetter,
    /// Strategy 22 (Q19, kept): reward >= R_good and nothing else.
    RewardOnly,
}

use Strategy::*;

impl Strategy {
    /// The framework's 22 strategies, in number order: what `--strategy all` runs and
    /// `friq bench reduction` times (docs/friq-spec.md 5).
    pub const ALL: [Strategy; 22] = [
        MinQ,
        MaxQ,
        HalfGroupRemoval,
        BuildMinAndMaxQ,
        AntecedentRedundancy,
        EliminateDuplicatedFirst,
        EliminateDuplicatedMinQ,
        EliminateDuplicatedMaxQ,
        EliminateDuplicatedMergeMean,
        EliminateSimilarFirst,
        EliminateSimilarMinQ,
        EliminateSimilarMaxQ,
        EliminateSimilarMergeMean,
        KmeansRemoveOne,
        KmeansRemoveMany,
        KmeansReplaceOne,
        KmeansReplaceMany,
        KmeansBuildCentroid,
        KmeansBuildMinAndMaxQ,
        KmeansBuildMaxAbsQ,
        KmeansBuildMinAbsQ,
        ClusterHierarchical,
    ];

    /// Every strategy: the framework's 22, then friq's forward selection (23).
    pub const EVERY: [Strategy; 23] = {
        let mut every = [ForwardSelection; 23];
        let mut i = 0;
        while i < 22 {
            every[i] = Strategy::ALL[i];
            i += 1;
        }
        every
    };

    /// The framework's number, 1-22.
    pub fn number(self) -> usize {
        self as usize + 1
    }

    /// The kebab-case name (the `reduction_strategy` word).
    pub fn name(self) -> &'static str {
        STRATEGY_WORDS[self as usize]
    }

    /// Look a name up.
    pub fn parse(name: &str) -> Option<Strategy> {
        Strategy::EVERY.into_iter().find(|s| s.name() == name)
    }

    /// Whether the result depends only on the rule-base and settings. 14-21 use k-means with a
    /// seeded random start (reproducible for a given `seed`, but not MATLAB's result).
    pub fn deterministic(self) -> bool {
        !(KmeansRemoveOne..=KmeansBuildMinAbsQ).contains(&self)
    }

    /// Whether this strategy may follow antecedent-redundancy (6-13).
    pub fn is_secondary(self) -> bool {
        (EliminateDuplicatedFirst..=EliminateSimilarMergeMean).contains(&self)
    }

    /// The accept test of the frame.
    pub fn accept_test(self) -> AcceptTest {
        match self {
            MinQ | MaxQ | HalfGroupRemoval => AcceptTest::Strict,
            ClusterHierarchical => AcceptTest::RewardOnly,
            _ => AcceptTest::AllowBetter,
        }
    }

    /// Whether \[C\]'s equal-steps test applies in reference mode (strategies 1-2 only).
    pub fn c_equal_steps(self) -> bool {
        matches!(self, MinQ | MaxQ)
    }

    /// The iteration cap, baseline included: |RB_in| + 1 for 1-2, 50000 for the others
    /// (docs/friq-spec.md 5; Q4 fixed: the cap applies).
    pub fn iteration_cap(self, input_rules: usize) -> usize {
        if self.c_equal_steps() {
            input_rules + 1
        } else {
            50_000
        }
    }

    /// One line saying what the strategy does.
    pub fn description(self) -> &'static str {
        match self {
            MinQ => "remove rules one at a time, smallest |q| first; keep each removal that passes",
            MaxQ => "remove rules one at a time, largest |q| first; keep each removal that passes",
            HalfGroupRemoval => {
                "remove the group of rules with |q| in the lower part of the range, halving the \
                 range on failure; MIN_Q on what is left"
            }
            BuildMinAndMaxQ => {
                "build up from nothing, adding the largest and the smallest q each round, until \
                 a rule-base passes"
            }
            AntecedentRedundancy => {
                "turn antecedents into `any` for a rule and its close neighbours, one state at \
                 a time; optionally hand over to strategies 6-13"
            }
            EliminateDuplicatedFirst => "remove rules at the same position as an earlier one",
            EliminateDuplicatedMinQ => {
                "sort by |q| ascending, then remove rules at the same position"
            }
            EliminateDuplicatedMaxQ => {
                "sort by |q| descending, then remove rules at the same position"
            }
            EliminateDuplicatedMergeMean => {
                "replace rules at the same position by their mean, appended at the end"
            }
            EliminateSimilarFirst => "remove rules whose states lie within 0.1 of a kept rule",
            EliminateSimilarMinQ => "sort by |q| ascending, then remove rules within 0.1",
            EliminateSimilarMaxQ => "sort by |q| descending, then remove rules within 0.1",
            EliminateSimilarMergeMean => {
                "replace a rule and the rules within 0.1 by their mean, appended at the end"
            }
            KmeansRemoveOne => {
                "k-means on the rows; remove a cluster, re-clustering after every removal"
            }
            KmeansRemoveMany => {
                "k-means on the rows; remove every cluster of a clustering that can go"
            }
            KmeansReplaceOne => {
                "k-means on the rows; replace a cluster by its centroid, re-clustering after each"
            }
            KmeansReplaceMany => {
                "k-means on the rows; replace every cluster of a clustering that can go"
            }
            KmeansBuildCentroid => "the k cluster centroids as the rule-base, k = 2, 3, ...",
            KmeansBuildMinAndMaxQ => "per cluster the largest and the smallest q, k = 2, 3, ...",
            KmeansBuildMaxAbsQ => "per cluster the rule with the largest |q|, k = 2, 3, ...",
            KmeansBuildMinAbsQ => "per cluster the rule with the smallest |q|, k = 2, 3, ...",
            ClusterHierarchical => {
                "split recursively around two pivots, collecting each branch's extreme-q rules \
                 until the collection succeeds"
            }
            ForwardSelection => {
                "build up from nothing: add the grid rule (or, first, the pair) that most \
                 improves the success rate on many starts, until the task is solved"
            }
        }
    }
}

impl fmt::Display for Strategy {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_numbers_follow_the_setting_words() {
        assert_eq!(STRATEGY_WORDS.len(), Strategy::EVERY.len());
        assert_eq!(Strategy::EVERY[..22], Strategy::ALL);
        for (i, s) in Strategy::EVERY.into_iter().enumerate() {
            assert_eq!(s.number(), i + 1);
            assert_eq!(Strategy::parse(s.name()), Some(s));
        }
        assert_eq!(MinQ.name(), "min-q");
        assert_eq!(ClusterHierarchical.number(), 22);
        assert_eq!(ForwardSelection.number(), 23);
        assert_eq!(ForwardSelection.name(), "forward-selection");
        assert!(!KmeansBuildMinAbsQ.deterministic() && ClusterHierarchical.deterministic());
        assert_eq!(MinQ.iteration_cap(182), 183);
        assert_eq!(HalfGroupRemoval.iteration_cap(182), 50_000);
    }
}
