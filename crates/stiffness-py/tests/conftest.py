"""Shared fixtures: the repository, the command-line binary, a learned model.

The model tests need the `stiffness` command line (its outputs are the
reference): `cargo xtask python` passes its path in STIFFNESS_BIN.
"""

import os
import pathlib
import subprocess

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]


@pytest.fixture(scope="session")
def root():
    return ROOT


@pytest.fixture(scope="session")
def cli():
    path = os.environ.get("STIFFNESS_BIN")
    if not path:
        pytest.skip("STIFFNESS_BIN is not set (cargo xtask python sets it)")
    return pathlib.Path(path)


@pytest.fixture(scope="session")
def learned_run(cli, tmp_path_factory):
    """`stiffness learn` on fixtures/arm/planar, both model formats' folder."""
    out = tmp_path_factory.mktemp("learn") / "run"
    subprocess.run(
        [str(cli), "learn", "--demos", str(ROOT / "fixtures/arm/planar/DEMOS.csv"), "--out", str(out)],
        check=True,
        capture_output=True,
    )
    return out


@pytest.fixture(scope="session")
def model_path(learned_run):
    return learned_run / "model.cbor"


@pytest.fixture()
def rng():
    return np.random.default_rng(12345)
