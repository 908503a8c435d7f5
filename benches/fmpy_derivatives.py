"""The launcher FMU's der(x) as a Simulink-like importer calls it: fmpy's
FMI 3.0 Model Exchange API, `fmi3GetContinuousStateDerivatives` at the
lift-off state, timed over N calls, once with the JIT (the FMU's default)
and once interpreted (`EOM_ENGINE=interpreter`), each in its own process.

Usage: python benches/fmpy_derivatives.py EOM_BINARY WORKDIR [N]
(the venv of .ci/run has fmpy). Prints one JSON line per engine:
{"engine", "calls", "us_per_call", "instantiate_ms"}.
"""

import ctypes
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from fmpy import extract, fmi3, read_model_description

EOM, WORK = sys.argv[1], Path(sys.argv[2])
N = int(sys.argv[3]) if len(sys.argv) > 3 else 20000


def run(fmu):
    md = read_model_description(str(fmu))
    unzipdir = extract(str(fmu))
    f = fmi3.FMU3Model(guid=md.instantiationToken, unzipDirectory=unzipdir,
                       modelIdentifier=md.modelExchange.modelIdentifier, instanceName="bench")
    start = time.perf_counter()
    f.instantiate()
    instantiate_ms = (time.perf_counter() - start) * 1e3
    f.enterInitializationMode()
    f.exitInitializationMode()
    f.enterContinuousTimeMode()
    n = len(md.derivatives)
    dx = np.zeros(n)
    ptr = dx.ctypes.data_as(ctypes.POINTER(ctypes.c_double))
    f.getContinuousStateDerivatives(ptr, n)
    start = time.perf_counter()
    for _ in range(N):
        f.getContinuousStateDerivatives(ptr, n)
    us = (time.perf_counter() - start) * 1e6 / N
    f.terminate()
    f.freeInstance()
    return {"engine": os.environ.get("EOM_ENGINE", "jit"), "calls": N, "us_per_call": us,
            "instantiate_ms": instantiate_ms}


if len(sys.argv) > 4:
    print(json.dumps(run(Path(sys.argv[4]))))
    sys.exit(0)
WORK.mkdir(parents=True, exist_ok=True)
fmu = WORK / "launcher-bench.fmu"
subprocess.run([EOM, "fmu", "models/launcher.eom", "--state", "models/states/launcher.json", "--out", str(fmu)],
               check=True, capture_output=True)
for engine in ("jit", "interpreter"):
    env = dict(os.environ, EOM_ENGINE=engine)
    out = subprocess.run([sys.executable, __file__, EOM, str(WORK), str(N), str(fmu)], env=env,
                         check=True, capture_output=True, text=True)
    print(out.stdout.strip())
