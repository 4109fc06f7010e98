"""Shared fixtures: the repository's files and the `atv` command line, whose JSON output
is the Rust library's answer the bindings are checked against."""

import json
import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
VEHICLES = REPO / "fixtures" / "vehicles"


@pytest.fixture(scope="session")
def atv_bin():
    """The `atv` binary: $ATV_BIN, or the workspace's debug build (built if missing)."""
    given = os.environ.get("ATV_BIN")
    if given:
        return pathlib.Path(given)
    metadata = json.loads(
        subprocess.run(
            ["cargo", "metadata", "--format-version", "1", "--no-deps"],
            cwd=REPO,
            check=True,
            capture_output=True,
            text=True,
        ).stdout
    )
    subprocess.run(["cargo", "build", "-q", "-p", "atv-cli"], cwd=REPO, check=True)
    return pathlib.Path(metadata["target_directory"]) / "debug" / "atv"


@pytest.fixture(scope="session")
def cli(atv_bin):
    """Runs `atv ARGS...` and returns its stdout; fails the test on a non-zero exit."""

    def run(*args):
        done = subprocess.run(
            [str(atv_bin), *args], capture_output=True, text=True, check=False
        )
        assert done.returncode == 0, done.stderr
        return done.stdout

    return run
