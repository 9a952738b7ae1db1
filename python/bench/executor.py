"""Judging on a slow Python environment: `friq.evaluate`, and `friq.reduce` (MIN_Q judged on
`--episodes` starts), in one process against the same calls split over 2 Ray workers
(`friq.ray.Executor`) and over a 2-process pool, in the same run.

    python python/bench/executor.py [--episodes 40] [--repeat 3] [--address auto]

The environment is the corridor of python/tests/envs.py whose `step` first burns 0.5 ms of
CPU (a busy loop on `time.process_time`), as a plant model in Python would. Every side judges
the same learned rule-base on the same starts, so the figures and the reduced rules must be
equal (checked); the
speed-up is the in-process wall time over the executor's, the best of `--repeat` runs each.
Ray is started with `ray.init(num_cpus=2)` unless `--address` names a cluster; its start-up is
not timed.
"""

import argparse
import concurrent.futures
import multiprocessing
import os
import sys
import time
import warnings
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))

from envs import CORRIDOR_FRB, Corridor  # noqa: E402

STEP_CPU = 0.0005


class SlowCorridor(Corridor):
    """The corridor with 0.5 ms of CPU in every step."""

    def step(self, action):
        until = time.process_time() + STEP_CPU
        while time.process_time() < until:
            pass
        return super().step(action)


def best(fn, repeat):
    times, result = [], None
    for _ in range(repeat):
        t = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t)
    return min(times), result


def jobs(learned, episodes):
    """The timed calls, by name: each takes an executor (None: in process)."""
    env = lambda ex: SlowCorridor if ex else SlowCorridor()  # noqa: E731
    settings = {"reduction_episodes": episodes}
    return {
        "evaluate": lambda ex=None: friq.evaluate(learned, env=env(ex), episodes=episodes, seed=5, executor=ex),
        "reduce (MIN_Q)": lambda ex=None: friq.reduce(
            learned, env=env(ex), strategy="min-q", settings=settings, executor=ex
        ).to_frb(),
    }


def sides(a):
    """The executors to time against one process: a spawned 2-process pool, 2 Ray actors."""
    import friq.ray
    import ray

    spawn = multiprocessing.get_context("spawn")
    yield "process pool, 2 workers", concurrent.futures.ProcessPoolExecutor(2, mp_context=spawn)
    path = os.pathsep.join([str(HERE.parent / "tests"), str(HERE)])
    runtime_env = {"env_vars": {"PYTHONPATH": path}}
    if a.address:
        ray.init(address=a.address, runtime_env=runtime_env)
    else:
        ray.init(num_cpus=2, include_dashboard=False, runtime_env=runtime_env)
    yield "Ray, 2 actors", friq.ray.Executor(actors=2)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--episodes", type=int, default=40)
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--address", default=None)
    a = p.parse_args()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        learned = friq.train(friq.parse(CORRIDOR_FRB, "corridor.frb"), env=Corridor(), seed=0)
    calls = jobs(learned, a.episodes)
    alone = {name: best(call, a.repeat) for name, call in calls.items()}
    print(f"{a.episodes} episodes of {STEP_CPU * 1e3:.1f} ms CPU a step, best of {a.repeat}")
    print("| call | side | seconds | speed-up |\n|---|---|--:|--:|")
    for name, (seconds, _) in alone.items():
        print(f"| {name} | one process | {seconds:.3f} | 1.00× |")
    for side, executor in sides(a):
        for name, call in calls.items():
            call(executor)  # start the workers
            seconds, result = best(lambda: call(executor), a.repeat)
            assert result == alone[name][1], f"{side} changed the result of {name}"
            print(f"| {name} | {side} | {seconds:.3f} | {alone[name][0] / seconds:.2f}× |")
        executor.shutdown()


if __name__ == "__main__":
    import friq

    main()
