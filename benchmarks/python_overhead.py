#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""The cost of using canyon from Python, measured against the C++ programs on the same work:

1. canyon.run against `canyon run --out x.csv` on the bundled GSDC Pixel 5 drive (RINEX, 1985
   epochs): wall and CPU time of the whole call (reading, SPP, solve; the tool also starts a process
   and writes its CSV), canyon.run as the first call of a new interpreter and repeated in one;
2. a 3 600-epoch GNSS graph (7 satellites an epoch: pseudorange and Doppler factors, CV, SMM and
   clock model between epochs) built from numpy arrays with the array forms and solved with
   Levenberg-Marquardt, against the same graph built and solved in C++ (tests/python/graph_reference,
   which times its build and its solve apart from reading the description).

    PYTHONPATH=build/python /usr/bin/python3 benchmarks/python_overhead.py --build build [--repeat 5]
"""
import argparse
import os
import pathlib
import resource
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "python"))
import canyon  # noqa: E402
import test_graph  # noqa: E402  (the scenario and the graph description of the graph test)


def timed(fn):
    """(wall s, CPU s) of fn(): the CPU time of this process and of the children it waited for."""
    r0, c0, t0 = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN), time.perf_counter()
    fn()
    t1, r1, c1 = time.perf_counter(), resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime + r1.ru_stime - r0.ru_utime - r0.ru_stime) + (c1.ru_utime + c1.ru_stime - c0.ru_utime - c0.ru_stime)
    return t1 - t0, cpu


FIRST_CALL = """
import resource, sys, time
import canyon
r0, t0 = resource.getrusage(resource.RUSAGE_SELF), time.perf_counter()
canyon.run(sys.argv[1], obs=sys.argv[2], nav=sys.argv[3])
r1 = resource.getrusage(resource.RUSAGE_SELF)
print(time.perf_counter() - t0, r1.ru_utime + r1.ru_stime - r0.ru_utime - r0.ru_stime)
"""


def run_overhead(build, repeat, method):
    """Wall and CPU time of `canyon run` (a new process each time) against canyon.run, both as the
    first call of a new interpreter (the import not counted) and as a repeated call in one; the
    three alternate, so that a shared machine's load falls on all alike. Medians of `repeat`."""
    obs = build / "tests" / "data" / "Pixel5_GnssLog.21o"
    nav = ROOT / "data" / "gsdc-excerpts" / "rinex" / "nav" / "brdc1180.21n"
    tool = build / "examples" / "canyon"
    tool_t, first_t, warm_t = [], [], []
    with tempfile.TemporaryDirectory() as d:
        cmd = [str(tool), "run", "--method", method, "--obs", str(obs), "--nav", str(nav), "--out", str(pathlib.Path(d) / "x.csv")]
        first = [sys.executable, "-c", FIRST_CALL, method, str(obs), str(nav)]
        canyon.run(method, obs=obs, nav=nav)  # the files in the page cache, this interpreter warm
        for _ in range(repeat):
            tool_t.append(timed(lambda: subprocess.run(cmd, check=True, capture_output=True)))
            out = subprocess.run(first, check=True, capture_output=True, text=True, env=os.environ).stdout.split()
            first_t.append((float(out[0]), float(out[1])))
            warm_t.append(timed(lambda: canyon.run(method, obs=obs, nav=nav)))
    med = [[statistics.median(x[i] for x in t) for i in (0, 1)] for t in (tool_t, first_t, warm_t)]
    print(f"canyon.run {method}, Pixel 5 drive (1985 epochs), medians of {repeat}:")
    for name, (w, c) in zip(("tool (new process)", "canyon.run, first call", "canyon.run, repeated"), med):
        print(f"  {name:24s} wall {w:.3f} s ({100 * (w - med[0][0]) / med[0][0]:+5.1f} %), "
              f"CPU {c:.3f} s ({100 * (c - med[0][1]) / med[0][1]:+5.1f} %)")


def graph_overhead(build, repeat, epochs):
    """The graph of tests/python/test_graph.py over `epochs` epochs, built with the array forms and
    solved, against graph_reference's build and solve of the same description (its third run, in a
    warm process like the interpreter's; the two alternating)."""
    test_graph.EPOCHS = epochs
    truth, meas = test_graph.scenario(3)
    reference = build / "tests" / "python" / "python_graph_reference"
    cpp, py = [], []
    with tempfile.TemporaryDirectory() as d:
        path = pathlib.Path(d) / "graph.txt"
        path.write_text(test_graph.describe(truth, meas))
        for _ in range(repeat):
            r = subprocess.run([str(reference), str(path), "3"], check=True, capture_output=True, text=True)
            f = r.stderr.split()
            cpp.append([float(f[f.index(k) + 1]) for k in ("build_s", "solve_s", "build_cpu_s", "solve_cpu_s")])
            t0, c0 = time.perf_counter(), time.process_time()
            g, v = test_graph.build_python(truth, meas)
            t1, c1 = time.perf_counter(), time.process_time()
            s = canyon.optimize_levenberg_marquardt(g, v)
            py.append([t1 - t0, time.perf_counter() - t1, c1 - c0, time.process_time() - c1])
            assert s.converged(), s.report()
    c = [statistics.median(x[i] for x in cpp) for i in range(4)]
    p = [statistics.median(x[i] for x in py) for i in range(4)]
    print(f"{epochs}-epoch graph ({len(g)} factors, {len(v)} variables, {len(s.iterations)} LM iterations), medians of "
          f"{repeat}:")
    for what, i in (("wall", 0), ("CPU", 2)):
        print(f"  {what}: Python build {p[i]:.3f} s + solve {p[i + 1]:.3f} s = {p[i] + p[i + 1]:.3f} s; C++ build "
              f"{c[i]:.3f} s + solve {c[i + 1]:.3f} s = {c[i] + c[i + 1]:.3f} s; ratio {(p[i] + p[i + 1]) / (c[i] + c[i + 1]):.2f}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=os.environ.get("BUILD", "build"), help="build directory (default: build)")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--method", default="FGO-CV-SMM")
    ap.add_argument("--epochs", type=int, default=3600)
    a = ap.parse_args()
    build = pathlib.Path(a.build).resolve()
    run_overhead(build, a.repeat, a.method)
    graph_overhead(build, a.repeat, a.epochs)


if __name__ == "__main__":
    main()
