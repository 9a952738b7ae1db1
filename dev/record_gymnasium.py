#!/usr/bin/env python3
"""Record Gymnasium and numpy reference values into tests/fixtures/gymnasium/ (dev only).

friq's Gymnasium-exact presets (src/env/gymnasium/, docs/gymnasium.md) are tested against
these files; the tests read only the fixtures, so Python is needed only to re-record them.

Setup (never the system Python):

    python3 -m venv /work/venv-gym
    /work/venv-gym/bin/pip install gymnasium==1.4.0
    /work/venv-gym/bin/python dev/record_gymnasium.py [ID ...]

Every float is recorded exactly, as the hex digits of its IEEE-754 bits (16 for a float64,
8 for a float32), and every integer wider than 53 bits as a decimal string, so that no JSON
reader can round them. Each file starts with a header line naming the versions.
"""

import json
import os
import platform
import struct
import sys

import gymnasium as gym
import numpy as np

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "fixtures", "gymnasium")

# Seeds for the RNG fixtures: small, word boundaries, 64-bit and wider-than-64-bit ones.
RNG_SEEDS = [0, 1, 2, 42, 12345, 2**32 - 1, 2**32, 2**63 + 5, 2**64 - 1, 2**64, 2**100 + 7, 2**128 + 3]
# Seeds for `reset(seed=S)`: all fit u64, the interface of friq's presets. With 835 and 1506
# numpy's float32 cos/sin of Acrobot's start angles is 1 ulp from the correctly rounded value.
RESET_SEEDS = [0, 1, 2, 3, 7, 42, 123, 835, 1000, 1506, 31337, 2**31 - 1, 2**32, 2**40 + 1, 2**63 + 5, 2**64 - 1]
N_RAW = 8
AFTER_END = 2
N_RANDOM = 8


def f64(x):
    return struct.pack(">d", float(x)).hex()


def f32(x):
    return struct.pack(">f", float(np.float32(x))).hex()


def header(kind, **extra):
    head = {
        "kind": "header",
        "fixture": kind,
        "gymnasium": gym.__version__,
        "numpy": np.__version__,
        "python": platform.python_version(),
        "machine": platform.machine(),
        "recorded_by": "dev/record_gymnasium.py",
    }
    head.update(extra)
    return head


def rng_records():
    yield header("numpy-rng", note="SeedSequence(seed) -> PCG64 -> Generator, fresh per field")
    for seed in RNG_SEEDS:
        ss = np.random.SeedSequence(seed)
        state = np.random.PCG64(np.random.SeedSequence(seed)).state["state"]
        raw_bg = np.random.PCG64(np.random.SeedSequence(seed))
        raw = [str(int(v)) for v in raw_bg.random_raw(N_RAW)]
        random = [f64(v) for v in np.random.Generator(np.random.PCG64(seed)).random(N_RANDOM)]
        uniform = np.random.Generator(np.random.PCG64(seed)).uniform(-0.05, 0.05, size=(4,))
        uniform_scalar = np.random.Generator(np.random.PCG64(seed)).uniform(low=-0.6, high=-0.4)
        yield {
            "kind": "rng",
            "seed": str(seed),
            "pool": [int(w) for w in ss.pool],
            "generate_state_u32": [int(w) for w in ss.generate_state(8, np.uint32)],
            "generate_state_u64": [str(int(w)) for w in ss.generate_state(4, np.uint64)],
            "pcg_state": str(state["state"]),
            "pcg_inc": str(state["inc"]),
            "random_raw": raw,
            "random": random,
            "uniform": {"low": f64(-0.05), "high": f64(0.05), "values": [f64(v) for v in uniform]},
            "uniform_scalar": {"low": f64(-0.6), "high": f64(-0.4), "value": f64(uniform_scalar)},
        }


def state_of(env):
    return [f64(v) for v in np.asarray(env.unwrapped.state, dtype=np.float64)]


def as_action(env, action):
    """The action as the environment takes it: the index of a Discrete space, or for a Box
    a float32 array (the space's dtype), as an agent sampling the space passes it."""
    if isinstance(env.action_space, gym.spaces.Discrete):
        return int(action), int(action)
    a = np.array([action], dtype=env.action_space.dtype)
    return a, float(a[0])


def step_record(env, action):
    taken, recorded = as_action(env, action)
    obs, reward, terminated, truncated, _ = env.step(taken)
    return {
        # An index, or the float32 force as a JSON number (exact: Python's repr round-trips).
        "action": recorded,
        "obs": [f32(v) for v in obs],
        "reward": float(reward),
        "terminated": bool(terminated),
        "truncated": bool(truncated),
        "state": state_of(env),
    }


# Hand-written controllers that reach the episode ends random actions rarely reach
# (CartPole's truncation at 500, MountainCar's goal, Acrobot's height). They only choose
# the actions; the fixtures record the actions, so the Rust tests replay them.
def cartpole_controller(obs, _t):
    return 1 if obs[2] + 0.5 * obs[3] > 0 else 0


def mountaincar_controller(obs, _t):
    return 2 if obs[1] >= 0 else 0


def acrobot_controller(obs, _t):
    return 2 if obs[5] >= 0 else 0


# MountainCarContinuous-v0: push with the velocity, at full force and at fractions of it (the
# float32 force times the power is then inexact), and now and then against the bounds.
def mountaincar_continuous_controller(obs, t):
    sign = 1.0 if obs[1] >= 0 else -1.0
    return sign * (1.0, 0.7, 0.3, -0.45, 1.0)[t % 5]


ENVS = [
    ("CartPole-v1", cartpole_controller, [(0, 11), (1, 12), (42, 13), (2**63 + 5, 14), (7, 15)], [3]),
    ("MountainCar-v0", mountaincar_controller, [(0, 21), (42, 22)], [3, 1000]),
    ("Acrobot-v1", acrobot_controller, [(0, 31)], [3, 1000]),
    ("MountainCarContinuous-v0", mountaincar_continuous_controller, [(0, 41)], [3, 1000, 7]),
]


def episode(env, seed, policy):
    """One episode from reset(seed): `policy` is a controller or an action RNG."""
    obs, _ = env.reset(seed=seed)
    record = {
        "kind": "episode",
        "seed": str(seed),
        "policy": policy if isinstance(policy, str) else "controller",
        "reset_obs": [f32(v) for v in obs],
        "reset_state": state_of(env),
        "steps": [],
        "after_end": [],
    }
    if isinstance(policy, str) and isinstance(env.action_space, gym.spaces.Discrete):
        rng = np.random.default_rng(int(policy.split("=")[1]))
        choose = lambda _obs, _t: int(rng.integers(env.action_space.n))  # noqa: E731
    elif isinstance(policy, str):
        rng = np.random.default_rng(int(policy.split("=")[1]))
        choose = lambda _obs, _t: float(rng.uniform(-1.0, 1.0))  # noqa: E731
    else:
        choose = policy
    t = 0
    while not record["steps"] or not (record["steps"][-1]["terminated"] or record["steps"][-1]["truncated"]):
        record["steps"].append(step_record(env, choose(obs, t)))
        obs = np.array([struct.unpack(">f", bytes.fromhex(h))[0] for h in record["steps"][-1]["obs"]])
        t += 1
    # Gymnasium lets an episode be stepped on past its end (with a warning): record AFTER_END
    # more steps (CartPole then pays 0, TimeLimit keeps `truncated`).
    for _ in range(AFTER_END):
        record["after_end"].append(step_record(env, choose(obs, t)))
        obs = np.array([struct.unpack(">f", bytes.fromhex(h))[0] for h in record["after_end"][-1]["obs"]])
        t += 1
    return record


def env_records(env_id, controller, random_episodes, controller_seeds):
    env = gym.make(env_id)
    yield header(
        env_id,
        max_episode_steps=env.spec.max_episode_steps,
        reward_threshold=env.spec.reward_threshold,
        note=(
            "random policies are `actions=N`: np.random.default_rng(N).integers(n_actions) per step"
            if isinstance(env.action_space, gym.spaces.Discrete)
            else "random policies are `actions=N`: np.random.default_rng(N).uniform(-1, 1) per step, "
            "taken as a float32 array; `action` is that float32 force"
        ),
    )
    for seed in RESET_SEEDS:
        obs, _ = env.reset(seed=seed)
        yield {"kind": "reset", "seed": str(seed), "obs": [f32(v) for v in obs], "state": state_of(env)}
    # reset() without a seed continues the generator of the last seeded reset.
    env.reset(seed=5)
    chain = []
    for _ in range(3):
        obs, _ = env.reset()
        chain.append({"obs": [f32(v) for v in obs], "state": state_of(env)})
    yield {"kind": "reset_chain", "seed": "5", "resets": chain}
    for seed, action_seed in random_episodes:
        yield episode(env, seed, f"actions={action_seed}")
    for seed in controller_seeds:
        yield episode(env, seed, controller)
    env.close()


def write(name, records):
    path = os.path.join(OUT, name)
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        for r in records:
            f.write(json.dumps(r, separators=(",", ":")) + "\n")
    os.replace(tmp, path)
    print(f"{path}: {os.path.getsize(path)} bytes", file=sys.stderr)


def main():
    """Every fixture, or with ids as arguments (e.g. `MountainCarContinuous-v0`) only theirs."""
    os.makedirs(OUT, exist_ok=True)
    only = set(sys.argv[1:])
    if not only:
        write("numpy_rng.jsonl", rng_records())
    for env_id, *episodes in ENVS:
        if not only or env_id in only:
            write(f"{env_id}.jsonl", env_records(env_id, *episodes))


if __name__ == "__main__":
    main()
