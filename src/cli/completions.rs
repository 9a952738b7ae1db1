//! `friq completions SHELL`: shell completion scripts.

use clap::CommandFactory;
use clap_complete::Shell;

/// Print a completion script for a shell, e.g. `friq completions bash > /etc/bash_completion.d/friq`.
#[derive(clap::Args)]
pub struct Args {
    /// The shell.
    shell: Shell,
}

pub fn run(args: Args) -> i32 {
    clap_complete::generate(
        args.shell,
        &mut super::Cli::command(),
        "friq",
        &mut std::io::stdout(),
    );
    super::SUCCESS
}
