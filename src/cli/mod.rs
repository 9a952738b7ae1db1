//! The command-line interface: one file per subcommand.
//!
//! Each subcommand parses its raw arguments (clap), validates them into what the library needs,
//! runs, and returns its [`Outcome`]: an exit code (0 success, 1 a verdict of "no": `check`
//! found errors, `fmt --check` would change a file, `diff` found differences, `run` saw an
//! episode fail; 130 a run that Ctrl-C stopped), or the error that stopped it. [`main`] is the
//! one place where an error becomes a message and exit code 2.
//!
//! Output goes through [`print`], which returns write errors instead of panicking (ripgrep's
//! way): a closed pipe ends the command quietly, any other write error is exit code 2 with a
//! message.

/// `println!` that returns the write error (see [`print`]).
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::cli::print(&format!("{}\n", format_args!($($arg)*)))
    };
}

/// `print!` that returns the write error (see [`print`]).
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::cli::print(&format!($($arg)*))
    };
}

mod bench;
mod bench_gymnasium;
mod bench_process;
mod bench_reduce;
mod bench_scaling;
mod check;
mod codegen;
mod completions;
mod csv;
mod diff;
mod env;
mod evaluate;
mod export;
mod extract;
mod fmt;
mod import;
mod infer;
mod list;
mod plot;
mod progress;
mod reduce;
mod report;
mod run;
mod sentences;
mod starts;
mod table;
mod train;

use clap::{Parser, Subcommand};

/// Exit code: success.
pub const SUCCESS: i32 = 0;
/// Exit code: the answer is "no".
pub const VERDICT_NO: i32 = 1;
/// Exit code: the command could not do its job.
pub const FAILURE: i32 = 2;

/// friq: readable fuzzy rule-bases learned by FRIQ-learning on top of FIVE interpolation.
///
/// Write or seed a sparse rule-base in a `.frb` file, let friq learn and shrink it, and read
/// the result as a handful of rules in near-natural language.
#[derive(Parser)]
#[command(name = "friq", version, about, long_about)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    Check(check::Args),
    Fmt(fmt::Args),
    Export(export::Args),
    Import(import::Args),
    List(list::Args),
    Reduce(reduce::Args),
    Infer(infer::Args),
    Table(table::Args),
    Sentences(sentences::Args),
    Diff(diff::Args),
    Env(env::Args),
    Plot(plot::Args),
    Report(report::Args),
    Extract(extract::Args),
    Train(train::Args),
    Run(run::Args),
    Evaluate(evaluate::Args),
    Bench(bench::Args),
    Completions(completions::Args),
    Codegen(codegen::Args),
}

/// What a command ends with: its exit code, or the error that stopped it.
pub(crate) type Outcome = Result<i32, friq::Diagnostics>;

/// Run the command line; returns the exit code.
pub fn main() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let code = if e.use_stderr() { FAILURE } else { SUCCESS };
            let _ = e.print();
            return code;
        }
    };
    let outcome = match cli.command {
        Command::Check(a) => check::run(a),
        Command::Fmt(a) => fmt::run(a),
        Command::Export(a) => export::run(a),
        Command::Import(a) => import::run(a),
        Command::List(a) => list::run(a),
        Command::Reduce(a) => reduce::run(a),
        Command::Infer(a) => infer::run(a),
        Command::Table(a) => table::run(a),
        Command::Sentences(a) => sentences::run(a),
        Command::Diff(a) => diff::run(a),
        Command::Env(a) => env::run(a),
        Command::Plot(a) => plot::run(a),
        Command::Report(a) => report::run(a),
        Command::Extract(a) => extract::run(a),
        Command::Train(a) => train::run(a),
        Command::Run(a) => run::run(a),
        Command::Evaluate(a) => evaluate::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Completions(a) => completions::run(a),
        Command::Codegen(a) => codegen::run(a),
    };
    outcome.unwrap_or_else(|errors| fail(&errors))
}

/// Refuse an output that is one of the inputs (`None` is standard output).
pub(crate) fn guard(
    out: Option<&std::path::Path>,
    inputs: &[&std::path::Path],
) -> Result<(), friq::Error> {
    match out {
        Some(o) if o.as_os_str() != "-" => friq::unstable::output::ensure_not_input(o, inputs),
        _ => Ok(()),
    }
}

/// The output file of `-o`, unless it is standard output (`None` or `-`).
pub(crate) fn file_output(out: Option<&std::path::Path>) -> Option<&std::path::Path> {
    out.filter(|o| o.as_os_str() != "-")
}

/// `--set NAME=VALUE` arguments, checked; every bad one is reported.
pub(crate) fn parse_sets(
    sets: &[String],
) -> Result<Vec<(friq::model::SettingName, friq::model::SettingValue)>, friq::Diagnostics> {
    let (ok, errors): (Vec<_>, Vec<_>) = sets
        .iter()
        .map(|t| friq::unstable::language::parse_assignment_in("--set", t, "--set alpha=0.5"))
        .partition(Result::is_ok);
    if errors.is_empty() {
        Ok(ok.into_iter().map(Result::unwrap).collect())
    } else {
        Err(friq::Diagnostics(
            errors.into_iter().filter_map(Result::err).collect(),
        ))
    }
}

/// Write `text` to standard output and flush it.
///
/// # Errors
/// The write error, e.g. a closed pipe or a full disk.
pub(crate) fn print(text: &str) -> Result<(), friq::Error> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|()| out.flush())
        .map_err(|e| friq::Error::from_io(format!("cannot write the output: {e}"), e))
}

/// An error a command ends with.
pub(crate) trait Failure: std::fmt::Display {
    /// Whether it is a closed standard output (a pipe whose reader left).
    fn broken_pipe(&self) -> bool;
}

impl Failure for friq::Error {
    fn broken_pipe(&self) -> bool {
        self.io_kind() == Some(std::io::ErrorKind::BrokenPipe)
    }
}

impl Failure for friq::Diagnostics {
    fn broken_pipe(&self) -> bool {
        self.errors().iter().any(Failure::broken_pipe)
    }
}

/// Print an error (with its source excerpt) to stderr and return [`FAILURE`]; a closed pipe
/// ends quietly with [`SUCCESS`], as ripgrep does: the reader asked for no more.
fn fail(e: &impl Failure) -> i32 {
    if e.broken_pipe() {
        return SUCCESS;
    }
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "{e:#}");
    FAILURE
}

/// `--templates DIR`, shared by the commands that render templates.
#[derive(clap::Args)]
pub(crate) struct TemplatesArg {
    /// A folder of templates (`table.txt.j2`, `labels.md.j2`, `sentences.txt.j2`,
    /// `macros.j2`, ...) that replace the shipped ones of the same name.
    #[arg(long, value_name = "DIR")]
    templates: Option<std::path::PathBuf>,
}

impl TemplatesArg {
    /// The shipped templates with the folder's replacements.
    pub(crate) fn load(&self) -> Result<friq::report::Templates, friq::Error> {
        match &self.templates {
            Some(dir) => friq::report::Templates::with_overrides(dir),
            None => Ok(friq::report::Templates::embedded()),
        }
    }
}
