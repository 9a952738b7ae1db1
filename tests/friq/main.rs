//! The integration tests of friq: one binary, a module per area.

// Tests make and read their files directly (friq itself goes through its input and output
// layers, clippy.toml).
#![allow(clippy::disallowed_methods)]

mod agents;
mod antecedents;
mod architecture;
mod cli;
mod codegen;
mod comments;
mod common;
mod diff;
mod environments;
mod exchange;
mod extract;
mod forward;
mod gymnasium;
mod gymnasium_bridge;
mod hostile;
mod language;
mod learn;
mod lsp;
mod outputs;
mod plot;
mod pong;
mod process;
mod reduce;
mod report;
mod robust;
mod slow_env;
mod sweep;
mod words;
mod workflow;
