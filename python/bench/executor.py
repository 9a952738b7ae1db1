"""Judging on a slow Python environment: `friq.evaluate` in one process against the same call
split over 2 Ray workers (`friq.ray.Executor`) and over a 2-process pool, in the same run.

    python python/bench/executor.py [--episodes 40] [--repeat 3] [--address auto]

The environment is the corridor of python/tests/envs.py whose `step` first burns 0.5 ms of
CPU (a busy loop on `time.process_time`), as a plant model in Python would. Every side judges
the same learned rule-base on the same starts, so the figures must be equal (checked); the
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


def main():
    import friq
    import friq.ray
    import ray

    p = argparse.ArgumentParser()
    p.add_argument("--episodes", type=int, default=40)
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--address", default=None)
    a = p.parse_args()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        learned = friq.train(friq.parse(CORRIDOR_FRB, "corridor.frb"), env=Corridor(), seed=0)
    judge = lambda ex=None: friq.evaluate(  # noqa: E731
        learned, env=SlowCorridor if ex else SlowCorridor(), episodes=a.episodes, seed=5, executor=ex
    )
    alone_s, alone = best(judge, a.repeat)
    spawn = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(2, mp_context=spawn) as pool:
        judge(pool)  # start the workers
        pool_s, pooled = best(lambda: judge(pool), a.repeat)
    path = os.pathsep.join([str(HERE.parent / "tests"), str(HERE)])
    runtime_env = {"env_vars": {"PYTHONPATH": path}}
    if a.address:
        ray.init(address=a.address, runtime_env=runtime_env)
    else:
        ray.init(num_cpus=2, include_dashboard=False, runtime_env=runtime_env)
    executor = friq.ray.Executor(actors=2)
    judge(executor)  # start the actors
    ray_s, on_ray = best(lambda: judge(executor), a.repeat)
    assert pooled == alone and on_ray == alone, "the executors changed the figures"
    steps = alone["steps"]["mean"] * alone["episodes"]
    print(f"{a.episodes} episodes, {steps:.0f} steps of {STEP_CPU * 1e3:.1f} ms CPU, best of {a.repeat}")
    print(f"| side | seconds | speed-up |\n|---|--:|--:|\n| one process | {alone_s:.3f} | 1.00× |")
    print(f"| process pool, 2 workers | {pool_s:.3f} | {alone_s / pool_s:.2f}× |")
    print(f"| Ray, 2 actors | {ray_s:.3f} | {alone_s / ray_s:.2f}× |")


if __name__ == "__main__":
    main()
