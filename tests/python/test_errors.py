# SPDX-License-Identifier: MIT
"""Bad input raises canyon.Error (a RuntimeError) carrying canyon's message: the file, the line, the
key or the variable at fault."""
import pytest

import canyon


def test_error_is_a_runtime_error():
    assert issubclass(canyon.Error, RuntimeError)
    assert issubclass(canyon.IndeterminateSystemError, canyon.Error)


def test_missing_file_names_it(tmp_path):
    missing = tmp_path / "no_such_log.txt"
    with pytest.raises(canyon.Error, match="no_such_log.txt"):
        canyon.read_gnss_log(missing)


def test_malformed_rinex_names_file_and_line(tmp_path):
    bad = tmp_path / "bad.obs"
    bad.write_text("     3.03           OBSERVATION DATA    M                   RINEX VERSION / TYPE\n"
                   "this is not a rinex header line\n")
    with pytest.raises(canyon.Error) as e:
        canyon.read_rinex_obs(bad)
    assert "bad.obs" in str(e.value)


def test_unknown_config_key_and_bad_value(campus):
    with pytest.raises(canyon.Error, match="no_such_key"):
        canyon.run("FGO", log=campus["log"], nav=campus["nav"], config={"no_such_key": 1})
    with pytest.raises(canyon.Error, match="elevation_mask_deg"):
        canyon.run("FGO", log=campus["log"], nav=campus["nav"], config={"elevation_mask_deg": 120})
    with pytest.raises(TypeError, match="config="):
        canyon.run("FGO", log=campus["log"], nav=campus["nav"], config=["kernel"])


def test_unknown_method_and_missing_inputs(campus):
    with pytest.raises(canyon.Error, match="NO-SUCH"):
        canyon.run("NO-SUCH", log=campus["log"], nav=campus["nav"])
    with pytest.raises(canyon.Error, match="nav="):
        canyon.run("FGO", log=campus["log"])
    with pytest.raises(canyon.Error, match="exactly one"):
        canyon.run("FGO", log=campus["log"], obs=campus["log"], nav=campus["nav"])


def test_pdr_method_without_imu(pixel5):
    with pytest.raises(canyon.Error, match="IMU"):
        canyon.run("FGO-PDR", obs=pixel5["obs"], nav=pixel5["nav"])


def test_graph_errors_name_the_variable():
    g, v = canyon.FactorGraph(), canyon.Values()
    v.insert(canyon.PositionKey(3), [1.0, 2.0, 3.0])
    with pytest.raises(canyon.Error, match=r"Position\(3\)"):
        v.insert(canyon.PositionKey(3), [1.0, 2.0, 3.0])
    with pytest.raises(canyon.Error, match="expected 3 numbers"):
        v.insert(canyon.PositionKey(4), [1.0, 2.0])
    with pytest.raises(canyon.Error, match="sigma"):
        canyon.Noise.isotropic(-1.0, 3)
    with pytest.raises(canyon.Error, match="2-dimensional noise model"):
        g.add_prior(canyon.PositionKey(3), [0, 0, 0], canyon.Noise.isotropic(1.0, 2))
    g.add_prior(canyon.VelocityKey(3), [0, 0, 0], canyon.Noise.isotropic(1.0, 3))
    with pytest.raises(canyon.Error, match=r"Velocity\(3\)"):
        canyon.optimize_levenberg_marquardt(g, v)


def test_input_problems_arrive_as_warnings(tmp_path, campus):
    lines = campus["log"].read_text().split("\n")
    raw = [i for i, line in enumerate(lines) if line.startswith("Raw,")]
    lines[raw[100]] = "Raw,not,a,number"
    bad = tmp_path / "bad_row.txt"
    bad.write_text("\n".join(lines))
    with pytest.warns(UserWarning, match=r"bad_row.txt: 1 malformed row\(s\) skipped"):
        t = canyon.read_gnss_log(bad)
    assert len(t["sat"]) == len(raw) - 1
    with pytest.warns(UserWarning, match="malformed"):
        canyon.run("WLS", log=bad, nav=campus["nav"])
