"""Shared fixtures: the installed fatigue-usd (the wheel), authored shots, real data."""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
from pathlib import Path

import pytest

import fatigue_usd  # noqa: F401  registers the FatigueAPI schema with pxr, as users get it

ROOT = Path(__file__).resolve().parent.parent
SHARED = ROOT.parent / "shared" / "data"


def fatigue_usd(*args: str, check: bool = True, **kwargs) -> subprocess.CompletedProcess:
    """Run the installed command line (python -m fatigue_usd ...)."""
    result = subprocess.run([sys.executable, "-m", "fatigue_usd", *args], capture_output=True, text=True, **kwargs)
    if check and result.returncode != 0:
        raise AssertionError(f"fatigue-usd {' '.join(args)} exited {result.returncode}:\n{result.stdout}\n{result.stderr}")
    return result


def sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def shared(relative: str) -> Path:
    """A file under ../shared/data, or skip the test with a clear message."""
    path = SHARED / relative
    if not path.exists():
        pytest.skip(f"../shared/data/{relative} is absent (a user's clone has no ../shared); this test needs it")
    return path


@pytest.fixture(scope="session")
def demo_shot(tmp_path_factory) -> Path:
    """A short demo shot: procedural character, synthetic capture, jumping jacks, 12 fps."""
    out = tmp_path_factory.mktemp("demo") / "shot"
    fatigue_usd("demo", "--out", str(out), "--idle", "8", "--duration", "14", "--cooldown", "6", "--fps", "12", "--quiet")
    return out


@pytest.fixture(scope="session")
def synth_capture(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("capture") / "capture.csv"
    fatigue_usd("synth", "--out", str(out), "--idle", "6", "--duration", "20", "--cooldown", "6", "--seed", "3", "--quiet")
    return out
