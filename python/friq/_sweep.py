"""`friq.sweep`: every combination of a training seed and setting values, each run trained
(and reduced) and judged on common starts, one after another or on an executor's workers.

A run is a pure function of the seed rule-base's text, the environment creator, the training
seed and the settings: it runs in whichever process picks it up (a `ProcessPoolExecutor`'s,
a Ray worker's), builds its own environment there, and gives the same figures as it does in
process. Only ``cpu_seconds`` depends on where it ran.
"""

from __future__ import annotations

import itertools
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
    seeds: Iterable[int] = (),
    settings: Mapping[str, Any] | None = None,
    extract: bool = True,
    executor: Any = None,
    *,
    episodes: int = 100,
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
        The training seeds.
    settings : dict, optional
        Setting name to a value, or to a list of values: every combination of the lists'
        values is a run of every seed (``{"agents": [1, 2], "alpha": 0.2}`` is two runs per
        seed).
    extract : bool, default True
        Reduce each learned rule-base (the file's `reduction_strategy`, or `strategy`) and
        judge the reduced one; False judges the learned one.
    executor : concurrent.futures.Executor, optional
        Where the runs go (`friq.ray.Executor` for Ray); default None: one after another in
        this process.
    episodes : int, default 100
        The judging episodes of every run.
    judge_seed : int, default JUDGE_SEED
        The seed of the judging starts, common to every run.
    strategy : str, optional
        The reduction strategy, instead of the file's.

    Returns
    -------
    list of dict
        One per run, seeds outermost, in the order of `seeds` and of the settings' values:
        ``seed``, ``settings`` (the run's values), ``rules`` (learned), ``reduced_rules``
        (None without `extract`), ``success_rate``, ``interval``, ``mean_reward``,
        ``episodes`` (judged) and ``cpu_seconds``.

    Raises
    ------
    FriqError
        A run failed (its exception, raised where the run ran).
    TypeError
        An environment object with an executor.
    """
    seeds = [int(s) for s in seeds]
    combos = combinations(settings)
    if executor is not None and is_env_object(env):
        raise TypeError(
            "an environment object cannot be shared by an executor's workers: pass its class, "
            "a zero-argument function that makes it, or its Gymnasium id as `env`"
        )
    source = seed.path or f"{seed.name}.frb"
    jobs = [
        (seed.to_frb(), source, env, s, combo, extract, episodes, judge_seed, strategy)
        for s in seeds
        for combo in combos
    ]
    return run_all(run, jobs, executor)


def combinations(settings: Mapping[str, Any] | None) -> list[dict]:
    """Every combination of the listed values, the first name's values outermost.

    >>> combinations({"agents": [1, 2], "alpha": 0.2})
    [{'agents': 1, 'alpha': 0.2}, {'agents': 2, 'alpha': 0.2}]
    """
    settings = dict(settings or {})
    values = [v if isinstance(v, (list, tuple)) else [v] for v in settings.values()]
    return [dict(zip(settings, combo)) for combo in itertools.product(*values)]


def run_all(fn: Callable, jobs: list[tuple], executor: Any) -> list:
    """`fn(*job)` for every job, in order: in process, or submitted to `executor` at once and
    collected in order."""
    if executor is None:
        return [fn(*job) for job in jobs]
    futures = [executor.submit(fn, *job) for job in jobs]
    return [f.result() for f in futures]


def run(text, source, env, seed, settings, extract, episodes, judge_seed, strategy) -> dict:
    """One run of a sweep, wherever it is called: the figures of one seed and settings."""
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
        judged = _friq.evaluate(final, env=env, episodes=episodes, seed=judge_seed)
    return {
        "seed": seed,
        "settings": dict(settings),
        "rules": len(learned),
        "reduced_rules": len(final) if extract else None,
        "success_rate": judged["success_rate"],
        "interval": tuple(judged["interval"]),
        "mean_reward": judged["rewards"]["mean"],
        "episodes": judged["episodes"],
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
