//! `friq plot partitions|curve|reduction ...`: SVG plots of a rule-base or a run.

use std::path::{Path, PathBuf};

use crate::logs::{ReductionLog, TrainingLog};
use crate::model::RuleBase;
use crate::{language, output, plot};

/// Draw SVG plots of a rule-base's partitions, a learning curve or a reduction history.
///
/// The same input always gives the same bytes.
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    what: What,
}

#[derive(clap::Subcommand)]
enum What {
    /// One SVG per dimension (`DIR/NAME.svg`): the terms, their fuzzy sets, the scaling
    /// function and the rule positions.
    Partitions {
        /// The `.frb` file.
        file: PathBuf,
        /// The folder to write into (created if missing).
        #[arg(long, short, value_name = "DIR")]
        output: PathBuf,
    },
    /// The learning curve of a training log (`episode,steps,reward,rules,max_dq,seconds`):
    /// reward, steps and rules per episode.
    Curve {
        /// The training log.
        log: PathBuf,
        /// The SVG file to write.
        #[arg(long, short, value_name = "OUT.svg")]
        output: PathBuf,
    },
    /// The history of a reduction log (`trial,rules_removed,accepted,steps,reward`): rules left
    /// and reward per trial, accepted and rejected trials marked apart.
    Reduction {
        /// The reduction log.
        log: PathBuf,
        /// The number of rules the reduction started from (the constructed rule-base's).
        #[arg(long, value_name = "N")]
        initial_rules: u64,
        /// The SVG file to write.
        #[arg(long, short, value_name = "OUT.svg")]
        output: PathBuf,
    },
}

pub fn run(args: Args) -> i32 {
    let done = match args.what {
        What::Partitions { file, output } => match language::load(&file) {
            Ok(rb) => partitions(&rb, &output),
            Err(d) => return super::fail(&d),
        },
        What::Curve { log, output } => TrainingLog::read(&log)
            .and_then(|l| plot::learning_curve(&l))
            .and_then(|svg| output::write_atomic(&output, svg.as_bytes())),
        What::Reduction {
            log,
            initial_rules,
            output,
        } => ReductionLog::read(&log)
            .and_then(|l| plot::reduction_history(&l, initial_rules))
            .and_then(|svg| output::write_atomic(&output, svg.as_bytes())),
    };
    match done {
        Ok(()) => super::SUCCESS,
        Err(e) => super::fail(&e),
    }
}

/// Write one partition plot per dimension into `dir`.
fn partitions(rb: &RuleBase, dir: &Path) -> Result<(), crate::Error> {
    std::fs::create_dir_all(dir).map_err(|e| crate::Error::io(dir, "create the folder", e))?;
    for (i, name) in plot::file_names(rb).iter().enumerate() {
        let svg = plot::partition(rb, i)?;
        output::write_atomic(&dir.join(name), svg.as_bytes())?;
    }
    Ok(())
}
