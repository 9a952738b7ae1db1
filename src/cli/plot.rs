//! `friq plot partitions|surface|curve|reduction ...`: SVG plots of a rule-base or a run.

use std::path::{Path, PathBuf};

use friq::RuleBase;
use friq::inference::parse_point;
use friq::logs::{ReductionLog, TrainingLog};
use friq::plot;
use friq::plot::{SurfaceSpec, SurfaceValue};
use friq::unstable::output;
use friq::unstable::text::{did_you_mean, list_words};
use friq::{Error, ErrorKind};

/// Draw SVG plots of a rule-base's partitions or policy surface, a learning curve or a
/// reduction history.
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
    /// A heat map over two state dimensions, the others fixed: each cell coloured by the
    /// greedy action at its centre (a legend of the actions that occur) or by the best q there
    /// (a colour bar).
    ///
    /// Each axis spans the dimension's terms and rule positions, padded by one grid step (its
    /// `resolution`, else its smallest term gap) on each side, within the universe. The cells
    /// are answered as `friq infer --at` answers their centres.
    Surface {
        /// The `.frb` file.
        file: PathBuf,
        /// The state dimension on the x axis.
        #[arg(long, value_name = "DIM")]
        x: String,
        /// The state dimension on the y axis.
        #[arg(long, value_name = "DIM")]
        y: String,
        /// Values of every other state dimension: `DIM=VALUE` pairs separated by commas (or
        /// repeat `--fix`); a value is a number, a term name or `any`.
        #[arg(long, value_name = "DIM=VALUE,...")]
        fix: Vec<String>,
        /// What colours a cell: the greedy action or the best q.
        #[arg(long, value_enum, default_value = "action")]
        value: ValueArg,
        /// Cells per axis (the plot has N×N).
        #[arg(long, value_name = "N", default_value_t = 60,
              value_parser = clap::value_parser!(u16).range(1..=1000))]
        resolution: u16,
        /// Show the policy that runs: each cell quantised as learning did, as `friq run` and
        /// `infer --policy` see it (the report's surface). Without it the cells show the raw
        /// interpolation between the rules, as `infer --at` answers.
        #[arg(long)]
        policy: bool,
        /// The SVG file to write.
        #[arg(long, short, value_name = "OUT.svg")]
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
    /// The history of a reduction log (`trial,rules_removed,accepted,steps,reward,rules`):
    /// rules left and reward per trial, accepted and rejected trials marked apart.
    Reduction {
        /// The reduction log.
        log: PathBuf,
        /// Check that the reduction started from this many rules (the log records it).
        #[arg(long, value_name = "N")]
        initial_rules: Option<u64>,
        /// The SVG file to write.
        #[arg(long, short, value_name = "OUT.svg")]
        output: PathBuf,
    },
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum ValueArg {
    /// The greedy action (categorical colours).
    Action,
    /// The best q (a continuous colour scale).
    Q,
}

pub fn run(args: Args) -> super::Outcome {
    match args.what {
        What::Partitions { file, output } => partitions(&friq::load(&file)?, &output)?,
        What::Surface {
            file,
            x,
            y,
            fix,
            value,
            resolution,
            policy,
            output,
        } => {
            let rb = friq::load(&file)?;
            let spec = SurfaceSpec {
                quantise: policy,
                ..surface_spec(&rb, &x, &y, &fix, value, resolution.into())?
            };
            output::write_atomic(&output, plot::surface(&rb, &spec)?.as_bytes())?;
        }
        What::Curve { log, output } => TrainingLog::read(&log)
            .and_then(|l| plot::learning_curve(&l, &plot::CurveMarks::default()))
            .and_then(|svg| output::write_atomic(&output, svg.as_bytes()))?,
        What::Reduction {
            log,
            initial_rules,
            output,
        } => ReductionLog::read(&log)
            .and_then(|l| started_from(&log, l, initial_rules))
            .and_then(|l| plot::reduction_history(&l))
            .and_then(|svg| output::write_atomic(&output, svg.as_bytes()))?,
    }
    Ok(super::SUCCESS)
}

/// The log, if it started from `initial` rules (when given).
fn started_from(
    path: &Path,
    log: ReductionLog,
    initial: Option<u64>,
) -> Result<ReductionLog, friq::Error> {
    match initial {
        Some(n) if n != log.initial_rules() => Err(friq::Error::new(
            friq::ErrorKind::InvalidValue,
            format!(
                "`--initial-rules {n}` does not fit `{}`: the reduction started from {} rules",
                path.display(),
                log.initial_rules()
            ),
        )
        .hint("the log records the start; leave out `--initial-rules`")),
        _ => Ok(log),
    }
}

/// Write one partition plot per dimension into `dir`, as one set.
fn partitions(rb: &RuleBase, dir: &Path) -> Result<(), friq::Error> {
    std::fs::create_dir_all(dir).map_err(|e| friq::Error::io(dir, "create the folder", e))?;
    let mut set = output::Outputs::new();
    for (i, name) in plot::file_names(rb).iter().enumerate() {
        set.add(dir.join(name), plot::partition(rb, i)?);
    }
    set.write()
}

/// Resolve `--x`, `--y` and `--fix` against the rule-base: two different state dimensions on
/// the axes, every other one fixed.
fn surface_spec(
    rb: &RuleBase,
    x: &str,
    y: &str,
    fix: &[String],
    value: ValueArg,
    cells: usize,
) -> Result<SurfaceSpec, Error> {
    let x = state_named(rb, "--x", x)?;
    let y = state_named(rb, "--y", y)?;
    if x == y {
        return Err(Error::new(
            ErrorKind::InvalidValue,
            format!("`--x` and `--y` are both `{}`", rb.states[x].name),
        )
        .hint("plot two different state dimensions"));
    }
    let fixed = if fix.is_empty() {
        vec![None; rb.states.len() + 1]
    } else {
        parse_point(rb, &fix.join(","))?.values
    };
    let n = rb.states.len();
    if fixed[n].is_some() {
        return Err(Error::new(
            ErrorKind::InvalidValue,
            format!("`{}` is the action and cannot be fixed", rb.action.name),
        )
        .hint("the plot shows the greedy action (or the best q) over all actions; leave it out of `--fix`"));
    }
    for (k, axis) in [(x, "x"), (y, "y")] {
        if fixed[k].is_some() {
            let name = &rb.states[k].name;
            return Err(Error::new(
                ErrorKind::InvalidValue,
                format!("`{name}` is plotted on the {axis} axis and cannot be fixed too"),
            )
            .hint(format!("leave `{name}` out of `--fix`")));
        }
    }
    let missing: Vec<&str> = (0..n)
        .filter(|k| *k != x && *k != y && fixed[*k].is_none())
        .map(|k| rb.states[k].name.as_str())
        .collect();
    if !missing.is_empty() {
        let pairs: Vec<String> = missing.iter().map(|m| format!("{m}=VALUE")).collect();
        let (verb, them) = if missing.len() == 1 {
            ("is", "a number, a term name or `any`")
        } else {
            ("are", "numbers, term names or `any`")
        };
        return Err(Error::new(
            ErrorKind::Missing,
            format!("{} {verb} neither plotted nor fixed", all_of(&missing)),
        )
        .hint(format!("add `--fix {}` ({them})", pairs.join(","))));
    }
    let state = (0..n).map(|k| fixed[k].unwrap_or(0.0)).collect();
    Ok(SurfaceSpec {
        x,
        y,
        state,
        value: match value {
            ValueArg::Action => SurfaceValue::Action,
            ValueArg::Q => SurfaceValue::Q,
        },
        cells,
        quantise: false,
    })
}

/// The state dimension called `name` (for `flag`), or an error that says which there are.
fn state_named(rb: &RuleBase, flag: &str, name: &str) -> Result<usize, Error> {
    let names: Vec<&str> = rb.states.iter().map(|d| d.name.as_str()).collect();
    let list = format!("the state dimensions are {}", list_words(&names));
    if let Some(k) = names.iter().position(|s| *s == name) {
        return Ok(k);
    }
    if name == rb.action.name {
        return Err(Error::new(
            ErrorKind::InvalidValue,
            format!("`{name}` is the action, not a state dimension"),
        )
        .hint(format!("`{flag}` takes a state dimension; {list}")));
    }
    let e = Error::new(
        ErrorKind::UnknownName,
        format!("`{flag}`: unknown state dimension `{name}`"),
    );
    Err(match did_you_mean(name, names.iter().copied()) {
        Some(s) => e.hint(format!("did you mean `{s}`?")),
        None => e.hint(list),
    })
}

/// "`a`, `b` and `c`".
fn all_of(names: &[&str]) -> String {
    let quoted: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
    match quoted.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} and {last}", rest.join(", ")),
        _ => quoted.concat(),
    }
}
