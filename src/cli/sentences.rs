//! `friq sentences RB.frb`: the rules in near-natural language.

use std::path::PathBuf;

use super::TemplatesArg;
use crate::{language, output, report};

/// Print the rules as sentences in near-natural language.
///
/// Each sentence is built from the dimensions' phrases, e.g. "If the cart is to the right of
/// the center and it is not moving and ... then full throttle to the right."
/// Don't-care conditions are left out, values between terms read as numbers, and a rule whose
/// quality is bad reads "... is a bad idea: do something else." The output is a numbered list,
/// which is also Markdown.
#[derive(clap::Args)]
pub struct Args {
    /// The `.frb` file.
    file: PathBuf,
    #[command(flatten)]
    templates: TemplatesArg,
    /// Output file (default: standard output).
    #[arg(long, short)]
    output: Option<PathBuf>,
}

pub fn run(args: Args) -> i32 {
    if let Err(e) = super::guard(args.output.as_deref(), &[&args.file]) {
        return super::fail(&e);
    }
    let rb = match language::load(&args.file) {
        Ok(rb) => rb,
        Err(d) => return super::fail(&d),
    };
    let done = args
        .templates
        .load()
        .and_then(|t| report::sentences(&rb, &t))
        .and_then(|text| output::write_or_stdout(args.output.as_deref(), &text));
    match done {
        Ok(()) => super::SUCCESS,
        Err(e) => super::fail(&e),
    }
}
