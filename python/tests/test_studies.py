"""fly, stability, disperse and tank: the command's results bit for bit
(the same summary, histories, tables and rows), and a closed form for the
tank."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import eom
from conftest import MODELS, ROOT, columns_equal

ONE_TANK = ROOT / "scenarios" / "examples" / "one-tank.toml"


def _folder_frames(folder: Path, names):
    return {n: eom.read_csv(folder / f"{n}.csv") for n in names}


@pytest.fixture(scope="module")
def flown(tmp_path_factory):
    """The paper's launcher flown by Python into a folder, and by the command."""
    base = tmp_path_factory.mktemp("fly")
    return eom.fly(out=base / "py"), base


def test_fly_is_the_commands_flight(flown, eom_cmd) -> None:
    result, base = flown
    eom_cmd("fly", "--out", str(base / "cli"), "--quiet")
    cli_summary = json.loads((base / "cli" / "summary.json").read_text())
    assert result.summary == cli_summary
    assert result.out == base / "py"
    names = [c for c in result.cases]
    assert "nominal" in names and "elastic_wind" in names
    cli = _folder_frames(base / "cli", names)
    for n in names:
        assert columns_equal(result.cases[n], cli[n]) == [], n
    assert columns_equal(result.sweep, eom.read_csv(base / "cli" / "sweep.csv")) == []


def test_fly_histories_are_physical(flown) -> None:
    result, _ = flown
    calm, wind = result.cases["nominal"], result.cases["wind"]
    assert calm["t_s"].iloc[0] == 0.0 and calm["t_s"].iloc[-1] == pytest.approx(120.0)
    # a climb of tens of kilometres in the 120 s burn
    assert calm["altitude_m"].is_monotonic_increasing and calm["altitude_m"].iloc[-1] > 20e3
    # wind excites the angle of attack the calm flight hardly has
    assert wind["alpha_deg"].abs().max() > 3 * calm["alpha_deg"].abs().max()


def test_fly_without_out_leaves_nothing(tmp_path, monkeypatch) -> None:
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    r = eom.fly(ONE_TANK)
    assert r.out is None and r.cases
    assert list(tmp_path.iterdir()) == []


def test_fly_a_model_file_is_the_commands_model_flight(tmp_path, eom_cmd) -> None:
    # the launcher model file resized to the one-tank scenario's 1 × 1 × 1
    model = ROOT / "tests" / "models" / "launcher_1x1.eom"
    r = eom.fly(ONE_TANK, model=model, out=tmp_path / "py")
    eom_cmd("fly", str(ONE_TANK), "--model", str(model), "--out", str(tmp_path / "cli"), "--quiet")
    assert r.summary == json.loads((tmp_path / "cli" / "summary.json").read_text())
    cli = _folder_frames(tmp_path / "cli", r.cases)
    for n, frame in r.cases.items():
        assert columns_equal(frame, cli[n]) == [], n
    # the scenario as text flies the same
    again = eom.fly(ONE_TANK.read_text(), model=model.read_text())
    assert again.summary == r.summary


def test_stability_is_the_commands(tmp_path, eom_cmd) -> None:
    r = eom.stability(times=(20, 20, 100), out=tmp_path / "py")
    eom_cmd("stability", "--times", "20:20:100", "--out", str(tmp_path / "cli"), "--quiet")
    cli = tmp_path / "cli"
    assert r.summary == json.loads((cli / "stability_summary.json").read_text())
    assert columns_equal(r.modes, eom.read_csv(cli / "modes.csv")) == []
    assert columns_equal(r.margins, eom.read_csv(cli / "margins.csv")) == []
    assert columns_equal(r.peaks, eom.read_csv(cli / "peaks.csv")) == []
    assert len(r.margins) > 0
    # the same with the times as the command's string
    assert eom.stability(times="20:20:100").summary == r.summary


def test_disperse_rows_are_the_commands_runs(tmp_path, eom_cmd) -> None:
    c = eom.disperse(runs=6, seed=3, out=tmp_path / "py", threads=2)
    assert isinstance(c.runs, pd.DataFrame)
    assert list(c.runs["run"]) == list(range(6))
    assert c.statistics["runs"] == 6
    for i in (0, 5):
        row = eom_cmd.json("disperse", "--runs", "6", "--seed", "3", "--only", str(i))
        got = c.runs.iloc[i]
        for name, v in row["drawn"].items():
            assert got[name] == v, name
        for name, v in row["metrics"].items():
            assert (math.isnan(got[name]) and v is None) or got[name] == v, name
        assert got["status"] == row["status"]
    # the command's own campaign: the same table and statistics
    eom_cmd("disperse", "--runs", "6", "--seed", "3", "--out", str(tmp_path / "cli"), "--quiet")
    cli = tmp_path / "cli"
    assert c.statistics == json.loads((cli / "statistics.json").read_text())
    assert columns_equal(c.runs, eom.read_runs(cli / "runs.parquet")) == []


def test_disperse_resumes_its_folder(tmp_path) -> None:
    first = eom.disperse(runs=4, seed=9, out=tmp_path / "c")
    again = eom.disperse(runs=4, seed=9, out=tmp_path / "c")
    assert columns_equal(first.runs, again.runs) == []


def _g_xi(h: float, radius: float, g: float) -> float:
    """The first antisymmetric mode of a flat-bottomed cylinder (Abramson,
    NASA SP-106, Eq. 2.15): ω² = g ξ₁/R tanh(ξ₁ h/R), ξ₁ = 1.841184 (the
    first root of J₁')."""
    xi = 1.8411837813406593
    return math.sqrt(g * xi / radius * math.tanh(xi * h / radius)) / (2 * math.pi)


def test_tank_flat_cylinder_is_the_closed_form_and_the_command(eom_cmd) -> None:
    r = eom.tank(1.2, 1000.0, 3, diameter=1.3, acceleration=12.0, damping=0.01)
    assert r["method"] == "closed_form"
    assert r["liquid_mass"] == pytest.approx(1000.0 * math.pi * 0.65**2 * 1.2, rel=1e-14)
    assert r["modes"][0]["frequency_hz"] == pytest.approx(_g_xi(1.2, 0.65, 12.0), rel=1e-12)
    assert all(m["damping_ratio"] == 0.01 for m in r["modes"])
    cli = eom_cmd.json(
        "tank", "--diameter", "1.3", "--fill-height", "1.2", "--density", "1000", "--modes", "3",
        "--acceleration", "12", "--damping", "0.01", "--json",
    )
    assert r == cli


def test_tank_shapes_are_the_commands(eom_cmd, tmp_path) -> None:
    sphere = eom.tank(0.9, 1443.0, 2, shape="sphere", diameter=2.0, mesh=16)
    assert sphere["method"] == "numerical"
    assert sphere == eom_cmd.json(
        "tank", "--shape", "sphere", "--diameter", "2", "--fill-height", "0.9", "--density", "1443",
        "--modes", "2", "--mesh", "16", "--json",
    )
    dome = eom.tank(3.0, 791.0, 1, shape="dome", diameter=1.3, height=6.0, dome_ratio=0.7071, mesh=12)
    assert dome == eom_cmd.json(
        "tank", "--shape", "dome", "--diameter", "1.3", "--height", "6", "--dome-ratio", "0.7071",
        "--fill-height", "3", "--density", "791", "--modes", "1", "--mesh", "12", "--json",
    )
    # a contour as points, and as the command's CSV file: the same tank
    pts = [(0.0, 0.0), (0.5, 0.1), (0.8, 0.5), (0.8, 3.0)]
    csv = tmp_path / "wall.csv"
    csv.write_text("r,z\n" + "".join(f"{r},{z}\n" for r, z in pts))
    a = eom.tank(1.5, 1000.0, 2, contour=pts, mesh=12)
    b = eom.tank(1.5, 1000.0, 2, contour=csv, mesh=12)
    c = eom.tank(1.5, 1000.0, 2, contour=np.array(pts), mesh=12)
    cli = eom_cmd.json(
        "tank", "--contour", str(csv), "--fill-height", "1.5", "--density", "1000", "--modes", "2",
        "--mesh", "12", "--json",
    )
    assert a == b == c == cli
