//! `friq check FILE...`: validate rule files.

use std::path::PathBuf;

use crate::language;

/// Check rule files and print a one-line summary of each (dimensions, rules, grid size).
///
/// Every error of a file is reported with its location. Exit code 1 when any file has errors.
#[derive(clap::Args)]
pub struct Args {
    /// The `.frb` files to check.
    #[arg(required = true)]
    files: Vec<PathBuf>,
}

pub fn run(args: Args) -> i32 {
    let mut code = super::SUCCESS;
    for path in &args.files {
        match language::load(path) {
            Ok(rb) => {
                let dims: Vec<String> = rb
                    .dimensions()
                    .map(|d| format!("{} ({})", d.name, d.terms.len()))
                    .collect();
                println!(
                    "{}: ok: {} state dimensions and 1 action [{}], {} rules, grid of {} points",
                    path.display(),
                    rb.states.len(),
                    dims.join(", "),
                    rb.rules.len(),
                    rb.grid_size()
                );
            }
            Err(d) => {
                eprintln!("{d:#}\n");
                let n = d.errors().len();
                eprintln!(
                    "{}: {n} error{}",
                    path.display(),
                    if n == 1 { "" } else { "s" }
                );
                let unreadable = d.errors().iter().any(|e| e.kind() == crate::ErrorKind::Io);
                code = code.max(if unreadable {
                    super::FAILURE
                } else {
                    super::VERDICT_NO
                });
            }
        }
    }
    code
}
