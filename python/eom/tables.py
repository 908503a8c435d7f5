"""Tables that eom writes, read back with their numbers exact."""

from __future__ import annotations

import os
from typing import IO, Union

import pandas as pd

# pandas 3 parses every shortest round-trip decimal exactly by default (and
# deprecates the option); earlier versions need float_precision="round_trip"
_PANDAS_3 = int(pd.__version__.split(".")[0]) >= 3


def read_csv(source: Union[str, "os.PathLike[str]", IO[str]]) -> pd.DataFrame:
    """A CSV file written by eom (``eom simulate --out``, a flight's
    history, ``modes.csv``) as a frame, every number the bits eom wrote
    (eom writes each as its shortest round-trip decimal)."""
    if _PANDAS_3:
        return pd.read_csv(source)
    return pd.read_csv(source, float_precision="round_trip")
