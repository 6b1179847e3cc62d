#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Runs FGO-CV-SMM and FGO-PDR-CV-SMM on a GnssLogger log (default: the bundled simulated campus walk)
and compares their tracks with the ground truth; plots tracks and errors when matplotlib is installed.

    python3 examples/python/fgo_gnss_logger.py [LOG NAV TRUTH] [--plot out.png]
"""
import argparse
import pathlib

import numpy as np

import canyon

DATA = pathlib.Path(__file__).resolve().parents[2] / "data"


def enu(track_x, track_y, track_z, lat_deg, lon_deg, origin):
    """East and north (m) of ECEF points from `origin` (ECEF), in the frame at (lat_deg, lon_deg)."""
    lat, lon = np.radians(lat_deg), np.radians(lon_deg)
    d = np.column_stack([track_x, track_y, track_z]) - origin
    east = -np.sin(lon) * d[:, 0] + np.cos(lon) * d[:, 1]
    north = -np.sin(lat) * np.cos(lon) * d[:, 0] - np.sin(lat) * np.sin(lon) * d[:, 1] + np.cos(lat) * d[:, 2]
    return east, north


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("files", nargs="*", help="LOG NAV TRUTH (default: data/sim/campus)")
    ap.add_argument("--plot", help="write the figure to this file (default: show it)")
    a = ap.parse_args()
    log, nav, truth_file = (a.files if len(a.files) == 3 else
                            [DATA / "sim/campus/gnss_log.txt", DATA / "nagoya-septentrio-static/base.nav",
                             DATA / "sim/campus/ground_truth.csv"])
    truth = canyon.read_truth(truth_file)
    origin = np.array([truth["x_m"][0], truth["y_m"][0], truth["z_m"][0]])
    lat0, lon0 = truth["lat_deg"][0], truth["lon_deg"][0]
    te, tn = enu(truth["x_m"], truth["y_m"], truth["z_m"], lat0, lon0, origin)
    by_tow = {round(t, 3): i for i, t in enumerate(truth["gps_tow"])}
    results = {}
    for method in ("FGO-CV-SMM", "FGO-PDR-CV-SMM"):
        track, summary = canyon.run(method, log=log, nav=nav)
        e, n = enu(track["x_m"], track["y_m"], track["z_m"], lat0, lon0, origin)
        idx = np.array([by_tow.get(round(t, 3), -1) for t in track["gps_tow"]])
        ok = (idx >= 0) & np.isfinite(e)
        err = np.hypot(e[ok] - te[idx[ok]], n[ok] - tn[idx[ok]])
        results[method] = (track["gps_tow"][ok], e, n, err)
        print(f"{method:15s} {summary['epochs']} epochs, solved in {summary['solve_s']:.3f} s: "
              f"horizontal RMSE {np.sqrt(np.mean(err ** 2)):.2f} m, max {err.max():.2f} m")
    try:
        import matplotlib
        if a.plot:
            matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no plot (apt-get install python3-matplotlib)")
        return
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 5))
    ax1.plot(te, tn, "k-", lw=2, label="truth")
    for method, (t, e, n, err) in results.items():
        ax1.plot(e, n, ".-", ms=2, label=method)
        ax2.plot(t - t[0], err, label=method)
    ax1.set(xlabel="east (m)", ylabel="north (m)", aspect="equal", title="tracks")
    ax2.set(xlabel="time (s)", ylabel="horizontal error (m)", title="errors")
    ax1.legend()
    ax2.legend()
    if a.plot:
        fig.savefig(a.plot, dpi=100)
        print(f"wrote {a.plot}")
    else:
        plt.show()


if __name__ == "__main__":
    main()
