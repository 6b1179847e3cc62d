# SPDX-License-Identifier: MIT
"""A GNSS graph built in Python (pseudorange, Doppler, CV, SMM, clock factors) gives the solution the
same graph built with the C++ API gives (tests/python/graph_reference.cpp, through a text file)."""
import os
import subprocess

import numpy as np
import pytest

import canyon

EPOCHS, SATS, GPS = 12, 7, 0


def scenario(seed=7):
    """A receiver walking east at 1.2 m/s, satellites ~20 000 km away, noisy pseudoranges and rates."""
    rng = np.random.default_rng(seed)
    p0 = np.array([-2418000.0, 5386000.0, 2405000.0])
    up = p0 / np.linalg.norm(p0)
    east = np.cross([0, 0, 1.0], up)
    east /= np.linalg.norm(east)
    truth = [p0 + 1.2 * k * east for k in range(EPOCHS)]
    dirs = rng.normal(size=(SATS, 3)) + 2.0 * up
    dirs /= np.linalg.norm(dirs, axis=1)[:, None]
    sat = p0 + 2.0e7 * dirs
    sat_v = rng.normal(scale=2000.0, size=(SATS, 3))
    meas = []
    for k in range(EPOCHS):
        for s in range(SATS):
            sp = sat[s] + k * sat_v[s]
            los = (sp - truth[k]) / np.linalg.norm(sp - truth[k])
            sagnac = 7.2921151467e-5 / 299792458.0 * (sp[0] * truth[k][1] - sp[1] * truth[k][0])  # Earth rotation
            rho = np.linalg.norm(sp - truth[k]) + sagnac + 30.0 + rng.normal(scale=3.0)
            if s == 0 and k == 5:
                rho += 80.0  # one outlier for the Huber kernel
            rate = los @ (sat_v[s] - 1.2 * east) + 0.1 + rng.normal(scale=0.1)
            meas.append((k, sp, rho, sat_v[s], rate))
    return truth, meas


def describe(truth, meas):
    """The graph as graph_reference.cpp reads it; the same order the Python graph adds the factors."""
    lines = []
    for k, p in enumerate(truth):
        q = p + 5.0  # initial values off the truth
        lines.append(f"init {k} {GPS} {q[0]!r} {q[1]!r} {q[2]!r} 0.0 0.0 0.0 0.0 0.0")
    for k, sp, rho, sv, rate in meas:
        lines.append(f"pr {k} {GPS} {rho!r} {sp[0]!r} {sp[1]!r} {sp[2]!r} 3.0")
    for k, sp, rho, sv, rate in meas:
        lines.append(f"dop {k} {GPS} {rate!r} {sp[0]!r} {sp[1]!r} {sp[2]!r} {sv[0]!r} {sv[1]!r} {sv[2]!r} 0.2")
    for k in range(EPOCHS - 1):
        lines += [f"cv {k} {k + 1} 1.0 0.5", f"smm {k} {k + 1} 1.0 0.3", f"clk {k} {k + 1} {GPS} 1.0 3.0",
                  f"drift {k} {k + 1} 0.3"]
    return "\n".join(lines) + "\n"


def build_python(truth, meas, arrays=True):
    """The graph of `describe`: with the array forms (N factors a call) or one factor a call."""
    g, v = canyon.FactorGraph(), canyon.Values()
    ids = np.arange(EPOCHS)
    v.insert_many("Position", ids, np.array(truth) + 5.0)
    v.insert_many("Velocity", ids, np.zeros((EPOCHS, 3)))
    v.insert_many("ClockBias", ids * 8 + GPS, np.zeros(EPOCHS))
    v.insert_many("ClockDrift", ids, np.zeros(EPOCHS))
    ep = np.array([m[0] for m in meas])
    sp = np.array([m[1] for m in meas])
    sv = np.array([m[3] for m in meas])
    huber = canyon.RobustKernel.huber(1.345)
    cv, smm = canyon.Noise.isotropic(0.5, 3), canyon.Noise.isotropic(0.3, 3)
    if arrays:
        g.add_pseudoranges(ep, ep * 8 + GPS, [m[2] for m in meas], sp, np.full(len(meas), 3.0), huber,
                           systems=np.full(len(meas), GPS))
        g.add_dopplers(ep, np.full(len(meas), GPS), [m[4] for m in meas], sp, sv, np.full(len(meas), 0.2))
        g.add_motion(ids[:-1], ids[1:], np.ones(EPOCHS - 1), cv=cv, smm=smm)
        g.add_clock_models(ids[:-1], ids[1:], np.full(EPOCHS - 1, GPS), np.ones(EPOCHS - 1), 3.0, 0.3)
        return g, v
    P, V, D = canyon.PositionKey, canyon.VelocityKey, canyon.ClockDriftKey
    for k, sat, rho, _, _ in meas:
        g.add_pseudorange(P(k), canyon.clock_bias_key(k, GPS), rho, sat, 3.0, huber, system=GPS)
    for k, sat, _, sat_v, rate in meas:
        g.add_doppler(P(k), V(k), D(k), rate, sat, sat_v, 0.2, system=GPS)
    for k in range(EPOCHS - 1):
        g.add_constant_velocity(P(k), P(k + 1), V(k), V(k + 1), 1.0, cv)
        g.add_smoothness(V(k), V(k + 1), 1.0, smm)
        g.add_clock_bias(canyon.clock_bias_key(k, GPS), canyon.clock_bias_key(k + 1, GPS), D(k), D(k + 1), 1.0, 3.0)
        g.add_between(D(k), D(k + 1), 0.0, canyon.Noise.isotropic(0.3, 1))
    return g, v


@pytest.mark.parametrize("arrays", [True, False], ids=["array_forms", "one_factor_a_call"])
def test_python_graph_equals_cpp_graph(tmp_path, arrays):
    reference = os.environ.get("CANYON_GRAPH_REFERENCE")
    if not reference:
        pytest.skip("CANYON_GRAPH_REFERENCE (graph_reference) not given")
    truth, meas = scenario()
    (tmp_path / "graph.txt").write_text(describe(truth, meas))
    out = subprocess.run([reference, str(tmp_path / "graph.txt")], check=True, capture_output=True, text=True).stdout
    lines = out.split("\n")
    _, initial, final, iterations = lines[0].split()
    cpp = np.array([[float(x) for x in line.split()[1:]] for line in lines[1:] if line])

    g, v = build_python(truth, meas, arrays)
    assert len(g) == 2 * len(meas) + 4 * (EPOCHS - 1)
    assert abs(g.error(v) - float(initial)) <= 1e-9 * float(initial)
    summary = canyon.optimize_levenberg_marquardt(g, v)
    assert summary.converged(), summary.report()
    assert len(summary.iterations) == int(iterations)
    assert abs(summary.final_cost - float(final)) <= 1e-9 * max(1.0, float(final))
    ids = np.arange(EPOCHS)
    py = np.hstack([v.get_many("Position", ids), v.get_many("Velocity", ids),
                    np.array([v.at(canyon.clock_bias_key(k, GPS)) for k in ids]), v.get_many("ClockDrift", ids)])
    assert np.max(np.abs(py[:, :3] - cpp[:, :3])) < 1e-6  # m
    assert np.max(np.abs(py[:, 3:] - cpp[:, 3:])) < 1e-6
    # and the solution is near the truth: the graph is what the test meant
    assert np.max(np.linalg.norm(py[:, :3] - np.array(truth), axis=1)) < 15.0


def test_marginals_of_a_prior_are_its_covariance():
    g, v = canyon.FactorGraph(), canyon.Values()
    cov = np.array([[4.0, 1.0, 0.0], [1.0, 2.0, 0.5], [0.0, 0.5, 1.0]])
    g.add_prior(canyon.PositionKey(0), [1.0, 2.0, 3.0], canyon.Noise.covariance(cov))
    g.add_prior(canyon.ClockBiasKey(0), 10.0, canyon.Noise.isotropic(2.0, 1))
    v.insert(canyon.PositionKey(0), [0.0, 0.0, 0.0])
    v.insert(canyon.ClockBiasKey(0), 0.0)
    s = canyon.optimize_gauss_newton(g, v)
    assert np.allclose(v.at(canyon.PositionKey(0)), [1.0, 2.0, 3.0], atol=1e-9)
    assert s.final_cost < 1e-18
    m = canyon.Marginals(g, v)
    assert np.allclose(m.covariance(canyon.PositionKey(0)), cov, atol=1e-12)
    assert np.allclose(m.covariance(canyon.ClockBiasKey(0)), [[4.0]], atol=1e-12)


def test_keys_values_and_kernels():
    k = canyon.PositionKey(17)
    assert repr(k) == "PositionKey(17)" and str(k) == "Position(17)" and k == canyon.PositionKey(17)
    assert canyon.PositionKey.dim == 3 and canyon.ClockDriftKey.dim == 1
    assert canyon.clock_bias_key(5, 3) == canyon.ClockBiasKey(43)
    v = canyon.Values()
    v[k] = [1.0, 2.0, 3.0]
    v[k] = np.array([4.0, 5.0, 6.0])
    assert list(v[k]) == [4.0, 5.0, 6.0] and k in v and len(v) == 1 and v.dim == 3
    assert list(v.ids("Position")) == [17]
    v.erase(k)
    assert k not in v
    huber = canyon.RobustKernel.huber(1.0)
    assert huber.rho(0.25) == 0.25 and abs(huber.rho(4.0) - 3.0) < 1e-15  # 2k√s − k²
    assert canyon.RobustKernel.parse("cauchy:2").kind == "cauchy"


def test_release_of_the_gil_lets_threads_solve():
    import threading
    truth, meas = scenario(11)
    results = []

    def solve():
        g, v = build_python(truth, meas)
        results.append(canyon.optimize_levenberg_marquardt(g, v).final_cost)

    threads = [threading.Thread(target=solve) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(results) == 2 and results[0] == results[1]
