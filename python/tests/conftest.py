"""Shared fixtures: the repository, the `friq` command to compare with, the shipped rule-bases."""

import os
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
# The paper's three seeds, in the order the tests' ids name them (the Gymnasium presets' and
# Pong's seeds are other tasks, with other starts).
SEEDS = [ROOT / "rulebases" / f"{name}.frb" for name in ("acrobot", "cartpole", "mountaincar")]
REFERENCE = {
    "cartpole": ROOT / "tests/fixtures/reference/frirl_example_cartpole.frirlrb.txt",
    "mountaincar": ROOT / "tests/fixtures/reference/frirl_example_mountaincar.frirlrb.txt",
}


def friq_command() -> Path:
    """The `friq` command: $FRIQ_BIN, else the repository's release or debug build."""
    given = os.environ.get("FRIQ_BIN")
    candidates = [Path(given)] if given else [ROOT / "target/release/friq", ROOT / "target/debug/friq"]
    for c in candidates:
        if c.is_file() and os.access(c, os.X_OK):
            return c
    pytest.fail(
        "the `friq` command to compare with is missing: run `cargo build` in the repository "
        f"(looked for {', '.join(map(str, candidates))}; or set FRIQ_BIN)",
        pytrace=False,
    )


@pytest.fixture(scope="session")
def friq_bin() -> Path:
    return friq_command()


@pytest.fixture(scope="session")
def cli(friq_bin):
    """Run `friq ARGS...`; returns stdout, fails the test with stderr on a non-zero exit."""

    def run(*args, ok=(0,)):
        done = subprocess.run([str(friq_bin), *map(str, args)], capture_output=True, text=True)
        if done.returncode not in ok:
            pytest.fail(f"friq {' '.join(map(str, args))} exited {done.returncode}:\n{done.stderr}")
        return done.stdout

    return run


@pytest.fixture(scope="session")
def reference_rulebases(tmp_path_factory, cli):
    """The reference's learned cart-pole (182 rules) and mountain-car (110 rules) rule-bases,
    imported into rule files with `friq import --like SEED`."""
    out = tmp_path_factory.mktemp("reference")
    paths = []
    for name, table in REFERENCE.items():
        path = out / f"{name}-reference.frb"
        cli("import", table, "--like", ROOT / "rulebases" / f"{name}.frb", "-o", path)
        paths.append(path)
    return paths


@pytest.fixture
def seed_copy(tmp_path):
    """A copy of a shipped seed in a temporary folder."""

    def copy(name: str) -> Path:
        dst = tmp_path / name
        shutil.copy(ROOT / "rulebases" / name, dst)
        return dst

    return copy
