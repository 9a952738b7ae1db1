"""A swinging pendulum for friq, written from Gymnasium's Pendulum-v1 documentation.

friq runs it as `environment process "python3 pendulum.py"` (README "Environment protocol").
The pendulum hangs from a pivot; θ = 0 is upright. Each step applies the torque u (at most
2 either way) for dt = 0.05 s with g = 10, m = 1, l = 1:

    θ̇' = clip(θ̇ + (3g / (2l) · sin θ + 3 / (m l²) · u) · dt, -8, 8),   θ' = θ + θ̇' · dt

and costs θ² + 0.1·θ̇² + 0.001·u² (θ taken into [-π, π)). It observes (cos θ, sin θ, θ̇),
starts at a seeded random angle in [-π, π] turning at [-1, 1], and stops after 200 steps
(truncated). Its starts come from Python's `random`, so they are not Gymnasium's.

Its spec says `"restore": true`: every reply carries the whole state (θ, θ̇), and
`{"op":"restore","state":[θ, θ̇],"steps":K}` puts it back there, K steps into an episode, so
friq's forward selection can resume episodes instead of running them again. Run it as
`python3 pendulum.py --no-restore` to leave that out. Standard library only.
"""
import json
import math
import random
import sys

G, M, L, DT, MAX_SPEED, MAX_TORQUE, LIMIT = 10.0, 1.0, 1.0, 0.05, 8.0, 2.0, 200
RESTORE = "--no-restore" not in sys.argv[1:]
theta, speed, steps = math.pi, 0.0, 0


def reply(message):
    sys.stdout.write(json.dumps(message, separators=(",", ":")) + "\n")
    sys.stdout.flush()


def observed(extra):
    extra.update(obs=[math.cos(theta), math.sin(theta), speed], state=[theta, speed])
    return extra


def normalised(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def step(u):
    global theta, speed, steps
    u = max(-MAX_TORQUE, min(MAX_TORQUE, u))
    cost = normalised(theta) ** 2 + 0.1 * speed**2 + 0.001 * u**2
    speed += (3 * G / (2 * L) * math.sin(theta) + 3.0 / (M * L**2) * u) * DT
    speed = max(-MAX_SPEED, min(MAX_SPEED, speed))
    theta += speed * DT
    steps += 1
    return observed({"reward": -cost, "terminated": False, "truncated": steps >= LIMIT})


for line in sys.stdin:
    request = json.loads(line)
    op = request.get("op")
    if op == "spec":
        spec = {"observation": {"dims": 3, "names": ["cos_theta", "sin_theta", "theta_dot"]},
                "action": {"low": -MAX_TORQUE, "high": MAX_TORQUE}}
        if RESTORE:
            spec["restore"] = True
        reply(spec)
    elif op == "reset":
        rng = random.Random(request["seed"])  # null: Python's own seeding
        theta, speed, steps = rng.uniform(-math.pi, math.pi), rng.uniform(-1.0, 1.0), 0
        reply(observed({}))
    elif op == "step":
        reply(step(float(request["action"])))
    elif op == "restore" and RESTORE:
        (theta, speed), steps = request["state"], request["steps"]
        reply({})
    elif op == "close":
        break
    else:
        reply({"error": f"unknown op {op!r}"})
