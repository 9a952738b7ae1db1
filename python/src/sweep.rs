//! What `friq.sweep` (python/friq/_sweep.py) takes from the library: the plan of its runs,
//! checked as `friq sweep` checks it ([`SweepPlan`]), and the judgement of a run's result as
//! `friq sweep` judges it ([`friq::workflow::Runner::judge_result`]).

use friq::model::{SettingName, SettingValue};
use friq::workflow::{SweepPlan, SweepRun, meets_threshold};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

use crate::errors::{friq_error, value_error};
use crate::rulebase::PyRuleBase;
use crate::workflow::{assignment, evaluated};

/// The runs of a sweep over the training seeds `seeds` (in their order, each with every
/// combination of the values of `settings`, the first setting's varying slowest) as
/// `(name, seed, settings)`: the run's folder name in `friq sweep`, its seed and its values.
/// `settings` maps a name to a value or to a list or tuple of values. Checked as `friq sweep`
/// checks its `--set`s, with the same messages (`seed` among them, a value twice, out of its
/// range); `seeds` must name at least one seed, none of them twice.
#[pyfunction(name = "_sweep_runs")]
#[pyo3(signature = (seeds, settings, extract, judge_seed))]
pub fn sweep_runs<'py>(
    py: Python<'py>,
    seeds: Vec<u64>,
    settings: Option<&Bound<'py, PyDict>>,
    extract: bool,
    judge_seed: u64,
) -> PyResult<Vec<(String, u64, Bound<'py, PyDict>)>> {
    let axes = axes(settings)?;
    let plan = |s: u64| {
        SweepPlan::new(s..=s, axes.clone(), extract)
            .and_then(|p| p.judged_from(judge_seed))
            .map_err(friq_error)
    };
    check_seeds(&seeds)?;
    plan(seeds[0])?;
    let mut out = Vec::new();
    for s in seeds {
        for run in plan(s)?.runs() {
            out.push((run.name.clone(), run.seed, values(py, &run)?));
        }
    }
    Ok(out)
}

/// At least one seed, none of them twice (its runs would be the same runs again).
fn check_seeds(seeds: &[u64]) -> PyResult<()> {
    if seeds.is_empty() {
        return Err(value_error(
            "`seeds` is empty: give at least one training seed, e.g. `seeds=range(1, 11)`",
        ));
    }
    let twice = seeds
        .iter()
        .enumerate()
        .find(|&(i, s)| seeds[..i].contains(s));
    match twice {
        Some((_, s)) => Err(value_error(format!(
            "seed {s} is in `seeds` twice: its runs would be the same runs again; give each seed once"
        ))),
        None => Ok(()),
    }
}

/// `settings` as the sweep's axes: each name with its values (one for a value that is not a
/// list or tuple), each value read as `friq.train`'s `settings=` reads it.
fn axes(settings: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<(SettingName, Vec<SettingValue>)>> {
    let Some(settings) = settings else {
        return Ok(Vec::new());
    };
    let mut axes = Vec::with_capacity(settings.len());
    for (name, value) in settings.iter() {
        let name: String = name.extract()?;
        let values: Vec<Bound<'_, PyAny>> =
            if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
                value.try_iter()?.collect::<PyResult<_>>()?
            } else {
                vec![value]
            };
        let parsed = values
            .iter()
            .map(|v| assignment(&name, v))
            .collect::<PyResult<Vec<_>>>()?;
        let setting = match parsed.first() {
            Some((setting, _)) => *setting,
            None => SettingName::parse(&name)
                .ok_or_else(|| value_error(format!("unknown setting `{name}`")))?,
        };
        axes.push((setting, parsed.into_iter().map(|(_, v)| v).collect()));
    }
    Ok(axes)
}

/// A run's settings as a dict: whole numbers as `int` (as `summary.json` has them), other
/// numbers as `float`, words as `str`.
fn values<'py>(py: Python<'py>, run: &SweepRun) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    for (name, value) in &run.settings {
        let name = name.to_string();
        match value {
            SettingValue::Number(x) if x.fract() == 0.0 && x.abs() <= 9_007_199_254_740_992.0 => {
                out.set_item(name, *x as i64)?
            }
            SettingValue::Number(x) => out.set_item(name, *x)?,
            SettingValue::Word(w) => out.set_item(name, w)?,
        }
    }
    Ok(out)
}

/// The judgement of a sweep's run's result `rb` in `env` on the starts of `seed`, as `friq
/// sweep` judges it: `report_episodes` episodes, or one from a fixed start. The figures of
/// `summary.json`'s runs, under its keys: `judged_episodes`, `successes`, `success_rate`,
/// `success_interval`, `mean_reward`, `reward_threshold` and `meets_threshold`.
#[pyfunction(name = "_judge")]
#[pyo3(signature = (rb, env = None, *, seed))]
pub fn judge<'py>(
    py: Python<'py>,
    rb: &PyRuleBase,
    env: Option<&Bound<'py, PyAny>>,
    seed: u64,
) -> PyResult<Bound<'py, PyDict>> {
    let e = evaluated(py, rb, env, |runner, input| {
        runner.judge_result(input, seed)
    })?;
    let out = PyDict::new(py);
    out.set_item("judged_episodes", e.episodes)?;
    out.set_item("successes", e.successes)?;
    out.set_item("success_rate", e.success_rate)?;
    out.set_item(
        "success_interval",
        (e.success_interval[0], e.success_interval[1]),
    )?;
    out.set_item("mean_reward", e.reward.mean)?;
    out.set_item("reward_threshold", e.reward_threshold)?;
    out.set_item("meets_threshold", meets_threshold(&e))?;
    Ok(out)
}
