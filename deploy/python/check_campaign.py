"""Reads a campaign written by `eom disperse` with pyarrow and checks it
against statistics.json with numpy, independently of eom's own code:

    python deploy/python/check_campaign.py OUT_DIR

* the table reads (pyarrow), one row per run 0..N-1, in order;
* for every metric and draw: count, mean, standard deviation (ddof = 1),
  min, max and the percentiles P1, P50, P90, P99, P99.73 of the runs flown
  to the end equal numpy's (numpy.percentile, method "linear": the
  definition statistics.json documents), to 1e-9 relative (statistics.json
  rounds to 12 significant digits);
* each percentile's 95 % confidence interval is the pair of order
  statistics of the binomial ranks, computed here with exact fractions
  (`fractions`, `math.comb`), or null where no such ranks exist;
* the failed runs are the table's rows with status "failed".

Exits 1 naming the first difference.
"""

import json
import math
import sys
from fractions import Fraction

import numpy as np
import pyarrow.parquet as pq


def ranks(n, p):
    """1-based ranks (r, s) with P(B <= r-1) <= 2.5 % (largest r) and
    P(B <= s-1) >= 97.5 % (smallest s), B ~ Binomial(n, p), exactly; None
    where either leaves 1..n."""
    p = Fraction(p).limit_denominator(10**6)
    cdf, r, s = Fraction(0), None, None
    for k in range(n + 1):
        cdf += math.comb(n, k) * p**k * (1 - p) ** (n - k)
        if cdf <= Fraction(1, 40):
            r = k + 1
        if cdf >= Fraction(39, 40):
            s = k + 1
            break
    return (r, s) if r is not None and s is not None and s <= n else None


def main(out):
    table = pq.read_table(f"{out}/runs.parquet").to_pydict()
    with open(f"{out}/statistics.json") as f:
        stats = json.load(f)
    runs = table["run"]
    if runs != list(range(stats["runs"])):
        sys.exit(f"runs are not 0..{stats['runs'] - 1} in order")
    ok = [s == "ok" for s in table["status"]]
    if stats["failed"] != ok.count(False):
        sys.exit(f"statistics.json counts {stats['failed']} failed runs, the table {ok.count(False)}")
    checked = 0
    for column in stats["metrics"] + stats["drawn"]:
        name = column["name"]
        values = np.array([v for v, good in zip(table[name], ok) if good and v is not None], dtype=float)
        if column["count"] != len(values):
            sys.exit(f"{name}: count {column['count']}, the table has {len(values)}")
        if len(values) == 0:
            continue
        want = {
            "mean": values.mean(),
            "sigma": values.std(ddof=1) if len(values) > 1 else None,
            "min": values.min(),
            "max": values.max(),
        }
        for key, p in [("p1", 1), ("p50", 50), ("p90", 90), ("p99", 99), ("p99_73", 99.73)]:
            want[key] = np.percentile(values, p, method="linear")
        got = dict(column["percentiles"])
        got.update({k: column[k] for k in ["mean", "sigma", "min", "max"]})
        for key, w in want.items():
            g = got[key]
            if (w is None) != (g is None) or (w is not None and abs(g - w) > 1e-9 * max(abs(w), 1e-300)):
                sys.exit(f"{name}.{key}: statistics.json {g}, numpy {w}")
            checked += 1
        ordered = np.sort(values)
        intervals = dict(column["confidence_95"])
        for key, p in [("p1", 0.01), ("p50", 0.5), ("p90", 0.9), ("p99", 0.99), ("p99_73", 0.9973)]:
            rs = ranks(len(values), p)
            want = None if rs is None else [ordered[rs[0] - 1], ordered[rs[1] - 1]]
            g = intervals[key]
            if (want is None) != (g is None) or (want is not None and any(abs(a - b) > 1e-9 * max(abs(b), 1e-300) for a, b in zip(g, want))):
                sys.exit(f"{name}.{key}: confidence interval {g} in statistics.json, {want} from the binomial ranks")
            checked += 1
    print(f"{out}: {len(runs)} runs read with pyarrow; {checked} statistics agree with numpy")


if __name__ == "__main__":
    main(sys.argv[1])
