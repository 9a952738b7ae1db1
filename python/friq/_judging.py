"""`friq.evaluate(executor=)` and `friq.reduce(executor=)`: the starts of an evaluation, and
of every candidate a reduction judges, split into one part per worker, each part run where
the executor puts it (on an environment the worker builds itself), and the parts' episodes
put together into the figures one process gives, bit for bit."""

from __future__ import annotations

from typing import Any

from . import _friq
from ._sweep import check_executor, is_env_object, make, run_all, whole_number


def evaluate(rb: Any, env: Any = None, *, episodes: int = 100, seed: int = 1, executor: Any = None) -> dict:
    """Greedy episodes without learning (`friq evaluate`): how often the rule-base succeeds.

    Parameters
    ----------
    rb : RuleBase
        The rule-base to judge.
    env : str, type, callable or environment object, optional
        Where the episodes run, as for `train`. Default None: the file's own environment.
        With `executor`, a creator (a Gymnasium id, a class or a zero-argument callable), so
        that every worker builds its own.
    episodes : int, default 100
        How many episodes, each from its own seeded start.
    seed : int, default 1
        The seed of the starts: episode i is reset with ``episode_seed(seed, i)``. Use
        another seed than training's to judge on starts it never saw.
    executor : concurrent.futures.Executor, optional
        Default None: in this process. Any executor (a process pool with the ``spawn``
        context, `friq.ray.Executor`): the starts are split into one part per worker, and
        the figures are the same as in process.

    Returns
    -------
    dict
        ``episodes``, ``successes``, ``success_rate`` (successes / episodes), ``interval``
        (its Wilson 95% interval, a pair), ``steps`` and ``rewards`` (each a dict of
        ``mean``, ``min``, ``max``). An episode succeeds when its reward is above the
        `success_above` setting.

    Raises
    ------
    FriqError
        ``episodes`` below 1 or `seed` outside 0 to 2^53 (a `FriqValueError`), or the
        environment failed.
    TypeError
        `episodes` or `seed` not an int, an executor without `submit`, or an environment
        object with an executor.

    Examples
    --------
    With `reduced` from `reduce`'s example (MIN_Q judged on the file's 100 seeded starts,
    `reduction_episodes`): its 13 rules succeed from 100 other starts too.

    >>> result = friq.evaluate(reduced, episodes=100, seed=12345)
    >>> result["success_rate"], result["rewards"]["mean"]
    (1.0, 500.0)
    """
    episodes = whole_number("episodes", episodes, low=1, high=None)
    seed = whole_number("seed", seed)
    check_executor(executor)
    if executor is None:
        return _friq.evaluate(rb, env, episodes=episodes, seed=seed)
    refuse_object(env)
    source = rb.path or f"{rb.name}.frb"
    jobs = [(rb.to_frb(), source, env, seed, first, count) for first, count in parts(episodes, workers(executor))]
    runs = [run for part in run_all(evaluate_part, jobs, executor) for run in part]
    return summary(runs)


def reduce(
    rb: Any,
    env: Any = None,
    *,
    strategy: str | None = None,
    settings: Any = None,
    out: Any = None,
    executor: Any = None,
) -> Any:
    """Rule-base reduction (`friq reduce`): leave out what the rule-base does not need.

    Parameters
    ----------
    rb : RuleBase
        The rule-base to reduce, usually what `train` returned.
    env : str, type, callable or environment object, optional
        Where the candidates are judged, as for `train`. Default None: the file's own
        environment. With `executor`, a creator (a Gymnasium id, a class or a zero-argument
        callable), so that every worker builds its own.
    strategy : str, optional
        The strategy by name, as ``friq reduce --strategy`` takes it: ``"min-q"``,
        ``"forward-selection"``, ``"half-group-removal"``, ... (``friq list strategies``).
        Default None: the file's `reduction_strategy` setting.
    settings : dict of str to float, int or str, optional
        Settings to change first, e.g. ``{"reduction_episodes": 20}``. Default None.
    out : str or os.PathLike, optional
        Also write the reduced rule file there, with its trial log (``OUT.reduce.csv``).
        Default None: nothing is kept.
    executor : concurrent.futures.Executor, optional
        Default None: in this process. Any executor (a process pool with the ``spawn``
        context, `friq.ray.Executor`): every candidate's judging episodes are split into one
        part per worker, and the result is the one in process gives. Forward selection
        judges its candidate sets by policy table in this process and sends the rest.

    Returns
    -------
    RuleBase
        The reduced rule-base.

    Raises
    ------
    FriqError
        An unknown strategy or setting (a `FriqValueError`), or the environment failed.
    Interrupted
        Ctrl-C: stopped after the current trial; ``result`` holds what was accepted.
    TypeError
        An executor without `submit`, or an environment object with an executor.

    Warns
    -----
    NotReducedWarning
        Nothing the strategy built did as well as the input (the result is the input,
        unchanged), or forward selection's result does not hold on its held-out starts.
        Try another strategy, more `reduction_episodes`, or a lower `validation_success_rate`.

    Examples
    --------
    With `learned` from `train`'s example:

    >>> reduced = friq.reduce(learned, strategy="min-q")
    >>> len(reduced)
    13
    """
    check_executor(executor)
    if executor is None:
        return _friq.reduce(rb, env, strategy=strategy, settings=settings, out=out)
    refuse_object(env)
    source = rb.path or f"{rb.name}.frb"
    n = workers(executor)

    def judge(text: str, seed: int, starts: int) -> list:
        jobs = [(text, source, env, seed, first, count) for first, count in parts(starts, n)]
        runs = [run for part in run_all(evaluate_part, jobs, executor) for run in part]
        return [(steps, reward, success) for _, steps, reward, success in runs]

    return _friq.reduce(rb, env, strategy=strategy, settings=settings, out=out, judge=judge)


def refuse_object(env: Any) -> None:
    """An environment object cannot go to an executor's workers."""
    if is_env_object(env):
        raise TypeError(
            "an environment object cannot be shared by an executor's workers: pass its class, "
            "a zero-argument function that makes it, or its Gymnasium id as `env`"
        )


def workers(executor: Any) -> int:
    """How many parts to split work into for `executor`: its `max_workers` (a
    `friq.ray.Executor`'s, or the pools' `_max_workers`), else 2."""
    for name in ("max_workers", "_max_workers"):
        n = getattr(executor, name, None)
        if isinstance(n, int) and n > 0:
            return n
    return 2


def parts(n: int, k: int) -> list[tuple[int, int]]:
    """`n` episodes as at most `k` runs of consecutive starts, `(first, count)`, the first
    ones a start longer.

    >>> parts(5, 2)
    [(0, 3), (3, 2)]
    """
    k = max(1, min(k, n))
    size, extra = divmod(n, k)
    out, first = [], 0
    for i in range(k):
        count = size + (i < extra)
        out.append((first, count))
        first += count
    return out


def evaluate_part(text: str, source: str, env: Any, seed: int, first: int, count: int) -> list:
    """The episodes `first` to `first + count - 1` of an evaluation, wherever it is called."""
    rb = _friq.parse(text, source)
    return _friq.evaluate(rb, make(env), episodes=count, seed=seed, first=first, runs=True)["runs"]


def summary(runs: list) -> dict:
    """The figures of `runs` (`(episode, steps, reward, success)` in episode order) as the
    library sums them: in episode order from 0.0, the mean a division by the count."""
    n = len(runs)
    successes = sum(1 for r in runs if r[3])
    low, high = _friq._wilson_interval(successes, n)
    return {
        "episodes": n,
        "successes": successes,
        "success_rate": successes / n,
        "interval": (low, high),
        "steps": stats([float(r[1]) for r in runs]),
        "rewards": stats([r[2] for r in runs]),
    }


def stats(values: list[float]) -> dict:
    total = 0.0
    for v in values:
        total += v
    return {"mean": total / len(values), "min": min(values), "max": max(values)}
