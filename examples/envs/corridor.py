"""A corridor for friq: a point at x in [-1, 1] walks to the goal at x >= 0.85.

friq runs it as `environment process "python3 corridor.py"` and speaks JSON Lines
on its standard input and output (README "Environment protocol").
"""
import json
import random
import sys

GOAL, WALL, STEP = 0.85, -1.0, 0.1
x = 0.0

def reply(message):
    print(json.dumps(message), flush=True)

for line in sys.stdin:
    request = json.loads(line)
    if request["op"] == "spec":
        reply({"observation": {"dims": 1, "names": ["x"]},
               "action": {"values": [-1, 0, 1]}})
    elif request["op"] == "reset":
        seed = request["seed"]  # null: the default start
        x = 0.0 if seed is None else random.Random(seed).uniform(-0.8, 0.8)
        reply({"obs": [x]})
    elif request["op"] == "step":
        x = max(WALL, x + STEP * request["action"])
        done = x >= GOAL
        reply({"obs": [x], "reward": 100.0 if done else -1.0,
               "terminated": done, "truncated": False})
    elif request["op"] == "close":
        break
    else:
        reply({"error": f"unknown op {request['op']!r}"})
