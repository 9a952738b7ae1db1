//! The integration tests of friq: one binary, a module per area.

mod antecedents;
mod architecture;
mod cli;
mod codegen;
mod common;
mod diff;
mod environments;
mod exchange;
mod extract;
mod forward;
mod gymnasium;
mod gymnasium_bridge;
mod language;
mod learn;
mod plot;
mod pong;
mod process;
mod reduce;
mod report;
mod robust;
mod words;
mod workflow;
