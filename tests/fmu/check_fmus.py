"""eom's FMUs in a real importer: fmpy (https://github.com/CATIA-Systems/FMPy).

For each model, FMI 3.0 and FMI 2.0:
  * `eom fmu` exports it; fmpy's validation (schema, names, model
    structure, start values) reports no problem;
  * fmpy simulates it as Model Exchange (its CVode) and as Co-Simulation
    (eom's Dormand-Prince inside the FMU); every state matches
    `eom simulate` of the same model and state to 1e-6 (relative to
    1 + |x|: the launcher's position is kilometres);
then misuse through fmpy's low-level API: calls in the wrong state, unknown
value references, non-finite inputs, a mass matrix that turns singular and a
gimbal lock during a step. Each must return the error status and log a
message through the logger callback; the process must survive them all.

Usage: python check_fmus.py EOM_BINARY WORKDIR
"""

import ctypes
import json
import math
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import fmpy
from fmpy import fmi2, fmi3, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

EOM = sys.argv[1]
WORK = Path(sys.argv[2])
WORK.mkdir(parents=True, exist_ok=True)

TOL = 1e-6
# model file, state file, simulated span (s), whether fmpy drives the
# time-varying parameters as inputs (else the FMU lets them follow the rates
# of the state file, as eom simulate does)
MODELS = {
    "double_pendulum": ("models/examples/double_pendulum.eom", "tests/fmu/double_pendulum.json", 3.0, False),
    "rigid_body_quat": ("models/examples/rigid_body_quat.eom", "models/states/rigid_body_quat.json", 3.0, False),
    "slosh_cart": ("models/examples/slosh_cart.eom", "models/states/slosh_cart.json", 3.0, False),
    # the 1x1 launcher at 60 s of the elastic_wind case (eom state), driven
    "launcher_1x1": ("tests/models/launcher_1x1.eom", "tests/models/states/launcher_1x1.json", 1.0, True),
    # the 2x3x2 launcher at lift-off (its bundled state), left to drain
    "launcher": ("models/launcher.eom", "models/states/launcher.json", 1.0, False),
}
failures = []


def check(ok, what):
    print(("  ok   " if ok else "  FAIL ") + what)
    if not ok:
        failures.append(what)


def export(model, state, version, name):
    out = WORK / f"{name}-fmi{version}.fmu"
    cmd = [EOM, "fmu", model, "--fmi", str(version), "--out", str(out)]
    if state:
        cmd += ["--state", state]
    subprocess.run(cmd, check=True)
    return out


def reference(model, state, t0, span):
    out = WORK / (Path(model).stem + "-ref.csv")
    subprocess.run([EOM, "simulate", model, "--state", state, "--until", str(t0 + span),
                    "--dt", "0.01", "--tol", "1e-12", "--out", str(out)], check=True)
    return read_csv(out)


class Table(dict):
    """Columns of a CSV by name, in order (names may hold commas: `psi[0,1]`)."""

    def __init__(self, names, rows):
        super().__init__((n, np.array([r[i] for r in rows])) for i, n in enumerate(names))
        self.names = names


def read_csv(path):
    import csv
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return Table(rows[0], [[float(x) for x in r] for r in rows[1:]])


def taylor_inputs(md, state, t0, span):
    """The time-varying parameters' values and rates along the Taylor
    polynomial of the state file's rates (what eom simulate follows), on a
    dense grid for fmpy's linear interpolation between samples."""
    s = json.load(open(state))
    rates = s.get("parameter_rates", {})
    if not rates:
        return None
    params = s["parameters"]
    names = [v.name for v in md.modelVariables if v.causality == "input"]
    t = np.linspace(t0, t0 + span, int(round(span / 1e-3)) + 1)

    def flat(v):
        return list(np.asarray(v, dtype=float).ravel()) if isinstance(v, list) else [float(v)]

    columns = {}
    for fam, r in rates.items():
        values = flat(params[fam])
        rr = np.asarray(r, dtype=float)
        order = rr.shape[-1] if rr.ndim > np.asarray(params[fam]).ndim else 1
        rr = rr.reshape(len(values), order)
        shape = np.asarray(params[fam]).shape
        for k, y0 in enumerate(values):
            idx = np.unravel_index(k, shape) if shape else ()
            el = fam + ("[" + ",".join(str(i) for i in idx) + "]" if shape else "")
            c = [y0] + list(rr[k])
            dt = t - t0
            for d in range(len(c)):
                val = sum(c[j] * dt ** (j - d) / math.factorial(j - d) for j in range(d, len(c)))
                key = el if d == 0 else (f"der({el})" if d == 1 else f"der({el},{d})")
                columns[key] = val
    # the model's own inputs stay at their start values
    for v in md.modelVariables:
        if v.causality == "input" and v.name not in columns:
            columns[v.name] = np.full_like(t, float(v.start))
    dtype = [("time", np.float64)] + [(n, np.float64) for n in names]
    sig = np.zeros(len(t), dtype=dtype)
    sig["time"] = t
    for n in names:
        sig[n] = columns[n]
    return sig


def compare(ref, res, states, label):
    worst, worst_abs, where = 0.0, 0.0, ""
    for n in states:
        a = np.interp(ref["t"], res["time"], res[n])
        err = np.abs(a - ref[n]) / (1.0 + np.abs(ref[n]))
        k = int(np.argmax(err))
        if err[k] > worst:
            worst, worst_abs, where = err[k], abs(a[k] - ref[n][k]), f"{n} at t = {ref['t'][k]:.2f} s"
    check(worst <= TOL, f"{label}: states match eom simulate, worst {worst:.2e} relative ({worst_abs:.2e} absolute, {where})")


for name, (model, state, span, drive) in MODELS.items():
    print(name)
    t0 = json.load(open(state)).get("t", 0.0)
    ref = reference(model, state, t0, span)
    for version in (3, 2):
        fmu = export(model, state, version, name)
        problems = validate_fmu(str(fmu))
        check(problems == [], f"FMI {version}: fmpy validation: {problems or 'no problems'}")
        md = read_model_description(str(fmu))
        states = [d.variable.derivative.name for d in md.derivatives]
        check(states == ref.names[1:1 + len(states)], f"FMI {version}: states in the order of eom simulate")
        sig = taylor_inputs(md, state, t0, span) if drive else None
        for kind in ("ModelExchange", "CoSimulation"):
            # fmpy's Model Exchange driver sets continuous inputs at its output
            # points only (its CVode right-hand side does not interpolate them:
            # fmpy/sundials/__init__.py), so a model with time-varying
            # parameters needs fine output points there; the FMU's
            # co-simulation follows their rates between communication points
            interval = 1e-4 if (sig is not None and kind == "ModelExchange") else 0.01
            started = time.perf_counter()
            res = fmpy.simulate_fmu(str(fmu), fmi_type=kind, start_time=t0, stop_time=t0 + span,
                                    output_interval=interval, relative_tolerance=1e-12, input=sig,
                                    output=states + ["kinetic_energy"])
            print(f"  ({kind}: {len(res)} output points in {time.perf_counter() - started:.1f} s)")
            compare(ref, res, states, f"FMI {version} {kind}")
            e = np.interp(ref["t"], res["time"], res["kinetic_energy"])
            check(np.max(np.abs(e - ref["T"]) / (1 + np.abs(ref["T"]))) <= TOL, f"FMI {version} {kind}: kinetic energy matches")


# --- misuse -----------------------------------------------------------------

print("misuse")
messages = []


def status_of(call):
    try:
        call()
        return 0
    except FMICallException as e:
        return e.status


def log3(env, status, category, message):
    messages.append((status, message.decode()))


LOG3 = fmi3.fmi3LogMessageCallback(log3)


def log2(env, name, status, category, message):
    messages.append((status, message.decode()))


def callbacks2():
    cb = fmi2.fmi2CallbackFunctions()
    cb.logger = fmi2.fmi2CallbackLoggerTYPE(log2)
    cb.allocateMemory = fmi2.fmi2CallbackAllocateMemoryTYPE(fmpy.calloc)
    cb.freeMemory = fmi2.fmi2CallbackFreeMemoryTYPE(fmpy.free)
    return cb


def expect_error(call, words, what):
    messages.clear()
    st = status_of(call)
    said = " | ".join(m for _, m in messages)
    check(st == 3 and all(w in said for w in words), f"{what}: status {st}, logged: {said or '(nothing)'}")


def open_fmu(fmu, cls):
    md = read_model_description(str(fmu))
    unzipdir = fmpy.extract(str(fmu))
    ident = (md.coSimulation or md.modelExchange).modelIdentifier
    inst = cls(guid=md.guid if md.fmiVersion == "2.0" else md.instantiationToken, unzipDirectory=unzipdir,
               modelIdentifier=ident, instanceName="misuse")
    vr = {v.name: v.valueReference for v in md.modelVariables}
    return md, inst, vr


def initialized(fmu, cls, version):
    """An instance of `fmu` through fmpy's class `cls`, instantiated with the
    logger above and out of initialization mode."""
    md, f, vr = open_fmu(fmu, cls)
    if version == 3:
        f.instantiate(logMessage=LOG3)
        f.enterInitializationMode()
    else:
        f.instantiate(callbacks=callbacks2())
        f.setupExperiment(startTime=0.0)
        f.enterInitializationMode()
    f.exitInitializationMode()
    return md, f, vr


dp = WORK / "double_pendulum-fmi3.fmu"
for version in (3, 2):
    fmu = WORK / f"double_pendulum-fmi{version}.fmu"
    if version == 3:
        md, f, vr = open_fmu(fmu, fmi3.FMU3Slave)
        f.instantiate(logMessage=LOG3)
        expect_error(lambda: f.doStep(0.0, 0.01), ["fmi3DoStep", "must not be called"], "FMI 3: doStep before initialization")
        f.enterInitializationMode()
        f.exitInitializationMode()
        expect_error(lambda: f.getFloat64([9999]), ["unknown value reference 9999"], "FMI 3: unknown value reference")
        expect_error(lambda: f.setFloat64([vr["m1"]], [1.0]), ["m1", "cannot be set"], "FMI 3: a fixed parameter after initialization")
        expect_error(lambda: f.setFloat64([vr["kinetic_energy"]], [1.0]), ["calculated"], "FMI 3: setting an output")
        expect_error(lambda: f.doStep(5.0, 0.01), ["starts at 5"], "FMI 3: a step from the wrong time")
        expect_error(lambda: f.doStep(0.0, float("nan")), ["positive"], "FMI 3: a NaN step size")
        check(status_of(lambda: f.doStep(0.0, 0.01)) == 0, "FMI 3: a good step after refused calls")
        f.terminate()
        f.freeInstance()
        md, f, vr = open_fmu(fmu, fmi3.FMU3Model)
        f.instantiate(logMessage=LOG3)
        expect_error(lambda: f.setContinuousStates(np.zeros(4).ctypes.data_as(ctypes.POINTER(ctypes.c_double)), 4),
                     ["must not be called"], "FMI 3 ME: states before initialization")
        f.freeInstance()
    else:
        md, f, vr = open_fmu(fmu, fmi2.FMU2Slave)
        f.instantiate(callbacks=callbacks2())
        expect_error(lambda: f.doStep(0.0, 0.01), ["fmi2DoStep", "must not be called"], "FMI 2: doStep before initialization")
        f.setupExperiment(startTime=0.0)
        f.enterInitializationMode()
        f.exitInitializationMode()
        expect_error(lambda: f.getReal([4242]), ["unknown value reference 4242"], "FMI 2: unknown value reference")
        expect_error(lambda: f.getInteger([0]), ["Real variables only"], "FMI 2: an Integer that does not exist")
        check(status_of(lambda: f.doStep(0.0, 0.01)) == 0, "FMI 2: a good step after refused calls")
        f.terminate()
        f.freeInstance()

# a non-finite input (the quaternion rigid body's force Fx)
for version, cls in ((3, fmi3.FMU3Slave), (2, fmi2.FMU2Slave)):
    fmu = export("models/examples/rigid_body_quat.eom", "models/states/rigid_body_quat.json", version, "rigid_body_quat")
    md, f, vr = initialized(fmu, cls, version)
    if version == 3:
        expect_error(lambda: f.setFloat64([vr["Fx"]], [float("nan")]), ["Fx", "not a finite number"], "FMI 3: NaN input")
        expect_error(lambda: f.setFloat64([vr["Fx"]], [float("inf")]), ["Fx", "not a finite number"], "FMI 3: infinite input")
    else:
        expect_error(lambda: f.setReal([vr["Fx"]], [float("nan")]), ["Fx", "not a finite number"], "FMI 2: NaN input")
    f.freeInstance()

# a mass matrix that degenerates during a step: the reel pendulum's length
# reeled in to zero (L = 0.05 m, der(L) = -1 m/s: zero at 0.05 s, inside a
# 0.1 s step; the angular rate grows without bound before M = m L² is
# exactly singular, so the step fails by its step limit, at that time)
reel_state = WORK / "reel.json"
reel_state.write_text(json.dumps({"parameters": {"m": 1.0, "g": 9.81, "L": 0.05}, "parameter_rates": {"L": -1.0},
                                  "coordinates": {"th": 0.3}, "velocities": {"th": 0.0}}))
for version, cls in ((3, fmi3.FMU3Slave), (2, fmi2.FMU2Slave)):
    fmu = export("models/examples/reel_pendulum.eom", str(reel_state), version, "reel_pendulum")
    md, f, vr = initialized(fmu, cls, version)
    expect_error(lambda: f.doStep(0.0, 0.1), ["step from 0 s", "t = "], f"FMI {version}: the length reeled in to zero during a step (the step collapses)")
    f.freeInstance()

# a singular mass matrix in Model Exchange: the reel pendulum's length set to
# zero (M = m L²), then the derivatives asked for
dx_buf = np.zeros(2)
for version, cls in ((3, fmi3.FMU3Model), (2, fmi2.FMU2Model)):
    fmu = WORK / f"reel_pendulum-fmi{version}.fmu"
    md, f, vr = initialized(fmu, cls, version)
    if version == 3:
        f.updateDiscreteStates()
        f.enterContinuousTimeMode()
        f.setFloat64([vr["L"]], [0.0])
        expect_error(lambda: f.getContinuousStateDerivatives(dx_buf.ctypes.data_as(ctypes.POINTER(ctypes.c_double)), 2), ["mass matrix is singular", "t = 0 s", "th = 0.3"],
                     "FMI 3 ME: singular mass matrix")
    else:
        f.newDiscreteStates()
        f.enterContinuousTimeMode()
        f.setReal([vr["L"]], [0.0])
        expect_error(lambda: f.getDerivatives(dx_buf.ctypes.data_as(ctypes.POINTER(ctypes.c_double)), 2), ["mass matrix is singular", "t = 0 s", "th = 0.3"],
                     "FMI 2 ME: singular mass matrix")
    f.freeInstance()

# gimbal lock: the Euler-angle rigid body pitched up through 90 degrees
gl_state = WORK / "gimbal.json"
gl_state.write_text(json.dumps({
    "parameters": {"m": 100.0, "Ixx": 10.0, "Iyy": 20.0, "Izz": 25.0, "Ixz": 0.0, "g": 9.81},
    "coordinates": {"xn": 0.0, "yn": 0.0, "zn": 0.0, "phi": 0.0, "theta": 1.5, "psi": 0.0},
    "velocities": {"u": 0.0, "v": 0.0, "w": 0.0, "p": 0.0, "q": 1.0, "r": 0.0},
    "inputs": {"Fx": 0.0, "Fy": 0.0, "Fz": 0.0, "Mx": 0.0, "My": 0.0, "Mz": 0.0}}))
for version, cls in ((3, fmi3.FMU3Slave), (2, fmi2.FMU2Slave)):
    fmu = export("models/examples/rigid_body.eom", str(gl_state), version, "rigid_body_euler")
    md, f, vr = initialized(fmu, cls, version)
    expect_error(lambda: f.doStep(0.0, 0.2), ["singular"], f"FMI {version}: gimbal lock during a step")
    f.freeInstance()

# a wrong instantiation token: no instance, a message
messages.clear()
md = read_model_description(str(dp))
unzipdir = fmpy.extract(str(dp))
f = fmi3.FMU3Slave(guid="{not-this-one}", unzipDirectory=unzipdir, modelIdentifier="DoublePendulum", instanceName="x")
try:
    f.instantiate(logMessage=LOG3)
    check(False, "FMI 3: a wrong instantiation token is refused")
except Exception:
    check(any("instantiation token" in m for _, m in messages), "FMI 3: a wrong instantiation token is refused with a message")

print(f"{len(failures)} failures")
sys.exit(1 if failures else 0)
