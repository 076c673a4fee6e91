"""Shared helpers of the nasch Python tests: where the repository and its CLI are."""

import os
import pathlib
import shutil
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]


def xtask_binary():
    """The CLI the bit-identity tests compare with: $NASCH_XTASK, or the release build of
    this checkout (``cargo build --release -p xtask``), or ``cargo run``."""
    env = os.environ.get("NASCH_XTASK")
    if env:
        return [env]
    built = ROOT / "target" / "release" / "xtask"
    if built.exists():
        return [str(built)]
    if shutil.which("cargo"):
        return ["cargo", "run", "--quiet", "--release", "-p", "xtask", "--"]
    return None


@pytest.fixture(scope="session")
def xtask():
    cmd = xtask_binary()
    if cmd is None:
        pytest.fail("no nasch CLI: set NASCH_XTASK or build it (cargo build --release -p xtask)")

    def run(*args, cwd=None):
        return subprocess.run(cmd + list(args), cwd=cwd or ROOT, capture_output=True, text=True)

    return run
