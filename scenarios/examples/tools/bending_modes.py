#!/usr/bin/env python3
"""Free–free bending modes of a scenario's vehicle from a beam finite-element
model, printed as the scenario's `[[bending.modes]]` tables.

    python3 scenarios/examples/tools/bending_modes.py scenarios/examples/three-tank.toml [--times 0,60,119]

An independent program (numpy and scipy, not eom): Euler–Bernoulli beam
elements with cubic Hermite shape functions, consistent mass matrices, the
vehicle's mass along its axis at each time T (default 0, lift-off) and a uniform
bending stiffness EI. The mass: each `vehicle.structure` cylinder spread
evenly over its length, each `vehicle.items` mass at its station, each
tank's liquid spread evenly over its fill (the whole liquid moves with the
wall: the slosh pendulums are the flight model's, not this one's; a common
simplification of a launcher's beam model). The stiffness: a thin
aluminium shell, E = 70 GPa (assumed: 2xxx/7xxx alloys 70–72 GPa), 4 mm
thick (assumed, as the shared launcher notes' estimate), on the radius
`vehicle.diameter / 2`: EI = E π r³ t.

Printed per mode: its frequency, the stations (the element nodes every
`--station-step` m), the shape φ and slope φ' there (the element's own
degrees of freedom), and the generalized mass φᵀ M φ, with φ scaled to
φ(0) = +2 (the uniform free–free beam's value at its aft end), at the
first time as the mode's table and at the later ones as its fills.
"""

import argparse
import math
import tomllib

import numpy as np
from scipy.linalg import eigh

E_MODULUS = 70e9  # Pa, assumed
SHELL_THICKNESS = 4e-3  # m, assumed


def line_masses(sc, t, edges):
    """Mass in each element [edges[i], edges[i+1]] (kg), and point masses (station, kg)."""
    v = sc["vehicle"]
    per_element = np.zeros(len(edges) - 1)

    def spread(start, length, mass):
        for i in range(len(edges) - 1):
            a, b = max(start, edges[i]), min(start + length, edges[i + 1])
            if b > a:
                per_element[i] += mass * (b - a) / length

    for c in v["structure"]:
        spread(c["start"], c["length"], c["mass"])
    for j, tank in enumerate(v["tanks"]):
        flow = tank.get("flow")
        if flow is None:
            p = sc["propulsion"]
            r = p["mixture_ratio"]
            share = r / (1 + r) if tank["propellant"] == "oxidizer" else 1 / (1 + r)
            same = [o for o in v["tanks"] if o.get("propellant") == tank["propellant"]]
            flow = p["mass_flow"] * share * tank["liquid_mass"] / sum(o["liquid_mass"] for o in same)
        liquid = tank["liquid_mass"] - flow * t
        fill = liquid / (tank["density"] * math.pi * tank["diameter"] ** 2 / 4)
        spread(tank["bottom"], fill, liquid)
    points = [(m["station"], m["mass"]) for m in v.get("items", [])]
    return per_element, points


def assemble(edges, per_element, points, ei):
    n = len(edges)
    k = np.zeros((2 * n, 2 * n))
    m = np.zeros((2 * n, 2 * n))
    for i in range(n - 1):
        h = edges[i + 1] - edges[i]
        ke = ei / h**3 * np.array(
            [[12, 6 * h, -12, 6 * h], [6 * h, 4 * h * h, -6 * h, 2 * h * h],
             [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h * h, -6 * h, 4 * h * h]])
        mu = per_element[i] / h
        me = mu * h / 420 * np.array(
            [[156, 22 * h, 54, -13 * h], [22 * h, 4 * h * h, 13 * h, -3 * h * h],
             [54, 13 * h, 156, -22 * h], [-13 * h, -3 * h * h, -22 * h, 4 * h * h]])
        dofs = [2 * i, 2 * i + 1, 2 * i + 2, 2 * i + 3]
        k[np.ix_(dofs, dofs)] += ke
        m[np.ix_(dofs, dofs)] += me
    for x, mass in points:
        # a point mass on the nearest node
        i = int(np.argmin(np.abs(edges - x)))
        m[2 * i, 2 * i] += mass
    return k, m


def modes_at(sc, t, count, element):
    """(edges, EI, total mass, [(frequency Hz, φ and φ' at the nodes, φᵀMφ)]) at time t."""
    length = sc["vehicle"]["length"]
    n_el = round(length / element)
    edges = np.linspace(0.0, length, n_el + 1)
    r = sc["vehicle"]["diameter"] / 2
    ei = E_MODULUS * math.pi * r**3 * SHELL_THICKNESS
    per_element, points = line_masses(sc, t, edges)
    k, m = assemble(edges, per_element, points, ei)
    w2, vecs = eigh(k, m)
    total = per_element.sum() + sum(p for _, p in points)
    out = []
    # the two lowest are the rigid translation and rotation (ω ≈ 0)
    for i in range(2, 2 + count):
        phi = vecs[:, i] / vecs[0, i] * 2.0
        out.append((math.sqrt(w2[i]) / (2 * math.pi), phi, phi @ m @ phi))
    return edges, ei, total, out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario")
    ap.add_argument("--times", default="0", help="flight times of the fills, s, comma-separated (the first the table's)")
    ap.add_argument("--modes", type=int, default=None, help="modes to print (default: bending.frequencies_hz's count)")
    ap.add_argument("--element", type=float, default=0.25, help="element length, m")
    ap.add_argument("--station-step", type=float, default=1.0, help="printed station spacing, m")
    a = ap.parse_args()
    with open(a.scenario, "rb") as f:
        sc = tomllib.load(f)
    times = [float(x) for x in a.times.split(",")]
    count = a.modes or len(sc["bending"]["frequencies_hz"])
    every = round(a.station_step / a.element)
    fills = [modes_at(sc, t, count, a.element) for t in times]
    fmt = lambda xs, d: "[" + ", ".join(f"{x:.{d}f}" for x in xs) + "]"
    edges, ei = fills[0][0], fills[0][1]
    print(f"# {len(edges) - 1} beam elements of {edges[1]:.3f} m, EI = {ei:.4g} N m²"
          " (scenarios/examples/tools/bending_modes.py)")
    for t, (_, _, total, modes) in zip(times, fills):
        print(f"# t = {t} s: {total:.0f} kg; " + ", ".join(f"mode {i + 1} {f:.3f} Hz" for i, (f, _, _) in enumerate(modes)))
    for i in range(count):
        for n, (t, (_, _, _, modes)) in enumerate(zip(times, fills)):
            f_hz, phi, gm = modes[i]
            shape, slope = phi[0::2][::every], phi[1::2][::every]
            if n == 0:
                print(f"[[bending.modes]]    # mode {i + 1}: {f_hz:.3f} Hz at {t} s (bending.frequencies_hz)")
                print(f"stations = {fmt(edges[::every], 1)}")
                if t != 0.0:
                    print(f"time = {t}")
            else:
                print("[[bending.modes.fills]]")
                print(f"time = {t}")
                print(f"frequency_hz = {f_hz:.3f}")
            print(f"shape = {fmt(shape, 5)}")
            print(f"slope = {fmt(slope, 6)}")
            print(f"generalized_mass = {gm:.1f}")


if __name__ == "__main__":
    main()
