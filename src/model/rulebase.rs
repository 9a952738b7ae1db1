//! The rule-base: header, settings, dimensions, quality words and rules.

use super::{Dimension, QualityWord, Rule, SettingName, Settings};

/// A complete `.frb` experiment: what [`load`](crate::load) reads and
/// [`print`](crate::print()) writes.
///
/// ```
/// let rb = friq::load("rulebases/cartpole.frb".as_ref())?;
/// let names: Vec<&str> = rb.dimensions().map(|d| d.name.as_str()).collect();
/// assert_eq!(names, ["shift", "speed", "pole", "fall", "force"]);
/// assert_eq!(rb.shepard_power(), 5.0); // the default: the antecedent dimensions
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct RuleBase {
    /// The rule-base's name (`rulebase NAME`).
    pub name: String,
    /// The `description` line, if any.
    pub description: Option<String>,
    /// The environment the rule-base runs in (`cartpole`, ...), if any.
    pub environment: Option<super::EnvironmentDecl>,
    /// Comment lines at the top of the file, above `rulebase` (and at the end of its line).
    pub comments: Vec<String>,
    /// Comment lines above the `description` line (and at the end of its lines).
    pub description_comments: Vec<String>,
    /// Comment lines above the `environment` line (and at the end of it).
    pub environment_comments: Vec<String>,
    /// The settings, given or defaulted.
    pub settings: Settings,
    /// The state dimensions, in order.
    pub states: Vec<Dimension>,
    /// The action dimension.
    pub action: Dimension,
    /// The quality words, in ascending order of q.
    pub quality: Vec<QualityWord>,
    /// Comment lines directly above the `quality` block.
    pub quality_comments: Vec<String>,
    /// Comment lines after the last quality word, above the block's `}`.
    pub quality_end_comments: Vec<String>,
    /// The rules, in rule-base order.
    pub rules: Vec<Rule>,
    /// Comment lines after the last item of the file.
    pub trailing_comments: Vec<String>,
}

impl RuleBase {
    /// All dimensions: the states, then the action (FIVE's dimension order).
    pub fn dimensions(&self) -> impl Iterator<Item = &Dimension> {
        self.states.iter().chain(std::iter::once(&self.action))
    }

    /// The number of antecedent dimensions m = n + 1.
    pub fn antecedent_dims(&self) -> usize {
        self.states.len() + 1
    }

    /// The Shepard power: the setting, or m by default (docs/friq-spec.md 2.9).
    pub fn shepard_power(&self) -> f64 {
        self.settings
            .number(SettingName::ShepardPower)
            .unwrap_or(self.antecedent_dims() as f64)
    }

    /// The quality word of q, if the file defines words.
    pub fn quality_word(&self, q: f64) -> Option<&str> {
        super::quality::word_for(&self.quality, q).map(|w| w.word.as_str())
    }

    /// The quality label of q as tables and sentences show it: the file's word for q when the
    /// file defines quality words, else the reference's humanize label against the q range of
    /// this rule-base's rules ([`super::humanize`], docs/friq-spec.md 6).
    pub fn quality_label(&self, q: f64) -> Option<&str> {
        if !self.quality.is_empty() {
            return self.quality_word(q);
        }
        let (min, max) = self.q_range();
        super::humanize(q, min, max)
    }

    /// The smallest and largest q of the rules (`(inf, -inf)` without rules).
    pub fn q_range(&self) -> (f64, f64) {
        self.rules
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| {
                (lo.min(r.q), hi.max(r.q))
            })
    }

    /// Number of grid points of the state-action space (the size of a covering rule-base).
    /// `None` when the count does not fit in a `usize`.
    pub fn grid_size(&self) -> Option<usize> {
        self.dimensions()
            .try_fold(1usize, |n, d| n.checked_mul(d.terms.len().max(1)))
    }

    /// The dimension called `name`, with its index (the action is index n).
    pub fn dimension_named(&self, name: &str) -> Option<(usize, &Dimension)> {
        self.dimensions().enumerate().find(|(_, d)| d.name == name)
    }
}
