"""One tank's liquid as its equivalent pendulum model (``eom tank --json``)."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Dict, Optional, Sequence, Tuple, Union

import numpy as np

from . import _eom


def tank(
    fill_height: float,
    density: float,
    modes: int,
    *,
    shape: str = "flat",
    diameter: Optional[float] = None,
    height: Optional[float] = None,
    dome_ratio: float = 1.0,
    contour: Union[None, str, "os.PathLike[str]", Sequence[Tuple[float, float]], np.ndarray] = None,
    acceleration: float = 9.80665,
    damping: float = 0.0,
    method: str = "auto",
    mesh: Optional[int] = None,
) -> Dict[str, Any]:
    """The equivalent pendulum model of the liquid ``fill_height`` m deep
    (above the tank's lowest inside point) of ``density`` kg/m³, with
    ``modes`` slosh modes at the axial acceleration ``acceleration`` m/s².

    Args:
        shape: ``"flat"`` (a flat-bottomed cylinder of ``diameter``, closed
            form: the paper's Eq. 1, corrected), ``"dome"`` (a cylinder of
            ``diameter`` and inside ``height`` closed by elliptical domes
            ``dome_ratio`` × radius high) or ``"sphere"`` (of ``diameter``).
        contour: instead of ``shape``, the wall as ``(r, z)`` points in m from
            the lowest point up, or a CSV file of them (columns ``r,z``).
        method: ``"auto"`` (the closed form where it exists) or
            ``"numerical"`` (finite elements always).
        mesh: finite-element cells across the radius (default 48).

    Returns ``eom tank --json``'s dict: ``method``, ``liquid_mass`` (kg),
    ``liquid_center`` (m), ``modes`` (each ``mass`` kg, ``length`` m,
    ``hinge`` and ``bob`` m from the lowest point, ``frequency_hz``,
    ``damping_ratio``) and ``fixed`` (``mass``, ``position``, ``inertia`` kg m²)."""
    points, csv = None, None
    if isinstance(contour, (str, os.PathLike)):
        csv = Path(contour).read_text()
    elif contour is not None:
        points = [(float(r), float(z)) for r, z in np.asarray(contour, dtype=float).reshape(-1, 2)]
    text = _eom.tank(
        fill_height,
        density,
        modes,
        shape=shape,
        diameter=diameter,
        height=height,
        dome_ratio=dome_ratio,
        contour=points,
        contour_csv=csv,
        acceleration=acceleration,
        damping=damping,
        method=method,
        mesh=mesh,
    )
    report: Dict[str, Any] = json.loads(text)
    return report
