"""What the tests share: the repository's files and the CLI to compare with.

The CLI is `$TAILLESS` (CI sets it to the release build), else the workspace's
`target/release/tailless`; a missing one fails the comparisons rather than skip them."""

import json
import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
ITU = ROOT / "tables" / "itu-tailless"
BUNDLE = ITU / "bundle.bin"
DRIVE = ITU / "drive.toml"
MISSION = ITU / "mission.toml"
AIRCRAFT = ITU / "aircraft.toml"
MOLICEL = ROOT / "tests" / "data" / "itu-molicel" / "bundle.bin"


def cli_path() -> Path:
    p = Path(os.environ.get("TAILLESS", ROOT / "target" / "release" / "tailless"))
    if not p.exists():
        pytest.fail(f"the CLI {p} is not built: cargo build --release -p tailless, or set TAILLESS")
    return p


def cli(*args: str, cwd: Path = ROOT) -> dict:
    """The CLI's one JSON object for `args` (run from the repository's root)."""
    r = subprocess.run([str(cli_path()), *args, "--json"], cwd=cwd, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, f"tailless {' '.join(args)}: {r.stderr}"
    return json.loads(r.stdout)


@pytest.fixture(scope="session")
def itu():
    import tailless

    return tailless.Vehicle(BUNDLE)
