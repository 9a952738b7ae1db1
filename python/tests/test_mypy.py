"""mypy checks the README's Python example against the shipped stubs, and refuses wrong calls."""

import subprocess
import sys

from conftest import ROOT
from test_readme import readme_example

# Calls the stubs must refuse: a number as `env`, a state that is no array-like, a misspelt
# keyword. Each line is one error.
WRONG = """\
import friq

rb = friq.load("rulebases/cartpole.frb")
friq.train(rb, env=3)
rb.q_values({"shift": 1.0})
friq.evaluate(rb, episode=5)
"""


def test_mypy_accepts_the_readme_and_refuses_wrong_calls(tmp_path):
    good = tmp_path / "readme_example.py"
    good.write_text(readme_example())
    bad = tmp_path / "wrong.py"
    bad.write_text(WRONG)
    done = subprocess.run(
        [
            sys.executable, "-m", "mypy", "--strict", "--no-error-summary",
            "--cache-dir", str(ROOT / "target" / "mypy-cache"), str(good), str(bad),
        ],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    errors = [line for line in done.stdout.splitlines() if ": error:" in line]
    assert not [e for e in errors if e.startswith("readme_example.py")], done.stdout
    lines = sorted({int(e.split(":")[1]) for e in errors if e.startswith("wrong.py")})
    assert lines == [4, 5, 6], done.stdout + done.stderr
