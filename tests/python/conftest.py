# SPDX-License-Identifier: MIT
"""Shared fixtures of the Python tests: the bundled data, the canyon tool and the C++ graph program,
all passed in by ctest through environment variables (tests/python/CMakeLists.txt)."""
import csv
import math
import os
import pathlib

import pytest


def _env_path(name):
    value = os.environ.get(name)
    return pathlib.Path(value) if value else None


@pytest.fixture(scope="session")
def data_dir():
    d = _env_path("CANYON_DATA_DIR") or pathlib.Path(__file__).resolve().parents[2] / "data"
    assert d.is_dir(), f"bundled data not found at {d}"
    return d


@pytest.fixture(scope="session")
def campus(data_dir):
    """The simulated campus walk: GnssLogger log with IMU rows, navigation file, truth."""
    d = data_dir / "sim" / "campus"
    return {"log": d / "gnss_log.txt", "nav": data_dir / "nagoya-septentrio-static" / "base.nav",
            "truth": d / "ground_truth.csv", "steps": d / "steps.csv"}


@pytest.fixture(scope="session")
def pixel5(data_dir):
    """The GSDC 2021 Pixel 5 drive: RINEX observations (decompressed by the build) and navigation."""
    obs = _env_path("CANYON_PIXEL5_OBS") or data_dir / "gsdc2021-pixel5" / "Pixel5_GnssLog.21o.xz"
    return {"obs": obs, "nav": data_dir / "gsdc-excerpts" / "rinex" / "nav" / "brdc1180.21n",
            "truth": data_dir / "gsdc2021-pixel5" / "ground_truth.csv",
            "nav_2020": data_dir / "gsdc2021-pixel5" / "MTV" / "2020-05-14-US-MTV-1" / "hour1350.20n"}


@pytest.fixture(scope="session")
def tool():
    t = _env_path("CANYON_TOOL")
    if t is None:
        pytest.skip("CANYON_TOOL (the canyon tool) not given")
    return t


def read_csv(path):
    """A CSV file as (header, rows of str)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def cell(value, decimals):
    """A number as canyon's CsvWriter writes it with `decimals` (None: an integer); NaN is empty."""
    if isinstance(value, str):
        return value
    if decimals is None:
        return str(int(value))
    v = float(value)
    return "" if math.isnan(v) else f"{v:.{decimals}f}"
