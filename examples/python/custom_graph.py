#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Builds a GNSS factor graph by hand from a log's prepared measurements: pseudorange (eqs. (3)-(4))
and Doppler (eqs. (5)-(7)) factors with a Cauchy kernel, constant-velocity (eqs. (14)-(15)) and
smoothness (eqs. (16)-(18)) factors and a clock model between epochs; solves it with
Levenberg-Marquardt and prints the summary and the last position's marginal covariance.

    python3 examples/python/custom_graph.py [LOG NAV] [--epochs N]
"""
import argparse
import pathlib

import numpy as np

import canyon

DATA = pathlib.Path(__file__).resolve().parents[2] / "data"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("files", nargs="*", help="LOG NAV (default: the simulated campus walk)")
    ap.add_argument("--epochs", type=int, default=60)
    a = ap.parse_args()
    log, nav = a.files if len(a.files) == 2 else (DATA / "sim/campus/gnss_log.txt", DATA / "nagoya-septentrio-static/base.nav")
    epochs, meas = canyon.prepare(log=log, nav=nav)
    n = min(a.epochs, len(epochs["gps_tow"]))
    graph, values = canyon.FactorGraph(), canyon.Values()
    kernel = canyon.RobustKernel.cauchy(2.0)
    P, V, D = canyon.PositionKey, canyon.VelocityKey, canyon.ClockDriftKey
    for k in range(n):
        m = meas["epoch"] == k
        sat = np.column_stack([meas["sat_x_m"][m], meas["sat_y_m"][m], meas["sat_z_m"][m]])
        sat_v = np.column_stack([meas["sat_vx_mps"][m], meas["sat_vy_mps"][m], meas["sat_vz_mps"][m]])
        rho, systems = meas["corrected_pseudorange_m"][m], meas["system"][m]
        p0 = np.array([epochs["x_m"][k], epochs["y_m"][k], epochs["z_m"][k]])  # single-point start
        values.insert(P(k), p0)
        values.insert(V(k), np.zeros(3))
        values.insert(D(k), 0.0)
        for s in np.unique(systems):  # one receiver clock bias per constellation
            own = systems == s
            values.insert(canyon.clock_bias_key(k, int(s)), float(np.median(rho[own] - np.linalg.norm(sat[own] - p0, axis=1))))
            for i in np.flatnonzero(own):
                graph.add_pseudorange(P(k), canyon.clock_bias_key(k, int(s)), rho[i], sat[i], meas["sigma_m"][m][i],
                                      kernel, system=int(s))
        rate = meas["corrected_range_rate_mps"][m]
        for i in np.flatnonzero(np.isfinite(rate)):
            graph.add_doppler(P(k), V(k), D(k), rate[i], sat[i], sat_v[i], meas["range_rate_sigma_mps"][m][i], kernel,
                              system=int(systems[i]))
        if k > 0:
            dt = epochs["gps_tow"][k] - epochs["gps_tow"][k - 1]
            graph.add_constant_velocity(P(k - 1), P(k), V(k - 1), V(k), dt, canyon.Noise.isotropic(0.5, 3))
            graph.add_smoothness(V(k - 1), V(k), dt, canyon.Noise.diagonal([0.3, 0.3, 0.1]))
            for s in np.intersect1d(np.unique(meas["system"][meas["epoch"] == k - 1]), np.unique(systems)):
                graph.add_clock_bias(canyon.clock_bias_key(k - 1, int(s)), canyon.clock_bias_key(k, int(s)), D(k - 1),
                                     D(k), dt, 3.0 * np.sqrt(dt))
            graph.add_between(D(k - 1), D(k), 0.0, canyon.Noise.isotropic(0.3 * np.sqrt(dt), 1))
    settings = canyon.OptimizerSettings()
    settings.max_iterations = 50
    summary = canyon.optimize_levenberg_marquardt(graph, values, settings)
    print(summary.report())
    last = P(n - 1)
    print(f"{last}: {values.at(last)} (ECEF, m)")
    print("marginal covariance (m^2):")
    print(canyon.Marginals(graph, values).covariance(last))


if __name__ == "__main__":
    main()
