"""friq.report writes the report folder of `friq report`."""

import friq

from conftest import ROOT


def test_the_same_folder_as_the_cli(tmp_path, cli):
    seed = ROOT / "rulebases" / "mountaincar.frb"
    rb = friq.load(seed)
    ours = tmp_path / "py"
    theirs = tmp_path / "cli"
    path = friq.report(rb, ours)
    cli("report", seed, "-o", theirs)
    assert path == str(ours / "report.md")
    names = sorted(p.name for p in theirs.iterdir())
    assert sorted(p.name for p in ours.iterdir()) == names
    assert "report.md" in names and any(n.endswith(".svg") for n in names)
    for n in names:
        assert (ours / n).read_bytes() == (theirs / n).read_bytes(), n


def test_text_format_and_no_usage(tmp_path):
    rb = friq.load(ROOT / "rulebases" / "cartpole.frb")
    path = friq.report(rb, tmp_path, format="txt", usage=False)
    assert path.endswith("report.txt")
    assert "cart-pole" in open(path).read()
