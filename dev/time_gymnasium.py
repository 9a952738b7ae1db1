#!/usr/bin/env python3
"""Steps per second of Gymnasium's own Python environments, stepping in-process.

`friq bench gymnasium` runs this (it is built into friq) with `$FRIQ_PYTHON` (or `python3`)
and prints the figures side by side with friq's presets timed in the same run; it can also
be run by hand:

    /work/venv-gym/bin/python dev/time_gymnasium.py [--steps N] [--repeat R]

Times `gymnasium.make(ID)` (with its TimeLimit/OrderEnforcing/PassiveEnvChecker wrappers)
and the bare `env.unwrapped`, best of R batches of N steps. Both friq and this script step
the same action pattern, `(i // 4 + i // 11) % n` at global step i, and reset with seeds
0, 1, 2, ... at every episode end (resets are part of the cost, as in an episode loop).

Output: a `# versions` line, then one line per task: `ID<TAB>make steps/s<TAB>bare steps/s`.
"""

import argparse
import platform
import time

import gymnasium as gym
import numpy as np

IDS = ["CartPole-v1", "MountainCar-v0", "Acrobot-v1"]


def action(i, n):
    """The action at global step i: the same pattern as friq's side."""
    return (i // 4 + i // 11) % n


def run(env, n_actions, bare, max_steps, steps):
    seed = 0
    env.reset(seed=seed)
    elapsed = 0
    for i in range(steps):
        _, _, terminated, truncated, _ = env.step(action(i, n_actions))
        elapsed += 1
        # The bare env has no TimeLimit: count its steps as the wrapper would.
        if bare and elapsed >= max_steps:
            truncated = True
        if terminated or truncated:
            seed += 1
            env.reset(seed=seed)
            elapsed = 0


def rate(env_id, bare, steps, repeat):
    env = gym.make(env_id)
    max_steps = env.spec.max_episode_steps
    n = env.action_space.n
    if bare:
        env = env.unwrapped
    run(env, n, bare, max_steps, steps // 10)  # warm-up
    best = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        run(env, n, bare, max_steps, steps)
        best = min(best, time.perf_counter() - t)
    return steps / best


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=50_000)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    print(
        f"# gymnasium {gym.__version__}, numpy {np.__version__}, python {platform.python_version()},"
        f" {platform.machine()}; best of {args.repeat} x {args.steps} steps",
        flush=True,
    )
    for i in IDS:
        made = rate(i, False, args.steps, args.repeat)
        bare = rate(i, True, args.steps, args.repeat)
        print(f"{i}\t{made:.0f}\t{bare:.0f}", flush=True)


if __name__ == "__main__":
    main()
