#!/usr/bin/env python3
"""A Gymnasium task as a friq process environment (README "Gymnasium bridge").

    python3 gymnasium_env.py ID        # e.g. CartPole-v1; needs `pip install gymnasium`

friq runs this for `environment gymnasium "ID"` (the source is built into friq and run with
`$FRIQ_PYTHON -c SOURCE ID`, or `python3`). It speaks friq's process protocol on
stdin/stdout, one JSON object per line and one reply per request:

    {"op":"spec"}              -> {"observation":{"dims":N[,"names":[...]]},"action":{...}
                                   [,"reward_threshold":R]}
    {"op":"reset","seed":S}    -> {"obs":[...][,"state":[...]]}       (S an integer or null)
    {"op":"step","action":A}   -> {"obs":[...],"reward":R,"terminated":T,"truncated":U[,"state":[...]]}
    {"op":"restore","state":[...],"steps":K} -> {}   (the tasks of RESTORE only)
    {"op":"close"}             -> no reply; the process exits

The task is `gymnasium.make(ID)` with its registered wrappers, so `truncated` includes the
TimeLimit; `terminated` and `truncated` are passed through as Gymnasium gives them. The
observation must be a Box (flattened to N numbers). A Discrete(n) action has the values
0..n-1 (a rule-base's action term is the index; a Discrete with `start` s maps index i to
s + i); a 1-D Box action has {"low": L, "high": H}. The spec carries the task's registered
`reward_threshold` (the mean reward that counts as solved) when it has one. Replies carry `state` when the unwrapped
environment has one (the classic-control tasks do). For the tasks of RESTORE, whose step is a
function of `unwrapped.state` alone, the spec says "restore": true and `restore` puts the task
back at a `state` it sent, K steps into the episode (the TimeLimit's count), so that friq's
forward selection can resume episodes there instead of running them again. A request the bridge cannot serve gets
{"error": "..."} and the bridge goes on. Standard library plus gymnasium (and its numpy).
"""

import json
import math
import sys

# Observation names for the tasks whose documentation names them: friq's built-in presets'
# (`env::shape`; tests/friq/gymnasium_bridge.rs checks that both agree).
NAMES = {
    "CartPole-v1": ["x", "x_dot", "theta", "theta_dot"],
    "MountainCar-v0": ["position", "velocity"],
    "MountainCarContinuous-v0": ["position", "velocity"],
    "Acrobot-v1": [
        "cos_theta1",
        "sin_theta1",
        "cos_theta2",
        "sin_theta2",
        "theta1_dot",
        "theta2_dot",
    ],
}

# Tasks whose next step depends on nothing but `unwrapped.state` (and the TimeLimit's count),
# so that setting both puts the task exactly where it was.
RESTORE = {"Pendulum-v1"}


class Refused(Exception):
    """A request the bridge cannot serve; its message goes back as {"error": ...}."""


def numbers(values):
    """A flat list of Python floats (float32 values widen exactly)."""
    import numpy as np

    return np.asarray(values, dtype=np.float64).ravel().tolist()


class Bridge:
    def __init__(self, env_id):
        import gymnasium
        from gymnasium import spaces

        self.env_id = env_id
        self.env = gymnasium.make(env_id)
        obs_space, act_space = self.env.observation_space, self.env.action_space
        if not isinstance(obs_space, spaces.Box):
            raise Refused(f"`{env_id}` has a {type(obs_space).__name__} observation; friq needs a Box")
        self.dims = int(math.prod(obs_space.shape))
        if isinstance(act_space, spaces.Discrete):
            self.discrete = (int(act_space.n), int(act_space.start))
            self.action_spec = {"values": list(range(self.discrete[0]))}
        elif isinstance(act_space, spaces.Box) and math.prod(act_space.shape) == 1:
            self.discrete = None
            low, high = float(act_space.low.ravel()[0]), float(act_space.high.ravel()[0])
            self.action_spec = {"low": low, "high": high}
        else:
            raise Refused(
                f"`{env_id}` has the action space {act_space}; friq needs a Discrete or a 1-D Box"
            )
        self.started = False

    def spec(self, _request):
        observation = {"dims": self.dims}
        names = NAMES.get(self.env_id)
        if names is not None and len(names) == self.dims:
            observation["names"] = names
        spec = {"observation": observation, "action": self.action_spec}
        threshold = getattr(self.env.spec, "reward_threshold", None)
        if threshold is not None and math.isfinite(threshold):
            spec["reward_threshold"] = float(threshold)
        if self.env_id in RESTORE:
            spec["restore"] = True
        return spec

    def restore(self, request):
        if self.env_id not in RESTORE:
            raise Refused(f"`{self.env_id}` cannot be restored (its spec does not say `restore`)")
        state, steps = request.get("state"), request.get("steps")
        if not isinstance(state, list) or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in state
        ):
            raise Refused("`restore` needs `state`, a list of numbers the task sent")
        if isinstance(steps, bool) or not isinstance(steps, int) or steps < 0:
            raise Refused("`restore` needs `steps`, a non-negative integer")
        import numpy as np

        if not self.started:
            self.env.reset()
            self.started = True
        unwrapped = self.env.unwrapped
        unwrapped.state = np.array(state, dtype=np.float64)
        env = self.env
        while env is not unwrapped:
            if hasattr(env, "_elapsed_steps"):
                env._elapsed_steps = steps
            env = env.env
        return {}

    def with_state(self, reply):
        state = getattr(self.env.unwrapped, "state", None)
        if state is not None:
            try:
                reply["state"] = numbers(state)
            except (TypeError, ValueError):
                pass  # a state that is not numbers is not shown
        return reply

    def reset(self, request):
        seed = request.get("seed")
        if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int) or seed < 0):
            raise Refused(f"`seed` must be a non-negative integer or null, got {json.dumps(seed)}")
        obs, _info = self.env.reset(seed=seed)
        self.started = True
        return self.with_state({"obs": numbers(obs)})

    def action(self, value):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise Refused(f"`action` must be a finite number, got {json.dumps(value)}")
        if self.discrete is not None:
            n, start = self.discrete
            if value != int(value) or not 0 <= value < n:
                raise Refused(
                    f"`{self.env_id}` takes the action indices 0 to {n - 1}, got {json.dumps(value)}"
                )
            return start + int(value)
        low, high = self.action_spec["low"], self.action_spec["high"]
        if not low <= value <= high:
            raise Refused(f"`{self.env_id}` takes actions in [{low}, {high}], got {json.dumps(value)}")
        space = self.env.action_space
        import numpy as np

        return np.full(space.shape, value, dtype=space.dtype)

    def step(self, request):
        if not self.started:
            raise Refused("`step` before the first `reset`")
        if "action" not in request:
            raise Refused("a `step` request needs an `action`")
        obs, reward, terminated, truncated, _info = self.env.step(self.action(request["action"]))
        reply = {
            "obs": numbers(obs),
            "reward": float(reward),
            "terminated": bool(terminated),
            "truncated": bool(truncated),
        }
        return self.with_state(reply)


def reply(obj):
    sys.stdout.write(json.dumps(obj, separators=(",", ":")) + "\n")
    sys.stdout.flush()


def serve(bridge):
    ops = {"spec": bridge.spec, "reset": bridge.reset, "step": bridge.step, "restore": bridge.restore}
    for line in sys.stdin:
        if not line.strip():
            continue
        try:
            request = json.loads(line)
            if not isinstance(request, dict):
                raise Refused("a request is one JSON object per line")
            op = request.get("op")
            if op == "close":
                break
            if op not in ops:
                raise Refused(f"unknown `op` {json.dumps(op)}; the ops are spec, reset, step, restore, close")
            reply(ops[op](request))
        except json.JSONDecodeError as e:
            reply({"error": f"not JSON: {e}"})
        except Refused as e:
            reply({"error": str(e)})
        except Exception as e:  # the task's own failure, e.g. Gymnasium refusing a step
            reply({"error": f"`{bridge.env_id}` failed: {type(e).__name__}: {e}"})
    bridge.env.close()


def main(argv):
    if len(argv) != 2:
        sys.stderr.write("usage: gymnasium_env.py ID   (a Gymnasium id such as CartPole-v1)\n")
        return 2
    try:
        import gymnasium  # noqa: F401
    except ImportError as e:
        sys.stderr.write(
            f"error: cannot import gymnasium ({e}) in `{sys.executable}`; install it there "
            f"(`{sys.executable} -m pip install gymnasium`), or set `FRIQ_PYTHON` to a Python "
            f"that has it (`FRIQ_PYTHON=/path/to/venv/bin/python`)\n"
        )
        return 2
    try:
        bridge = Bridge(argv[1])
    except Refused as e:
        sys.stderr.write(f"error: {e}\n")
        return 2
    except Exception as e:  # gymnasium.make's errors: unknown id, missing extras
        sys.stderr.write(f"error: cannot make `{argv[1]}`: {e}\n")
        return 2
    serve(bridge)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
