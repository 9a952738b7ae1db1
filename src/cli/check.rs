//! `friq check FILE...`: validate rule files.

use std::path::PathBuf;

/// Check rule files and print a one-line summary of each (dimensions, rules, grid size).
///
/// Every error and warning of a file is reported with its location, the first ten of each
/// kind in full and the rest counted. Exit code 1 when any file has errors; warnings (such
/// as duplicate rules, which FIVE allows) do not fail the check.
#[derive(clap::Args)]
pub struct Args {
    /// The `.frb` files to check; a folder stands for the `.frb` files in it.
    #[arg(required = true)]
    files: Vec<PathBuf>,
}

pub fn run(args: Args) -> super::Outcome {
    let mut code = super::SUCCESS;
    let files = super::rule_files(&args.files)?;
    for path in &files {
        match friq::load_with_warnings(path) {
            Ok((rb, warnings)) => {
                if !warnings.is_empty() {
                    eprintln!("{}\n", super::shown(&warnings));
                }
                let dims: Vec<String> = rb
                    .dimensions()
                    .map(|d| format!("{} ({})", d.name, d.terms.len()))
                    .collect();
                let noted = match warnings.len() {
                    0 => String::new(),
                    1 => " (1 warning)".into(),
                    n => format!(
                        " ({} warnings)",
                        friq::unstable::number::thousands(n as f64)
                    ),
                };
                let grid = rb
                    .grid_size()
                    .map_or("more than 2^64".to_string(), |n| n.to_string());
                outln!(
                    "{}: ok{noted}: {} [{}], {}, grid of {grid} points",
                    path.display(),
                    plural(rb.states.len(), "state dimension") + " and 1 action",
                    dims.join(", "),
                    plural(rb.rules.len(), "rule"),
                )?;
            }
            Err(d) => {
                eprintln!("{}\n", super::shown(d.errors()));
                let n = d.errors().len();
                eprintln!(
                    "{}: {n} error{}",
                    path.display(),
                    if n == 1 { "" } else { "s" }
                );
                let unreadable = d.errors().iter().any(|e| e.kind() == friq::ErrorKind::Io);
                code = code.max(if unreadable {
                    super::FAILURE
                } else {
                    super::VERDICT_NO
                });
            }
        }
    }
    Ok(code)
}

/// "1 rule", "2 rules".
fn plural(n: usize, noun: &str) -> String {
    if n == 1 {
        format!("1 {noun}")
    } else {
        format!("{n} {noun}s")
    }
}
