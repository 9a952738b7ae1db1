//! `friq report RB.frb -o DIR [--format md|txt]`: a report folder.

use std::path::PathBuf;

use super::TemplatesArg;
use super::table::TextFormatArg;
use friq::Diagnostics;
use friq::logs;
use friq::workflow::{self, ReportInputs};

/// Write a report of a rule-base: `report.md` (or `report.txt`) and the SVGs it shows.
///
/// The report leads with the summary: when the file names an environment, whether the task
/// is solved, the success rate over `report_episodes` seeded starts with its 95% Wilson
/// interval, and the greedy run; the stop test of construction and the reduction strategy
/// when the file's provenance records them. Then the rules as sentences and tables (term
/// names, then labels and quality words), the policy surface (`surface.svg`) and rule usage
/// of the greedy run, and last the settings and every dimension with its partition plot.
/// The learning curve and the reduction history are added when their logs are found: by
/// default `RB.log.csv` and `RB.reduce.csv` next to the rule-base, as `train` and `reduce`
/// write them. A log that does not belong to the rule file (its provenance records another
/// log's fingerprint) is refused.
#[derive(clap::Args)]
pub struct Args {
    /// The `.frb` file.
    file: PathBuf,
    /// The folder to write (created if needed).
    #[arg(long, short)]
    output: PathBuf,
    /// Markdown (`report.md`) or plain text (`report.txt`).
    #[arg(long, short, value_enum, default_value = "md")]
    format: TextFormatArg,
    /// The training log (default: RB.log.csv if it exists).
    #[arg(long)]
    training_log: Option<PathBuf>,
    /// The reduction log (default: RB.reduce.csv if it exists).
    #[arg(long)]
    reduction_log: Option<PathBuf>,
    /// Run no episodes: no rule usage, policy surface or success rate.
    #[arg(long)]
    no_usage: bool,
    #[command(flatten)]
    templates: TemplatesArg,
}

pub fn run(args: Args) -> super::Outcome {
    report(args)?;
    Ok(super::SUCCESS)
}

fn report(args: Args) -> Result<(), Diagnostics> {
    let rb = friq::load(&args.file)?;
    let templates = args.templates.load()?;
    let existing = |p: PathBuf| p.is_file().then_some(p);
    let inputs = ReportInputs {
        training_log: args
            .training_log
            .or_else(|| existing(logs::training_log_path(&args.file))),
        reduction_log: args
            .reduction_log
            .or_else(|| existing(logs::reduction_log_path(&args.file))),
        rule_file: Some(args.file),
        stages: Vec::new(),
        usage: !args.no_usage,
        sessions: None,
    };
    let path = workflow::write_report(&rb, &args.output, args.format.into(), &templates, &inputs)?;
    super::print(&format!("wrote {}\n", path.display()))?;
    Ok(())
}
