"""Every failure is an exception of eom's hierarchy naming where: a model
file's line and column, a state's or scenario's key, a numerical failure's
time and state; never a crash of the interpreter."""

from __future__ import annotations

import json
import math

import pytest

import eom
from conftest import MODELS, ROOT
from test_model import CART_POLE, CART_STATE


def test_the_hierarchy() -> None:
    for cls in (eom.ModelError, eom.InputError, eom.NumericalError):
        assert issubclass(cls, eom.Error)
    assert issubclass(eom.ModelError, ValueError)
    assert issubclass(eom.InputError, ValueError)
    assert issubclass(eom.NumericalError, ArithmeticError)


def test_a_model_error_points_at_the_token() -> None:
    # line 3, column 17: the undeclared `k` (columns counted from 1)
    text = "model Bad {\n    coordinates { x }\n    kinetic = 1/2*k*der(x)^2;\n}\n"
    with pytest.raises(eom.ModelError) as e:
        eom.Model(text, file="bad.eom")
    assert (e.value.line, e.value.column) == (3, 19), str(e.value)
    assert e.value.file == "bad.eom"
    assert str(e.value).startswith("bad.eom:3:19:")
    assert e.value.errors[0][:2] == (3, 19)


def test_every_model_error_is_listed() -> None:
    text = "model Bad {\n    coordinates { x }\n    kinetic = a*der(x)^2;\n    potential = b*x;\n}\n"
    with pytest.raises(eom.ModelError) as e:
        eom.Model(text)
    lines = [line for line, _, _ in e.value.errors]
    assert lines == [3, 4], e.value.errors


def test_a_missing_model_file_is_an_os_error(tmp_path) -> None:
    with pytest.raises(FileNotFoundError):
        eom.Model.from_file(tmp_path / "none.eom")


def test_a_bad_state_names_every_key(tmp_path) -> None:
    m = eom.Model.from_file(CART_POLE)
    s = json.loads(json.dumps(CART_STATE))
    del s["parameters"]["mp"]
    s["coordinates"]["z"] = 1.0
    with pytest.raises(eom.InputError) as e:
        m.eval(s)
    keys = {k for k, _ in e.value.errors}
    assert {"parameters.mp", "coordinates.z"} <= keys, e.value.errors
    assert e.value.key in keys


def test_a_non_finite_state_value_names_its_key() -> None:
    m = eom.Model.from_file(CART_POLE)
    s = json.loads(json.dumps(CART_STATE))
    s["velocities"]["th"] = math.nan
    with pytest.raises(eom.InputError) as e:
        m.simulate(s, until=1.0)
    assert e.value.key == "velocities.th"


def test_a_state_of_the_wrong_type() -> None:
    m = eom.Model.from_file(CART_POLE)
    with pytest.raises(eom.InputError) as e:
        m.eval([1, 2, 3])  # type: ignore[arg-type]
    assert e.value.key == "state"


@pytest.mark.parametrize(
    "kwargs, key",
    [
        ({"until": 0.1}, "until"),  # before the state's t = 0.25
        ({"until": 1.0, "dt": -1.0}, "dt"),
        ({"until": 1.0, "tol": 1.0}, "tol"),
        ({"until": 1.0, "method": "euler"}, "method"),
        ({"until": 1e300}, "until"),  # too many rows
        ({"until": 1.0, "max_steps": 0}, "max_steps"),
    ],
)
def test_bad_settings_name_their_key(kwargs, key: str) -> None:
    m = eom.Model.from_file(CART_POLE)
    with pytest.raises(eom.InputError) as e:
        m.simulate(CART_STATE, **kwargs)
    assert e.value.key == key, str(e.value)


def test_a_singular_mass_matrix_is_a_numerical_error_with_time_and_state() -> None:
    m = eom.Model.from_file(CART_POLE)
    s = json.loads(json.dumps(CART_STATE))
    s["parameters"].update(mc=0.0, mp=0.0)  # M = 0
    with pytest.raises(eom.NumericalError) as e:
        m.eval(s)
    assert e.value.time == 0.25
    assert e.value.state["th"] == 0.6 and e.value.state["der(th)"] == 1.1
    with pytest.raises(eom.NumericalError) as e:
        m.simulate(s, until=1.0)
    assert e.value.time == 0.25


def test_a_step_limit_stops_with_the_time_and_state() -> None:
    m = eom.Model.from_file(CART_POLE)
    with pytest.raises(eom.NumericalError) as e:
        m.simulate(CART_STATE, until=100.0, max_steps=5)
    assert e.value.time is not None and 0.25 < e.value.time < 100.0
    assert set(e.value.state) == set(m.states)


def test_a_bad_engine_name() -> None:
    with pytest.raises(eom.InputError) as e:
        eom.Model(CART_POLE.read_text(), engine="llvm")
    assert e.value.key == "engine"


def test_a_bad_scenario_names_its_key() -> None:
    text = eom.PAPER_SCENARIO.replace("height = 7.5 ", "height = -7.5 ", 1)
    assert text != eom.PAPER_SCENARIO
    with pytest.raises(eom.InputError) as e:
        eom.fly(text)
    assert e.value.key == "vehicle.tanks[0].height", str(e.value)
    assert str(e.value).startswith("<scenario text>: bad scenario:")


def test_an_unknown_scenario_key() -> None:
    text = eom.PAPER_SCENARIO.replace("[flight]\n", "[flight]\nduratoin = 3.0\n", 1)
    with pytest.raises(eom.InputError) as e:
        eom.stability(text, times=(10, 10, 20))
    assert "duratoin" in str(e.value)


def test_a_launcher_model_with_an_error_is_a_model_error() -> None:
    text = (MODELS / "launcher.eom").read_text()
    # line 88 of models/launcher.eom: `kinetic = 1/2*m*norm2(...)`, the
    # mass `m` misspelt `mm` at column 19
    lines = text.split("\n")
    assert lines[87].startswith("    kinetic = 1/2*m*norm2(")
    lines[87] = lines[87].replace("1/2*m*", "1/2*mm*", 1)
    with pytest.raises(eom.ModelError) as e:
        eom.fly(model="\n".join(lines))
    assert (e.value.line, e.value.column) == (88, 19), str(e.value)
    assert e.value.file == "<model text>"


def test_a_model_that_is_not_a_launcher_is_an_input_error() -> None:
    with pytest.raises(eom.InputError) as e:
        eom.fly(model=CART_POLE)
    assert e.value.key == "model"


def test_bad_times_and_runs() -> None:
    with pytest.raises(eom.InputError) as e:
        eom.stability(times="1:0:10")
    assert e.value.key == "times"
    with pytest.raises(eom.InputError) as e:
        eom.stability(times="every second")
    assert e.value.key == "times"
    with pytest.raises(eom.InputError) as e:
        eom.disperse(runs=0)
    assert e.value.key == "runs"
    with pytest.raises(eom.InputError) as e:
        eom.disperse()
    assert e.value.key == "runs"
    with pytest.raises(eom.InputError) as e:
        eom.disperse(runs=3, threads=0)
    assert e.value.key == "threads"


def test_an_out_folder_of_other_files_is_refused(tmp_path) -> None:
    (tmp_path / "mine.txt").write_text("keep")
    with pytest.raises(eom.InputError) as e:
        eom.fly(out=tmp_path)
    assert e.value.key == "out"
    assert (tmp_path / "mine.txt").read_text() == "keep"


def test_a_bad_tank() -> None:
    with pytest.raises(eom.InputError) as e:
        eom.tank(1.0, 1000.0, 2, shape="cone", diameter=1.0)
    assert e.value.key == "shape"
    with pytest.raises(eom.InputError) as e:
        eom.tank(1.0, 1000.0, 2, shape="dome", diameter=1.0)
    assert e.value.key == "height"
    with pytest.raises(eom.InputError):
        eom.tank(-1.0, 1000.0, 2, diameter=1.0)
    with pytest.raises(eom.InputError) as e:
        eom.tank(0.5, 1000.0, 1, contour=[(0.0, 0.0), (0.5, -1.0)])
    assert e.value.key == "contour"
    assert ROOT.exists()
