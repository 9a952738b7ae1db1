"""`friq.ray.Executor`: a `concurrent.futures.Executor` whose work runs on Ray, on whatever
cluster `ray.init()` connected to (a local instance, or ``ray.init(address="ray://head:10001")``).

Everything that takes ``executor=`` (`friq.sweep`, `friq.evaluate`, `friq.reduce`) submits
plain functions with picklable arguments, so Ray runs the same work a `ProcessPoolExecutor`
would, with the same results:

>>> import ray, friq, friq.ray
>>> ray.init(num_cpus=2)                                      # doctest: +SKIP
>>> runs = friq.sweep(seed, env="CartPole-v1", seeds=range(8),
...                   executor=friq.ray.Executor())           # doctest: +SKIP

With ``actors=N`` the work goes to N long-lived actors in turn instead of one task per call
(each actor keeps its process, imports and environments' modules warm between calls).
"""

from __future__ import annotations

import concurrent.futures
import itertools
import threading
from typing import Any, Callable


def _call(fn: Callable, args: tuple, kwargs: dict) -> Any:
    return fn(*args, **kwargs)


class Executor(concurrent.futures.Executor):
    """Runs submitted calls as Ray tasks (default) or on a pool of Ray actors.

    Parameters
    ----------
    actors : int, optional
        Run on this many actors, round robin, instead of one task per call.
    num_cpus : float, default 1
        The CPUs each task or actor asks Ray for.
    max_workers : int, optional
        How many calls the work is split for (`friq.evaluate` splits its starts into this
        many parts); default: `actors`, else the cluster's CPUs over `num_cpus`.
    **options
        Further Ray options for every task or actor (``resources=``, ``runtime_env=``, ...).

    Raises
    ------
    ImportError
        Ray is not installed (``pip install "ray[default]"``).

    Notes
    -----
    Each actor holds its `num_cpus` from creation until `shutdown()`, busy or not. On
    ``ray.init(num_cpus=2)``, ``Executor(actors=2)`` holds both CPUs, and the tasks of a
    task-mode ``Executor()`` made next wait for a CPU that never frees: a call on it hangs
    without an error. Shut the actors down first (``with Executor(actors=2) as executor:``
    shuts them down at the end of the block), or leave Ray CPUs for both.
    """

    def __init__(
        self,
        actors: int | None = None,
        *,
        num_cpus: float = 1,
        max_workers: int | None = None,
        **options: Any,
    ) -> None:
        import ray

        if not ray.is_initialized():
            ray.init()
        self._ray = ray
        self._lock = threading.Lock()
        self._shutdown = False
        self._pending: set = set()
        if actors is None:
            self._task = ray.remote(num_cpus=num_cpus, **options)(_call)
            self._actors = None
        else:
            if actors < 1:
                raise ValueError(f"`actors` must be at least 1, got {actors}")
            actor = ray.remote(num_cpus=num_cpus, **options)(_Worker)
            self._actors = [actor.remote() for _ in range(actors)]
            self._turn = itertools.cycle(self._actors)
        cpus = ray.cluster_resources().get("CPU", 1)
        self._max_workers = max_workers or actors or max(1, int(cpus // num_cpus))

    @property
    def max_workers(self) -> int:
        """How many calls run at once at most: what work is split for."""
        return self._max_workers

    def submit(self, fn: Callable, /, *args: Any, **kwargs: Any) -> concurrent.futures.Future:
        with self._lock:
            if self._shutdown:
                raise RuntimeError("cannot submit to a `friq.ray.Executor` after `shutdown`")
            if self._actors is None:
                ref = self._task.remote(fn, args, kwargs)
            else:
                ref = next(self._turn).call.remote(fn, args, kwargs)
            self._pending.add(ref)
        future = ref.future()
        future.add_done_callback(lambda _: self._done(ref))
        return future

    def _done(self, ref: Any) -> None:
        with self._lock:
            self._pending.discard(ref)

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        """No more submissions; the actors are killed (their CPUs freed). With `wait` (the
        default), first wait for the calls submitted before, as
        `concurrent.futures.Executor.shutdown` does; without it, the actors are killed at
        once and their unfinished calls fail. `cancel_futures` cancels the calls that have not
        started (Ray tasks; an actor's queue goes with the actor)."""
        with self._lock:
            self._shutdown = True
            pending = list(self._pending)
        if cancel_futures and self._actors is None:
            for ref in pending:
                self._ray.cancel(ref)
        if wait and pending:
            self._ray.wait(pending, num_returns=len(pending), fetch_local=False)
        with self._lock:
            actors, self._actors = self._actors, None
        for actor in actors or []:
            self._ray.kill(actor)


class _Worker:
    """A Ray actor that runs calls."""

    def call(self, fn: Callable, args: tuple, kwargs: dict) -> Any:
        return fn(*args, **kwargs)
