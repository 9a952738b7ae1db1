"""The README's Python example runs as it is written."""

import os
import re

import friq
import pytest

from conftest import ROOT


def readme_example() -> str:
    text = (ROOT / "README.md").read_text()
    section = text.split("\n## Python\n", 1)[1]
    match = re.search(r"```python\n(.*?)```", section, re.S)
    assert match, "the README's Python section has a ```python example"
    return match.group(1)


def test_the_readme_example_runs(tmp_path, capsys):
    code = readme_example()
    assert len([l for l in code.splitlines() if l.strip()]) <= 14
    (tmp_path / "python").symlink_to(ROOT / "python")
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        # Training runs all its episodes without the stop test holding, and says so.
        with pytest.warns(friq.NotSolvedWarning, match="the stop test never held in 300 episodes"):
            exec(compile(code, "README.md", "exec"), {})
    finally:
        os.chdir(cwd)
    printed = capsys.readouterr().out.splitlines()
    # What the README says it prints: a controller that works, in friq and in Gymnasium.
    assert printed == ["813 -> 2 rules", "1.0", "500 steps"]
    text = (ROOT / "README.md").read_text()
    assert "It prints `813 -> 2 rules`, `1.0` and `500 steps`" in text
    report = (tmp_path / "out" / "cartpole-v1" / "report.md").read_text()
    assert "**Solved**: 100 of 100 seeded starts succeed, and the mean reward 500 meets the threshold 475" in report
