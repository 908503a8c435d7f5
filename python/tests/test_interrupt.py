"""Long calls release the interpreter (other Python threads run meanwhile)
and answer Ctrl-C: a ``KeyboardInterrupt`` within a second, after which
the next call runs normally."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import pytest

import eom
from test_model import CART_POLE, CART_STATE

# A child process that starts a long call, reports the moment it caught
# Ctrl-C (time.monotonic is the system's monotonic clock, shared by both
# processes), then makes a short call to show it still works.
CHILD = textwrap.dedent(
    """
    import sys, time, json
    import eom
    sys.path.insert(0, sys.argv[1])
    from test_model import CART_POLE, CART_STATE
    m = eom.Model.from_file(CART_POLE)
    # undamped: the steps stay short for the whole 10^6 s (minutes of work)
    undamped = json.loads(json.dumps(CART_STATE))
    undamped["parameters"].update(c_cart=0.0, c_pivot=0.0)
    calls = {
        "simulate": lambda: m.simulate(undamped, until=1e6, tol=1e-12, dt=1.0),
        "fly": lambda: eom.fly(),
        "stability": lambda: eom.stability(),
        "disperse": lambda: eom.disperse(runs=100000, threads=1),
    }
    print("ready", flush=True)
    try:
        calls[sys.argv[2]]()
        print("finished", flush=True)
    except KeyboardInterrupt:
        print("interrupted", time.monotonic(), flush=True)
    print("after", len(m.simulate(CART_STATE, until=1.25)), flush=True)
    """
)


# when to press Ctrl-C, s after the call starts: inside it (the paper's
# flight and its stability analysis take about 1.2 s of this machine, the
# others minutes)
PRESS = {"simulate": 1.0, "fly": 0.3, "stability": 0.3, "disperse": 1.0}


@pytest.mark.parametrize("call", list(PRESS))
def test_ctrl_c_stops_a_long_call_within_a_second(call: str) -> None:
    here = os.path.dirname(__file__)
    p = subprocess.Popen(
        [sys.executable, "-c", CHILD, here, call], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    try:
        assert p.stdout is not None
        assert p.stdout.readline().strip() == "ready"
        time.sleep(PRESS[call])
        sent = time.monotonic()
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=60)
    finally:
        p.kill()
    lines = out.split("\n")
    assert lines[0].startswith("interrupted"), (out, err)
    caught = float(lines[0].split()[1])
    assert caught - sent < 1.0, f"{call}: KeyboardInterrupt {caught - sent:.3f} s after Ctrl-C"
    # the next call runs to its end: 101 rows from t = 0.25 s to 1.25 s
    assert lines[1] == "after 101", (out, err)
    assert p.returncode == 0, err


def test_a_simulation_releases_the_interpreter() -> None:
    m = eom.Model.from_file(CART_POLE)
    done = threading.Event()
    span = {}

    undamped = dict(CART_STATE, parameters=dict(CART_STATE["parameters"], c_cart=0.0, c_pivot=0.0))
    m.eval(undamped)  # derived for the other thread before the clock starts

    def work() -> None:
        m.eval(undamped)
        span["start"] = time.monotonic()
        m.simulate(undamped, until=2e4, tol=1e-12, dt=1.0)
        span["end"] = time.monotonic()
        done.set()

    t = threading.Thread(target=work)
    ticks = []
    t.start()
    while not done.is_set():
        ticks.append(time.monotonic())
        time.sleep(0.001)
    t.join()
    inside = [x for x in ticks if span["start"] < x < span["end"]]
    # this thread ran on while the other integrated (with the interpreter
    # held, it could not have ticked at all until the call returned)
    assert span["end"] - span["start"] > 0.1, "the call was too short to tell"
    assert len(inside) > 20, len(inside)
    assert m.name == "CartPole"


def test_a_model_is_used_from_any_thread() -> None:
    m = eom.Model.from_file(CART_POLE)
    here = m.eval(CART_STATE)["accelerations"]
    there = []
    t = threading.Thread(target=lambda: there.append(m.eval(CART_STATE)["accelerations"]))
    t.start()
    t.join()
    assert len(there) == 1 and (there[0] == here).all()
