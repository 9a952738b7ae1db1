//! `friq export FILE --format yaml|json|csv`: a rule-base in another format.

use std::path::PathBuf;

use friq::exchange::{self, Format};
use friq::unstable::output;

/// Write a rule-base as YAML or JSON (complete twins of the rule file) or as the reference's
/// numeric table (csv: antecedents in dimension order, the action, q; `%.18f` each).
#[derive(clap::Args)]
pub struct Args {
    /// The `.frb` file.
    file: PathBuf,
    /// The format.
    #[arg(long, short, value_enum)]
    format: ExchangeFormatArg,
    /// Output file (default: standard output).
    #[arg(long, short)]
    output: Option<PathBuf>,
}

/// A format on the command line.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum ExchangeFormatArg {
    Csv,
    Yaml,
    Json,
}

impl From<ExchangeFormatArg> for Format {
    fn from(f: ExchangeFormatArg) -> Format {
        match f {
            ExchangeFormatArg::Csv => Format::Csv,
            ExchangeFormatArg::Yaml => Format::Yaml,
            ExchangeFormatArg::Json => Format::Json,
        }
    }
}

pub fn run(args: Args) -> super::Outcome {
    if let Some(out) = super::file_output(args.output.as_deref()) {
        output::prepare_file(out)?;
    }
    let rb = friq::load(&args.file)?;
    let text = exchange::export(&rb, args.format.into());
    output::write_or_stdout(args.output.as_deref(), &text)?;
    Ok(super::SUCCESS)
}
