//! `friq codegen RB.frb --lang c|rust [-o DIR] [--name PREFIX] [--f32]`: a standalone controller.

use std::path::PathBuf;

use friq::codegen::{self, Lang, Names, Precision};
use friq::unstable::output;
use friq::{Diagnostics, Error, ErrorKind};

/// Write the rule-base as a standalone controller in C99 or Rust.
///
/// The generated code has the rule-base's constants inlined, uses no heap and no global
/// mutable state, and computes the same bits as `friq infer` (compile C with
/// `-ffp-contract=off`). C gives `DIR/PREFIX.h` and `DIR/PREFIX.c` with `friq_q`,
/// `friq_q_values`, `friq_best_action` and `friq_policy` (`--name` replaces `friq`);
/// Rust gives one module `DIR/PREFIX.rs` with `q`, `q_values`, `best_action` and `policy`.
/// `--f32` generates single precision for small microcontrollers: smaller and faster, with q
/// within the bound the header states.
#[derive(clap::Args)]
pub struct Args {
    /// The rule-base.
    #[arg(value_name = "RB.frb")]
    file: PathBuf,
    /// The language.
    #[arg(long, value_enum)]
    lang: LangArg,
    /// The output folder (created when missing).
    #[arg(long, short, value_name = "DIR", default_value = ".")]
    output: PathBuf,
    /// File stem and symbol prefix (default: files `friq_controller.*`, symbols `friq_*`).
    #[arg(long, value_name = "PREFIX")]
    name: Option<String>,
    /// Single precision (`float`/`f32`) for small microcontrollers: not bit for bit, q within
    /// the bound the generated header states.
    #[arg(long = "f32")]
    single: bool,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum LangArg {
    C,
    Rust,
}

pub fn run(args: Args) -> super::Outcome {
    generate(&args)?;
    Ok(super::SUCCESS)
}

/// An error of code generation as one line naming the rule file, with its hint.
fn in_file(e: &Error, file: &std::path::Path) -> Error {
    let named = Error::new(e.kind(), format!("{}: {}", file.display(), e.message()));
    match e.hint_text() {
        Some(h) => named.hint(h),
        None => named,
    }
}

/// Generates the files and writes them into the output folder as one set.
fn generate(args: &Args) -> Result<(), Diagnostics> {
    let names = Names::new(args.name.as_deref())?;
    let rb = friq::load(&args.file)?;
    let lang = match args.lang {
        LangArg::C => Lang::C,
        LangArg::Rust => Lang::Rust,
    };
    let precision = if args.single {
        Precision::Single
    } else {
        Precision::Exact
    };
    let files = codegen::generate(&rb, lang, precision, &names)
        .map_err(|d| Diagnostics(d.0.iter().map(|e| in_file(e, &args.file)).collect()))?;
    std::fs::create_dir_all(&args.output).map_err(|e| {
        Error::new(
            ErrorKind::Io,
            format!("cannot create `{}`: {e}", args.output.display()),
        )
    })?;
    // The files are one set (a `.h` of one run beside a `.c` of another would compile), all
    // written before anything is printed.
    let mut set = output::Outputs::new();
    for f in files {
        set.add(args.output.join(&f.name), f.text);
    }
    let wrote: String = set
        .paths()
        .map(|p| format!("wrote {}\n", p.display()))
        .collect();
    set.write()?;
    super::print(&wrote)?;
    Ok(())
}
