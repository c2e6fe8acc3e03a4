"""`isac-smc replay` and `isac-smc plot` on recorded trials (the session
fixtures of conftest.py), and their bad input."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from isac_drake.apps.cli import main
from isac_drake.data.dataset import write_manifest
from isac_drake.data.trial_file import save_trial
from isac_drake.sim.robot import ARM_JOINTS, hand_kinematics


@pytest.fixture(scope="module")
def trial_file(aligned_trial, tmp_path_factory):
    return save_trial(aligned_trial, tmp_path_factory.mktemp("trial"))


def _run(capsys, *args):
    code = main([str(a) for a in args])
    out = capsys.readouterr()
    return code, out.out, out.err


def test_replay_publishes_the_recorded_joint_trajectory(aligned_trial):
    from drake import lcmt_viewer_draw
    from pydrake.lcm import DrakeLcm

    from isac_drake.apps.replay import TrialReplay

    lcm = DrakeLcm("memq://")
    drawn = []
    lcm.Subscribe("DRAKE_VIEWER_DRAW", lambda b: drawn.append(lcmt_viewer_draw.decode(b)))
    replay = TrialReplay(aligned_trial, "meldis", lcm=lcm)
    waits = []
    n = replay.play(speed=10.0, sleep=waits.append)  # the sleeps are only collected
    lcm.HandleSubscriptions(0)
    assert len(drawn) == n > 10
    # every published hand pose is the forward kinematics of the stored joints
    arm = [aligned_trial.joint_names.index(j) for j in ARM_JOINTS]
    times = aligned_trial.joint_times
    for msg in drawn:
        i = int(np.argmin(np.abs(times - msg.timestamp / 1e3)))
        assert abs(times[i] - msg.timestamp / 1e3) < 1e-3
        hand = msg.link_name.index("plant::isac::hand")
        X = hand_kinematics().X_WH(aligned_trial.joint_positions[i, arm])
        np.testing.assert_allclose(msg.position[hand], X.translation(), atol=1e-9)
    # in order, spanning the trial, paced by the recorded times
    stamps = [m.timestamp for m in drawn]
    assert stamps == sorted(stamps) and stamps[-1] / 1e3 == pytest.approx(times[-1], abs=1e-3)
    assert waits and max(waits) <= (times[-1] - times[0]) / 10.0 + 1e-6


def test_replay_html_is_a_page_with_the_animation(trial_file, tmp_path, capfd):
    page = tmp_path / "new" / "folder" / "trial.html"  # made as needed
    assert main(["replay", str(trial_file), "--html", str(page)]) == 0
    out, err = capfd.readouterr()  # the file descriptors: Drake logs below Python
    html = page.read_text()
    assert len(html) > 100_000 and "<html" in html.lower()
    assert "animation" in html and "hand" in html  # the recorded clip and the robot
    # only the file written: no "Meshcat listening ..." for a server nobody uses
    assert out.startswith(f"wrote {page} (") and out.count("\n") == 1
    assert err == ""


def test_plot_trial_marks_its_episodes(aligned_trial, tmp_path):
    from isac_drake.apps.plots import plot_trial

    png = tmp_path / "t.png"
    drawn = plot_trial(aligned_trial, png)
    assert png.stat().st_size > 20_000 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    events = aligned_trial.motor_events
    assert [(s, t0) for s, t0, _ in drawn["episodes"]] == [(e.state, e.time) for e in events]
    assert [t1 for _, _, t1 in drawn["episodes"]] == [e.time for e in events[1:]] + [
        aligned_trial.times[-1]]
    assert drawn["groups"][:3] == ["S1 hand pose [m]", "S1 hand pose [rad]", "S2 fingers [rad]"]
    assert len(drawn["groups"]) == 7


def test_plot_cli_trial_and_dataset(aligned_trial, aligned_trial_other_seed, rolled_plus_trial,
                                    rolled_minus_trial, trial_file, tmp_path, capsys):
    code, out, err = _run(capsys, "plot", trial_file, "--out", tmp_path / "one.png")
    assert code == 0, err and (tmp_path / "one.png").exists()
    data = tmp_path / "data"
    for t in (aligned_trial, aligned_trial_other_seed, rolled_plus_trial, rolled_minus_trial):
        save_trial(t, data)
    write_manifest(data)
    code, out, err = _run(capsys, "plot", data)
    assert code == 0, err
    assert (data / "dataset.png").stat().st_size > 20_000
    assert "+0 deg: 2" in out and "+10 deg: 1" in out and "-10 deg: 1" in out


def test_replay_and_plot_bad_input(tmp_path, capsys):
    missing = tmp_path / "missing.h5"
    for cmd in (["replay", missing, "--html", tmp_path / "x.html"], ["plot", missing]):
        code, _, err = _run(capsys, *cmd)
        assert code == 2 and "missing.h5" in err and "does not exist" in err
    corrupt = tmp_path / "corrupt.h5"
    corrupt.write_bytes(b"\x89HDF\r\n\x1a\n but not really")
    for cmd in (["replay", corrupt, "--html", tmp_path / "x.html"], ["plot", corrupt]):
        code, _, err = _run(capsys, *cmd)
        assert code == 2 and "corrupt.h5" in err
        assert err.count("\n") == 1
    assert not (tmp_path / "x.html").exists()
    code, _, err = _run(capsys, "replay", missing, "--speed", "0")
    assert code == 2 and "positive" in err


def test_a_port_in_use_is_reported_with_the_option(tmp_path, capsys):
    import socket

    with socket.socket() as s:
        s.bind(("localhost", 0))
        s.listen()
        port = s.getsockname()[1]
        code, _, err = _run(capsys, "interactive", "--port", port, "--out", tmp_path / "d")
    assert code == 2
    assert f"port {port}" in err and "--port" in err
    assert not (tmp_path / "d").exists()


def test_replay_in_meshcat_at_speed(trial_file, capsys):
    code, out, err = _run(capsys, "replay", trial_file, "--speed", "100")
    assert code == 0, err
    assert "Meshcat: http://localhost:" in out and "at 100x" in out and "frames" in out


@pytest.fixture
def a_file(tmp_path):
    path = tmp_path / "somefile.txt"
    path.write_text("not a folder")
    return path


def _outputs(trial_file, where):
    """(command, the output option) of every command here that writes, writing to `where`."""
    return [(["plot", trial_file, "--out", where], "--out"),
            (["replay", trial_file, "--html", where], "--html"),
            (["interactive", "--out", where, "--port", "1"], "--out")]


def test_outputs_are_checked_before_the_work(trial_file, tmp_path, a_file, capsys):
    # (--port 1 cannot be served: the checks come first, or the port's error would show)
    cannot_create = (f": {a_file} is a file, not a folder",)
    cases = {  # where -> (the commands that take it, what the message says)
        tmp_path: (["plot", "replay"], ("is a folder, not a file",)),
        a_file: (["interactive"], ("is a file, not a folder",)),
        a_file / "out.png": (["plot", "replay", "interactive"], cannot_create),
        a_file / "deeper" / "out.png": (["plot", "replay", "interactive"], cannot_create),
    }
    for where, (commands, message) in cases.items():
        for cmd, option in _outputs(trial_file, where):
            if cmd[0] not in commands:
                continue
            code, out, err = _run(capsys, *cmd)
            assert code == 2 and err.count("\n") == 1, (cmd, err)
            assert f"{option} {where}:" in err or f"{option} {where} " in err, (cmd, err)
            assert all(m in err for m in message), (cmd, err)
            assert out == ""


def test_an_unwritable_output_folder_is_reported(trial_file, tmp_path, capsys, monkeypatch):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    if os.geteuid() == 0:  # root may write anywhere, and os.access says so: make it say no
        access = os.access
        monkeypatch.setattr(os, "access", lambda path, mode: Path(path) != locked
                            and access(path, mode))
    try:
        for cmd, option in _outputs(trial_file, locked / "sub" / "out.png"):
            code, _, err = _run(capsys, *cmd)
            assert code == 2 and f"no permission to write in {locked}" in err, (cmd, err)
    finally:
        locked.chmod(0o700)


def test_plot_writes_into_a_new_folder(trial_file, tmp_path, capsys):
    png = tmp_path / "figures" / "one.png"
    code, out, err = _run(capsys, "plot", trial_file, "--out", png)
    assert code == 0, err
    assert png.stat().st_size > 20_000 and out.startswith(f"wrote {png}:")
