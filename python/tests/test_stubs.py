"""The type stubs describe what the extension exports, and everything exported is documented."""

import ast
import inspect

import friq

from conftest import ROOT

STUBS = ROOT / "python" / "friq" / "__init__.pyi"


def stub_names():
    tree = ast.parse(STUBS.read_text())
    top = {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            top[node.name] = node
    declared = next(
        n.value for n in tree.body if isinstance(n, ast.Assign) and n.targets[0].id == "__all__"
    )
    return top, [e.value for e in declared.elts]


def test_every_export_has_a_stub_and_a_docstring():
    top, declared = stub_names()
    assert sorted(declared) == sorted(friq.__all__)
    for name in friq.__all__:
        assert name in top, f"`{name}` has no stub"
        assert inspect.getdoc(getattr(friq, name)), f"`{name}` has no docstring"


def test_stub_signatures_name_the_real_parameters():
    top, _ = stub_names()
    for name, node in top.items():
        if isinstance(node, ast.FunctionDef) and hasattr(friq, name):
            real = inspect.signature(getattr(friq, name))
            stub = [a.arg for a in node.args.args + node.args.kwonlyargs]
            assert stub == list(real.parameters), name
    methods = {n.name for n in top["RuleBase"].body if isinstance(n, ast.FunctionDef)}
    public = {m for m in dir(friq.RuleBase) if not m.startswith("_")}
    assert public <= methods, public - methods
