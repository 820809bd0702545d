"""Shared fixtures: the repository, its bundled scenarios and the `cheerios` CLI binary.

The CLI is what the Python results are compared with: `CHEERIOS_BIN` if set, else the
release binary of this checkout (`$CARGO_TARGET_DIR/release/cheerios`, `target/` when the
variable is unset; built here if missing).
"""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "scenarios"


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def scenarios() -> Path:
    return SCENARIOS


@pytest.fixture(scope="session")
def cli() -> Path:
    env = os.environ.get("CHEERIOS_BIN")
    if env:
        return Path(env)
    # Where cargo builds: CARGO_TARGET_DIR if set (relative paths from the checkout).
    exe = ROOT / (os.environ.get("CARGO_TARGET_DIR") or "target") / "release" / "cheerios"
    if not exe.exists():
        subprocess.run(["cargo", "build", "--release", "--bin", "cheerios"], cwd=ROOT, check=True)
    return exe


def run_cli(cli: Path, *args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([str(cli), *map(str, args)], cwd=cwd, capture_output=True, text=True)


# A short two-cylinder run on the paper's gel: every writer on, frames included.
PAIR_SHORT = {
    "name": "pair-short",
    "description": "two cylinders, 30 time units",
    "gel": {"stiffness": 2000.0},
    "cylinders": {"count": 2, "gap": 10.0, "radius": 3.0, "density": 0.35},
    "run": {"duration": 30.0, "stop_when": "coalesced"},
    "output": {"interval": 1.0, "frames": True, "frame_interval": 10.0},
}

PAIR_SHORT_TOML = """\
name = "pair-short"
description = "two cylinders, 30 time units"

[gel]
stiffness = 2000.0

[cylinders]
count = 2
gap = 10.0
radius = 3.0
density = 0.35

[run]
duration = 30.0
stop_when = "coalesced"

[output]
interval = 1.0
frames = true
frame_interval = 10.0
"""
