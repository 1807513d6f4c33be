"""Shared settings of the Python package's tests: small designs, and the command line to compare
with (the binary `cargo test` built, or $SOFTFOLD)."""
import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]

#: A small design: one magnet force, a short search, one candidate screened and verified. Enough
#: to exercise every stage in a few seconds; the results are the library's either way.
SMALL = {
    "magnet_forces_n": [1.5],
    "population": 12,
    "generations": 6,
    "screen_candidates": 2,
    "refine_rounds": 0,
    "verify_refine_rounds": 0,
    "verify_candidates": 1,
}


def without_timing(text: str) -> dict:
    """A report's content, its timing (the one part that differs between runs) taken out."""
    report = json.loads(text)
    report.pop("timing", None)
    report.pop("wall_s", None)
    return report


@pytest.fixture(scope="session")
def cli():
    """Runs the softfold command line; skips when it has not been built."""
    binary = pathlib.Path(os.environ.get("SOFTFOLD", ROOT / "target" / "debug" / "softfold"))
    if not binary.exists():
        pytest.skip(f"no softfold binary at {binary} (build it with cargo, or set SOFTFOLD)")

    def run(*args: str) -> None:
        subprocess.run([str(binary), *args], check=True, capture_output=True, text=True)

    return run


@pytest.fixture(scope="session")
def small_config(tmp_path_factory) -> pathlib.Path:
    path = tmp_path_factory.mktemp("config") / "small.json"
    path.write_text(json.dumps(SMALL))
    return path
