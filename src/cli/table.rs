//! `friq table RB.frb [--labels] [--format text|md]`: the rules as a table.

use std::path::PathBuf;

use super::TemplatesArg;
use friq::report::{RuleBaseContext, TableStyle, Template, TextFormat, Words};
use friq::unstable::output;

/// Print the rules as a table (Table I of the paper, or Table II with `--labels`).
///
/// The columns are R#, one per state dimension, the action and q, with term names; with
/// `--labels`, the dimension and term labels and a quality column instead.
/// Values between terms show as numbers and don't-care conditions as `*`. The quality column
/// says how the rule's action compares with the other actions at the rule's position, as the
/// rule-base answers there (`best here`, `as good as LABEL`, `worse than LABEL`); with
/// `--words absolute` it is the quality word of q: the file's (its `quality` block), else the
/// reference's humanize label.
#[derive(clap::Args)]
pub struct Args {
    /// The `.frb` file.
    file: PathBuf,
    /// Show labels and quality words instead of term names and q.
    #[arg(long)]
    labels: bool,
    #[command(flatten)]
    words: WordsArg,
    /// An aligned plain-text table, or Markdown.
    #[arg(long, short, value_enum, default_value = "text")]
    format: TextFormatArg,
    #[command(flatten)]
    templates: TemplatesArg,
    /// Output file (default: standard output).
    #[arg(long, short)]
    output: Option<PathBuf>,
}

/// `--words relative|absolute`, shared by `table` and `sentences`.
#[derive(clap::Args)]
pub struct WordsArg {
    /// How a rule's q is put in words: against the other actions at the rule's position
    /// (`relative`), or the quality word of q alone (`absolute`).
    #[arg(long, value_enum, default_value = "relative")]
    words: WordsValue,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum WordsValue {
    Relative,
    Absolute,
}

impl WordsArg {
    /// The words chosen.
    pub fn words(&self) -> Words {
        match self.words {
            WordsValue::Relative => Words::Relative,
            WordsValue::Absolute => Words::Absolute,
        }
    }
}

/// A text format on the command line.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum TextFormatArg {
    /// Plain text, aligned for a terminal (also `txt`).
    #[value(alias = "txt")]
    Text,
    /// Markdown.
    Md,
}

impl From<TextFormatArg> for TextFormat {
    fn from(f: TextFormatArg) -> TextFormat {
        match f {
            TextFormatArg::Text => TextFormat::Text,
            TextFormatArg::Md => TextFormat::Markdown,
        }
    }
}

pub fn run(args: Args) -> super::Outcome {
    let style = if args.labels {
        TableStyle::Labels
    } else {
        TableStyle::Names
    };
    let rb = friq::load(&args.file)?;
    let context = RuleBaseContext::with_words(&rb, args.words.words());
    let templates = args.templates.load()?;
    let text = templates.render(Template::table(style, args.format.into()), &context)?;
    output::write_or_stdout(args.output.as_deref(), &text)?;
    Ok(super::SUCCESS)
}
