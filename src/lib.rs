//! friq: fuzzy rule-bases learned by FRIQ-learning on top of FIVE interpolation.
//!
//! A rule-base is a `.frb` file: [`load`] reads it into a typed [`RuleBase`] (every error
//! located, [`Diagnostics`]) and [`print()`] writes it back. The pipeline runs in four steps,
//! each a call in [`workflow`]:
//!
//! 1. **load** a seed rule-base: [`load`];
//! 2. **train** it by FRIQ-learning in its environment ([`env`](mod@env); one learner, or
//!    parallel agents that merge their rule-bases, the `agents` setting):
//!    [`workflow::train_to_file`] writes the learned rule-base and its episode log
//!    ([`logs::TrainingLog`]);
//! 3. **reduce** it to the rules that matter (22 strategies, [`Strategy`]):
//!    [`workflow::reduce_to_file`] with a checked [`ReduceConfig`], writing its trial log
//!    ([`logs::ReductionLog`]);
//! 4. **report** on it: tables, sentences, plots, rule usage ([`report`], [`plot`]):
//!    [`workflow::write_report`]; or all of it at once with [`workflow::extract`], and over
//!    many training seeds and settings at once with [`workflow::sweep`];
//!    [`workflow::evaluate`] judges a rule-base on seeded starts.
//!
//! Around the pipeline: [`inference`] loads a rule-base into FIVE to answer queries;
//! [`codegen`] writes it as a standalone controller; [`exchange`] converts it to YAML, JSON
//! and the reference table; [`diff`] compares two rule-bases. Progress and cancellation go
//! through a [`workflow::Observer`], so any front end (the `friq` command, the Python package) drives
//! the same pipeline. The `friq` command itself is the binary target (`src/main.rs`, built
//! with the `cli` feature, on by default); the library has no command-line dependencies.
//!
//! The stages themselves (the language, learning, reduction, the FIVE engine) are private
//! modules; [`unstable`] opens what friq's own tools, benchmarks and tests reach into,
//! without the promises of the rest.
//!
#![doc = include_str!("../docs/library.md")]
#![warn(missing_docs)]
// Tests read and write their fixtures directly; friq itself only through `input` and
// `output` (clippy.toml).
#![cfg_attr(test, allow(clippy::disallowed_methods))]

mod check;
pub mod codegen;
pub mod diff;
pub mod env;
mod error;
mod evaluation;
pub mod exchange;
mod five;
pub mod inference;
mod input;
mod interval;
mod language;
mod learn;
pub mod logs;
pub mod model;
mod number;
mod output;
pub mod plot;
mod reduce;
pub mod report;
mod source;
pub mod unstable;
mod usage;
mod vectors;
pub mod workflow;

pub use check::{load, load_with_warnings, parse, parse_str, parse_with_warnings};
pub use error::{Diagnostics, Error, ErrorKind};
pub use language::print;
pub use learn::LearnConfig;
pub use model::rulebase::RuleBase;
pub use reduce::{ReduceConfig, Strategy};
pub use source::{Location, Source};
