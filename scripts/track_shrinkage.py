#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""How much a track's motion shrinks against the truth's.

    scripts/track_shrinkage.py TRUTH.csv NAME=TRACK.csv [NAME=TRACK.csv ...]

TRUTH.csv: canyon's truth (gps_time_s,lat_deg,lon_deg,height_m,vel_e_mps,vel_n_mps,vel_u_mps, as
`canyon simulate` writes it). TRACK.csv: canyon's solution CSV written with the truth (`canyon compare
--out DIR`: DIR/tracks/METHOD.csv), whose error_e_m/error_n_m columns are track minus truth in ENU at
the truth, so the track's horizontal displacement over a window is the truth's plus the change of the
error. For each window w (5, 10, 30 s) over every pair of epochs w apart where the truth moved at
least 0.25 m/s on average:

  along = Σ Δtrack·Δtruth / Σ |Δtruth|²   the least-squares scale that maps the truth's displacement
                                           onto the track's (1: no shrinkage; what a stride scale
                                           fitted to the track's displacements is multiplied by)
  cross = √(mean (Δtrack·n)²) / mean |Δtruth|   the motion across the truth's direction n, relative
  length = Σ |Δtrack| / Σ |Δtruth|

and, from the track's velocity columns (vx_mps.. in ECEF, rotated to ENU at the truth), over the
epochs where the truth moves at least 0.25 m/s: `along` the least-squares scale of the truth's
horizontal velocity onto the track's, `speed` Σ |v_track| / Σ |v_truth| (and the median of the
per-epoch ratio).
Standard library only; prints one line per track and window.
"""

import csv
import math
import sys

WINDOWS_S = (5, 10, 30)
MIN_SPEED_MPS = 0.25


def read_truth(path):
    rows = {}
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            t = round(float(r["gps_time_s"]), 3)
            rows[t] = (float(r["lat_deg"]), float(r["lon_deg"]), float(r["vel_e_mps"]), float(r["vel_n_mps"]))
    return rows


def enu_of(truth):
    """Local East/North (m) of every truth epoch about the first (WGS-84 radii of curvature)."""
    a, e2 = 6378137.0, 6.69437999014e-3
    t0 = min(truth)
    lat0 = math.radians(truth[t0][0])
    lon0 = math.radians(truth[t0][1])
    w = math.sqrt(1.0 - e2 * math.sin(lat0) ** 2)
    rn, rm = a / w, a * (1.0 - e2) / w ** 3
    return {t: ((math.radians(v[1]) - lon0) * rn * math.cos(lat0), (math.radians(v[0]) - lat0) * rm)
            for t, v in truth.items()}


def read_track(path):
    """gps time (week·604800 + tow) -> (error E, error N, vx, vy, vz) for rows with an error."""
    out = {}
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            if not r.get("error_e_m") or not r.get("error_n_m"):
                continue
            t = round(int(r["gps_week"]) * 604800 + float(r["gps_tow"]), 3)
            v = tuple(float(r[k]) if r[k] else math.nan for k in ("vx_mps", "vy_mps", "vz_mps"))
            out[t] = (float(r["error_e_m"]), float(r["error_n_m"])) + v
    return out


def window_stats(truth_en, track, w):
    num = den = cross2 = dist_truth = dist_track = 0.0
    n = 0
    for t, err0 in track.items():
        t1 = round(t + w, 3)
        if t1 not in track or t not in truth_en or t1 not in truth_en:
            continue
        dtx, dty = truth_en[t1][0] - truth_en[t][0], truth_en[t1][1] - truth_en[t][1]
        dlen = math.hypot(dtx, dty)
        if dlen < MIN_SPEED_MPS * w:
            continue
        err1 = track[t1]
        dx, dy = dtx + err1[0] - err0[0], dty + err1[1] - err0[1]
        num += dx * dtx + dy * dty
        den += dlen * dlen
        cross2 += ((dx * -dty + dy * dtx) / dlen) ** 2
        dist_truth += dlen
        dist_track += math.hypot(dx, dy)
        n += 1
    if n == 0:
        return None
    return num / den, math.sqrt(cross2 / n) / (dist_truth / n), dist_track / dist_truth, n


def velocity_stats(truth, track):
    num = den = speed = speed_truth = 0.0
    ratios = []
    for t, row in track.items():
        if t not in truth or not all(math.isfinite(x) for x in row[2:]):
            continue
        lat, lon, ve_t, vn_t = truth[t]
        s = math.hypot(ve_t, vn_t)
        if s < MIN_SPEED_MPS:
            continue
        la, lo = math.radians(lat), math.radians(lon)
        vx, vy, vz = row[2:]
        ve = -math.sin(lo) * vx + math.cos(lo) * vy
        vn = -math.sin(la) * math.cos(lo) * vx - math.sin(la) * math.sin(lo) * vy + math.cos(la) * vz
        num += ve * ve_t + vn * vn_t
        den += s * s
        ratios.append(math.hypot(ve, vn) / s)
        speed += math.hypot(ve, vn)
        speed_truth += s
    if not ratios:
        return None
    ratios.sort()
    return num / den, ratios[len(ratios) // 2], speed / speed_truth, len(ratios)


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    truth = read_truth(argv[1])
    truth_en = enu_of(truth)
    for spec in argv[2:]:
        name, _, path = spec.partition("=")
        track = read_track(path)
        for w in WINDOWS_S:
            s = window_stats(truth_en, track, w)
            if s:
                print(f"{name:<30} window {w:>2} s: along {s[0]:.3f}  cross {s[1]:.3f}  length {s[2]:.3f}  ({s[3]} pairs)")
        v = velocity_stats(truth, track)
        if v:
            print(f"{name:<30} velocity    : along {v[0]:.3f}  speed {v[2]:.3f} (median ratio {v[1]:.3f})  ({v[3]} epochs)")


if __name__ == "__main__":
    main(sys.argv)
