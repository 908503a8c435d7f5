"""eom: equations of motion from energies.

A model file states a mechanical system's kinetic and potential energy,
dissipation, kinematics and forces; eom derives its equations of motion
(Lagrange or Boltzmann–Hamel) symbolically and evaluates them as native
code. From Python:

* :class:`Model`: a model file derived at run time; ``eval``, ``simulate``
  (a pandas frame), ``linearize`` (numpy Jacobians), ``derivatives`` (many
  states at once);
* :func:`fly`, :func:`stability`, :func:`disperse`: the launcher's 6-DoF
  flight with propellant slosh and bending, its frozen-time stability, and
  dispersion campaigns, from a scenario (TOML) and optionally a launcher
  model file of your own;
* :func:`tank`: one tank's equivalent pendulum model.

The numbers are those of the ``eom`` command, bit for bit. Units are SI;
angles are radians except where a name says ``_deg``.
"""

from ._eom import PAPER_SCENARIO, __version__
from .errors import Error, InputError, ModelError, NumericalError
from .model import Linearization, Model
from .studies import Campaign, Flight, Stability, disperse, fly, read_runs, stability
from .tables import read_csv
from .tank import tank

__all__ = [
    "PAPER_SCENARIO",
    "Campaign",
    "Error",
    "Flight",
    "InputError",
    "Linearization",
    "Model",
    "ModelError",
    "NumericalError",
    "Stability",
    "__version__",
    "disperse",
    "fly",
    "read_csv",
    "read_runs",
    "stability",
    "tank",
]
