"""Where the real data and the placekit binary are (the same rules as the Rust tests: real
data missing is a failure when CI is set, a loud skip otherwise)."""

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def data() -> Path:
    d = Path(os.environ.get("PLACEKIT_DATA", ROOT.parent / "shared" / "data"))
    if not (d / "README.md").is_file():
        msg = f"real data not found at {d} (set PLACEKIT_DATA or put ../shared/data beside the checkout)"
        if os.environ.get("CI"):
            pytest.fail(msg + "; CI is set, so this test cannot be skipped")
        pytest.skip(msg)
    return d


@pytest.fixture(scope="session")
def cli() -> Path:
    exe = Path(os.environ.get("PLACEKIT_BIN", ROOT / "target" / "release" / "placekit"))
    if not exe.is_file():
        subprocess.run(["cargo", "build", "--release", "-p", "placekit-cli"], cwd=ROOT, check=True)
    return exe
