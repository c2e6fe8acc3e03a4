"""isac-smc replay TRIAL --rerun OUT.rrd: the recording written, read back
with Rerun's own reader (rerun.chunk.RrdReader), holds the trial."""

from __future__ import annotations

import sys
from collections import defaultdict

import numpy as np
import pytest
import rerun  # noqa: F401  (a missing rerun-sdk fails this test, never skips it)
from rerun.chunk import RrdReader

from isac_drake.apps.cli import main
from isac_drake.data.trial import Decision, ServoFrame, ServoRecord
from isac_drake.data.trial_file import save_trial


def _read(path):
    """entity path -> its chunks' record batches (static and on sim_time)."""
    batches = defaultdict(list)
    for chunk in RrdReader(path).stream().to_chunks():
        batches[chunk.entity_path].append(chunk.to_record_batch())
    return batches


def _timed_rows(batches, entity):
    return sum(b.num_rows for b in batches[entity] if "sim_time" in b.schema.names)


def _column(batches, entity, name):
    """The values of component `name` on the timeline, in time order."""
    rows = []
    for b in batches[entity]:
        if "sim_time" in b.schema.names and name in b.schema.names:
            d = b.to_pydict()
            rows += list(zip(d["sim_time"], d[name]))
    return [v for _, v in sorted(rows, key=lambda r: r[0])]


def _autonomous(trial):
    """The teleoperated fixture as an autonomous trial's record: two
    decisions and three servo frames (the writer logs whatever the trial
    holds; a real autonomous fixture costs a model and its teaching)."""
    t0 = float(trial.times[0])
    decisions = tuple(
        Decision(time=t0 + 1.0 + k, episode_end=t0 + 0.9 + k, category=0, categories=(0, 10, -10),
                 scores=(0.8, 0.1, 0.1), roll_estimate_deg=est[0], low_confidence=False,
                 correction_deg=-est[0], latency_ms=3.0, verdict=verdict, estimate_deg=est,
                 half_width_deg=(2.0, 3.0, 4.0), fused_deg=est, fused_half_width_deg=(2.0, 3.0, 4.0),
                 axis_verdicts=(verdict, "aligned", "aligned"), cpu_ms=2.0)
        for k, (verdict, est) in enumerate((("misaligned", (7.5, -1.0, 0.5)),
                                            ("aligned", (0.5, 0.2, -0.1)))))
    frames = tuple(
        ServoFrame(time=t0 + 0.5 + 0.1 * k, found=k != 1, marker_xyz=(0.4, -0.1, 0.9),
                   marker_fk_xyz=(0.41, -0.1, 0.9), uv=(320.0, 240.0), pixels=50,
                   correction_xy=(0.01 * k, 0.0), residual_m=0.01)
        for k in range(3))
    servo = ServoRecord(mode="visual", lost=False, taught_offset_m=(0.0, -0.1, 0.0),
                        placed_offset_m=(0.0, -0.1, 0.0), frames=frames)
    return trial.replace(trial_id="auto_like", decisions=decisions, servo=servo,
                         draws={**trial.draws, "reflex": True})


@pytest.fixture(scope="module")
def written(aligned_trial, tmp_path_factory):
    """(trial, .rrd path, what was read back, stdout) for the teleoperated
    fixture and its autonomous-like copy."""
    folder = tmp_path_factory.mktemp("rerun")
    out = {}
    for trial in (aligned_trial, _autonomous(aligned_trial)):
        path = save_trial(trial, folder)
        rrd = folder / f"{trial.trial_id}.rrd"
        assert main(["replay", str(path), "--rerun", str(rrd)]) == 0
        out[trial.trial_id] = (trial, rrd, _read(rrd))
    return out


def test_every_bus_channel_is_a_series_with_one_row_per_sample(written, aligned_trial):
    trial, _, batches = written[aligned_trial.trial_id]
    for c in trial.channels:
        entity = f"/bus/{c.sensor}/{c.name}"
        assert _timed_rows(batches, entity) == len(trial.times), entity
    c = trial.channels[0]
    values = np.array(_column(batches, f"/bus/{c.sensor}/{c.name}", "Scalars:scalars"),
                      dtype=float).ravel()
    np.testing.assert_allclose(values, trial.signals[:, 0])


def test_the_motor_events_are_a_text_log(written, aligned_trial):
    trial, _, batches = written[aligned_trial.trial_id]
    texts = [t[0] for t in _column(batches, "/motor/events", "TextLog:text")]
    assert texts == [e.state for e in trial.motor_events]


def test_the_bodies_move_with_their_shapes(written, aligned_trial):
    trial, _, batches = written[aligned_trial.trial_id]
    bodies = [e for e in batches if e.count("/") == 3 and e.startswith("/world/")]
    assert {"/world/isac/hand", "/world/pole/pole"} <= set(bodies)
    for entity in bodies:
        assert _timed_rows(batches, entity) == len(trial.joint_times), entity
    shapes = [e for e in batches if e.count("/") == 4 and e.startswith("/world/")]
    assert any(e.startswith("/world/isac/hand/") for e in shapes)
    assert any(e.startswith("/world/pole/pole/") for e in shapes)
    # the hand moves over the trial
    hand = _column(batches, "/world/isac/hand", "Transform3D:translation")
    assert np.ptp(np.array([h[0] for h in hand]), axis=0).max() > 0.05


def test_a_teleoperated_trial_has_no_supervisor_or_servo(written, aligned_trial):
    _, _, batches = written[aligned_trial.trial_id]
    assert not [e for e in batches if e.startswith(("/supervisor", "/servo"))]


def test_decisions_and_the_servo_of_an_autonomous_trial(written):
    trial, _, batches = written["auto_like"]
    texts = [t[0] for t in _column(batches, "/supervisor/decisions", "TextLog:text")]
    assert len(texts) == 2
    assert texts[0].startswith("misaligned") and "roll +7.5" in texts[0]
    roll = np.ravel(_column(batches, "/supervisor/estimate_deg/roll", "Scalars:scalars"))
    np.testing.assert_allclose(roll, [7.5, 0.5])
    assert _timed_rows(batches, "/supervisor/estimate_deg/yaw") == 2
    for entity in ("/servo/found", "/servo/marker_xyz/x", "/servo/uv/v", "/servo/residual_m",
                   "/servo/correction_xy/x"):
        assert _timed_rows(batches, entity) == len(trial.servo.frames), entity
    found = np.ravel(_column(batches, "/servo/found", "Scalars:scalars"))
    np.testing.assert_array_equal(found, [1, 0, 1])


def test_an_existing_recording_is_refused(written, aligned_trial, tmp_path, capsys):
    trial, rrd, _ = written[aligned_trial.trial_id]
    before = rrd.read_bytes()
    path = save_trial(trial, tmp_path)
    assert main(["replay", str(path), "--rerun", str(rrd)]) == 2
    err = capsys.readouterr().err
    assert "already exists" in err and err.count("\n") == 1
    assert rrd.read_bytes() == before


def test_a_name_without_rrd_is_refused(aligned_trial, tmp_path, capsys):
    path = save_trial(aligned_trial, tmp_path)
    assert main(["replay", str(path), "--rerun", str(tmp_path / "out.rr")]) == 2
    err = capsys.readouterr().err
    assert ".rrd" in err and err.count("\n") == 1
    assert not (tmp_path / "out.rr").exists()


def test_without_rerun_sdk_one_line(aligned_trial, tmp_path, monkeypatch, capsys):
    path = save_trial(aligned_trial, tmp_path)
    monkeypatch.setitem(sys.modules, "rerun", None)  # import rerun -> ImportError
    assert main(["replay", str(path), "--rerun", str(tmp_path / "out.rrd")]) == 2
    err = capsys.readouterr().err
    assert "rerun-sdk" in err and "isac_drake[rerun]" in err and err.count("\n") == 1
    assert not (tmp_path / "out.rrd").exists()


def test_shapes_map_to_rerun_and_an_unmapped_one_is_left_out(tmp_path):
    import rerun as rr
    from pydrake.geometry import Box, Cylinder, HalfSpace, Mesh, Sphere

    from isac_drake.apps.rerun_log import _shape_archetype

    color = [0.5, 0.5, 0.5, 1.0]
    assert isinstance(_shape_archetype(rr, Box(0.1, 0.2, 0.3), color)[0], rr.Boxes3D)
    assert isinstance(_shape_archetype(rr, Cylinder(0.02, 1.0), color)[0], rr.Cylinders3D)
    assert isinstance(_shape_archetype(rr, Sphere(0.05), color)[0], rr.Ellipsoids3D)
    obj = tmp_path / "tri.obj"
    obj.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    asset, scale = _shape_archetype(rr, Mesh(str(obj), 2.0), color)
    assert isinstance(asset, rr.Asset3D)
    np.testing.assert_allclose(scale, [2.0, 2.0, 2.0])
    assert _shape_archetype(rr, HalfSpace(), color) == (None, None)
