# SPDX-License-Identifier: MIT
"""The readers from Python against the files themselves and the values the C++ test suite asserts
(tests/io): row counts, first and last records, ECEF of the truth."""
import math

import numpy as np

import canyon
from conftest import read_csv


def log_column(path, record, name):
    """The values of column `name` of the `record` rows of a GnssLogger log, read here as text."""
    header, out = None, []
    with open(path) as f:
        for line in f:
            if line.startswith(f"# {record},"):
                header = line[2:].strip().split(",")
            elif line.startswith(f"{record},"):
                out.append(float(line.strip().split(",")[header.index(name)]))
    return out


def test_rinex_obs_pixel5_as_the_cpp_reader(pixel5):
    t = canyon.read_rinex_obs(pixel5["obs"])
    # tests/io/rinex_obs_test.cpp: 1985 epochs; G05 1C of the first epoch 23738869.070 m, -16670.847
    # cycles, 3433.068 Hz, 33.400 dB-Hz; R09 1C of the first epoch without a pseudorange, channel -2
    assert len(np.unique(t["epoch"])) == 1985
    n = len(t["sat"])
    assert all(len(t[c]) == n for c in t)
    first = t["epoch"] == 0
    g05 = first & (t["sat"] == "G05") & (t["signal"] == "1C")
    assert g05.sum() == 1
    assert abs(t["pseudorange_m"][g05][0] - 23738869.070) < 1e-3
    assert abs(t["carrier_phase_cycles"][g05][0] - -16670.847) < 1e-3
    assert abs(t["doppler_hz"][g05][0] - 3433.068) < 1e-3
    assert abs(t["cn0_dbhz"][g05][0] - 33.400) < 1e-3
    r09 = first & (t["sat"] == "R09") & (t["signal"] == "1C")
    assert math.isnan(t["pseudorange_m"][r09][0])
    assert t["glonass_channel"][r09][0] == -2
    assert abs(t["carrier_frequency_hz"][r09][0] - (1602e6 - 2 * 0.5625e6)) < 1e-3
    g06 = (t["epoch"] == 1984) & (t["sat"] == "G06") & (t["signal"] == "5X")
    assert abs(t["carrier_phase_cycles"][g06][0] - 4644591.295) < 1e-3
    assert t["pseudorange_m"].dtype == np.float64 and t["sat"].dtype.kind == "U"


def test_gnss_log_campus_against_its_raw_rows(campus):
    t = canyon.read_gnss_log(campus["log"])
    cn0 = log_column(campus["log"], "Raw", "Cn0DbHz")
    # every Raw row of the simulated log is one measurement, its C/N0 as written; 301 epochs (README)
    assert len(t["sat"]) == len(cn0)
    assert len(np.unique(t["epoch"])) == 301
    assert math.isclose(float(np.sum(t["cn0_dbhz"])), math.fsum(cn0), rel_tol=1e-12)
    assert np.all(np.diff(t["gps_tow"]) >= 0)


def test_rinex_nav_counts_as_the_cpp_reader(pixel5, campus):
    nav = canyon.read_rinex_nav(pixel5["nav_2020"])
    assert len(nav["sat"]) == 415  # tests/io/rinex_nav_test.cpp: 415 GPS records
    assert all(s.startswith("G") for s in nav["sat"])
    base = canyon.read_rinex_nav([campus["nav"]])
    systems = {c: sum(1 for s in base["sat"] if s[0] == c) for c in "GRCJ"}
    assert systems == {"G": 13, "R": 19, "C": 32, "J": 3}  # tests/io/rinex_nav_test.cpp
    # Galileo: 67 records, I/NAV and F/NAV of the same epochs (kept apart, exact repeats dropped): as
    # many distinct (satellite, epoch) as the file's record lines have
    with open(campus["nav"]) as f:
        text = f.read().split("END OF HEADER")[1].split("\n")
    file_epochs = {(line[:3], line[4:23]) for line in text if line[:1] == "E" and line[1:3].isdigit()}
    gal = [s[0] == "E" for s in base["sat"]]
    assert len({(s, w, t) for s, w, t in zip(base["sat"][gal], base["toe_week"][gal], base["toe_tow"][gal])}) == \
        len(file_epochs) == 33
    assert set(base["kind"][[s[0] == "R" for s in base["sat"]]]) == {"glonass"}


def test_truth_against_the_file(pixel5):
    t = canyon.read_truth(pixel5["truth"])
    header, rows = read_csv(pixel5["truth"])
    assert len(t["lat_deg"]) == len(rows) == 1985
    lat, lon, h = header.index("latDeg"), header.index("lngDeg"), header.index("heightAboveWgs84EllipsoidM")
    assert np.array_equal(t["lat_deg"], [float(r[lat]) for r in rows])
    assert np.array_equal(t["lon_deg"], [float(r[lon]) for r in rows])
    assert np.array_equal(t["height_m"], [float(r[h]) for r in rows])
    # ECEF from WGS-84 geodetic (independent of canyon's conversion)
    a, f = 6378137.0, 1 / 298.257223563
    e2 = f * (2 - f)
    la, lo = math.radians(t["lat_deg"][0]), math.radians(t["lon_deg"][0])
    n = a / math.sqrt(1 - e2 * math.sin(la) ** 2)
    x = (n + t["height_m"][0]) * math.cos(la) * math.cos(lo)
    z = (n * (1 - e2) + t["height_m"][0]) * math.sin(la)
    assert abs(t["x_m"][0] - x) < 1e-6 and abs(t["z_m"][0] - z) < 1e-6


def test_imu_of_a_gnss_logger_log(campus):
    imu = canyon.read_imu(campus["log"])
    x = log_column(campus["log"], "UncalAccel", "UncalAccelXMps2")
    n_mag = len(log_column(campus["log"], "UncalMag", "UncalMagXMicroT"))
    # the Uncal* rows (preferred, as `canyon run` takes them), each sample as written
    assert len(imu["accel_mps2"]["x"]) == len(x) > 0
    assert math.isclose(float(np.sum(imu["accel_mps2"]["x"])), math.fsum(x), rel_tol=1e-12, abs_tol=1e-9)
    assert len(imu["mag_ut"]["x"]) == n_mag > 0
    assert "bias_x" in imu["accel_mps2"]
    g = np.linalg.norm(np.column_stack([imu["accel_mps2"][c] for c in "xyz"]), axis=1)
    assert 9.3 < float(np.median(g)) < 10.3  # gravity


def test_pandas_frames_when_available(campus):
    pd = __import__("pytest").importorskip("pandas")
    frame = pd.DataFrame(canyon.read_gnss_log(campus["log"]))
    assert list(frame.columns)[:5] == ["gps_week", "gps_tow", "epoch", "sat", "signal"]
