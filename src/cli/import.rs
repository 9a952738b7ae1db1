//! `friq import TABLE [--like SEED.frb] -o OUT.frb`: a rule file from another format.

use std::path::PathBuf;

use super::export::ExchangeFormatArg;
use friq::exchange::{self, Format};
use friq::unstable::{input, output};
use friq::{Error, ErrorKind};

/// Read a YAML/JSON twin, or a reference numeric table into the dimensions of a seed rule-base,
/// and write it as a `.frb` file.
#[derive(clap::Args)]
pub struct Args {
    /// The table or document.
    table: PathBuf,
    /// The format; by default from the file extension (`.yaml`/`.yml`, `.json`, else csv).
    #[arg(long, short, value_enum)]
    format: Option<ExchangeFormatArg>,
    /// The rule-base whose header, settings and dimensions a csv table's rows fit.
    #[arg(long)]
    like: Option<PathBuf>,
    /// Output `.frb` file (default: standard output).
    #[arg(long, short)]
    output: Option<PathBuf>,
}

pub fn run(args: Args) -> super::Outcome {
    let format = args.format.map(Format::from).unwrap_or_else(|| {
        match args.table.extension().and_then(|e| e.to_str()) {
            Some("yaml" | "yml") => Format::Yaml,
            Some("json") => Format::Json,
            _ => Format::Csv,
        }
    });
    let like = args.like.as_deref().map(friq::load).transpose()?;
    let kind = match format {
        Format::Csv => input::Kind::Table,
        Format::Yaml | Format::Json => input::Kind::Document,
    };
    let text = input::read_text(&args.table, kind)?;
    if format == Format::Csv && like.is_none() {
        return Err(Error::new(
            ErrorKind::Import,
            "a csv table has no dimensions: give the rule-base it fits",
        )
        .hint("use `--like SEED.frb`")
        .into());
    }
    let name = args.table.display().to_string();
    let rb = exchange::import(&name, &text, format, like.as_ref())?;
    output::write_or_stdout(args.output.as_deref(), &friq::print(&rb))?;
    Ok(super::SUCCESS)
}
