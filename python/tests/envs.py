"""Small environments with Gymnasium's `Env` interface, written without Gymnasium."""

import random


class Corridor:
    """A point on [-1, 1] walks left, stays or walks right (0.1 a step) to the goal x >= 0.85.

    Every step costs 1, the goal pays 100. `reset(seed=S)` starts at a uniform draw from
    [-0.8, 0.8] seeded by S; `reset()` starts at 0. No `action_space`: friq passes the action
    terms' values (-1, 0, 1) as numbers.
    """

    GOAL, WALL, STEP = 0.85, -1.0, 0.1

    def __init__(self):
        self.x = 0.0
        self.steps = 0
        self.seeds = []

    def reset(self, *, seed=None, options=None):
        self.seeds.append(seed)
        self.x = 0.0 if seed is None else random.Random(seed).uniform(-0.8, 0.8)
        return [self.x], {}

    def step(self, action):
        self.steps += 1
        self.x = max(self.WALL, self.x + self.STEP * action)
        done = self.x >= self.GOAL
        return [self.x], (100.0 if done else -1.0), done, False, {}


CORRIDOR_FRB = """\
# A seed for the corridor of python/tests/envs.py: a point on [-1, 1] walks left, stays or
# walks right, 0.1 a step, and must reach x >= 0.85. An episode that reaches the goal within
# 100 steps scores above 0.
rulebase "corridor"

settings {
    alpha = 0.5
    gamma = 1
    dq_insert_above = 0.4
    dq_insert_below = -0.4
    stop_tolerance = 1
    success_above = 0
    max_steps = 100
    max_episodes = 200
    seed = 0
    compat = clean
}

state x "the point is {term}" {
    universe -1 .. 1 step 0.05
    scaling 1
    resolution 0.1
    term wall = -1
    term left = -0.5
    term middle = 0
    term right = 0.5
    term goal = 1
}

action walk "{term}" {
    universe -2 .. 2 step 0.1
    scaling 1
    resolution 1
    term back = -1
    term stay = 0
    term ahead = 1
}

if x is wall then back (q = 0)
if x is wall then ahead (q = 0)
if x is goal then back (q = 0)
if x is goal then ahead (q = 0)
"""
