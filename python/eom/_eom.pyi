"""Type stubs of the native module ``eom._eom`` (Rust, PyO3). The package's
Python modules wrap it; use :mod:`eom`."""

from typing import Any, Dict, List, Optional, Sequence, Tuple, final

import numpy as np
import numpy.typing as npt

__all__ = ["Model", "PAPER_SCENARIO", "__version__", "disperse", "fly", "read_runs", "stability", "tank"]
__version__: str
PAPER_SCENARIO: str

@final
class Model:
    """A model file derived at run time, its tape evaluated by ``engine``.
    Used from the thread that made it."""

    def __new__(cls, text: str, file: Optional[str] = None, engine: str = "jit") -> "Model": ...
    @property
    def name(self) -> str: ...
    @property
    def file(self) -> str: ...
    @property
    def engine(self) -> str: ...
    @property
    def coordinates(self) -> List[str]: ...
    @property
    def velocities(self) -> List[str]: ...
    @property
    def states(self) -> List[str]: ...
    @property
    def parameters(self) -> List[str]: ...
    @property
    def inputs(self) -> List[str]: ...
    def eval_json(self, state: str) -> str:
        """``eom eval``'s JSON at the state-file text ``state``."""
    def simulate_rows(
        self,
        state: str,
        until: float,
        tol: float = 1e-9,
        method: str = "dopri5",
        dt: float = 0.01,
        max_steps: Optional[int] = None,
    ) -> Tuple[List[str], npt.NDArray[np.float64]]:
        """``eom simulate``'s columns and rows (``k × columns``)."""
    def linearize_arrays(
        self, state: str
    ) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], List[str], List[str]]:
        """``(A, B, state names, input names)``."""
    def derivatives(
        self, state: str, states: Optional[npt.NDArray[np.float64]] = None
    ) -> npt.NDArray[np.float64]:
        """``der(x)`` at the state, or at each row of ``states``."""

def fly(
    out: str,
    scenario: Optional[str] = None,
    scenario_name: str = ...,
    model: Optional[str] = None,
    model_file: str = ...,
    engine: str = "jit",
) -> List[str]:
    """Flies the scenario into ``out``; the cases' names."""

def stability(
    out: str,
    scenario: Optional[str] = None,
    scenario_name: str = ...,
    model: Optional[str] = None,
    model_file: str = ...,
    engine: str = "jit",
    times: Optional[Tuple[float, float, float]] = None,
) -> None:
    """The stability analysis into ``out``."""

def disperse(
    out: str,
    runs: int,
    seed: int = 1,
    threads: Optional[int] = None,
    scenario: Optional[str] = None,
    scenario_name: str = ...,
    model: Optional[str] = None,
    model_file: str = ...,
    engine: str = "jit",
) -> None:
    """A dispersion campaign into ``out``."""

def read_runs(path: str) -> Tuple[List[str], Dict[str, List[Any]]]:
    """A campaign table's column names and columns."""

def tank(
    fill_height: float,
    density: float,
    modes: int,
    shape: str = "flat",
    diameter: Optional[float] = None,
    height: Optional[float] = None,
    dome_ratio: float = 1.0,
    contour: Optional[Sequence[Tuple[float, float]]] = None,
    contour_csv: Optional[str] = None,
    acceleration: float = 9.80665,
    damping: float = 0.0,
    method: str = "auto",
    mesh: Optional[int] = None,
) -> str:
    """``eom tank --json``'s text."""
