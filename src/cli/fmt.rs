//! `friq fmt FILE... [--check | --write]`: the canonical form of rule files.

use std::path::PathBuf;

use friq::unstable::{input, output};

/// Print rule files in canonical form, check that they are, or rewrite them in place.
///
/// Canonical form keeps every comment that stands on its own line above an item; numbers are
/// written so that they read back to the same value.
#[derive(clap::Args)]
pub struct Args {
    /// The `.frb` files; a folder stands for the `.frb` files in it.
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// Exit with 1 if a file is not in canonical form (prints the names of such files).
    #[arg(long, conflicts_with = "write")]
    check: bool,
    /// Rewrite the files in place (atomically).
    #[arg(long)]
    write: bool,
}

pub fn run(args: Args) -> super::Outcome {
    let mut code = super::SUCCESS;
    let files = super::rule_files(&args.files)?;
    for path in &files {
        let text = input::read_text(path, input::Kind::Document)?;
        let rb = friq::parse(&friq::Source::new(path.display().to_string(), text.clone()))?;
        let canonical = friq::print(&rb);
        if args.check {
            if canonical != text {
                outln!("{}: not in canonical form", path.display())?;
                code = super::VERDICT_NO;
            }
        } else if args.write {
            if canonical != text {
                output::rewrite(path, canonical.as_bytes())?;
            }
        } else {
            out!("{canonical}")?;
        }
    }
    Ok(code)
}
