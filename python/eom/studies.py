"""The launcher's studies: :func:`fly`, :func:`stability` and
:func:`disperse` fly the scenario as ``eom fly``, ``eom stability`` and
``eom disperse`` do, into the same folder of results, and read it back as
dicts and pandas frames.

A scenario is ``None`` (the paper's launcher, built in), the path of a TOML
file, or TOML text (a string of more than one line); a launcher model
(``model``) is ``None`` (the compiled model whose sizes the scenario's fit),
the path of a model file, or its text, derived when the call starts. With ``out`` the results stay in that
folder (as the command leaves them, figures included); without, they are
read from a temporary folder that is removed.
"""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, Iterator, Optional, Tuple, Union

import pandas as pd

from . import _eom
from .tables import read_csv

PathOrText = Union[str, "os.PathLike[str]"]


def _source(value: Optional[PathOrText], default_name: str, text_name: str) -> Tuple[Optional[str], str]:
    """``(text, name)`` of a scenario or model given as a path or as text."""
    if value is None:
        return None, default_name
    if isinstance(value, os.PathLike):
        return Path(value).read_text(), os.fspath(value)
    if "\n" in value:
        return value, text_name
    return Path(value).read_text(), value


@contextlib.contextmanager
def _folder(out: Optional[PathOrText]) -> Iterator[Path]:
    """The results folder: ``out``, or one in a temporary directory removed
    on leaving."""
    if out is not None:
        yield Path(out)
        return
    with tempfile.TemporaryDirectory(prefix="eom-") as tmp:
        yield Path(tmp) / "results"


def _args(scenario: Optional[PathOrText], model: Optional[PathOrText], engine: str) -> Dict[str, Any]:
    text, name = _source(scenario, "paper-launcher.toml (built in)", "<scenario text>")
    mtext, mname = _source(model, "<model text>", "<model text>")
    return dict(scenario=text, scenario_name=name, model=mtext, model_file=mname, engine=engine)


@dataclass
class Flight:
    """The results of :func:`fly`.

    Attributes:
        summary: ``summary.json``: per case the peaks and their times, the
            damping sweep, the paper's claims checked.
        cases: case name → its history (``NAME.csv``'s columns, SI units).
        sweep: the damping sweep (``sweep.csv``), ``None`` without one.
        out: the results folder, ``None`` if it was temporary.
    """

    summary: Dict[str, Any]
    cases: Dict[str, pd.DataFrame]
    sweep: Optional[pd.DataFrame] = None
    out: Optional[Path] = None


def fly(
    scenario: Optional[PathOrText] = None,
    model: Optional[PathOrText] = None,
    *,
    out: Optional[PathOrText] = None,
    engine: str = "jit",
) -> Flight:
    """Flies every case of the scenario (``eom fly``): 6-DoF first-stage
    flight with slosh, bending, wind, guidance and control.

    Raises :class:`eom.InputError` naming every bad key of the scenario,
    :class:`eom.ModelError` for a model file's errors, and
    :class:`eom.NumericalError` for a flight that fails (with its time and
    state). Ctrl-C stops it."""
    with _folder(out) as folder:
        names = _eom.fly(os.fspath(folder), **_args(scenario, model, engine))
        summary = json.loads((folder / "summary.json").read_text())
        cases = {n: read_csv(folder / f"{n}.csv") for n in names}
        sweep_path = folder / "sweep.csv"
        sweep = read_csv(sweep_path) if sweep_path.exists() else None
    return Flight(summary=summary, cases=cases, sweep=sweep, out=None if out is None else Path(out))


@dataclass
class Stability:
    """The results of :func:`stability`.

    Attributes:
        summary: ``stability_summary.json``.
        modes: every mode at every time and configuration (``modes.csv``).
        margins: the pitch loop's gain and phase margins (``margins.csv``).
        peaks: ``peaks.csv``.
        out: the results folder, ``None`` if it was temporary.
    """

    summary: Dict[str, Any]
    modes: pd.DataFrame
    margins: pd.DataFrame
    peaks: pd.DataFrame
    out: Optional[Path] = None


def stability(
    scenario: Optional[PathOrText] = None,
    model: Optional[PathOrText] = None,
    *,
    times: Union[None, str, Tuple[float, float, float]] = None,
    out: Optional[PathOrText] = None,
    engine: str = "jit",
) -> Stability:
    """Frozen-time stability along the nominal trajectory (``eom
    stability``) at ``times``: ``(A, STEP, B)`` in s or ``"A:STEP:B"``
    (default every second of the burn from 1 s)."""
    if isinstance(times, str):
        parts = times.split(":")
        try:
            a, step, b = (float(p) for p in parts)
        except ValueError:
            from .errors import InputError

            msg = f"expected A:STEP:B in seconds (e.g. 1:1:120), got `{times}`"
            raise InputError(f"times: {msg}", key="times", errors=[("times", msg)]) from None
        times = (a, step, b)
    with _folder(out) as folder:
        _eom.stability(os.fspath(folder), times=times, **_args(scenario, model, engine))
        result = Stability(
            summary=json.loads((folder / "stability_summary.json").read_text()),
            modes=read_csv(folder / "modes.csv"),
            margins=read_csv(folder / "margins.csv"),
            peaks=read_csv(folder / "peaks.csv"),
            out=None if out is None else Path(out),
        )
    return result


@dataclass
class Campaign:
    """The results of :func:`disperse`.

    Attributes:
        runs: one row per run (``runs.parquet``'s columns: ``run``, the
            draws, the metrics, ``status``, ``failure_time_s``, ``failure``).
        statistics: ``statistics.json`` (means, percentiles with their
            confidence intervals, failures).
        out: the results folder, ``None`` if it was temporary.
    """

    runs: pd.DataFrame
    statistics: Dict[str, Any] = field(default_factory=dict)
    out: Optional[Path] = None


def read_runs(path: PathOrText) -> pd.DataFrame:
    """A campaign's Parquet table (``runs.parquet``) as a frame, without
    pyarrow: a null metric is NaN, a flown run's ``failure`` is ``None``."""
    columns, data = _eom.read_runs(os.fspath(path))
    frame = pd.DataFrame({c: data[c] for c in columns}, columns=columns)
    frame["run"] = frame["run"].astype("int64")
    return frame


def disperse(
    scenario: Optional[PathOrText] = None,
    runs: Optional[int] = None,
    seed: int = 1,
    threads: Optional[int] = None,
    *,
    model: Optional[PathOrText] = None,
    out: Optional[PathOrText] = None,
    engine: str = "jit",
) -> Campaign:
    """A dispersion (Monte Carlo) campaign of ``runs`` flights of the
    scenario's ``[dispersions]`` case (``eom disperse``): run ``i`` draws
    from ChaCha8(``seed``) on stream ``i``, on ``threads`` threads (default
    one per core). With ``out`` an existing campaign of the same settings
    is resumed."""
    if runs is None:
        from .errors import InputError

        msg = "the number of runs is required (runs=N)"
        raise InputError(f"runs: {msg}", key="runs", errors=[("runs", msg)])
    with _folder(out) as folder:
        _eom.disperse(os.fspath(folder), runs, seed, threads, **_args(scenario, model, engine))
        result = Campaign(
            runs=read_runs(folder / "runs.parquet"),
            statistics=json.loads((folder / "statistics.json").read_text()),
            out=None if out is None else Path(out),
        )
    return result
