"""The Python examples of the user guide's Python chapter and of the README
run as shown, in order, from the repository's root (so that they cannot
rot; the shell commands are run by .ci/docs-commands)."""

from __future__ import annotations

import contextlib
import io
import os
import re

import pytest

from conftest import ROOT

BLOCK = re.compile(r"^```python\n(.*?)^```", re.S | re.M)


@pytest.mark.parametrize("doc", ["docs/guide/python.md", "README.md"])
def test_the_python_examples_run(doc: str) -> None:
    blocks = BLOCK.findall((ROOT / doc).read_text())
    assert blocks, f"{doc} has no python block"
    namespace: dict = {}
    here = os.getcwd()
    os.chdir(ROOT)
    try:
        for i, code in enumerate(blocks):
            with contextlib.redirect_stdout(io.StringIO()) as out:
                exec(compile(code, f"{doc} block {i + 1}", "exec"), namespace)
            assert "Traceback" not in out.getvalue()
    finally:
        os.chdir(here)
