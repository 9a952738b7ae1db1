"""Gymnasium environments as `env`: actions mapped onto their action spaces."""

import friq
import pytest

try:
    import gymnasium
    import numpy as np
except ImportError as e:  # CI's venv has them: a missing one is a failure, never a skip.
    pytest.fail(
        f"{e.name} is missing: install the test requirements with "
        "`python3 -m pip install -r dev/requirements-ci.txt` (or run `.ci/run`)",
        pytrace=False,
    )

from conftest import ROOT

CARTPOLE_V1 = ROOT / "python" / "examples" / "cartpole-v1.frb"


class Recording(gymnasium.Wrapper):
    """Keeps every action friq passed."""

    def __init__(self, env):
        super().__init__(env)
        self.actions = []

    def step(self, action):
        self.actions.append(action)
        return self.env.step(action)


def test_discrete_actions_are_indices():
    env = Recording(gymnasium.make("CartPole-v1"))
    rb = friq.load(CARTPOLE_V1)
    with pytest.warns(friq.NotSolvedWarning):
        learned = friq.train(rb, env=env, seed=0, max_episodes=5)
    assert len(learned) >= len(rb)
    assert env.actions and {type(a) for a in env.actions} == {int}
    assert set(env.actions) <= {0, 1}


def test_discrete_actions_must_be_indices():
    rb = friq.parse(friq.load(CARTPOLE_V1).to_frb().replace('term right = 1 phrase "push', 'term right = 2 phrase "push'))
    with pytest.raises(friq.FriqError, match=r"no index of the environment's `Discrete\(2, start=0\)`"):
        friq.train(rb, env=gymnasium.make("CartPole-v1"), max_episodes=1)


def test_box_actions_are_arrays_of_the_spaces_shape_and_dtype():
    env = Recording(gymnasium.make("MountainCarContinuous-v0"))
    rb = friq.load(ROOT / "python" / "examples" / "mountaincar-continuous.frb")
    with pytest.warns(friq.NotSolvedWarning):
        friq.train(rb, env=env, seed=0, max_episodes=2)
    first = env.actions[0]
    assert isinstance(first, np.ndarray)
    assert (first.shape, first.dtype) == ((1,), np.float32)
    assert {float(a[0]) for a in env.actions} <= {-1.0, 0.0, 1.0}


def test_evaluate_on_gymnasium():
    rb = friq.load(CARTPOLE_V1)
    result = friq.evaluate(rb, env=gymnasium.make("CartPole-v1"), episodes=5, seed=1)
    assert result["episodes"] == 5
    assert 1 <= result["steps"]["min"] <= result["steps"]["max"] <= 500
