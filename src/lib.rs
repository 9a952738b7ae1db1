//! friq: fuzzy rule-bases learned by FRIQ-learning on top of FIVE.
pub mod env;
pub mod five;
