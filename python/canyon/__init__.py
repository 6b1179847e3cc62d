# SPDX-License-Identifier: MIT
"""canyon: smartphone GNSS/PDR positioning in urban canyons, from Python.

The same headers as the C++ library, compiled into one module (canyon._canyon). Tables (readers'
results, tracks, summaries) are dicts of numpy arrays, so ``pandas.DataFrame(table)`` makes a data
frame of one. Errors are raised as :class:`canyon.Error` with canyon's message (file, line, field).

Files and methods::

    track, summary = canyon.run("FGO-CV-SMM", log="gnss_log.txt", nav=["base.nav"])
    table, tracks = canyon.compare(log="gnss_log.txt", nav=["base.nav"], truth="truth.csv")
    obs = canyon.read_gnss_log("gnss_log.txt")

The factor graph (engine and the paper's factors)::

    g = canyon.FactorGraph(); v = canyon.Values()
    v.insert(canyon.PositionKey(0), [x, y, z])
    g.add_pseudorange(canyon.PositionKey(0), canyon.ClockBiasKey(0), rho, sat_pos, sigma)
    summary = canyon.optimize_levenberg_marquardt(g, v)

docs/python.md describes the whole API.
"""

import os as _os

import numpy as _numpy  # noqa: F401  (every table is numpy: imported with the package, not by the first call)

from . import _canyon
from ._canyon import *  # noqa: F401,F403  (the compiled classes and functions)
from ._canyon import Error, IndeterminateSystemError, METHODS  # noqa: F401

__all__ = [n for n in dir(_canyon) if not n.startswith("_")] + [
    "run", "compare", "prepare", "config", "simulate", "pdr", "read_rinex_nav"]


def _path(p, what):
    """The text of a path argument (str or os.PathLike); '' for None."""
    if p is None:
        return ""
    try:
        return _os.fspath(p)
    except TypeError:
        raise TypeError(f"{what}= must be a path (str or os.PathLike), got {type(p).__name__}") from None


def _paths(p, what):
    """A list of paths from one path or an iterable of them."""
    if p is None:
        return []
    if isinstance(p, (str, bytes, _os.PathLike)):
        return [_path(p, what)]
    return [_path(x, what) for x in p]


def _config_text(value):
    """A configuration value as the text `canyon run --set key=value` would give."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)  # the shortest text that reads back as the same double
    return str(value)


def _config_pairs(config):
    if config is None:
        return []
    if not hasattr(config, "items"):
        raise TypeError(f"config= must be a dict of configuration keys (docs/methods.md), got {type(config).__name__}")
    return [(str(k), _config_text(v)) for k, v in config.items()]


def _inputs(log=None, obs=None, gsdc=None, nav=None, imu=None):
    i = _canyon._Inputs()
    i.log, i.obs, i.gsdc, i.imu = _path(log, "log"), _path(obs, "obs"), _path(gsdc, "gsdc"), _path(imu, "imu")
    i.nav = _paths(nav, "nav")
    return i


def run(method, log=None, obs=None, gsdc=None, nav=None, imu=None, config=None):
    """Run one method on a recording, as ``canyon run --method METHOD ... --out x.csv``.

    Arguments:
        method: one of canyon.METHODS, any case: the paper's ("WLS", "PDR", "FGO", "EKF-PDR",
            "FGO-CV", "FGO-CV-SMM", "FGO-PDR", "FGO-PDR-SMM", "FGO-PDR-CV", "FGO-PDR-CV-SMM") and
            canyon's with carrier phase ("FGO-TDCP-CV-SMM", "FGO-PDR-TDCP-CV-SMM", docs/tdcp.md).
        log: an Android GnssLogger log (its Raw rows; its Accel/UncalAccel and Mag rows for PDR).
        obs: a RINEX 2.11/3.0x observation file (instead of log).
        gsdc: a GSDC 2022/2023 device_gnss.csv (instead of log).
        nav: a RINEX navigation file or a list of them (merged); required.
        imu: an IMU file (GSDC device_imu.csv, canyon plain CSV t_s,ax,ay,az[,mx,my,mz], or a
            GnssLogger log); default: the log's own IMU rows.
        config: a dict of configuration keys (docs/methods.md), e.g. {"profile": "paper",
            "pdr_sigma2_m2": 0.25, "kernel": "huber:1.345"}; values may be str, numbers or bool.

    Every file may be gzip or xz compressed. Input problems canyon works around are issued as
    warnings (UserWarning), bad input raises canyon.Error naming the file, line and field.

    Returns (track, summary):
        track: dict of numpy arrays, one entry per epoch, the columns of ``canyon run --out x.csv``:
            gps_week, gps_tow, unix_ms, lat_deg, lon_deg, height_m, x_m, y_m, z_m, vx_mps, vy_mps,
            vz_mps, sigma_h_m, num_sats, status, sigma_up_m (NaN where the CSV cell is empty).
        summary: dict: method, report (the solver's summary text, as ``--verbose`` prints), solve_s,
            variance_factor, covariance_scale, residual_correlation, factor_counts (dict), epochs,
            epochs_solved, epochs_suspect, integrity (text), pdr_calibration (table).
    """
    return _canyon._run(str(method), _inputs(log, obs, gsdc, nav, imu), _config_pairs(config))


def compare(log=None, obs=None, gsdc=None, nav=None, imu=None, truth=None, methods=None, config=None):
    """Run every method (or those of ``methods``) on a recording, as ``canyon compare``.

    The inputs and config as for :func:`run`; truth: a ground-truth file (GSDC ground_truth.csv,
    canyon truth CSV, smartLoc reference) for the error statistics; methods: names (any case).

    Returns (summary, tracks):
        summary: dict of numpy arrays, one entry per method: method, rmse_m, mean_m, std_m, max_m,
            availability, improvement_rmse_pct (over FGO), epochs_suspect, p50_m, p95_m,
            gsdc_score_m, rmse_up_m, mean_up_m, max_up_m, within_1sigma_ellipse,
            within_2sigma_ellipse, within_sigma_h, within_sigma_up (the columns of summary.csv;
            NaN without truth), solve_s, run (bool), note (why a method did not run).
        tracks: dict method name -> track (the columns of :func:`run`'s track).
    """
    names = [] if methods is None else [str(m) for m in ([methods] if isinstance(methods, str) else methods)]
    return _canyon._compare(names, _inputs(log, obs, gsdc, nav, imu), _config_pairs(config), _path(truth, "truth"))


def prepare(log=None, obs=None, gsdc=None, nav=None, imu=None, config=None):
    """The prepared measurements the methods' graphs are built from (SPP front end, as for :func:`run`).

    Returns (epochs, measurements):
        epochs: one row per epoch: gps_week, gps_tow, spp_status, x_m, y_m, z_m, vx_mps, vy_mps,
            vz_mps (single-point solution, ECEF), clock_drift_mps, num_used.
        measurements: one row per usable measurement: epoch (row of epochs), gps_tow, sat, signal,
            system (constellation index, for ClockBiasKey.of), spp_used, corrected_pseudorange_m
            (what |p^s - p_r| + Sagnac + clock bias should equal), sigma_m, sat_x_m .. sat_z_m,
            sat_vx_mps .. sat_vz_mps (ECEF at transmission), corrected_range_rate_mps,
            range_rate_sigma_mps, elevation_deg, cn0_dbhz.
    """
    return _canyon._prepare(_inputs(log, obs, gsdc, nav, imu), _config_pairs(config))


def config(settings=None):
    """Every configuration key with its value (str) after applying ``settings`` (a dict) to the defaults."""
    return _canyon._config(_config_pairs(settings))


def read_rinex_nav(paths):
    """The broadcast ephemerides of one RINEX navigation file or a list of them (merged).

    One row per ephemeris: sat, kind ('kepler' or 'glonass'), toe_week, toe_tow (GPST), health,
    iode (-1 for GLONASS), ura_m, sqrt_a (NaN for GLONASS).
    """
    return _canyon.read_rinex_nav(_paths(paths, "paths"))


def _wrap_path_reader(name):
    f = getattr(_canyon, name)

    def reader(path):
        return f(_path(path, "path"))

    reader.__name__ = reader.__qualname__ = name
    reader.__doc__ = f.__doc__
    return reader


for _name in ("read_gnss_log", "read_rinex_obs", "read_gsdc_device_gnss", "read_imu", "read_truth"):
    globals()[_name] = _wrap_path_reader(_name)
del _name


def simulate(preset, nav, seed=1, duration_s=None, out=None):
    """Simulate an urban-canyon pedestrian scenario, as ``canyon simulate``.

    Arguments:
        preset: "campus", "dense-urban" or "open-sky" (docs/simulator.md).
        nav: the RINEX navigation file whose satellites are simulated.
        seed: random seed (0 .. 2**64-1); duration_s: seconds (default: the preset's).
        out: a directory to write the scenario's files into (gnss_log.txt, ground_truth.csv, truth.csv,
            steps.csv, buildings.txt, scenario.txt), checked before anything is simulated; None: none.

    Returns a dict: truth (table of the true trajectory: gps_week, gps_tow, lat_deg, lon_deg,
    height_m, x_m, y_m, z_m, ve_mps, vn_mps, vu_mps), epochs, duration_s, files (written).
    """
    return _canyon._simulate(str(preset), _path(nav, "nav"), int(seed), duration_s, _path(out, "out"))


def pdr(imu, k=None):
    """Pedestrian dead reckoning alone on an IMU file, as ``canyon pdr --imu FILE``.

    Arguments:
        imu: a GnssLogger log, GSDC device_imu.csv or canyon plain IMU CSV (as :func:`read_imu`).
        k: the Weinberg constant K of eq. (10) (default: the pipeline's).

    Returns (steps, summary):
        steps: one row per step and suppressed candidate, the columns of ``canyon pdr --out``: t_s
            (from the first accelerometer sample), gps_week, gps_tow, length_m (0 for a suppressed
            candidate), heading_deg (clockwise from north, [0, 360)), feature, stationary (1:
            suppressed candidate).
        summary: dict: steps, suppressed, distance_m, k, heading_reference.
    """
    return _canyon._pdr(_path(imu, "imu"), None if k is None else float(k))
