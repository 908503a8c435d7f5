"""A model file derived at run time (:class:`Model`): its names, its
equations at a state, its trajectory and its Jacobians."""

from __future__ import annotations

import json
import os
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, List, Optional, Union

import numpy as np
import pandas as pd

from . import _eom
from ._state import State, state_text


@dataclass(frozen=True)
class Linearization:
    """The Jacobians of ``der(x) = F(x, u, t)`` at one state, ``x = (q, w)``.

    Attributes:
        A: ``∂F/∂x``, ``n × n`` (``n`` = coordinates + velocities), in SI units
            of each state's rate over the state.
        B: ``∂F/∂u``, ``n × m`` (``m`` inputs).
        states: the names of ``x`` (rows of both, columns of ``A``).
        inputs: the names of ``u`` (columns of ``B``).
    """

    A: np.ndarray
    B: np.ndarray
    states: List[str]
    inputs: List[str]


class Model:
    """A model file derived at run time, its tape evaluated by the JIT.

    ``Model(text)`` derives the model file text ``text``;
    :meth:`Model.from_file` reads a file. A model file with errors raises
    :class:`eom.ModelError` with every error's line and column. A model can
    be used from any thread: the first call on another thread derives the
    text again for that thread (the derivation keeps the file's source
    positions, which stay on the thread that made them).

    Args:
        text: the model file's text (the model language of ``docs/guide/model-language.md``).
        file: where the text came from, for messages.
        engine: ``"jit"`` (native code compiled when the model is loaded) or
            ``"interpreter"``; both give the same numbers bit for bit.
    """

    def __init__(self, text: str, *, file: Optional[str] = None, engine: str = "jit") -> None:
        self._args = (text, file, engine)
        self._owner = threading.get_ident()
        self._first = _eom.Model(text, file, engine)
        self._local = threading.local()

    @property
    def _m(self) -> _eom.Model:
        """This thread's derivation of the model."""
        if threading.get_ident() == self._owner:
            return self._first
        m: Optional[_eom.Model] = getattr(self._local, "model", None)
        if m is None:
            m = self._local.model = _eom.Model(*self._args)
        return m

    @classmethod
    def from_file(cls, path: Union[str, "os.PathLike[str]"], *, engine: str = "jit") -> "Model":
        """Reads and derives the model file at ``path``."""
        p = os.fspath(path)
        return cls(Path(p).read_text(), file=p, engine=engine)

    @property
    def name(self) -> str:
        """The model's name (its ``model`` declaration)."""
        return self._m.name

    @property
    def file(self) -> str:
        """Where the model's text came from."""
        return self._m.file

    @property
    def engine(self) -> str:
        """What evaluates the tape: ``"jit"`` or ``"interpreter"``."""
        return self._m.engine

    @property
    def coordinates(self) -> List[str]:
        """The coordinates ``q``, element by element (``"psi[0]"``), in the state's order."""
        return self._m.coordinates

    @property
    def velocities(self) -> List[str]:
        """The velocities ``w``, element by element, in the state's order."""
        return self._m.velocities

    @property
    def parameters(self) -> List[str]:
        """The parameters, element by element."""
        return self._m.parameters

    @property
    def inputs(self) -> List[str]:
        """The inputs, element by element."""
        return self._m.inputs

    @property
    def states(self) -> List[str]:
        """The state ``x = (q, w)``'s names, as the columns of :meth:`simulate`."""
        return self._m.states

    def eval(self, state: State) -> Dict[str, Any]:
        """The equations at ``state`` (a dict in the ``eom eval`` JSON
        contract, or a state file's path), as ``eom eval`` prints them:
        ``velocities`` (names), ``mass_matrix`` (``nv × nv``), ``forces`` and
        ``accelerations`` (``nv``; numpy arrays), ``coordinate_rates`` and
        ``energy`` (``kinetic`` and ``potential`` in J, ``dissipation`` in W).

        Raises :class:`eom.InputError` naming each bad key of the state, and
        :class:`eom.NumericalError` where the mass matrix is singular, a
        kinematic singularity is reached or a value is not finite."""
        out: Dict[str, Any] = json.loads(self._m.eval_json(state_text(state)))
        nv = len(out["velocities"])
        out["mass_matrix"] = np.array(out["mass_matrix"], dtype=float).reshape(nv, nv)
        out["forces"] = np.array(out["forces"], dtype=float)
        out["accelerations"] = np.array(out["accelerations"], dtype=float)
        return out

    def simulate(
        self,
        state: State,
        until: float,
        tol: float = 1e-9,
        method: str = "dopri5",
        dt: Optional[float] = None,
        max_steps: Optional[int] = None,
    ) -> pd.DataFrame:
        """Integrates from ``state`` to ``until`` s: the table of ``eom
        simulate`` (columns ``t``, the state ``(q, w)``, ``T``, ``U``, ``D``;
        one row every ``dt`` s, default 0.01), the same numbers.

        Args:
            method: ``"dopri5"`` (Dormand–Prince 5(4), adaptive), ``"rk4"``
                (fixed step ``dt``) or ``"implicit"`` (ESDIRK 5(4), L-stable).
            tol: relative and absolute error per step of the adaptive methods.
            max_steps: the step attempts the adaptive methods may take
                (default 10 000 000; ``"rk4"`` takes the steps its span needs).

        The interpreter is released while it runs; Ctrl-C stops it
        (``KeyboardInterrupt``). Raises :class:`eom.NumericalError` with the
        time and state of a failure."""
        columns, rows = self._m.simulate_rows(
            state_text(state), until, tol, method, 0.01 if dt is None else dt, max_steps
        )
        return pd.DataFrame(rows, columns=columns)

    def linearize(self, state: State) -> Linearization:
        """The Jacobians ``A = ∂F/∂x`` and ``B = ∂F/∂u`` of the first-order
        system at ``state`` (derived symbolically on the first call, then
        evaluated; ``der(w)`` rows solved with the mass matrix)."""
        a, b, states, inputs = self._m.linearize_arrays(state_text(state))
        return Linearization(A=a, B=b, states=states, inputs=inputs)

    def derivatives(self, state: State, states: Optional[np.ndarray] = None) -> np.ndarray:
        """``der(x)`` at ``state``, or at every row of ``states`` (``k × n``,
        the state ``(q, w)`` in the order of :attr:`states`) with the time,
        parameters and inputs of ``state``: an integrator's right-hand side,
        many states in one call. Returns ``k × n`` (``1 × n`` without
        ``states``)."""
        rows = None if states is None else np.ascontiguousarray(np.atleast_2d(states), dtype=float)
        return self._m.derivatives(state_text(state), rows)

    def __repr__(self) -> str:
        return repr(self._m)
