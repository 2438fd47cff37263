from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

REPO = Path(__file__).resolve().parents[1]
VENUES = REPO / "examples" / "venues"


@pytest.fixture
def venues() -> Path:
    return VENUES


@pytest.fixture
def cli():
    """Invoke the click CLI in-process; returns the click Result."""
    from sigframe.cli import main

    runner = CliRunner()

    def invoke(*args: str):
        return runner.invoke(main, [str(a) for a in args], catch_exceptions=False)

    return invoke


def run_sigframe(*args: str, env: dict | None = None, cwd: Path | None = None) -> subprocess.CompletedProcess:
    """Run the installed `sigframe` console command in a subprocess (a user's view)."""
    return subprocess.run(
        [sys.executable, "-m", "sigframe", *map(str, args)],
        capture_output=True,
        text=True,
        env=env,
        cwd=cwd,
        timeout=300,
    )
