//! The command-line interface: one file per subcommand.
//!
//! Each subcommand parses its raw arguments (clap), validates them into what the library needs,
//! runs, and returns its [`Outcome`]: an exit code (0 success, 1 a verdict of "no": `check`
//! found errors, `fmt --check` would change a file, `diff` found differences, `run` saw an
//! episode fail; 130 a run that Ctrl-C stopped), or the error that stopped it. [`main`] is the
//! one place where an error becomes a message and exit code 2.
//!
//! Output goes through [`print`], which returns write errors instead of panicking (ripgrep's
//! way): a closed pipe stops the printing quietly (the command's files are written first and
//! its exit code stays its verdict), any other write error is exit code 2 with a message.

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
mod bench_agents;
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
mod lsp;
mod plot;
mod progress;
mod reduce;
mod report;
mod run;
mod sentences;
mod starts;
mod sweep;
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
    Sweep(sweep::Args),
    Run(run::Args),
    Evaluate(evaluate::Args),
    Bench(bench::Args),
    Completions(completions::Args),
    Codegen(codegen::Args),
    Lsp(lsp::Args),
}

/// What a command ends with: its exit code, or the error that stopped it.
pub(crate) type Outcome = Result<i32, friq::Diagnostics>;

/// Run the command line; returns the exit code.
pub fn main() -> i32 {
    // No output of a command replaces a file it read (README "Commands").
    friq::unstable::input::note_inputs();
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
        Command::Sweep(a) => sweep::run(a),
        Command::Run(a) => run::run(a),
        Command::Evaluate(a) => evaluate::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Completions(a) => completions::run(a),
        Command::Codegen(a) => codegen::run(a),
        Command::Lsp(a) => lsp::run(a),
    };
    outcome.unwrap_or_else(|errors| fail(&errors))
}

/// The rule files that `check` and `fmt` take: a folder stands for the `*.frb` files in it
/// (sorted by name), and a temp file a killed friq left (`.NAME.friq-tmp-XXXXXX`, see
/// [`friq::unstable::output::is_leftover`]) is skipped with a note: it is half a file, not an input.
///
/// # Errors
/// A folder that cannot be read.
pub(crate) fn rule_files(
    args: &[std::path::PathBuf],
) -> Result<Vec<std::path::PathBuf>, friq::Error> {
    let mut files = Vec::new();
    for path in args {
        if path.is_dir() {
            let mut inside: Vec<_> = std::fs::read_dir(path)
                .map_err(|e| friq::Error::io(path, "read the folder", e))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.is_file() && p.extension().is_some_and(|x| x == "frb"))
                .collect();
            inside.sort();
            files.extend(inside);
        } else if friq::unstable::output::is_leftover(path) {
            eprintln!(
                "note: skipping `{}`: a temporary file of a friq write that was killed (remove it)",
                path.display()
            );
        } else {
            files.push(path.clone());
        }
    }
    Ok(files)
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

/// Whether standard output's reader has left (a closed pipe): nothing more is printed.
static READER_LEFT: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Write `text` to standard output and flush it. A closed pipe (`friq ... | head -c0`) is no
/// error: the reader asked for no more, so nothing more is printed and the command still
/// finishes its job and exits with its verdict.
///
/// # Errors
/// The write error, e.g. a closed pipe or a full disk.
pub(crate) fn print(text: &str) -> Result<(), friq::Error> {
    use std::io::Write;
    use std::sync::atomic::Ordering;
    if READER_LEFT.load(Ordering::Relaxed) {
        return Ok(());
    }
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {
            READER_LEFT.store(true, Ordering::Relaxed);
            Ok(())
        }
        done => done.map_err(|e| friq::Error::from_io(format!("cannot write the output: {e}"), e)),
    }
}

/// How many diagnostics of one kind a command shows before it counts the rest
/// ([`friq::unstable::text::render_capped`]).
const SHOWN_PER_KIND: usize = 10;

/// Diagnostics as a command shows them: with excerpts, at most [`SHOWN_PER_KIND`] of a kind.
pub(crate) fn shown(list: &[friq::Error]) -> String {
    friq::unstable::text::render_capped(list, SHOWN_PER_KIND)
}

/// An error a command ends with.
pub(crate) trait Failure {
    /// Whether it is a closed standard output (a pipe whose reader left).
    fn broken_pipe(&self) -> bool;
    /// The errors, for [`shown`].
    fn errors(&self) -> &[friq::Error];
}

impl Failure for friq::Error {
    fn broken_pipe(&self) -> bool {
        self.io_kind() == Some(std::io::ErrorKind::BrokenPipe)
    }

    fn errors(&self) -> &[friq::Error] {
        std::slice::from_ref(self)
    }
}

impl Failure for friq::Diagnostics {
    fn broken_pipe(&self) -> bool {
        self.errors().iter().any(Failure::broken_pipe)
    }

    fn errors(&self) -> &[friq::Error] {
        friq::Diagnostics::errors(self)
    }
}

/// Print an error (with its source excerpt) to stderr and return [`FAILURE`]; a closed pipe
/// ends quietly with [`SUCCESS`], as ripgrep does: the reader asked for no more.
fn fail(e: &impl Failure) -> i32 {
    if e.broken_pipe() {
        return SUCCESS;
    }
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "{}", shown(e.errors()));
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
