//! A rule file read and checked: its text lowered into a rule-base ([`crate::language`]),
//! then checked against what the text alone cannot decide.
//!
//! Lowering checks names, order and ranges; this module checks what needs the environments
//! and learning, with the source spans lowering records, so its errors are located as
//! lowering's are:
//!
//! - the `environment` line names a known environment, or a command line that splits into a
//!   program and its arguments;
//! - the file fits its built-in environment: state dimension count, action values in its range
//!   ([`crate::env::check_fit`], the check `train` makes too);
//! - edits of the grid do what the user expects: the reference quantisers of the paper's
//!   benchmarks ignore the file's grid in `compat = reference`, and elsewhere a term off the
//!   `resolution` lattice is a grid point of its own (warnings, docs/friq-spec.md 9);
//! - the Shepard power keeps every weight `1/d^P` in the range of numbers on the file's vague
//!   environments (docs/friq-spec.md 2.9), else every answer would be NaN.
//!
//! Every way of reading a rule file ([`load`], [`parse_str`], ...) goes through here; the
//! errors of both stages come together, in source order.

mod reference;

use std::path::Path;
use std::sync::Arc;

use crate::env::{self, EnvError, StateGrid};
use crate::error::{Diagnostics, Error, ErrorKind, did_you_mean, list_words};
use crate::language::{self, Anchors, Lowered, Spans};
use crate::model::{Compat, EnvironmentDecl, RuleBase, SettingName};
use crate::number;
use crate::source::{Location, Source};

/// Parse a source into a rule-base, or every error of the file. Warnings are dropped; see
/// [`parse_with_warnings`].
///
/// ```
/// use friq::Source;
///
/// let text = std::fs::read_to_string("tests/fixtures/valid/tiny.frb")?;
/// let rb = friq::parse(&Source::new("tiny.frb", text))?;
/// assert_eq!((rb.name.as_str(), rb.rules.len()), ("tiny", 2));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn parse(source: &Arc<Source>) -> Result<RuleBase, Diagnostics> {
    parse_with_warnings(source).map(|(rb, _)| rb)
}

/// Parse a source into a rule-base and its warnings (such as duplicate rules), or every error.
///
/// ```
/// use friq::Source;
///
/// let text = std::fs::read_to_string("tests/fixtures/valid/tiny.frb")?;
/// let twice = format!("{text}if position is left and velocity is slow then left (q = -10)\n");
/// let (rb, warnings) = friq::parse_with_warnings(&Source::new("twice.frb", twice))?;
/// assert_eq!(rb.rules.len(), 3);
/// assert!(warnings.iter().any(|w| w.message().starts_with("duplicate rule")));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn parse_with_warnings(source: &Arc<Source>) -> Result<(RuleBase, Vec<Error>), Diagnostics> {
    check(language::lower(source)?)
}

/// The checks of a lowered file, with lowering's own errors, in source order.
fn check(lowered: Lowered) -> Result<(RuleBase, Vec<Error>), Diagnostics> {
    let mut checked = Checked::default();
    checked.environment_line(&lowered);
    // The environment line's errors come first among those at one place: lowering met it
    // before anything else.
    let mut errors = std::mem::take(&mut checked.errors);
    errors.extend(lowered.errors);
    if let Some(rb) = &lowered.rulebase {
        checked.fit(rb, &lowered.anchors);
        checked.grids(rb, &lowered.anchors);
        if errors.is_empty() && checked.errors.is_empty() {
            checked.shepard_power(rb, &lowered.anchors);
        }
    }
    errors.append(&mut checked.errors);
    if errors.is_empty() {
        let rb = lowered
            .rulebase
            .expect("a rule-base is built whenever no error was recorded");
        let mut warnings = checked.warnings;
        warnings.extend(lowered.warnings);
        return Ok((rb, warnings));
    }
    errors.sort_by_key(|e| e.location().map_or(usize::MAX, |loc| loc.span.start));
    Err(Diagnostics(errors))
}

/// Parse a source as [`parse_with_warnings`] does, and say where each item is written: the
/// spans are there whenever the text follows the grammar, whatever its other errors.
///
/// ```
/// let source = friq::Source::new("t.frb", "rulebase t\nstate x { universe 0 .. 1 step 1 term a = 0 }\nif x is b then a (q = 1)\n");
/// let (checked, spans) = friq::unstable::check::parse_located(&source);
/// assert!(checked.is_err()); // no action dimension, and `b` is no term of `x`
/// assert_eq!(spans.unwrap().rules[0].conditions[0].dimension.name, "x");
/// ```
#[allow(clippy::type_complexity)]
pub fn parse_located(
    source: &Arc<Source>,
) -> (Result<(RuleBase, Vec<Error>), Diagnostics>, Option<Spans>) {
    match language::lower_located(source) {
        Ok((lowered, spans)) => (check(lowered), Some(spans)),
        Err(e) => (Err(e), None),
    }
}

/// Parse a text under a display name (the name the errors point at).
///
/// ```
/// let errors = friq::parse_str("broken.frb", "rulebase \"broken\"\n").unwrap_err();
/// let first = &errors.errors()[0];
/// assert_eq!(first.message(), "the rule-base has no action dimension");
/// assert_eq!(first.to_string(), "broken.frb:1:1: the rule-base has no action dimension");
/// ```
pub fn parse_str(name: &str, text: &str) -> Result<RuleBase, Diagnostics> {
    parse(&Source::new(name, text))
}

/// Read and parse a file.
///
/// ```
/// let rb = friq::load("rulebases/cartpole.frb".as_ref())?;
/// assert_eq!(rb.states.len(), 4);
/// let missing = friq::load("no/such.frb".as_ref()).unwrap_err();
/// assert_eq!(missing.errors()[0].kind(), friq::ErrorKind::Io);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn load(path: &Path) -> Result<RuleBase, Diagnostics> {
    load_with_warnings(path).map(|(rb, _)| rb)
}

/// Read and parse a file, keeping its warnings (what `friq check` prints).
///
/// ```
/// let (rb, warnings) = friq::load_with_warnings("tests/fixtures/warnings/duplicate_rule.frb".as_ref())?;
/// assert!(!rb.rules.is_empty());
/// assert!(warnings.iter().all(friq::Error::is_warning));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn load_with_warnings(path: &Path) -> Result<(RuleBase, Vec<Error>), Diagnostics> {
    let text = crate::input::read_text(path, crate::input::Kind::Document)?;
    let (mut rb, warnings) = parse_with_warnings(&Source::new(path.display().to_string(), text))?;
    // A process environment starts in the rule file's folder, or in the folder its `in`
    // gives relative to it (README "Environment protocol").
    if let Some(EnvironmentDecl::Process { dir, folder, .. }) = &mut rb.environment {
        let base = path.parent().filter(|p| !p.as_os_str().is_empty());
        let base = base.map_or_else(|| Path::new(".").to_path_buf(), Path::to_path_buf);
        *dir = Some(match folder {
            Some(f) => base.join(f),
            None => base,
        });
    }
    Ok((rb, warnings))
}

/// The errors and warnings of the checks, in the order they were found.
#[derive(Default)]
struct Checked {
    errors: Vec<Error>,
    warnings: Vec<Error>,
}

impl Checked {
    fn error(&mut self, kind: ErrorKind, at: &Location, message: impl Into<String>, hint: String) {
        self.errors
            .push(Error::new(kind, message).at(at.clone()).hint(hint));
    }

    /// The `environment` line's target: a built-in's name must be known, a process's command
    /// line must split into a program and its arguments.
    fn environment_line(&mut self, lowered: &Lowered) {
        let (Some(decl), Some(at)) = (&lowered.environment, &lowered.anchors.environment) else {
            return;
        };
        match decl {
            EnvironmentDecl::Builtin(name) => self.known_environment(name, at),
            EnvironmentDecl::Process { command, .. } => {
                if env::command::split(command).is_none_or(|argv| argv.is_empty()) {
                    self.error(
                        ErrorKind::InvalidValue,
                        at,
                        "the process environment's command line is empty or has an unclosed quote",
                        "give the program and its arguments, e.g. `environment process \"python3 my_env.py\"`".into(),
                    );
                }
            }
            EnvironmentDecl::Gymnasium(_) => {}
        }
    }

    fn known_environment(&mut self, name: &str, at: &Location) {
        let known = env::NAMES;
        if known.contains(&name) {
            return;
        }
        let hint = match did_you_mean(name, known.iter().copied()) {
            Some(s) => format!(
                "did you mean `{s}`? known environments: {}",
                list_words(known)
            ),
            None => format!("known environments: {}", list_words(known)),
        };
        let message = format!("unknown environment `{name}`");
        self.error(ErrorKind::UnknownName, at, message, hint);
    }

    /// A file naming a known built-in must fit it (docs/friq-spec.md 4): the check `train`
    /// makes through [`env::check_fit`], here with the location of what does not fit.
    fn fit(&mut self, rb: &RuleBase, anchors: &Anchors) {
        // Process and Gymnasium environments are checked when they start and say what they take.
        let Some(name) = rb.environment.as_ref().and_then(EnvironmentDecl::builtin) else {
            return;
        };
        let Some(builtin) = env::builtin(name) else {
            return; // already reported as an unknown environment
        };
        let (Some(env_at), Some(action)) = (&anchors.environment, &anchors.action) else {
            return;
        };
        let values: Vec<f64> = rb.action.terms.iter().map(|t| t.value).collect();
        let Err(e) = builtin.check_fit(rb.states.len(), &values) else {
            return;
        };
        let (at, note) = match &e {
            EnvError::DimensionMismatch { expected, .. } if rb.states.len() > *expected => {
                (&anchors.states[*expected].name, true)
            }
            EnvError::ActionOutOfRange {
                index: Some(index), ..
            } => (&action.terms[*index], true),
            _ => (env_at, false),
        };
        let mut err = Error::new(ErrorKind::InvalidValue, e.to_string()).at(at.clone());
        if note {
            err = err.note(
                Some(env_at.clone()),
                format!("the environment `{name}` is named here"),
            );
        }
        if let Some(h) = e.hint() {
            err = err.hint(h);
        }
        self.errors.push(err);
    }

    /// Warns where an edit of the grid would not do what the user expects (docs/friq-spec.md
    /// 9): in `compat = reference` the paper's benchmarks quantise their own way, elsewhere a
    /// term off the `resolution` lattice is a grid point of its own.
    fn grids(&mut self, rb: &RuleBase, anchors: &Anchors) {
        let Some(decl) = &rb.environment else {
            return;
        };
        let grids: Vec<StateGrid> = rb
            .states
            .iter()
            .map(|d| StateGrid {
                values: d.grid(),
                step: d.grid_step().unwrap_or(f64::NAN),
            })
            .collect();
        let at = |k: usize, term: Option<usize>| -> Location {
            term.and_then(|t| anchors.states[k].terms.get(t))
                .unwrap_or(&anchors.states[k].name)
                .clone()
        };
        let reference = decl
            .builtin()
            .and_then(env::builtin)
            .filter(|_| rb.settings.compat() == Compat::Reference)
            .and_then(|b| Some((b.name(), b.reference_quantiser()?)));
        if let Some((name, quantiser)) = reference {
            for ignored in reference::ignored_in_reference(quantiser, &grids) {
                let w = Error::new(
                    ErrorKind::InvalidValue,
                    format!(
                        "in `compat = reference` `{name}` does not quantise onto the grid of `{}`",
                        rb.states[ignored.dim].name
                    ),
                )
                .at(at(ignored.dim, ignored.term))
                .note(None, ignored.reason)
                .hint("set `compat = clean` to learn on the file's own grid (docs/friq-spec.md 9)")
                .warning();
                self.warnings.push(w);
            }
            return;
        }
        let Ok(grid) = env::FileGrid::new("file", &grids) else {
            return; // the terms are reported elsewhere
        };
        for (k, off) in grid.off_lattice().into_iter().enumerate() {
            let Some(t) = off else { continue };
            let d = &rb.states[k];
            let term = &d.terms[t];
            let step = number::format(grids[k].step);
            let w = Error::new(
                ErrorKind::InvalidValue,
                format!(
                    "term `{}` = {} is not on the lattice of {} steps from the first term {}",
                    term.name,
                    number::format(term.value),
                    if d.resolution.is_some() { format!("`resolution` {step}") } else { format!("the smallest term gap {step}") },
                    number::format(grids[k].values[0])
                ),
            )
            .at(at(k, Some(t)))
            .note(None, "observations snap to the nearest of the terms and the lattice points, so this term is a grid point of its own between lattice points (docs/friq-spec.md 9)")
            .hint("move the term onto the lattice, or give a `resolution` that divides the gaps between the terms")
            .warning();
            self.warnings.push(w);
        }
    }

    /// The Shepard power must keep every weight `1/d^P` in the f64 range on this rule-base's
    /// vague environments (docs/friq-spec.md 2.9), or every answer would be NaN.
    ///
    /// A dimension FIVE cannot build at all is an error here too (at its name), so `check`
    /// refuses what every other command refuses.
    fn shepard_power(&mut self, rb: &RuleBase, anchors: &Anchors) {
        let names = anchors.states.iter().chain(anchors.action.iter());
        let mut envs = Vec::new();
        for (d, at) in rb.dimensions().zip(names) {
            match crate::inference::vague_env(d) {
                Ok(env) => envs.push(env),
                Err(e) => self.errors.push(e.at(at.name.clone())),
            }
        }
        if envs.len() < rb.dimensions().count() {
            return;
        }
        let power = rb.shepard_power();
        let limit = crate::five::power_limit(&envs);
        if power <= limit {
            return;
        }
        let at = anchors
            .settings
            .iter()
            .find(|(n, _)| *n == SettingName::ShepardPower)
            .map_or(&anchors.header, |(_, l)| l);
        let message = format!(
            "`shepard_power` {} is too large for these universes: the rule weights 1/d^P would leave the range of numbers",
            number::format(power)
        );
        let most = (limit * 1e3).floor() / 1e3;
        let hint = if most > 0.0 {
            format!(
                "use a power of at most {} (the default is the number of antecedent dimensions, {})",
                number::format(most),
                rb.antecedent_dims()
            )
        } else {
            // No positive power keeps the weights in range: the universes are the problem.
            "no power works for these dimensions: the ratio of their largest to their smallest scaled distance leaves the range of numbers; widen very narrow fuzzy sets, narrow the universes or coarsen their steps".to_owned()
        };
        self.error(ErrorKind::InvalidValue, at, message, hint);
    }
}
