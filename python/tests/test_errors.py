"""Errors raise friq.FriqError with friq's located messages."""

import errno

import friq
import pytest

BAD = 'rulebase x\nstate a {\n  universe 0 .. 1 step 0.1\n  bogus\n}\n'


def test_a_bad_file_names_file_line_and_column(tmp_path):
    path = tmp_path / "bad.frb"
    path.write_text(BAD)
    with pytest.raises(friq.FriqError) as e:
        friq.load(path)
    text = str(e.value)
    assert f"{path}:4:3" in text
    assert "4 |   bogus\n" in text and "^^^^^" in text
    assert "found `bogus`" in text


def test_a_missing_file_is_named(tmp_path):
    with pytest.raises(FileNotFoundError, match="missing.frb") as e:
        friq.load(tmp_path / "missing.frb")
    assert isinstance(e.value, friq.FriqError) and isinstance(e.value, friq.FriqFileNotFoundError)
    assert e.value.errno == errno.ENOENT
    assert str(e.value).startswith("cannot read `")


def test_messages_carry_no_error_prefix(tmp_path):
    path = tmp_path / "bad.frb"
    path.write_text(BAD)
    with pytest.raises(ValueError) as e:
        friq.load(path)
    assert isinstance(e.value, friq.FriqValueError)
    assert not str(e.value).startswith("error")
    assert "\nerror: " not in str(e.value)
    assert type(e.value).__module__ == "friq" and repr(e.value).startswith("FriqValueError(")


def test_parse_names_its_source():
    with pytest.raises(friq.FriqError, match=r"text\.frb:4:3"):
        friq.parse(BAD, "text.frb")


def test_a_state_of_the_wrong_length(tmp_path):
    rb = friq.load(friq_seed("cartpole.frb"))
    with pytest.raises(friq.FriqValueError, match=r"has 3 values, rule-base `cart-pole` has 4 state dimensions \(shift, speed, pole, fall\)"):
        rb.q_values([0.0, 0.0, 0.0])
    with pytest.raises(TypeError):
        rb.q_values("abcd")


def test_no_rules_to_interpolate():
    rb = friq.parse(
        "rulebase empty\nstate a {\n  universe 0 .. 1 step 0.1\n  term lo = 0\n  term hi = 1\n}\n"
        "action u {\n  universe 0 .. 1 step 0.1\n  term off = 0\n  term on = 1\n}\n"
    )
    with pytest.raises(friq.FriqError, match="has no rules to interpolate"):
        rb.best_action([0.5])


def test_save_refuses_a_folder_and_keeps_nothing_half_written(tmp_path):
    rb = friq.load(friq_seed("mountaincar.frb"))
    with pytest.raises(friq.FriqError, match="is a folder"):
        rb.save(tmp_path)
    out = tmp_path / "sub" / "mc.frb"
    rb.save(out)
    assert friq.load(out).to_frb() == rb.to_frb()
    assert [p.name for p in out.parent.iterdir()] == ["mc.frb"]


def test_report_format_is_checked(tmp_path):
    rb = friq.load(friq_seed("mountaincar.frb"))
    with pytest.raises(friq.FriqError, match='unknown report format `pdf`; use "md" or "txt"'):
        friq.report(rb, tmp_path, format="pdf")


def friq_seed(name):
    from conftest import ROOT

    return ROOT / "rulebases" / name
