//! friq: fuzzy rule-bases learned by FRIQ-learning on top of FIVE.
pub mod cli;
pub mod diff;
pub mod env;
pub mod error;
pub mod exchange;
pub mod five;
pub mod inference;
pub mod language;
pub mod learn;
pub mod logs;
pub mod model;
pub mod number;
pub mod output;
pub mod plot;
pub mod reduce;
pub mod report;
pub mod source;
pub mod usage;

pub use error::{Diagnostics, Error, ErrorKind};
pub use model::RuleBase;
