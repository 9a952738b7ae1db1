"""Training, reducing and evaluating on Python objects with Gymnasium's interface."""

import os
import signal

import friq
import pytest

from envs import CORRIDOR_FRB, Corridor


@pytest.fixture
def corridor():
    return friq.parse(CORRIDOR_FRB, "corridor.frb")


def test_train_reduce_evaluate_a_python_environment(corridor):
    env = Corridor()
    learned = friq.train(corridor, env=env, seed=0)
    assert len(learned) > len(corridor)
    assert learned.solved is True and learned.stop_test_held is True
    assert corridor.solved is None and corridor.stop_test_held is None
    assert env.steps > 100
    # Every episode is reset with a seed of the run (a whole number below 2^53).
    assert all(isinstance(s, int) and 0 <= s < 2**53 for s in env.seeds)
    again = friq.train(corridor, env=Corridor(), seed=0)
    assert again.to_frb() == learned.to_frb()
    reduced = friq.reduce(learned, env=Corridor(), strategy="min-q")
    assert len(reduced) <= len(learned)
    result = friq.evaluate(learned, env=Corridor(), episodes=20, seed=1)
    assert result["episodes"] == 20
    assert 0 <= result["successes"] <= 20
    assert result["success_rate"] == result["successes"] / 20
    low, high = result["interval"]
    assert 0 <= low <= result["success_rate"] <= high <= 1
    for key in ("steps", "rewards"):
        s = result[key]
        assert s["min"] <= s["mean"] <= s["max"]


def test_an_environment_that_raises(corridor):
    class Broken(Corridor):
        def step(self, action):
            # Some episodes in: what was learned in them is the exception's result.
            if self.steps == 60:
                raise ValueError("the motor is gone")
            return super().step(action)

    with pytest.raises(friq.FriqError) as e:
        friq.train(corridor, env=Broken())
    text = str(e.value)
    assert "`ValueError`: the motor is gone" in text
    assert isinstance(e.value.__cause__, ValueError)
    # What was learned before the failure is the exception's, and no (deleted) file is named.
    assert isinstance(e.value.result, friq.RuleBase) and e.value.result.path is None
    assert len(e.value.result) >= len(corridor)
    assert "written" not in text and "/tmp" not in text and "friq-python" not in text


def test_an_environment_that_raises_with_out_keeps_the_file(corridor, tmp_path):
    class Broken(Corridor):
        def step(self, action):
            if self.steps == 150:
                raise RuntimeError("the motor is gone")
            return super().step(action)

    out = tmp_path / "partial.frb"
    with pytest.raises(friq.FriqError) as e:
        friq.train(corridor, env=Broken(), out=out)
    assert f"was written to {out}" in str(e.value)
    assert e.value.result.path == str(out)
    assert friq.load(out).to_frb() == e.value.result.to_frb()
    assert len(e.value.result) > len(corridor)


def test_a_stop_test_that_never_held_warns(corridor):
    with pytest.warns(friq.NotSolvedWarning, match=r"^not solved: the stop test never held in 30 episodes \(`max_episodes` = 30\); the result holds what was learned"):
        learned = friq.train(corridor, env=Corridor(), settings={"max_episodes": 30, "stop_window": 31})
    assert learned.stop_test_held is False and learned.solved is False
    assert friq.FriqError.result is None


@pytest.mark.parametrize(
    "reply, message",
    [
        (lambda obs: (obs, 1.0, False, {}), "not `(observation, reward, terminated, truncated, info)`"),
        (lambda obs: ([1.0, 2.0], 1.0, False, False, {}), "the observation has 2 values, the rule-base has 1"),
        (lambda obs: (obs, "much", False, False, {}), "the reward is not a number"),
        (lambda obs: ([float("nan")], 1.0, False, False, {}), "`step`: observation value 1 is NaN; friq learns only from finite values"),
        (lambda obs: (obs, float("inf"), False, False, {}), "`step`: the reward is inf"),
    ],
)
def test_bad_replies_are_named(corridor, reply, message):
    class Odd(Corridor):
        def step(self, action):
            return reply(super().step(action)[0])

    with pytest.raises(friq.FriqError, match=message.replace("(", r"\(").replace(")", r"\)")):
        friq.train(corridor, env=Odd())


def test_ctrl_c_stops_after_the_episode_and_keeps_the_result(corridor):
    class Interrupting(Corridor):
        def step(self, action):
            if self.steps == 150:
                os.kill(os.getpid(), signal.SIGINT)
            return super().step(action)

    before = signal.getsignal(signal.SIGINT)
    env = Interrupting()
    with pytest.raises(friq.Interrupted) as e:
        friq.train(corridor, env=env)
    assert isinstance(e.value, KeyboardInterrupt)
    assert isinstance(e.value.result, friq.RuleBase)
    assert len(e.value.result) >= len(corridor)
    # Stopped after the episode in which Ctrl-C came, not at once and not at the end.
    assert 150 < env.steps < 150 + 101
    assert signal.getsignal(signal.SIGINT) is before
