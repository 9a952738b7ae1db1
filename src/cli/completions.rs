//! `friq completions SHELL`: shell completion scripts.

use clap::CommandFactory;
use clap_complete::Shell;

/// Print a completion script for a shell, e.g. `friq completions bash > /etc/bash_completion.d/friq`.
#[derive(clap::Args)]
pub struct Args {
    /// The shell.
    shell: Shell,
}

pub fn run(args: Args) -> super::Outcome {
    // Generated into memory: clap_complete panics on a write error, `print` returns it.
    let mut script = Vec::new();
    clap_complete::generate(args.shell, &mut super::Cli::command(), "friq", &mut script);
    super::print(&String::from_utf8_lossy(&script))?;
    Ok(super::SUCCESS)
}
