"""A water tank with a lagging valve, for friq (docs/your-own-problem.md).

The tank's level h (0 empty, 1 full) must be held at the set point 0.6. Water flows in through
a valve whose opening follows the commanded opening with a lag (half the way each step), and
out through a hole at the bottom at a rate that grows with the square root of the level. The
controller sees the level's error h - 0.6 and the valve's actual opening, and commands the
opening 0 (closed), 0.5 or 1 (open). Every step costs the error's size; an episode lasts 200
steps and ends early, with a penalty of 100, when the tank runs dry or overflows.

friq runs it as `environment process "python3 tank.py"` and speaks JSON Lines on its standard
input and output (README "Environment protocol"). Standard library only.
"""
import json
import math
import random
import sys

SET_POINT = 0.6
INFLOW = 0.05      # level per step through the fully open valve
OUTFLOW = 0.03     # level per step through the hole at level 1
LAG = 0.5          # the share of the way to the commanded opening the valve moves per step
STEPS = 200

level, valve, steps = SET_POINT, 0.5, 0


def reply(message):
    print(json.dumps(message), flush=True)


def observation():
    return [level - SET_POINT, valve]


for line in sys.stdin:
    request = json.loads(line)
    op = request["op"]
    if op == "spec":
        reply({"observation": {"dims": 2, "names": ["error", "valve"]},
               "action": {"values": [0, 0.5, 1]},
               "reward_threshold": -10})
    elif op == "reset":
        seed = request["seed"]  # null: the default start
        rng = random.Random(seed)
        level = 0.3 if seed is None else rng.uniform(0.2, 0.9)
        valve = 0.0 if seed is None else rng.choice([0.0, 0.5, 1.0])
        steps = 0
        reply({"obs": observation()})
    elif op == "step":
        valve += LAG * (request["action"] - valve)
        level += INFLOW * valve - OUTFLOW * math.sqrt(max(level, 0.0))
        steps += 1
        failed = level <= 0.0 or level >= 1.0
        level = min(max(level, 0.0), 1.0)
        reward = -abs(level - SET_POINT) - (100.0 if failed else 0.0)
        reply({"obs": observation(), "reward": reward, "terminated": failed,
               "truncated": steps >= STEPS})
    elif op == "close":
        break
    else:
        reply({"error": f"unknown op {op!r}"})
