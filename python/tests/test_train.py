"""train and reduce give the command line's files; settings and errors are friq's."""

import subprocess
import warnings

import friq
import pytest

from conftest import ROOT


def test_train_and_reduce_write_what_the_cli_writes(tmp_path, cli):
    seed = ROOT / "rulebases" / "cartpole.frb"
    learned = friq.train(friq.load(seed), seed=0, out=tmp_path / "py" / "learned.frb")
    cli("train", seed, "-o", tmp_path / "learned.frb", "--seed", "0", "--quiet")
    assert len(learned) == 182
    # `friq train` exited 0: solved.
    assert learned.solved is True and learned.stop_test_held is True
    assert learned.path == str(tmp_path / "py" / "learned.frb")
    assert (tmp_path / "py" / "learned.frb").read_text() == (tmp_path / "learned.frb").read_text()
    reduced = friq.reduce(learned, strategy="min-q", out=tmp_path / "py" / "reduced.frb")
    cli("reduce", tmp_path / "learned.frb", "--strategy", "min-q", "-o", tmp_path / "reduced.frb", "--quiet")
    assert len(reduced) == 7
    assert (tmp_path / "py" / "reduced.frb").read_text() == (tmp_path / "reduced.frb").read_text()
    # The report of a written result finds its logs, as `friq report` does.
    report = friq.report(reduced, tmp_path / "report")
    assert "## Reduction" in open(report).read()


def test_in_memory_results_and_settings():
    seed = friq.load(ROOT / "rulebases" / "mountaincar.frb")
    with pytest.warns(friq.NotSolvedWarning, match=r"never held in 3 episodes \(`max_episodes` = 3\) and the greedy run fails"):
        learned = friq.train(seed, max_episodes=3, settings={"alpha": 0.4, "compat": "clean"})
    assert learned.path is None
    assert "max_episodes = 3" in learned.to_frb() and "compat = clean" in learned.to_frb()
    reduced = friq.reduce(learned, strategy="half-group-removal")
    assert len(reduced) <= len(learned)


def test_bad_settings_and_strategies_are_located():
    seed = friq.load(ROOT / "rulebases" / "mountaincar.frb")
    with pytest.raises(friq.FriqValueError, match=r"`alpha` must be in \(0, 1\], got 2"):
        friq.train(seed, settings={"alpha": 2})
    with pytest.raises(friq.FriqError, match="unknown setting"):
        friq.train(seed, settings={"alpah": 0.1})
    with pytest.raises(friq.FriqError, match="min-q"):
        friq.reduce(seed, strategy="min_q")
    with pytest.raises(friq.FriqError, match="names no environment"):
        friq.train(friq.parse(seed.to_frb().replace("environment mountaincar\n", "")))


def test_a_reduction_that_does_not_hold_warns_and_returns_its_result():
    """Issue 24 item 7: forward selection whose result does not hold on the held-out starts
    (the command line's `not validated`, exit 1) warns `NotReducedWarning` and returns it."""
    seed = friq.load(ROOT / "rulebases" / "cartpole-robust.frb")
    with pytest.warns(friq.NotSolvedWarning):
        learned = friq.train(seed, max_episodes=3)
    judging = {
        "reduction_episodes": 4,
        "reduction_horizon": 30,
        "reduction_success_rate": 0.25,
        "validation_episodes": 30,
        "validation_success_rate": 1,
        "validation_lower_bound": "off",
        "reduction_episodes_max": 4,
    }
    with pytest.warns(friq.NotReducedWarning, match=r"^not reduced: not validated: no rule-base the search built reached at least 100% on the held-out starts") as caught:
        reduced = friq.reduce(learned, strategy="forward-selection", settings=judging)
    assert 1 <= len(reduced) <= len(learned)
    # The warnings (this one, and that the input already fails) name this line, not the
    # package's own.
    assert len(caught) == 2 and {w.filename for w in caught} == {__file__}


def test_reducing_a_rule_base_that_already_fails_warns_as_friq_reduce_does(friq_bin, tmp_path):
    seed = ROOT / "rulebases" / "cartpole.frb"
    done = subprocess.run(
        [friq_bin, "reduce", seed, "--strategy", "min-q", "-o", tmp_path / "r.frb"], capture_output=True, text=True
    )
    cli_warning = done.stderr.splitlines()[0]
    assert cli_warning.startswith(f"warning: `{seed}` already fails: its greedy run ends after 17 steps")
    with pytest.warns(UserWarning) as caught:
        friq.reduce(friq.load(seed), strategy="min-q")
    assert [f"warning: {w.message}" for w in caught] == [cli_warning]
    assert [w.filename for w in caught] == [__file__]
    # A rule-base that succeeds gets no warning.
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        friq.reduce(friq.load(ROOT / "tests/fixtures/valid/table2.frb"), strategy="min-q")


def test_merge_settings_with_one_agent_warn_as_friq_train_does():
    seed = friq.load(ROOT / "rulebases" / "cartpole-robust.frb")
    with pytest.warns(UserWarning) as caught:
        friq.train(seed, max_episodes=2, settings={"merge_steps": 100})
    idle = [w for w in caught if not isinstance(w.message, friq.NotSolvedWarning)]
    assert [str(w.message) for w in idle] == [
        "`merge_steps` = 100 does nothing with one agent (`agents` = 1): set `agents` above 1 to merge parallel agents, or leave it out"
    ]
    assert [w.filename for w in idle] == [__file__]
    with warnings.catch_warnings():
        warnings.simplefilter("error", UserWarning)
        warnings.simplefilter("ignore", friq.NotSolvedWarning)
        friq.train(seed, max_episodes=2, settings={"merge_steps": 100, "agents": 2})
        friq.train(seed, max_episodes=2, settings={"merge_steps": "none"})
