"""The Python module against the CLI: same C++, so the same trajectory bit for bit (ctest
python_pytest; needs build/python on PYTHONPATH and TIRO_BINARY, both set by ctest)."""
import json
import os
import shutil
import subprocess

import numpy as np
import pytest

import tiro

BINARY = os.environ.get("TIRO_BINARY", "build/tiro")


@pytest.fixture(scope="module")
def session(tmp_path_factory):
    out = tmp_path_factory.mktemp("py") / "session"
    subprocess.run([BINARY, "sim", "--scenario", "quarry", "--season", "winter", "--seed", "2",
                    "--duration", "25", "--quiet", "--out", str(out)], check=True)
    yield out
    shutil.rmtree(out)  # 135 MB of PNG; pytest would keep it on disk for three runs


def run_in_python(path, method="tiro", config="", feed_offset=True, odometry=None):
    s = tiro.read_session(str(path))
    odom = tiro.Odometry(method, config=config, calibration=s.calibration)
    if odometry is not None:
        odometry.append(odom)
    if feed_offset:
        s.imu_time_offset_us = odom.imu_time_offset_us
    t, poses = [], []
    for kind, item in s:
        if kind == "imu":
            odom.add_imu(*item)
        elif kind == "scan":
            r = odom.add_scan(**item)
            t.append(r["t_s"])
            poses.append(r["pose"])
    return np.array(t), np.array(poses)


def test_version():
    assert tiro.__version__.count(".") == 2


def test_python_and_cli_give_bit_identical_trajectories(session, tmp_path):
    cli = tmp_path / "cli"
    subprocess.run([BINARY, "run", str(session), "--quiet", "--out", str(cli)], check=True)
    t, poses = run_in_python(session)
    assert len(t) > 90
    # The vehicle moves in this stretch: the test is not comparing two static runs.
    assert np.linalg.norm(poses[-1][:3, 3] - poses[0][:3, 3]) > 5.0
    tiro.write_trajectory(str(tmp_path / "py.tum"), t, poses)
    assert (tmp_path / "py.tum").read_bytes() == (cli / "trajectory.tum").read_bytes()


def test_an_imu_time_offset_is_fed_as_the_cli_feeds_it(session, tmp_path):
    config = tmp_path / "offset.yaml"
    config.write_text("imu:\n  time_offset_ms: 60\n")
    cli = tmp_path / "cli"
    subprocess.run([BINARY, "run", str(session), "--quiet", "--no-report", "--config", str(config),
                    "--out", str(cli)], check=True)
    assert tiro.Odometry("tiro", config=str(config)).imu_time_offset_us == 60000
    odometry = []
    t, poses = run_in_python(session, config=str(config), odometry=odometry)
    tiro.write_trajectory(str(tmp_path / "py.tum"), t, poses)
    assert (tmp_path / "py.tum").read_bytes() == (cli / "trajectory.tum").read_bytes()
    # The check of the IMU's clock sees the same scans as the CLI's (too few to warn: 25 s).
    summary = json.loads((cli / "summary.json").read_text())
    clock = odometry[0].imu_clock
    assert clock["pairs"] == summary["imu_clock_pairs"] > 50
    assert clock["correlation"] == summary["imu_clock_correlation"] != 0
    assert clock["registered_scans"] == summary["innovation_scans"]
    assert clock["rms_heading_innovation_deg"] == summary["rms_heading_innovation_deg"] > 0
    assert clock["warning"] is None
    # Fed only up to each sweep's end on the radar's clock, the method sees another IMU stream.
    t, poses = run_in_python(session, config=str(config), feed_offset=False)
    tiro.write_trajectory(str(tmp_path / "short.tum"), t, poses)
    assert (tmp_path / "short.tum").read_bytes() != (cli / "trajectory.tum").read_bytes()


def test_evaluate_returns_what_tiro_eval_json_writes(session, tmp_path):
    t, poses = run_in_python(session)
    tiro.write_trajectory(str(tmp_path / "est.tum"), t, poses)
    gt = str(session / "gt_6dof.txt")
    subprocess.run([BINARY, "eval", "--gt", gt, "--est", str(tmp_path / "est.tum"), "--2d",
                    "--json", str(tmp_path / "eval.json")], check=True, capture_output=True)
    expected = json.loads((tmp_path / "eval.json").read_text())
    assert tiro.evaluate(gt, str(tmp_path / "est.tum"), planar=True) == expected
    # Arrays work too: the session's ground truth as N x 8 TUM rows.
    rows = tiro.read_session(str(session)).ground_truth
    assert rows.shape[1] == 8
    got = tiro.evaluate(rows, str(tmp_path / "est.tum"), planar=True)
    assert got["ape_rmse_m"] == pytest.approx(expected["ape_rmse_m"], rel=1e-9)


def test_session_exposes_scans_imu_and_calibration(session):
    s = tiro.read_session(str(session))
    assert s.format == "fomo" and s.has_imu and len(s) > 90
    scan = s.scan(0)
    assert scan["image"].shape == (400, 6848) and scan["image"].dtype == np.uint8
    assert scan["azimuth_t_us"][0] == scan["t_us"]
    t_us, gyro, accel = s.imu
    assert gyro.shape == (len(t_us), 3) and np.all(np.diff(t_us) > 0)
    assert abs(np.median(accel[:, 2])) > 9.0  # gravity on the IMU's z (level start)
    T = s.calibration.lookup("base_link", "navtech")
    assert T.shape == (4, 4) and np.allclose(T[:3, :3] @ T[:3, :3].T, np.eye(3))
    with pytest.raises(KeyError):
        s.calibration.lookup("base_link", "no_such_frame")


def test_bad_input_raises_clear_errors(session, tmp_path):
    with pytest.raises(ValueError, match="not a known sequence layout"):
        tiro.read_session(str(tmp_path))
    with pytest.raises(ValueError, match="unknown method"):
        tiro.Odometry("no-such-method")
    bad = tmp_path / "bad.yaml"
    bad.write_text("no_such_key: 1\n")
    with pytest.raises(ValueError, match="no_such_key"):
        tiro.Odometry("tiro", config=str(bad))
    odom = tiro.Odometry("radar-only")
    with pytest.raises(ValueError, match="one entry per image row"):
        odom.add_scan(np.zeros((10, 20), np.uint8), np.arange(9), np.arange(10))
    # The readers' row checks: a repeated azimuth time, an encoder count past one revolution.
    stamps = np.arange(10) * 625
    stamps[4] = stamps[3]
    with pytest.raises(ValueError, match="row 4: azimuth timestamp .* unsorted or duplicate"):
        odom.add_scan(np.zeros((10, 20), np.uint8), stamps, np.arange(10))
    with pytest.raises(ValueError, match="row 2: encoder count 5600 >= 5600"):
        odom.add_scan(np.zeros((10, 20), np.uint8), np.arange(10) * 625, np.array(
            [0, 14, 5600, 42, 56, 70, 84, 98, 112, 126]))


def test_example_notebook_runs(session, tmp_path):
    script = os.path.join(os.environ.get("TIRO_SOURCE_DIR", "."), "examples", "notebook.py")
    out = tmp_path / "nb.png"
    r = subprocess.run(["/usr/bin/python3", script, str(session), str(out)], capture_output=True,
                       text=True, env=dict(os.environ))
    assert r.returncode == 0, r.stderr
    assert "2-D: APE" in r.stdout and out.stat().st_size > 10000
