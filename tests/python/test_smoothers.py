# SPDX-License-Identifier: MIT
"""The streaming smoothers stepping through a log epoch by epoch (the prepared measurements of the
simulated campus walk): the incremental smoother ends at the batch optimum of the same graph, the
fixed-lag smoother marginalises what leaves its window and stays near it."""
import numpy as np
import pytest

import canyon

P, V, D = canyon.PositionKey, canyon.VelocityKey, canyon.ClockDriftKey


@pytest.fixture(scope="module")
def prepared(campus):
    epochs, meas = canyon.prepare(log=campus["log"], nav=campus["nav"])
    return epochs, meas


def epoch_graph(k, epochs, meas, previous):
    """The factors and new variables of epoch k (pseudorange, Doppler, CV, SMM, clock model)."""
    g, v = canyon.FactorGraph(), canyon.Values()
    m = meas["epoch"] == k
    sat = np.column_stack([meas["sat_x_m"][m], meas["sat_y_m"][m], meas["sat_z_m"][m]])
    p0 = np.array([epochs["x_m"][k], epochs["y_m"][k], epochs["z_m"][k]])
    if not np.all(np.isfinite(p0)):
        p0 = previous
    systems = meas["system"][m]
    rho = meas["corrected_pseudorange_m"][m]
    v.insert(P(k), p0)
    vel = np.array([epochs["vx_mps"][k], epochs["vy_mps"][k], epochs["vz_mps"][k]])
    v.insert(V(k), vel if np.all(np.isfinite(vel)) else np.zeros(3))
    drift = epochs["clock_drift_mps"][k]
    v.insert(D(k), drift if np.isfinite(drift) else 0.0)
    for s in np.unique(systems):
        mine = systems == s
        v.insert(canyon.clock_bias_key(k, int(s)), float(np.median(rho[mine] - np.linalg.norm(sat[mine] - p0, axis=1))))
    cauchy = canyon.RobustKernel.cauchy(2.0)
    g.add_pseudoranges(np.full(m.sum(), k), 8 * k + systems, rho, sat, meas["sigma_m"][m], cauchy, systems=systems)
    r = np.isfinite(meas["corrected_range_rate_mps"][m]) & np.isfinite(meas["range_rate_sigma_mps"][m])
    sat_v = np.column_stack([meas["sat_vx_mps"][m], meas["sat_vy_mps"][m], meas["sat_vz_mps"][m]])
    g.add_dopplers(np.full(r.sum(), k), systems[r], meas["corrected_range_rate_mps"][m][r], sat[r], sat_v[r],
                   meas["range_rate_sigma_mps"][m][r], cauchy)
    if k > 0:
        dt = epochs["gps_tow"][k] - epochs["gps_tow"][k - 1]
        g.add_motion([k - 1], [k], [dt], cv=canyon.Noise.isotropic(0.5, 3), smm=canyon.Noise.isotropic(0.3, 3))
        before = np.unique(meas["system"][meas["epoch"] == k - 1])
        for s in np.intersect1d(before, np.unique(systems)):
            g.add_clock_bias(canyon.clock_bias_key(k - 1, int(s)), canyon.clock_bias_key(k, int(s)), D(k - 1), D(k), dt,
                             3.0 * np.sqrt(dt))
        g.add_between(D(k - 1), D(k), 0.0, canyon.Noise.isotropic(0.3 * np.sqrt(dt), 1))
    return g, v, p0


def stream(smoother, prepared):
    """Streams every epoch into `smoother`; returns the whole graph and its initial values for a batch solve."""
    epochs, meas = prepared
    batch_g, batch_v = canyon.FactorGraph(), canyon.Values()
    previous = None
    for k in range(len(epochs["gps_tow"])):
        g, v, p0 = epoch_graph(k, epochs, meas, previous)
        smoother.update(g, v, float(epochs["gps_tow"][k]))
        assert len(g) == 0, "update() takes the factors over"
        g2, _, _ = epoch_graph(k, epochs, meas, previous)
        batch_g.absorb(g2)
        for kind in ("Position", "Velocity", "ClockDrift", "ClockBias"):
            ids = v.ids(kind)
            batch_v.insert_many(kind, ids, v.get_many(kind, ids))
        previous = p0
    return batch_g, batch_v


def positions(source, n):
    return np.array([source.estimate(P(k)) for k in range(n)])


def test_incremental_smoother_ends_at_the_batch_optimum(prepared):
    n = len(prepared[0]["gps_tow"])
    s = canyon.IncrementalSmoother()
    g, v = stream(s, prepared)
    assert s.num_variables == len(v) and s.num_factors == len(g)
    s.finish()
    summary = canyon.optimize_levenberg_marquardt(g, v)
    assert summary.converged(), summary.report()
    batch = v.get_many("Position", np.arange(n))
    streamed = positions(s, n)
    assert np.max(np.linalg.norm(streamed - batch, axis=1)) < 0.01  # m
    assert np.allclose(s.estimate_all().get_many("Position", np.arange(n)), streamed, atol=1e-6)
    cov = s.marginal_covariance(P(n - 1))
    assert cov.shape == (3, 3) and np.all(np.linalg.eigvalsh(cov) > 0)


def test_fixed_lag_smoother_marginalises_and_stays_near_the_batch(prepared):
    n = len(prepared[0]["gps_tow"])
    settings = canyon.FixedLagSmootherSettings()
    settings.lag_s = 10.0
    s = canyon.FixedLagSmoother(settings)
    left = []
    s.set_marginalization_callback(lambda values: left.extend(values.ids("Position")))
    g, v = stream(s, prepared)
    assert s.num_marginalized > 0 and len(left) > n - 20
    assert not s.exists(P(0)) and s.exists(P(n - 1))
    canyon.optimize_levenberg_marquardt(g, v)
    # the newest epoch: the window holds what the batch solution knows about it but the far past
    last = np.linalg.norm(s.estimate(P(n - 1)) - v.at(P(n - 1)))
    assert last < 0.5, f"fixed-lag estimate of the last epoch {last:.3f} m from the batch"
