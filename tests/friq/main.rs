//! The integration tests of friq: one binary, a module per area.

mod common;
mod exchange;
mod language;
mod learn;
mod reduce;
