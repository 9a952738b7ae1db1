"""Training a Python environment in process and over the process protocol learns the same rules.

The in-process side calls `envs.Corridor` through the package; the process side runs
examples/envs/corridor.py (the same dynamics, speaking friq's JSON Lines protocol) from an
`environment process "..."` line, both through the package and through `friq train`.
"""

import sys

import friq
import pytest

from conftest import ROOT
from envs import CORRIDOR_FRB, Corridor

CORRIDOR_PY = ROOT / "examples" / "envs" / "corridor.py"
HEADER = 'rulebase "corridor"\n'


def process_seed(tmp_path):
    """The corridor seed with the process environment line, written to a file."""
    line = f'environment process "{sys.executable} {CORRIDOR_PY}"\n'
    path = tmp_path / "corridor-process.frb"
    path.write_text(CORRIDOR_FRB.replace(HEADER, HEADER + line))
    return path


def rules(rb):
    """The rules exactly: positions, action and q as floats, and their text."""
    return [(r.states, r.action, r.q, str(r)) for r in rb.rules]


def without_environment(text):
    return "".join(line for line in text.splitlines(True) if not line.startswith("environment "))


@pytest.mark.parametrize("seed", [0, 1, 7])
def test_in_process_and_process_protocol_learn_the_same_rules(tmp_path, cli, seed):
    settings = {"max_episodes": 300, "stop_window": 301}
    # The stop test cannot hold (its window is longer than the run): both warn, as the
    # command line exits 1.
    with pytest.warns(friq.NotSolvedWarning, match="in-process.frb holds what was learned"):
        in_process = friq.train(
            friq.parse(CORRIDOR_FRB, "corridor.frb"),
            env=Corridor(),
            seed=seed,
            settings=settings,
            out=tmp_path / "in-process.frb",
        )
    path = process_seed(tmp_path)
    with pytest.warns(friq.NotSolvedWarning):
        over_process = friq.train(friq.load(path), seed=seed, settings=settings, out=tmp_path / "process.frb")
    # Learning did something: the seed has 4 rules.
    assert len(in_process) > 10
    assert rules(in_process) == rules(over_process)
    assert without_environment(in_process.to_frb()) == without_environment(over_process.to_frb())
    # The command line over the protocol writes the same rule file as the package does (exit
    # 1: the stop test did not hold within the episodes, what was learned is written).
    cli(
        "train", path, "-o", tmp_path / "cli.frb", "--seed", seed, "--quiet",
        "--set", "max_episodes=300", "--set", "stop_window=301", ok=(1,),
    )
    assert (tmp_path / "cli.frb").read_text() == (tmp_path / "process.frb").read_text()
    # The logs agree episode by episode (steps, reward, rules, max |dq|), all but the time.
    assert untimed(tmp_path / "in-process.log.csv") == untimed(tmp_path / "process.log.csv")


def untimed(log):
    """A learning log without its `seconds` column."""
    rows = [line.split(",") for line in log.read_text().splitlines()]
    assert rows[0][-1] == "seconds"
    return [row[:-1] for row in rows]
