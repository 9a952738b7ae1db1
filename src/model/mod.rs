//! The typed rule-base model: what a `.frb` file means, independent of its text.
//!
//! A [`RuleBase`] owns its header, [`Settings`], state [`Dimension`]s, the action dimension,
//! [`QualityWord`]s and the ordered [`Rule`] list (order matters: docs/friq-spec.md 1). Rule
//! antecedents are numbers (NaN = don't care); term names are a presentation of those numbers.

mod dimension;
mod environment;
mod position;
mod quality;
mod rule;
pub(crate) mod rulebase;
mod settings;

pub(crate) use dimension::with_unit;
pub use dimension::{Dimension, DimensionComments, FuzzySet, Scaling, Term, UniverseSpec};
pub use environment::{EnvironmentDecl, Start};
pub(crate) use quality::word_for;
pub use quality::{QualityWord, humanize};
pub use rule::Rule;
pub(crate) use rule::same_value;
pub(crate) use rulebase::RuleBase;
pub(crate) use settings::STRATEGY_WORDS;
pub use settings::{Compat, Setting, SettingName, SettingValue, Settings};
