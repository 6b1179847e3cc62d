# SPDX-License-Identifier: MIT
"""canyon.simulate and canyon.pdr against `canyon simulate` and `canyon pdr` on the same inputs."""
import subprocess

import numpy as np
import pytest

import canyon
from conftest import cell, read_csv


def test_simulate_writes_what_the_tool_writes(tool, tmp_path, campus):
    mine = tmp_path / "module"
    r = canyon.simulate("campus", campus["nav"], seed=11, duration_s=30, out=mine)
    subprocess.run([str(tool), "simulate", "--preset", "campus", "--nav", str(campus["nav"]), "--seed", "11",
                    "--duration", "30", "--out", str(tmp_path / "tool")], check=True, capture_output=True)
    assert r["epochs"] == 31 and r["duration_s"] == 30
    assert sorted(p.name for p in mine.iterdir()) == sorted(p.name for p in (tmp_path / "tool").iterdir())
    for name in ("gnss_log.txt", "ground_truth.csv", "truth.csv", "steps.csv"):
        assert (mine / name).read_bytes() == (tmp_path / "tool" / name).read_bytes(), name
    truth = canyon.read_truth(mine / "truth.csv")
    assert np.allclose(truth["lat_deg"], r["truth"]["lat_deg"], rtol=0, atol=1e-9)


def test_simulate_refuses_a_bad_preset(campus):
    with pytest.raises(canyon.Error, match="no-such-preset"):
        canyon.simulate("no-such-preset", campus["nav"])


def test_pdr_steps_equal_the_tool(tool, tmp_path, campus):
    steps, summary = canyon.pdr(campus["log"])
    out = tmp_path / "steps.csv"
    subprocess.run([str(tool), "pdr", "--imu", str(campus["log"]), "--out", str(out)], check=True, capture_output=True)
    header, rows = read_csv(out)
    assert header == list(steps)
    assert len(rows) == len(steps["t_s"]) == summary["steps"] + summary["suppressed"]
    for j, (name, decimals) in enumerate([("t_s", 3), ("gps_week", None), ("gps_tow", 3), ("length_m", 3),
                                          ("heading_deg", 2), ("feature", 6), ("stationary", None)]):
        theirs = [r[j] for r in rows]
        if name == "heading_deg":  # the tool rounds to [0, 360) at 2 decimals
            d = np.abs(np.array([float(x) for x in theirs]) - steps[name])
            assert np.all(np.minimum(d, 360.0 - d) <= 0.005 + 1e-9)
        else:
            assert [cell(v, decimals) for v in steps[name]] == theirs, name
    # the walk of the campus scenario has 545 true steps (data/sim/campus/README.md)
    assert abs(summary["steps"] - 545) <= 30
