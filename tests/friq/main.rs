//! The integration tests of friq: one binary, a module per area.

mod cli;
mod common;
mod exchange;
mod language;
