"""q, q_values, best_action and policy give `friq infer`'s and `friq run`'s bits."""

import csv
import json
import random

import friq
import numpy as np
import pytest

from conftest import ROOT, SEEDS
from envs import CORRIDOR_FRB, Corridor

STATES = 300
POINTS = 100


def all_rulebases(reference_rulebases):
    return [*SEEDS, *reference_rulebases]


def universe(rb: friq.RuleBase):
    """(low, high) per state dimension from the rules' and terms' spread, padded."""
    spans = []
    for k in range(len(rb.state_names)):
        values = [r.states[k] for r in rb.rules if r.states[k] is not None] or [0.0]
        lo, hi = min(values), max(values)
        pad = (hi - lo) * 0.2 or 1.0
        spans.append((lo - pad, hi + pad))
    return spans


def random_states(rb, n, rng):
    spans = universe(rb)
    return [[rng.uniform(lo, hi) for lo, hi in spans] for _ in range(n)]


def infer_csv(cli, tmp_path, path, rows, header, *options):
    queries = tmp_path / "queries.csv"
    with open(queries, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows([[repr(v) for v in row] for row in rows])
    return json.loads(cli("infer", path, "--csv", queries, "--format", "json", *options))


@pytest.fixture(params=range(5), ids=["acrobot", "cartpole", "mountaincar", "cartpole-182", "mountaincar-110"])
def rulebase_path(request, reference_rulebases):
    return all_rulebases(reference_rulebases)[request.param]


def test_q_values_and_best_action_are_friq_infers_bits(rulebase_path, cli, tmp_path):
    rb = friq.load(rulebase_path)
    states = random_states(rb, STATES, random.Random(7))
    answers = infer_csv(cli, tmp_path, rulebase_path, states, rb.state_names)
    names = rb.action_names
    assert [n for n in answers[0] if n not in rb.state_names][:-1] == names
    table = rb.q_values(np.array(states))
    actions, qs = rb.best_action(states)
    assert table.shape == (STATES, len(names)) and table.dtype == np.float64
    assert actions.shape == qs.shape == (STATES,)
    differing_best = 0
    for i, (state, answer) in enumerate(zip(states, answers)):
        expected = [answer[n] for n in names]
        one = rb.q_values(state)
        assert isinstance(one, np.ndarray) and one.shape == (len(names),)
        assert one.tolist() == expected == table[i].tolist(), state
        action, q = rb.best_action(state)
        best = names.index(answer["best"])
        assert type(action) is float and type(q) is float
        assert (action, q) == (rb.actions[best], expected[best]) == (actions[i], qs[i])
        differing_best += best != 0
    # The states are not all answered alike (else the comparison would be weak).
    assert differing_best > 0 or len(rb) <= 32


def test_one_q_is_friq_infers_general_path(rulebase_path, cli, tmp_path):
    rb = friq.load(rulebase_path)
    rng = random.Random(11)
    lo, hi = min(rb.actions), max(rb.actions)
    points = [s + [rng.uniform(lo, hi)] for s in random_states(rb, POINTS, rng)]
    answers = infer_csv(cli, tmp_path, rulebase_path, points, [*rb.state_names, rb.action_name])
    for point, answer in zip(points, answers):
        assert rb.q(point[:-1], point[-1]) == answer["q"], point
    batch = np.array(points)
    assert rb.q(batch[:, :-1], batch[:, -1]).tolist() == [a["q"] for a in answers]
    # One action for every state, and one state with many actions.
    assert rb.q(batch[:3, :-1], batch[0, -1]).tolist() == [rb.q(p[:-1], batch[0, -1]) for p in points[:3]]
    assert rb.q(batch[0, :-1], batch[:3, -1]).tolist() == [rb.q(points[0][:-1], p[-1]) for p in points[:3]]


def test_policy_gives_friq_runs_actions(rulebase_path, cli, tmp_path):
    rb = friq.load(rulebase_path)
    trace = tmp_path / "trace.csv"
    cli("run", rulebase_path, "--trace", trace, ok=(0, 1))
    rows = list(csv.DictReader(open(trace)))
    action_column = list(rows[0])[-2]
    observations = np.array([[float(row[n]) for n in rb.state_names] for row in rows[1:]])
    assert rb.policy(observations).tolist() == [float(row[action_column]) for row in rows[1:]]
    assert len(rows) > 10
    for row in rows:
        state = [float(row[n]) for n in rb.state_names]
        expected = float(row[action_column])
        if row["step"] == "1":
            # compat = reference chooses the first action in the unquantised start (Q6).
            assert rb.best_action(state)[0] == expected
        else:
            assert rb.policy(state) == expected, row


def test_rules_len_and_text(cli):
    path = [p for p in SEEDS if p.name == "cartpole.frb"][0]
    rb = friq.load(path)
    assert len(rb) == len(rb.rules) == 32
    assert rb.to_frb() == cli("fmt", path)
    first = rb.rules[0]
    assert str(first).startswith("if shift is left and speed is left")
    assert (first.states, first.action, first.q) == ([-1.0, -1.0, -0.2094, -1.0], -1.0, 0.0)
    assert rb.state_names == ["shift", "speed", "pole", "fall"]
    assert len(rb.actions) == 21 and rb.environment == "cartpole"
    assert friq.parse(rb.to_frb()).to_frb() == rb.to_frb()


def test_any_is_none():
    rb = friq.parse(
        "rulebase t\nstate a {\n  universe 0 .. 1 step 0.1\n  term lo = 0\n  term hi = 1\n}\n"
        "action u {\n  universe 0 .. 1 step 0.1\n  term off = 0\n  term on = 1\n}\n"
        "if a is any then on (q = 2)\nif a is hi then off (q = 1)\n"
    )
    assert [r.states for r in rb.rules] == [[None], [1.0]]
    assert rb.policy([0.3]) == rb.best_action([0.3])[0]



@pytest.mark.parametrize("name", ["corridor", "fuzzy"])
def test_policy_of_a_file_without_environment_is_friq_infer_policy(name, cli, tmp_path):
    """Without an `environment` line, `policy` quantises onto the file's grid as learning on a
    Python environment did, and so does `friq infer --policy` (and the generated code,
    tests/friq/codegen.rs)."""
    if name == "corridor":
        path = tmp_path / "learned.frb"
        rb = friq.train(friq.parse(CORRIDOR_FRB), env=Corridor(), seed=0, out=path)
    else:
        path = ROOT / "tests" / "fixtures" / "valid" / "fuzzy.frb"
        rb = friq.load(path)
    assert rb.environment is None
    rng = random.Random(5)
    states = [[rng.uniform(lo - 0.3, hi + 0.3) for lo, hi in universe(rb)] for _ in range(STATES)]
    answers = infer_csv(cli, tmp_path, path, states, rb.state_names, "--policy")
    policies = [rb.policy(s) for s in states]
    assert policies == [rb.actions[rb.action_names.index(a["best"])] for a in answers]
    # Quantising matters: on some states the raw state's best action is another one.
    assert any(p != rb.best_action(s)[0] for p, s in zip(policies, states))
