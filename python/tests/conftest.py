"""Fixtures of the Python package's tests: the repository's model and state
files, and the ``eom`` command to compare with (``EOM_BIN``, else the
repository's ``target/release/eom`` or ``target/debug/eom``)."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path
from typing import List

import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[2]
MODELS = ROOT / "models"
STATES = MODELS / "states"


def _eom_bin() -> Path:
    given = os.environ.get("EOM_BIN")
    if given:
        return Path(given).resolve()
    for profile in ("release", "debug"):
        p = ROOT / "target" / profile / "eom"
        if p.exists():
            return p
    pytest.skip("no eom command to compare with (set EOM_BIN)")


@pytest.fixture(scope="session")
def eom_bin() -> Path:
    return _eom_bin()


class Command:
    """The ``eom`` command, run with arguments; its standard output."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def __call__(self, *args: str) -> str:
        r = subprocess.run([str(self.path), *args], capture_output=True, text=True, cwd=ROOT)
        assert r.returncode == 0, f"eom {' '.join(args)}: exit {r.returncode}\n{r.stderr}"
        return r.stdout

    def json(self, *args: str):
        return json.loads(self(*args))

    def csv(self, *args: str) -> pd.DataFrame:
        from io import StringIO

        import eom

        return eom.read_csv(StringIO(self(*args)))


@pytest.fixture(scope="session")
def eom_cmd(eom_bin: Path) -> Command:
    return Command(eom_bin)


def columns_equal(a: pd.DataFrame, b: pd.DataFrame) -> List[str]:
    """The columns where two frames differ in any bit (NaN equal to NaN)."""
    assert list(a.columns) == list(b.columns)
    assert len(a) == len(b)
    bad = []
    for c in a.columns:
        x, y = a[c], b[c]
        if x.dtype.kind == "f" or y.dtype.kind == "f":
            same = ((x.to_numpy() == y.to_numpy()) | (x.isna().to_numpy() & y.isna().to_numpy())).all()
        else:
            same = (x.fillna("").astype(str).to_numpy() == y.fillna("").astype(str).to_numpy()).all()
        if not same:
            bad.append(c)
    return bad


@pytest.fixture(scope="session")
def launcher_state(eom_cmd: Command, tmp_path_factory) -> Path:
    """The launcher model's state 60 s into the elastic, windy case (`eom
    state`): pitched over, slosh and bending excited, the tanks part empty
    (no symmetry of lift-off hides a term)."""
    path = tmp_path_factory.mktemp("state") / "launcher_60s.json"
    eom_cmd("state", "--case", "elastic_wind", "--at", "60", "--out", str(path))
    return path
