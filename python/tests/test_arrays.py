"""Queries take numpy's array-likes of shape (d,) or (n, d) and answer with numpy arrays."""

import friq
import numpy as np
import pytest

from conftest import ROOT

CARTPOLE = ROOT / "rulebases" / "cartpole.frb"
CARTPOLE_V1 = ROOT / "python" / "examples" / "cartpole-v1.frb"


@pytest.fixture(scope="module")
def rb():
    return friq.load(CARTPOLE)


@pytest.fixture(scope="module")
def states():
    rng = np.random.default_rng(3)
    return rng.uniform([-2.4, -3, -0.21, -3], [2.4, 3, 0.21, 3], size=(50, 4))


def test_a_batch_is_its_rows(rb, states):
    table = rb.q_values(states)
    assert table.shape == (50, 21)
    assert np.array_equal(table, np.array([rb.q_values(s) for s in states]))
    actions, qs = rb.best_action(states)
    assert [rb.best_action(s) for s in states] == list(zip(actions.tolist(), qs.tolist()))
    assert rb.policy(states).tolist() == [rb.policy(s) for s in states]


@pytest.mark.parametrize(
    "convert",
    [
        lambda a: a.tolist(),
        lambda a: tuple(map(tuple, a.tolist())),
        lambda a: np.asfortranarray(a),
        lambda a: np.repeat(a, 2, axis=1)[:, ::2],  # not contiguous
    ],
    ids=["list", "tuple", "fortran", "strided"],
)
def test_any_array_like(rb, states, convert):
    assert np.array_equal(rb.q_values(convert(states)), rb.q_values(states))


def test_float32_and_integer_observations_widen_exactly(rb, states):
    f32 = states.astype(np.float32)
    assert np.array_equal(rb.policy(f32), rb.policy(f32.astype(np.float64)))
    ints = np.array([[1, 0, 0, -1], [0, 2, 0, 0]])
    assert np.array_equal(rb.q_values(ints), rb.q_values(ints.astype(float)))


def test_a_gymnasium_observation():
    import gymnasium

    env = gymnasium.make("CartPole-v1")
    rb = friq.load(CARTPOLE_V1)
    observation = env.reset(seed=7)[0]
    assert observation.dtype == np.float32
    action = rb.policy(observation)
    assert type(action) is float and action in (0.0, 1.0)
    env.step(int(action))


def test_an_empty_batch(rb):
    assert rb.q_values(np.zeros((0, 4))).shape == (0, 21)
    assert rb.policy(np.zeros((0, 4))).shape == (0,)


@pytest.mark.parametrize(
    "state, message",
    [
        ([0.0, 0.0, 0.0], r"the state has 3 values, rule-base `cart-pole` has 4 state dimensions \(shift, speed, pole, fall\)"),
        (np.zeros((2, 3)), r"each state \(a row\) has 3 values, rule-base `cart-pole` has 4"),
        (np.zeros((2, 2, 4)), r"must have shape \(d,\) for one or \(n, d\) for n of them, with d = 4 .*; got shape \(2, 2, 4\)"),
        (0.5, r"got shape \(\)"),
        ([0.0, float("nan"), 0.0, 0.0], r"^the state: `speed` is NaN; friq answers only for finite values$"),
        ([[0, 0, 0, 0], [0, 0, 0, -np.inf]], r"^states\[1\]: `fall` is -inf"),
    ],
)
def test_bad_states_are_value_errors(rb, state, message):
    with pytest.raises(friq.FriqValueError, match=message) as e:
        rb.q_values(state)
    assert isinstance(e.value, ValueError) and isinstance(e.value, friq.FriqError)


def test_nan_observations_raise_in_every_query(rb):
    nan = [0.0, 0.0, float("nan"), 0.0]
    for query in (rb.policy, rb.best_action, rb.q_values, lambda s: rb.q(s, 0.0)):
        with pytest.raises(ValueError, match="`pole` is NaN"):
            query(nan)
    with pytest.raises(ValueError, match="the action is inf"):
        rb.q([0.0] * 4, float("inf"))


def test_text_is_a_type_error(rb):
    with pytest.raises(TypeError, match="must be numbers, got a string"):
        rb.q_values("abcd")
    with pytest.raises(TypeError, match="must be real numbers, got an array of dtype `<U1`"):
        rb.q_values(["a", "b", "c", "d"])


def test_q_pairs_states_and_actions(rb, states):
    with pytest.raises(ValueError, match="3 states and 2 actions: give one action, or one per state"):
        rb.q(states[:3], [1.0, 2.0])
    assert type(rb.q(states[0], 1.0)) is float
    assert rb.q(states[:3], [1.0, 2.0, 3.0]).shape == (3,)
