"""Tables that eom writes, read back with their numbers exact."""

from __future__ import annotations

import os
from typing import IO, Union

import pandas as pd

# pandas 3 parses every shortest round-trip decimal exactly by default (and
# deprecates the option); earlier versions need float_precision="round_trip"
_EXACT = {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}


def read_csv(source: Union[str, "os.PathLike[str]", IO[str]]) -> pd.DataFrame:
    """A CSV file written by eom (``eom simulate --out``, a flight's
    history, ``modes.csv``) as a frame, every number the bits eom wrote
    (eom writes each as its shortest round-trip decimal)."""
    return pd.read_csv(source, **_EXACT)
