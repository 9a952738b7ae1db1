"""The README's Python example runs as it is written."""

import os
import re


from conftest import ROOT


def readme_example() -> str:
    text = (ROOT / "README.md").read_text()
    section = text.split("\n## Python\n", 1)[1]
    match = re.search(r"```python\n(.*?)```", section, re.S)
    assert match, "the README's Python section has a ```python example"
    return match.group(1)


def test_the_readme_example_runs(tmp_path, capsys):
    code = readme_example()
    assert len([l for l in code.splitlines() if l.strip()]) <= 10
    (tmp_path / "python").symlink_to(ROOT / "python")
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        exec(compile(code, "README.md", "exec"), {})
    finally:
        os.chdir(cwd)
    printed = capsys.readouterr().out.splitlines()
    assert re.fullmatch(r"\d+ -> \d+ rules", printed[0])
    assert 0.0 <= float(printed[1]) <= 1.0
    assert (tmp_path / "out" / "cartpole-v1" / "report.md").is_file()
