"""One name per velocity: every output that lists coordinates and velocities
together writes an ordinary velocity `der(x)` (eom derive, simulate's
columns, an FMU's variables, Model.states), every list of velocities alone
writes its coordinate's or quasi-velocity's name (the state file, eval,
Model.velocities); a state file may key it either way."""

from __future__ import annotations

import json
import re
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest

import eom
from conftest import MODELS, STATES

CASES = [("slosh_cart", "slosh_cart"), ("rigid_body_quat", "rigid_body_quat")]


@pytest.mark.parametrize("model_name, state_name", CASES)
def test_every_output_names_the_state_alike(eom_cmd, tmp_path, model_name: str, state_name: str) -> None:
    path = MODELS / "examples" / f"{model_name}.eom"
    state = STATES / f"{state_name}.json"
    m = eom.Model.from_file(path)
    # together with the coordinates
    header = eom_cmd("simulate", str(path), "--state", str(state), "--until", "0.02").split("\n")[0].split(",")
    assert header[1:-3] == m.states
    derive = eom_cmd("derive", str(path), "--full")
    listed = re.search(r"^velocities w: (.*)$", derive, re.M)
    assert listed is not None
    assert [n.strip() for n in listed.group(1).split(",")] == m.states[len(m.coordinates):]
    fmu = tmp_path / "m.fmu"
    eom_cmd("fmu", str(path), "--state", str(state), "--out", str(fmu))
    with zipfile.ZipFile(fmu) as z:
        names = [v.get("name") for v in ET.fromstring(z.read("modelDescription.xml")).iter() if v.get("name")]
    assert names[names.index("time") + 1 : names.index("time") + 1 + len(m.states)] == m.states
    # velocities alone
    out = eom_cmd.json("eval", str(path), "--state", str(state))
    assert out["velocities"] == m.velocities == m.eval(state)["velocities"]
    keys = json.loads(state.read_text())["velocities"]
    flat = [f"{k}[{i}]" if isinstance(v, list) else k for k, v in keys.items() for i in range(len(v) if isinstance(v, list) else 1)]
    assert flat == m.velocities


def test_a_state_file_may_key_an_ordinary_velocity_as_der_x() -> None:
    m = eom.Model.from_file(MODELS / "examples" / "slosh_cart.eom")
    s = json.loads((STATES / "slosh_cart.json").read_text())
    spelled = dict(s, velocities={f"der({k})": v for k, v in s["velocities"].items()})
    assert np.array_equal(m.eval(spelled)["accelerations"], m.eval(s)["accelerations"])
    both = dict(s, velocities=dict(s["velocities"], **{"der(x)": 0.3}))
    with pytest.raises(eom.InputError) as e:
        m.eval(both)
    assert e.value.key == "velocities.der(x)"


def test_a_quaternion_off_unit_norm_is_refused() -> None:
    m = eom.Model.from_file(MODELS / "examples" / "rigid_body_quat.eom")
    s = json.loads((STATES / "rigid_body_quat.json").read_text())
    s["coordinates"].update(e0=0.7071 * 1.1, e2=0.7071 * 1.1)
    with pytest.raises(eom.InputError) as e:
        m.simulate(s, until=0.1)
    assert e.value.key == "coordinates.e0"
    s["coordinates"].update(e0=0.7071, e2=0.7071)  # four digits: within 1e-3
    assert len(m.simulate(s, until=0.1)) == 11
