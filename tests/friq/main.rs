//! The integration tests of friq: one binary, a module per area.

mod cli;
mod common;
mod diff;
mod exchange;
mod language;
mod plot;
mod report;
