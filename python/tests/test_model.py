"""eom.Model: names, eval, simulate, linearize and derivatives, against the
eom command (bit for bit), finite differences and conservation."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest

import eom
from conftest import MODELS, STATES, columns_equal

CART_POLE = MODELS / "examples" / "cart_pole.eom"
SLOSH_CART = MODELS / "examples" / "slosh_cart.eom"
LAUNCHER = MODELS / "launcher.eom"

# a cart-pole state away from every symmetry (the angle, rates and force
# nonzero, distinct masses)
CART_STATE = {
    "t": 0.25,
    "parameters": {"mc": 1.3, "mp": 0.4, "l": 0.7, "g": 9.81, "c_cart": 0.05, "c_pivot": 0.02},
    "coordinates": {"x": 0.1, "th": 0.6},
    "velocities": {"x": -0.2, "th": 1.1},
    "inputs": {"F": 0.8},
}


@pytest.fixture(scope="module")
def cart() -> eom.Model:
    return eom.Model.from_file(CART_POLE)


@pytest.fixture(scope="module")
def launcher() -> eom.Model:
    return eom.Model.from_file(LAUNCHER)


def test_names_are_the_model_files(cart: eom.Model) -> None:
    # as declared in models/examples/cart_pole.eom
    assert cart.name == "CartPole"
    assert cart.coordinates == ["x", "th"]
    assert cart.velocities == ["x", "th"]
    assert cart.parameters == ["mc", "mp", "l", "g", "c_cart", "c_pivot"]
    assert cart.inputs == ["F"]
    assert cart.states == ["x", "th", "der(x)", "der(th)"]
    assert cart.engine == "jit"
    assert "CartPole" in repr(cart)


def test_family_elements_are_named_as_eval_writes_them() -> None:
    m = eom.Model.from_file(SLOSH_CART)
    assert m.coordinates == ["x", "psi[0]", "psi[1]", "psi[2]"]
    assert m.parameters[:2] == ["m0", "g"]
    assert "m[2]" in m.parameters


def test_model_from_text_equals_model_from_file(cart: eom.Model) -> None:
    m = eom.Model(CART_POLE.read_text())
    assert m.file == "<model text>"
    a, b = m.eval(CART_STATE), cart.eval(CART_STATE)
    assert np.array_equal(a["accelerations"], b["accelerations"])


def test_cart_pole_eval_is_the_hand_derivation(cart: eom.Model) -> None:
    # M = [[mc+mp, mp l cos th], [mp l cos th, mp l^2]],
    # f = [F - c_cart xd + mp l sin th thd^2, -mp g l sin th - c_pivot thd]
    p, q, w = CART_STATE["parameters"], CART_STATE["coordinates"], CART_STATE["velocities"]
    mc, mp, l, g = p["mc"], p["mp"], p["l"], p["g"]
    th, xd, thd, F = q["th"], w["x"], w["th"], CART_STATE["inputs"]["F"]
    M = np.array([[mc + mp, mp * l * math.cos(th)], [mp * l * math.cos(th), mp * l * l]])
    f = np.array(
        [F - p["c_cart"] * xd + mp * l * math.sin(th) * thd**2, -mp * g * l * math.sin(th) - p["c_pivot"] * thd]
    )
    out = cart.eval(CART_STATE)
    assert out["velocities"] == ["x", "th"]
    assert np.allclose(out["mass_matrix"], M, rtol=1e-14, atol=1e-14)
    assert np.allclose(out["forces"], f, rtol=1e-13, atol=1e-14)
    assert np.allclose(out["accelerations"], np.linalg.solve(M, f), rtol=1e-12)
    T = 0.5 * (mc + mp) * xd**2 + mp * l * math.cos(th) * xd * thd + 0.5 * mp * l * l * thd**2
    assert out["energy"]["kinetic"] == pytest.approx(T, rel=1e-14)
    assert out["energy"]["potential"] == pytest.approx(-mp * g * l * math.cos(th), rel=1e-14)
    assert out["coordinate_rates"] == {"x": xd, "th": thd}


def _same_eval(py: dict, cli: dict) -> None:
    assert py["velocities"] == cli["velocities"]
    assert np.array_equal(py["mass_matrix"], np.array(cli["mass_matrix"]))
    assert np.array_equal(py["forces"], np.array(cli["forces"]))
    assert np.array_equal(py["accelerations"], np.array(cli["accelerations"]))
    assert py["coordinate_rates"] == cli["coordinate_rates"]
    assert py["energy"] == cli["energy"]


@pytest.mark.parametrize("at", ["lift-off", "60 s"])
def test_launcher_eval_is_the_commands_bit_for_bit(launcher: eom.Model, eom_cmd, launcher_state, at: str) -> None:
    state = STATES / "launcher.json" if at == "lift-off" else launcher_state
    cli = eom_cmd.json("eval", str(LAUNCHER), "--state", str(state))
    _same_eval(launcher.eval(state), cli)
    # the same state given as a dict
    _same_eval(launcher.eval(json.loads(state.read_text())), cli)


def test_state_given_with_numpy_values(cart: eom.Model) -> None:
    s = json.loads(json.dumps(CART_STATE))
    s["coordinates"]["th"] = np.float64(0.6)
    s["parameters"]["mc"] = np.array(1.3)
    assert np.array_equal(cart.eval(s)["accelerations"], cart.eval(CART_STATE)["accelerations"])


@pytest.mark.parametrize("method", ["dopri5", "rk4", "implicit"])
def test_simulate_is_the_commands_table_bit_for_bit(eom_cmd, tmp_path, method: str) -> None:
    m = eom.Model.from_file(SLOSH_CART)
    state = STATES / "slosh_cart.json"
    df = m.simulate(state, until=2.0, tol=1e-8, method=method, dt=0.05)
    cli = eom_cmd.csv(
        "simulate", str(SLOSH_CART), "--state", str(state), "--until", "2", "--method", method,
        "--dt", "0.05", "--tol", "1e-8",
    )
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns) == ["t", *m.states, "T", "U", "D"]
    assert len(df) == 41
    assert columns_equal(df, cli) == []


def test_simulate_conserves_energy_without_dissipation(cart: eom.Model) -> None:
    s = json.loads(json.dumps(CART_STATE))
    s["parameters"].update(c_cart=0.0, c_pivot=0.0)
    s["inputs"]["F"] = 0.0
    df = cart.simulate(s, until=5.25, tol=1e-11)
    e = df["T"] + df["U"]
    assert df["D"].abs().max() == 0.0
    assert (e - e.iloc[0]).abs().max() < 1e-8 * (abs(e.iloc[0]) + df["T"].max())
    # the horizontal momentum (mc + mp) xd + mp l cos(th) thd is conserved too (no force on x)
    p = s["parameters"]
    px = (p["mc"] + p["mp"]) * df["der(x)"] + p["mp"] * p["l"] * np.cos(df["th"]) * df["der(th)"]
    assert (px - px.iloc[0]).abs().max() < 1e-8


def test_engines_agree_bit_for_bit() -> None:
    jit = eom.Model.from_file(SLOSH_CART)
    interp = eom.Model.from_file(SLOSH_CART, engine="interpreter")
    assert interp.engine == "interpreter"
    state = STATES / "slosh_cart.json"
    assert columns_equal(jit.simulate(state, 1.0), interp.simulate(state, 1.0)) == []


def test_derivatives_are_evals_and_vectorized_rows_are_single_calls(cart: eom.Model) -> None:
    one = cart.derivatives(CART_STATE)
    out = cart.eval(CART_STATE)
    assert one.shape == (1, 4)
    assert np.array_equal(one[0, :2], [out["coordinate_rates"]["x"], out["coordinate_rates"]["th"]])
    assert np.array_equal(one[0, 2:], out["accelerations"])
    rng = np.random.default_rng(7)
    xs = rng.normal(size=(50, 4))
    many = cart.derivatives(CART_STATE, xs)
    assert many.shape == (50, 4)
    for i in (0, 17, 49):
        s = json.loads(json.dumps(CART_STATE))
        s["coordinates"] = {"x": xs[i, 0], "th": xs[i, 1]}
        s["velocities"] = {"x": xs[i, 2], "th": xs[i, 3]}
        assert np.array_equal(many[i], cart.derivatives(s)[0])


def test_linearize_is_the_finite_difference_of_derivatives(cart: eom.Model) -> None:
    lin = cart.linearize(CART_STATE)
    assert lin.states == cart.states and lin.inputs == ["F"]
    assert lin.A.shape == (4, 4) and lin.B.shape == (4, 1)
    x0 = np.array([0.1, 0.6, -0.2, 1.1])
    h = 1e-6
    for k in range(4):
        e = np.zeros(4)
        e[k] = h
        fd = (cart.derivatives(CART_STATE, x0 + e)[0] - cart.derivatives(CART_STATE, x0 - e)[0]) / (2 * h)
        assert np.allclose(lin.A[:, k], fd, rtol=1e-7, atol=1e-7), k
    up, down = json.loads(json.dumps(CART_STATE)), json.loads(json.dumps(CART_STATE))
    up["inputs"]["F"] += h
    down["inputs"]["F"] -= h
    fd = (cart.derivatives(up)[0] - cart.derivatives(down)[0]) / (2 * h)
    assert np.allclose(lin.B[:, 0], fd, rtol=1e-7, atol=1e-7)


def test_launcher_linearize_against_finite_differences(launcher: eom.Model, launcher_state) -> None:
    state = launcher_state
    lin = launcher.linearize(state)
    n = len(launcher.states)
    assert lin.A.shape == (n, n)
    t0 = json.loads(state.read_text())["t"]
    x0 = launcher.simulate(state, until=t0 + 0.01).iloc[0][launcher.states].to_numpy(dtype=float)
    # every coordinate's and velocity's column, 60 s into a pitched flight,
    # but the attitude quaternion's: the right-hand side evaluates at the
    # quaternion normalized (its unit-norm group), the Jacobian at the
    # quaternion as given, so the two differ off the unit sphere by design
    quaternion = ["e0", "e1", "e2", "e3"]
    assert all(q in launcher.coordinates for q in quaternion)
    bad = []
    for name in (s for s in launcher.states if s not in quaternion):
        k = launcher.states.index(name)
        h = 1e-6 * max(1.0, abs(x0[k]))
        e = np.zeros(n)
        e[k] = h
        fd = (launcher.derivatives(state, x0 + e)[0] - launcher.derivatives(state, x0 - e)[0]) / (2 * h)
        scale = np.abs(fd).max() + 1e-12
        if np.abs(lin.A[:, k] - fd).max() > 1e-5 * scale:
            bad.append((name, np.abs(lin.A[:, k] - fd).max(), scale))
    assert bad == []
