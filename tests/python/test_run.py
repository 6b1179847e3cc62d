# SPDX-License-Identifier: MIT
"""canyon.run against `canyon run --out x.csv` on the same inputs: every cell identical to the last
written digit (the tool's CSV writer: fixed decimals per column, NaN empty)."""
import subprocess

import numpy as np
import pytest

import canyon
from conftest import cell, read_csv

# decimals of each column of the tool's track CSV (methods::solution_csv_columns; None: integer)
DECIMALS = {"gps_week": None, "gps_tow": 3, "unix_ms": None, "lat_deg": 9, "lon_deg": 9, "height_m": 3, "x_m": 3,
            "y_m": 3, "z_m": 3, "vx_mps": 3, "vy_mps": 3, "vz_mps": 3, "sigma_h_m": 3, "num_sats": None,
            "status": None, "sigma_up_m": 3}


def tool_track(tool, tmp_path, method, args):
    out = tmp_path / f"{method}.csv"
    subprocess.run([str(tool), "run", "--method", method, *map(str, args), "--out", str(out)], check=True,
                   capture_output=True)
    return read_csv(out)


def assert_same_track(track, header, rows):
    assert list(track) == header, "the track's columns are the tool's, in its order"
    assert len(track["gps_tow"]) == len(rows)
    for j, name in enumerate(header):
        mine = [cell(v, DECIMALS[name]) for v in track[name]]
        theirs = [r[j] for r in rows]
        diff = [i for i, (a, b) in enumerate(zip(mine, theirs)) if a != b]
        assert not diff, f"{name}: row {diff[0]}: module {mine[diff[0]]!r}, tool {theirs[diff[0]]!r} ({len(diff)} rows differ)"


@pytest.mark.parametrize("method", ["FGO-CV-SMM", "FGO-PDR-CV-SMM", "EKF-PDR"])
def test_run_campus_equals_the_tool(tool, tmp_path, campus, method):
    track, summary = canyon.run(method, log=campus["log"], nav=campus["nav"])
    header, rows = tool_track(tool, tmp_path, method, ["--log", campus["log"], "--nav", campus["nav"]])
    assert_same_track(track, header, rows)
    assert summary["method"] == method and summary["epochs"] == len(rows)
    assert summary["epochs_solved"] == sum(r[header.index("status")] != "no_solution" for r in rows)


def test_run_pixel5_with_config_equals_the_tool(tool, tmp_path, pixel5):
    config = {"kernel": "huber:1.5", "cv_sigma_mps": 0.25, "doppler_weight_factor": 5, "use_doppler": True}
    track, summary = canyon.run("fgo-cv", obs=pixel5["obs"], nav=[pixel5["nav"]], config=config)
    sets = ["--set", "kernel=huber:1.5", "--set", "cv_sigma_mps=0.25", "--set", "doppler_weight_factor=5",
            "--set", "use_doppler=true"]
    header, rows = tool_track(tool, tmp_path, "FGO-CV", ["--obs", pixel5["obs"], "--nav", pixel5["nav"], *sets])
    assert_same_track(track, header, rows)
    assert summary["factor_counts"]["pseudorange"] > 0
    assert "iterations" in summary["report"] or "iter" in summary["report"]
    # the configuration changed the result: the default configuration gives another track
    default, _ = canyon.run("FGO-CV", obs=pixel5["obs"], nav=pixel5["nav"])
    assert not np.allclose(default["x_m"], track["x_m"], rtol=0, atol=1e-4, equal_nan=True)


def test_compare_rows_match_separate_runs(campus):
    table, tracks = canyon.compare(log=campus["log"], nav=campus["nav"], truth=campus["truth"],
                                   methods=["WLS", "FGO-CV-SMM"])
    assert list(table["method"]) == ["WLS", "FGO-CV-SMM"]
    assert all(table["run"])
    track, _ = canyon.run("FGO-CV-SMM", log=campus["log"], nav=campus["nav"])
    assert np.array_equal(tracks["FGO-CV-SMM"]["x_m"], track["x_m"], equal_nan=True)
    # RMSE of the horizontal error against the truth, computed here from the track and the truth file
    truth = canyon.read_truth(campus["truth"])
    e = truth_errors(track, truth)
    assert abs(table["rmse_m"][1] - float(np.sqrt(np.mean(e ** 2)))) < 1e-6
    assert table["rmse_m"][1] < table["rmse_m"][0], "FGO-CV-SMM beats WLS on the campus walk"


def truth_errors(track, truth):
    """Horizontal errors (m) at the epochs the truth has a point at the same time (1 Hz both)."""
    t_truth = {round(t, 3): i for i, t in enumerate(truth["gps_tow"])}
    out = []
    for k, t in enumerate(track["gps_tow"]):
        i = t_truth.get(round(t, 3))
        if i is None or not np.isfinite(track["x_m"][k]):
            continue
        lat, lon = np.radians(truth["lat_deg"][i]), np.radians(truth["lon_deg"][i])
        d = np.array([track["x_m"][k] - truth["x_m"][i], track["y_m"][k] - truth["y_m"][i],
                      track["z_m"][k] - truth["z_m"][i]])
        east = -np.sin(lon) * d[0] + np.cos(lon) * d[1]
        north = -np.sin(lat) * np.cos(lon) * d[0] - np.sin(lat) * np.sin(lon) * d[1] + np.cos(lat) * d[2]
        out.append(np.hypot(east, north))
    return np.array(out)
