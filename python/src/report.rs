//! `friq.report`: the report folder of `friq report`.

use std::path::PathBuf;

use friq::logs;
use friq::report::{Templates, TextFormat};
use friq::workflow::{self, ReportInputs};
use pyo3::prelude::*;

use crate::environment;
use crate::errors::value_error;
use crate::rulebase::{PyRuleBase, existing};
use crate::workflow::Run;

/// Write the report of a rule-base into a folder, as `friq report` does.
///
/// The report (``report.md`` or ``report.txt``) gives the rules as tables and sentences, the
/// partitions, and, when the rule-base can run, its greedy run, its success rate over
/// `report_episodes` seeded starts, the policy surface and each rule's usage. A rule-base
/// read from or written to a file gets its learning curve and reduction history from the
/// logs beside that file (``RB.log.csv``, ``RB.reduce.csv``), checked to belong to it.
///
/// Parameters
/// ----------
/// rb : RuleBase
///     The rule-base to report on.
/// dir : str or os.PathLike
///     The folder to write into (created if needed); the report's SVGs go beside it.
/// env : str, type, callable or environment object, optional
///     Where the rule-base runs for its usage, surface and success rate, as for `train`.
///     Default None: the file's own environment; a rule-base without one and without `env`
///     is reported "not judged".
/// format : {"md", "txt"}, default "md"
///     Markdown or plain text.
/// usage : bool, default True
///     Run the rule-base (usage, surface, success rate); False writes the tables only.
/// templates : str or os.PathLike, optional
///     A folder of templates overriding the built-in ones (``friq report --templates``).
///
/// Returns
/// -------
/// str
///     The report's path.
///
/// Raises
/// ------
/// FriqError
///     An unknown format (a `FriqValueError`), a log that does not belong to the rule file, a
///     folder that cannot be written, or the environment failed.
///
/// Examples
/// --------
/// With `reduced` from `reduce`'s example:
///
/// >>> friq.report(reduced, "out/CartPole-v1")
/// 'out/CartPole-v1/report.md'
/// >>> friq.report(reduced, "out/on-gymnasium", env=gymnasium.make("CartPole-v1"))
/// 'out/on-gymnasium/report.md'
#[pyfunction]
#[pyo3(signature = (rb, dir, env = None, *, format = "md", usage = true, templates = None))]
pub fn report(
    py: Python<'_>,
    rb: &PyRuleBase,
    dir: PathBuf,
    env: Option<&Bound<'_, PyAny>>,
    format: &str,
    usage: bool,
    templates: Option<PathBuf>,
) -> PyResult<String> {
    let format = match format {
        "md" => TextFormat::Markdown,
        "txt" => TextFormat::Text,
        other => {
            return Err(value_error(format!(
                "unknown report format `{other}`; use \"md\" or \"txt\""
            )));
        }
    };
    let env = environment::resolve(env)?;
    let input = env.apply(&rb.rb);
    let mut run = Run::start(py, &env, &input)?;
    let inputs = ReportInputs {
        training_log: rb
            .path
            .as_deref()
            .and_then(|p| existing(logs::training_log_path(p))),
        reduction_log: rb
            .path
            .as_deref()
            .and_then(|p| existing(logs::reduction_log_path(p))),
        rule_file: rb.path.clone(),
        stages: Vec::new(),
        usage,
        sessions: run.factory(),
    };
    let written = py.detach(|| {
        let templates = match &templates {
            Some(d) => Templates::with_overrides(d)?,
            None => Templates::embedded(),
        };
        workflow::write_report(&input, &dir, format, &templates, &inputs)
    });
    Ok(run.check(py, written)?.display().to_string())
}
