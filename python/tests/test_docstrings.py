"""Every function's docstring is enough to use it: numpydoc sections naming each parameter with
its default, and examples that run as written (with the outputs they show)."""

import doctest
import inspect
import os
import warnings

import friq

from conftest import ROOT

FUNCTIONS = [friq.load, friq.parse, friq.train, friq.reduce, friq.evaluate, friq.report]
METHODS = ["q", "q_values", "best_action", "policy", "to_frb", "save"]


def documented():
    return [*FUNCTIONS, *(getattr(friq.RuleBase, m) for m in METHODS)]


def test_every_parameter_is_documented_with_its_default():
    for f in documented():
        doc = inspect.getdoc(f)
        name = f.__qualname__
        for section in ("Returns" if f.__name__ not in ("save",) else "Raises", "Examples"):
            assert f"\n{section}\n" in doc, f"{name}: no {section} section"
        params = [p for p in inspect.signature(f).parameters.values() if p.name != "self"]
        if params:
            assert "\nParameters\n----------\n" in doc, name
        for p in params:
            line = next((l for l in doc.splitlines() if l.startswith(f"{p.name} : ")), None)
            assert line, f"{name}: parameter `{p.name}` is not documented"
            if p.default is not inspect.Parameter.empty:
                assert "default" in line or "optional" in line, f"{name}: `{p.name}` gives no default"


def test_help_shows_the_signature():
    assert str(inspect.signature(friq.train)) == (
        "(rb, env=None, *, seed=0, max_episodes=None, settings=None, out=None)"
    )


def test_the_examples_run_as_written(tmp_path):
    """In docstring order (`train`'s example makes the `learned` that `reduce`'s reduces),
    in a folder where `out/` may be written."""
    for name in ("rulebases", "python"):
        (tmp_path / name).symlink_to(ROOT / name)
    parser, runner = doctest.DocTestParser(), doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    globs = {"friq": friq}
    order = [friq.RuleBase, *documented()]
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", friq.NotSolvedWarning)
            for f in order:
                test = parser.get_doctest(inspect.getdoc(f), globs, f.__qualname__, None, 0)
                assert test.examples, f"{f.__qualname__} has no example"
                runner.run(test, clear_globs=False)
                globs.update(test.globs)
    finally:
        os.chdir(cwd)
    failed, tried = runner.summarize(verbose=False)
    assert failed == 0 and tried > 30
