"""The type stubs (`cheerios/_native.pyi`) against the compiled module, by mypy's stubtest:
a function, argument or default that the stub and the module disagree on fails here."""

from __future__ import annotations

import subprocess
import sys

import pytest

pytest.importorskip("mypy", reason="mypy is in the package's `test` extra")


def test_stubs_match_the_compiled_module():
    r = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "cheerios._native"], capture_output=True, text=True
    )
    assert r.returncode == 0, r.stdout + r.stderr
