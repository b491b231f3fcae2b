"""Shared helpers: the repository root, the CLI binary the Rust suite
built, and case files read as dicts."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def cli() -> Path:
    """target/release/demfat (built by `cargo test --release`, or built here)."""
    exe = ROOT / "target" / "release" / ("demfat.exe" if os.name == "nt" else "demfat")
    if not exe.exists():
        subprocess.run(["cargo", "build", "--release", "--bin", "demfat"], cwd=ROOT, check=True)
    return exe


def load_case(path: Path) -> dict:
    if sys.version_info >= (3, 11):
        import tomllib
    else:  # pragma: no cover
        tomllib = pytest.importorskip("tomli")
    with open(path, "rb") as f:
        return tomllib.load(f)
