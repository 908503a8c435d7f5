"""The Python package's per-call overhead, beside the command's own
figures, measured in one run (this machine's speed drifts):

    python python/benches/overhead.py [--eom target/release/eom] [--runs 1000]

prints one JSON object: for the cart-pole and the launcher model, the time
of `Model.eval`, of `Model.derivatives` at one state and per state of a
batch of 1000, and `eom eval --bench`'s time of one evaluation and solve
(the work inside every call); and `eom.disperse(runs=N)` against `eom
disperse --runs N`, wall-clock seconds, the same threads.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import tempfile
import time
import timeit
from pathlib import Path

import numpy as np

import eom

ROOT = Path(__file__).resolve().parents[2]


def per_call(fn, n: int) -> float:
    """Seconds per call: the best of five repetitions of n calls."""
    return min(timeit.repeat(fn, number=n, repeat=5)) / n


def model_figures(path: Path, state_path: Path, eom_bin: Path) -> dict:
    m = eom.Model.from_file(path)
    state = json.loads(state_path.read_text())
    x = m.derivatives(state)  # warm
    batch = np.repeat(np.atleast_2d(m.simulate(state, until=state.get("t", 0.0) + 0.01).iloc[0][m.states].to_numpy(float)), 1000, axis=0)
    bench = json.loads(
        subprocess.run(
            [str(eom_bin), "eval", str(path), "--state", str(state_path), "--bench", "200000"],
            capture_output=True, text=True, check=True,
        ).stdout
    )
    return {
        "eval_us": per_call(lambda: m.eval(state), 2000) * 1e6,
        "derivatives_us": per_call(lambda: m.derivatives(state), 2000) * 1e6,
        "derivatives_batch_us_per_state": per_call(lambda: m.derivatives(state, batch), 20) * 1e6 / len(batch),
        "command_evaluation_us": bench["ns_per_evaluation"] / 1e3,
        "states": x.shape[1],
    }


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--eom", default=str(ROOT / "target" / "release" / "eom"))
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--threads", type=int, default=2)
    a = ap.parse_args()
    eom_bin = Path(a.eom)
    out = {
        "cart_pole": model_figures(ROOT / "models/examples/cart_pole.eom", ROOT / "python/benches/cart_pole.json", eom_bin),
        "launcher": model_figures(ROOT / "models/launcher.eom", ROOT / "models/states/launcher.json", eom_bin),
    }
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        eom.disperse(runs=a.runs, threads=a.threads, out=Path(tmp) / "py")
        py = time.perf_counter() - start
        start = time.perf_counter()
        subprocess.run(
            [str(eom_bin), "disperse", "--runs", str(a.runs), "--threads", str(a.threads), "--out", str(Path(tmp) / "cli"), "--quiet"],
            check=True, capture_output=True,
        )
        cli = time.perf_counter() - start
    out["disperse"] = {"runs": a.runs, "threads": a.threads, "python_s": py, "command_s": cli}
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
