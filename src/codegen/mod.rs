//! Standalone controllers: a rule-base as C99 or Rust source (`friq codegen`).
//!
//! The generated code answers the questions of [`crate::inference`] with the same bits:
//! the same snapping (docs/friq-spec.md 2.6), the same distance accumulation in rule order
//! (2.8), the same exact-hit rule and Shepard sums (2.9), the same first-maximum choice (3.5),
//! and a correctly rounded power where friq uses `core_math::pow`. Everything is a constant
//! table; the functions use the stack only, touch no global mutable state and are reentrant.
//!
//! [`generate`] is the one entry point. Inside (private files): `model` holds what is
//! emitted, built once from a rule-base (`Controller`); `power` how `|d|^P` is computed so
//! that it matches friq; `quantiser` the observation quantiser of the rule-base's environment
//! as data; `c` and `rust` are the two emitters; `single` is `--f32`, single precision within
//! a documented bound ([`crate::unstable::codegen`] opens the power and the single-precision
//! model to friq's tests).

pub(crate) mod c;
mod comment;
mod literal;
pub(crate) mod model;
mod names;
pub(crate) mod power;
pub(crate) mod quantiser;
pub(crate) mod rust;
pub(crate) mod single;

pub use comment::CommentText;
pub(crate) use model::Controller;
pub use names::{DEFAULT_STEM, Names};
pub(crate) use power::Power;

use crate::error::Diagnostics;
use crate::model::RuleBase;

/// The target language.
///
/// ```
/// use friq::codegen::{Lang, Names, Precision};
///
/// let rb = friq::load("rulebases/cartpole.frb".as_ref())?;
/// let names = Names::new(Some("pole"))?;
/// let c = friq::codegen::generate(&rb, Lang::C, Precision::Exact, &names)?;
/// assert_eq!(
///     c.iter().map(|f| f.name.as_str()).collect::<Vec<_>>(),
///     ["pole.h", "pole.c"]
/// );
/// let rust = friq::codegen::generate(&rb, Lang::Rust, Precision::Exact, &names)?;
/// assert_eq!(rust[0].name, "pole.rs");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Lang {
    /// C99: `PREFIX.h` and `PREFIX.c`.
    C,
    /// Rust: one module, `PREFIX.rs`.
    Rust,
}

/// The arithmetic of the generated code.
///
/// ```
/// use friq::codegen::{Lang, Names, Precision};
///
/// let rb = friq::load("rulebases/cartpole.frb".as_ref())?;
/// let names = Names::new(None)?;
/// let files = friq::codegen::generate(&rb, Lang::Rust, Precision::Single, &names)?;
/// assert!(files[0].text.contains("f32"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Precision {
    /// `double`/`f64`: friq's bits.
    #[default]
    Exact,
    /// `float`/`f32` (`--f32`): within [`single::Tolerance`].
    Single,
}

/// One generated file: its name (no folder) and its text.
///
/// ```
/// use friq::codegen::{Lang, Names, Precision};
///
/// let rb = friq::load("rulebases/cartpole.frb".as_ref())?;
/// let dir = tempfile::tempdir()?;
/// for file in friq::codegen::generate(&rb, Lang::C, Precision::Exact, &Names::new(None)?)? {
///     std::fs::write(dir.path().join(&file.name), &file.text)?;
/// }
/// assert!(dir.path().join("friq_controller.c").is_file());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct File {
    /// The file name, e.g. `friq_controller.c`.
    pub name: String,
    /// The source text.
    pub text: String,
}

/// The controller of `rb` in `lang` and `precision`: the files to write, in order.
///
/// ```
/// use friq::codegen::{Lang, Names, Precision};
///
/// let rb = friq::load("rulebases/cartpole.frb".as_ref())?;
/// let files = friq::codegen::generate(&rb, Lang::C, Precision::Exact, &Names::new(None)?)?;
/// let header = &files[0];
/// assert_eq!(header.name, "friq_controller.h");
/// assert!(header.text.contains("friq_q"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
/// A rule-base FIVE cannot load (see [`crate::inference::Interpolator::new`]), one without
/// rules, an environment without a known quantiser, or (single precision) one whose
/// distances do not fit `f32`.
pub fn generate(
    rb: &RuleBase,
    lang: Lang,
    precision: Precision,
    names: &Names,
) -> Result<Vec<File>, Diagnostics> {
    let controller = Controller::new(rb)?;
    if precision == Precision::Single {
        let single = single::Single::new(rb)?;
        let about = about(&controller, lang, precision);
        return Ok(match lang {
            Lang::C => single::c::emit(&single, &about, names),
            Lang::Rust => single::rust::emit(&single, &about, names),
        });
    }
    Ok(match lang {
        Lang::C => c::emit(&controller, names),
        Lang::Rust => rust::emit(&controller, names),
    })
}

/// The lines of the comment every generated file starts with: where it comes from, what it
/// reproduces and how to build it.
fn about(c: &Controller, lang: Lang, precision: Precision) -> Vec<String> {
    let mut lines = vec![
        format!(
            "Generated by `friq codegen` from rule-base \"{}\": {} rules, {} state dimensions, {} actions.",
            c.name,
            c.rules(),
            c.state_dims(),
            c.actions.len()
        ),
        "No heap, no global mutable state, reentrant; only the standard math library.".into(),
    ];
    if precision == Precision::Exact {
        lines.push(match c.power {
            Power::Exact(p) => format!(
                "Computes the same bits as `friq infer` (Shepard power {p}, correctly rounded)."
            ),
            Power::General(p) => format!(
                "Shepard power {p} is not whole: it uses the library `pow`, so q agrees with `friq infer` within {:e} of the largest |q| of the rules.",
                power::GENERAL_TOLERANCE
            ),
        });
    }
    if lang == Lang::C {
        lines.push(match precision {
            Precision::Exact => "Compile with -ffp-contract=off (no fused multiply-add), e.g. `cc -std=c99 -O2 -ffp-contract=off -c FILE.c`; link with -lm.",
            Precision::Single => "Compile with -ffp-contract=off (the bound assumes no fused multiply-add), e.g. `cc -std=c99 -O2 -ffp-contract=off -c FILE.c`; link with -lm.",
        }.into());
    }
    lines.push(match c.exact_hit {
        crate::five::ExactHit::First => {
            "An exact hit answers with the first hitting rule (compat = reference).".into()
        }
        _ => "An exact hit answers with the mean of the hitting rules (compat = clean).".into(),
    });
    lines.push(match c.quantiser.0.first() {
        Some(quantiser::Rule::Snap(_)) => {
            "`policy` quantises the observation onto the rule-base's grid (its terms and `resolution` lattice), as friq's learner does, then takes the best action."
                .into()
        }
        _ => {
            "`policy` quantises the observation with the benchmark's reference quantiser, as friq's learner does, then takes the best action."
                .into()
        }
    });
    lines
}
