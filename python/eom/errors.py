"""The exceptions of eom.

Every failure of an eom call is one of these (or ``OSError`` for a file that
cannot be written, ``KeyboardInterrupt`` on Ctrl-C); none crashes the
interpreter.

* :class:`ModelError`: a model file's errors, each with its line and column;
* :class:`InputError`: a bad state, scenario, option or output folder, naming
  the key (``"parameters.m[1]"``, ``"vehicle.tanks[0].height"``, ``"dt"``);
* :class:`NumericalError`: a failure of the numbers (a singular mass matrix,
  a collapsed step, a flight guard), with the time and the state.
"""

from __future__ import annotations

from typing import Dict, List, Optional, Sequence, Tuple


class Error(Exception):
    """Base class of eom's exceptions."""


class ModelError(Error, ValueError):
    """A model file that cannot be derived.

    Attributes:
        file: where the text came from (a path, or ``"<model text>"``).
        line, column: the first error's place, 1-based (``None`` for an
            error of the model as a whole).
        errors: every error, as ``(line, column, message)``.
    """

    def __init__(
        self,
        message: str,
        *,
        file: Optional[str] = None,
        line: Optional[int] = None,
        column: Optional[int] = None,
        errors: Sequence[Tuple[Optional[int], Optional[int], str]] = (),
    ) -> None:
        super().__init__(message)
        self.file = file
        self.line = line
        self.column = column
        self.errors: List[Tuple[Optional[int], Optional[int], str]] = list(errors)


class InputError(Error, ValueError):
    """A bad state, scenario, option or output folder.

    Attributes:
        key: the first offending key (``None`` where no key applies).
        errors: every problem, as ``(key, message)``.
    """

    def __init__(
        self, message: str, *, key: Optional[str] = None, errors: Sequence[Tuple[str, str]] = ()
    ) -> None:
        super().__init__(message)
        self.key = key
        self.errors: List[Tuple[str, str]] = list(errors)


class NumericalError(Error, ArithmeticError):
    """A numerical failure: what, when and where.

    Attributes:
        time: the time of the failure, s (``None`` if before any time).
        state: the state there, name to value (SI units; empty where the
            failure has no state, e.g. a flight guard).
    """

    def __init__(
        self, message: str, *, time: Optional[float] = None, state: Optional[Dict[str, float]] = None
    ) -> None:
        super().__init__(message)
        self.time = time
        self.state: Dict[str, float] = dict(state or {})
