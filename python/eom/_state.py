"""States given to a model: a dict in the ``eom eval`` JSON contract, or the
path of a state file, turned into the state file's text (which the model
reads and checks, naming each bad key)."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any, Mapping, Union

from .errors import InputError

State = Union[Mapping[str, Any], str, "os.PathLike[str]"]


def _plain(value: Any, key: str) -> Any:
    """``value`` with numpy scalars and arrays as Python numbers and lists;
    an ``InputError`` naming ``key`` for a number that is not finite (JSON
    has none)."""
    if isinstance(value, Mapping):
        return {str(k): _plain(v, f"{key}.{k}" if key else str(k)) for k, v in value.items()}
    if hasattr(value, "tolist") and not isinstance(value, (str, bytes)):
        value = value.tolist()
    if isinstance(value, (list, tuple)):
        return [_plain(v, f"{key}[{i}]") for i, v in enumerate(value)]
    if isinstance(value, bool):
        return value
    if isinstance(value, (int, float)):
        if not math.isfinite(value):
            msg = f"expected a finite number, got {value}"
            raise InputError(f"state: `{key}`: {msg}", key=key, errors=[(key, msg)])
        return value
    return value


def state_text(state: State) -> str:
    """The state file text of ``state`` (a dict, or a state file's path)."""
    if isinstance(state, (str, os.PathLike)):
        return Path(state).read_text()
    if not isinstance(state, Mapping):
        msg = f"expected a dict in the eom eval contract or a state file's path, got {type(state).__name__}"
        raise InputError(f"state: {msg}", key="state", errors=[("state", msg)])
    try:
        # the common case at C speed: plain Python numbers, all finite
        return json.dumps(state, allow_nan=False)
    except (TypeError, ValueError):
        # numpy values, or a number that is not finite (named by _plain)
        return json.dumps(_plain(state, ""))
