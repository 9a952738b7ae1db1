"""`friq.sweep`: every combination of a training seed and setting values, each run trained
(and reduced) and judged on common starts, one after another or on an executor's workers.

A run is a pure function of the seed rule-base's text, the environment creator, the training
seed and the settings: it runs in whichever process picks it up (a `ProcessPoolExecutor`'s,
a Ray worker's), builds its own environment there, and gives the same figures as it does in
process. Only ``cpu_seconds`` depends on where it ran.
"""

from __future__ import annotations

import numbers
import time
import warnings
from typing import Any, Callable, Iterable, Mapping

from . import _friq

#: The seed of the starts every run of a sweep is judged on: episode i starts from
#: ``reset(episode_seed(JUDGE_SEED, i))``, the starts ``friq sweep`` judges on by default,
#: which training (seeded from small numbers) does not use.
JUDGE_SEED = 1_000_000


def sweep(
    seed: Any,
    env: Any = None,
    seeds: Iterable[int] | None = None,
    settings: Mapping[str, Any] | None = None,
    extract: bool = True,
    executor: Any = None,
    *,
    judge_seed: int = JUDGE_SEED,
    strategy: str | None = None,
) -> list[dict]:
    """Train (and with `extract` reduce) `seed` once per training seed and setting values.

    Parameters
    ----------
    seed : RuleBase
        The seed rule-base every run starts from.
    env : str, type or callable, optional
        The environment creator: a Gymnasium id (or a name friq builds in), a class, or a
        zero-argument callable, so that every worker builds its own environment. An
        environment object works too, but only without an executor. Default None: the
        file's own environment.
    seeds : iterable of int
        The training seeds, whole numbers from 0 to 2^53, at least one and each once
        (``range(1, 11)``). Required.
    settings : dict, optional
        Setting name to a value, or to a list of values: every combination of the lists'
        values is a run of every seed (``{"agents": [1, 2], "alpha": 0.2}`` is two runs per
        seed). Checked as ``friq sweep --set`` checks them: not `seed` (the seeds set it),
        no value twice.
    extract : bool, default True
        Reduce each learned rule-base (the file's `reduction_strategy`, or `strategy`) and
        judge the reduced one; False judges the learned one.
    executor : concurrent.futures.Executor, optional
        Where the runs go (`friq.ray.Executor` for Ray); default None: one after another in
        this process.
    judge_seed : int, default JUDGE_SEED
        The seed of the judging starts, common to every run. Each result is judged as
        ``friq sweep`` judges it: on `report_episodes` starts (a setting), or on one where
        the environment always starts in the same state.
    strategy : str, optional
        The reduction strategy, instead of the file's.

    Returns
    -------
    list of dict
        One per run, seeds outermost, in the order of `seeds` and of the settings' values,
        with the keys and figures of a run in ``friq sweep``'s ``summary.json``: ``name``
        (its folder there), ``seed``, ``settings`` (the run's values), ``episodes``
        (training episodes), ``stop_test_held``, ``rules_learned``, ``rules_reduced`` (None
        without `extract`), ``judged_episodes``, ``successes``, ``success_rate``,
        ``success_interval`` (its Wilson 95% interval, a pair), ``mean_reward``,
        ``cpu_seconds`` (this process's, with the environment's Python), ``reward_threshold``
        and ``meets_threshold``.

    Raises
    ------
    FriqValueError
        A setting the sweep refuses (`seed`, a value twice, out of range), as ``friq sweep``
        refuses it; a seed out of range, no seeds, or a seed twice.
    FriqError
        A run failed (its exception, raised where the run ran).
    TypeError
        No `seeds`, a seed that is not an int, `seeds` a string, an executor without `submit`, or an
        environment object with an executor.
    """
    if seeds is None:
        raise TypeError("friq.sweep() needs `seeds`, the training seeds: e.g. `seeds=range(1, 11)`")
    seeds = whole_numbers("seeds", seeds)
    judge_seed = whole_number("judge_seed", judge_seed)
    check_executor(executor)
    runs = _friq._sweep_runs(seeds, dict(settings or {}), extract, judge_seed)
    if executor is not None and is_env_object(env):
        raise TypeError(
            "an environment object cannot be shared by an executor's workers: pass its class, "
            "a zero-argument function that makes it, or its Gymnasium id as `env`"
        )
    source = seed.path or f"{seed.name}.frb"
    text = seed.to_frb()
    jobs = [(text, source, env, name, s, values, extract, judge_seed, strategy) for name, s, values in runs]
    return run_all(run, jobs, executor)


#: The largest seed friq takes (a setting's number is exact up to 2^53).
MAX_SEED = 2**53


def whole_number(name: str, value: Any, low: int = 0, high: int | None = MAX_SEED) -> int:
    """`value` as an int from `low` to `high` (None: no bound): `TypeError` for anything but
    an int (a bool, a float, a string), `friq.FriqValueError` (a `ValueError`) naming `name`
    and the range outside it.

    >>> whole_number("episodes", 5, low=1, high=None)
    5
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"`{name}` must be a whole number (an int), got {value!r} ({type(value).__name__})")
    if value < low or (high is not None and value > high):
        allowed = f"at least {low}" if high is None else f"from {low} to {'2^53' if high == MAX_SEED else high}"
        raise _friq.FriqValueError(f"`{name}` must be {allowed}, got {value}")
    return int(value)


def whole_numbers(name: str, values: Iterable[Any]) -> list[int]:
    """Every value of `values` as [`whole_number`] checks it; a string is no iterable of
    numbers here.

    >>> whole_numbers("seeds", range(3))
    [0, 1, 2]
    """
    if isinstance(values, (str, bytes)):
        raise TypeError(f"`{name}` must be an iterable of ints (e.g. `range(1, 11)`), got the string {values!r}")
    return [whole_number(name, v) for v in values]


def check_executor(executor: Any) -> None:
    """None, or an object with `submit` (a `concurrent.futures.Executor`, `friq.ray.Executor`)."""
    if executor is not None and not callable(getattr(executor, "submit", None)):
        raise TypeError(
            "`executor` must be a `concurrent.futures.Executor` (an object with `submit`, e.g. "
            f"`friq.ray.Executor()`) or None, got {type(executor).__name__}"
        )


def run_all(fn: Callable, jobs: list[tuple], executor: Any) -> list:
    """`fn(*job)` for every job, in order: in process, or submitted to `executor` at once and
    collected in order."""
    if executor is None:
        return [fn(*job) for job in jobs]
    futures = [executor.submit(fn, *job) for job in jobs]
    return [f.result() for f in futures]


def run(text, source, env, name, seed, settings, extract, judge_seed, strategy) -> dict:
    """One run of a sweep, wherever it is called: the figures of one seed and settings, as a
    run of ``friq sweep``'s ``summary.json`` has them."""
    clock = time.process_time()
    rb = _friq.parse(text, source)
    env = make(env)
    with warnings.catch_warnings():
        # An unsolved run is a figure of the sweep, not a warning of every worker.
        warnings.simplefilter("ignore")
        learned = _friq.train(rb, env=env, seed=seed, settings=settings or None)
        final = learned
        if extract:
            final = _friq.reduce(learned, env=env, strategy=strategy, settings=settings or None)
        judged = _friq._judge(final, env, seed=judge_seed)
    return {
        "name": name,
        "seed": seed,
        "settings": settings,
        "episodes": learned.episodes,
        "stop_test_held": learned.stop_test_held,
        "rules_learned": len(learned),
        "rules_reduced": len(final) if extract else None,
        **judged,
        "cpu_seconds": time.process_time() - clock,
    }


def is_env_object(env: Any) -> bool:
    """An environment object (with `reset` and `step`), not a creator."""
    return not isinstance(env, (str, type)) and hasattr(env, "reset") and hasattr(env, "step")


def make(env: Any) -> Any:
    """The environment a worker runs: a creator (a class or a zero-argument callable) called
    for an object of the worker's own; an id, an object or None as it is."""
    if env is None or isinstance(env, str) or is_env_object(env) or not callable(env):
        return env
    return env()
