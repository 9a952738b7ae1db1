//! `friq sentences RB.frb`: the rules in near-natural language.

use std::path::PathBuf;

use super::TemplatesArg;
use super::table::WordsArg;
use friq::report::{RuleBaseContext, Template};
use friq::unstable::output;

/// Print the rules as sentences in near-natural language.
///
/// Each sentence is built from the dimensions' phrases, e.g. "If the cart is to the right of
/// the center and it is not moving and ... then full throttle to the right."
/// Don't-care conditions are left out and a value between terms reads as the nearest term with
/// a hedge ("about to the right", "between not moving and moving to the right"). Each rule's
/// action is compared with the other actions at the rule's position, as the rule-base answers
/// there: "... is the best action here.", "... is worse than push to the left." With
/// `--words absolute` a rule whose quality word is bad reads "... is a bad idea: do something
/// else." instead. The output is a numbered list, which is also Markdown.
#[derive(clap::Args)]
pub struct Args {
    /// The `.frb` file.
    file: PathBuf,
    #[command(flatten)]
    words: WordsArg,
    #[command(flatten)]
    templates: TemplatesArg,
    /// Output file (default: standard output).
    #[arg(long, short)]
    output: Option<PathBuf>,
}

pub fn run(args: Args) -> super::Outcome {
    let rb = friq::load(&args.file)?;
    let templates = args.templates.load()?;
    let context = RuleBaseContext::with_words(&rb, args.words.words());
    let text = templates.render(Template::Sentences, &context)?;
    output::write_or_stdout(args.output.as_deref(), &text)?;
    Ok(super::SUCCESS)
}
