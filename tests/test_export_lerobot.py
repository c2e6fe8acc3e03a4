"""`isac-smc export --format lerobot`: a LeRobotDataset (format v3.0) read
back with pyarrow alone, against the trial files; and, where LeRobot is
installed, read by LeRobot's own loader offline.

pyarrow is imported here unconditionally: it is in the [test] extra, and a
test environment without it must fail, not skip."""

from __future__ import annotations

import json

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from isac_drake.data.dataset import load_dataset, write_manifest
from isac_drake.data.lerobot_export import (MOTOR_STATE_NAMES, QUANTILES, ExportError,
                                            export_lerobot, latest_at_or_before)
from isac_drake.data.trial import COMMAND_NAMES, Channel, PoleRecord
from isac_drake.data.trial_file import load_trial, save_trial
from synthetic_trials import make_trial

JOINTS = ("shoulder_yaw", "shoulder_pitch", "elbow", "wrist_roll", "wrist_pitch", "wrist_yaw",
          "finger_1_joint", "finger_2_joint", "thumb_joint")
FEATURES = ("observation.state", "observation.joint_positions", "action", "motor_state",
            "next.done", "next.success", "timestamp", "frame_index", "episode_index", "index",
            "task_index")
STATS = ("min", "max", "mean", "std", "count", "q01", "q10", "q50", "q90", "q99")
F32 = dict(rtol=0, atol=0)  # values are the trial's, cast to float32: compared exactly


def exportable(category: int, r: int, *, kind: str = "pole"):
    """A synthetic trial (100 Hz bus from t = 0) with what the export needs:
    commands every 20 ms and joints every 5 ms, both from t = 0 and on
    other clocks than the bus, a pole record and the operator's draws."""
    t = make_trial(category, r)
    ct = np.arange(0.0, t.times[-1] + 0.05, 0.02)
    jt = np.arange(0.0, t.times[-1] + 0.05, 0.005)
    rng = np.random.default_rng([category + 20, r])
    commands = rng.normal(size=(ct.size, len(COMMAND_NAMES)))
    commands[:, 6] = ct > t.times[-1] / 2  # the fingers close half way
    pole = PoleRecord(true_xy=(0.42, -0.2), found=True, estimate_xy=(0.421, -0.199),
                      radius_m=0.02, grasp_height=0.9, source="scene",
                      lean_deg=(float(category) / 2, -1.5), kind=kind,
                      turn_deg=12.0 if kind == "tube" else 0.0)
    return t.replace(command_times=ct, commands=commands, joint_times=jt,
                     joint_positions=rng.normal(size=(jt.size, len(JOINTS))), joint_names=JOINTS,
                     pole=pole, draws={"roll_deg": category + 0.5, "fixation_s": 0.4,
                                       "human": False})


TRIALS = [(0, 0), (10, 0), (-10, 0), (0, 1)]


@pytest.fixture(scope="module")
def dataset_folder(tmp_path_factory):
    folder = tmp_path_factory.mktemp("teleop")
    for c, r in TRIALS:
        save_trial(exportable(c, r), folder)
    write_manifest(folder)
    return folder


def cli(argv) -> int:
    from isac_drake.apps import cli as command_line

    return command_line.main(argv)


@pytest.fixture(scope="module")
def exported(dataset_folder, tmp_path_factory):
    out = tmp_path_factory.mktemp("exports") / "isac_lerobot"
    assert cli(["export", str(dataset_folder), "--format", "lerobot", "--out", str(out)]) == 0
    trials = sorted((load_trial(p) for p in dataset_folder.glob("*.h5")),
                    key=lambda t: t.trial_id)
    return out, trials


def read_json(path):
    return json.loads(path.read_text())


def data_table(out):
    return pa.concat_tables(pq.read_table(p) for p in sorted((out / "data").glob("*/*.parquet")))


def brute_latest(sample_times, t):
    """The latest sample at or before t, one by one (ties within a
    nanosecond count as at t: the loggers share one clock)."""
    return max(j for j, s in enumerate(sample_times) if s <= t + 1e-9)


# ------------------------------------------------------------- layout ----


def test_the_export_has_lerobots_v3_layout_and_info(exported, capsys):
    out, trials = exported
    files = sorted(str(p.relative_to(out)) for p in out.rglob("*") if p.is_file())
    assert files == ["data/chunk-000/file-000.parquet", "meta/episodes/chunk-000/file-000.parquet",
                     "meta/info.json", "meta/isac_trials.json", "meta/stats.json",
                     "meta/tasks.parquet"]
    info = read_json(out / "meta/info.json")
    frames = sum(len(t.times) for t in trials)
    assert info["codebase_version"] == "v3.0" and info["fps"] == 100
    assert (info["total_episodes"], info["total_frames"], info["total_tasks"]) == (
        len(TRIALS), frames, 1)
    assert info["splits"] == {"train": f"0:{len(TRIALS)}"}
    assert info["data_path"] == "data/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet"
    assert info["video_path"] is None and info["chunks_size"] == 1000
    assert info["data_files_size_in_mb"] == 100 and info["robot_type"] == "isac"
    f = info["features"]
    assert tuple(f) == FEATURES
    assert f["observation.state"] == {"dtype": "float32", "shape": [19],
                                      "names": list(trials[0].channel_names)}
    assert f["observation.joint_positions"] == {"dtype": "float32", "shape": [9],
                                                "names": list(JOINTS)}
    assert f["action"] == {"dtype": "float32", "shape": [7], "names": list(COMMAND_NAMES)}
    assert f["motor_state"] == {"dtype": "int64", "shape": [1], "names": list(MOTOR_STATE_NAMES)}
    assert MOTOR_STATE_NAMES == ("fixation", "servo", "approach", "stop", "grasp", "hold",
                                 "release")
    for name in ("next.done", "next.success"):
        assert f[name] == {"dtype": "bool", "shape": [1], "names": None}
    assert f["timestamp"]["dtype"] == "float32"
    assert all(f[n] == {"dtype": "int64", "shape": [1], "names": None}
               for n in ("frame_index", "episode_index", "index", "task_index"))


def test_the_data_columns_have_lerobots_types(exported):
    out, _ = exported
    schema = pq.read_schema(out / "data/chunk-000/file-000.parquet")
    assert schema.names == list(FEATURES)
    assert schema.field("observation.state").type == pa.list_(pa.float32(), 19)
    assert schema.field("observation.joint_positions").type == pa.list_(pa.float32(), 9)
    assert schema.field("action").type == pa.list_(pa.float32(), 7)
    assert schema.field("next.done").type == pa.bool_()
    assert schema.field("next.success").type == pa.bool_()
    assert schema.field("timestamp").type == pa.float32()
    for name in ("motor_state", "frame_index", "episode_index", "index", "task_index"):
        assert schema.field(name).type == pa.int64()


def test_the_tasks_file_is_lerobots_frame_indexed_by_task(exported):
    out, _ = exported
    table = pq.read_table(out / "meta/tasks.parquet")
    assert table.column("task_index").to_pylist() == [0]
    assert table.column("__index_level_0__").to_pylist() == ["reach for the pole and grasp it"]
    pandas = json.loads(table.schema.metadata[b"pandas"])
    assert pandas["index_columns"] == ["__index_level_0__"]


# ------------------------------------------------------------- values ----


def test_every_frame_is_the_trials_bus_sample_and_what_held_then(exported):
    """Episodes in trial-id order; state, joints, commands and motor state
    at each bus time; done and success on the last frame; timestamps from 0."""
    out, trials = exported
    rows = data_table(out)
    ep = rows.column("episode_index").to_numpy()
    assert (rows.column("index").to_numpy() == np.arange(rows.num_rows)).all()
    assert (rows.column("task_index").to_numpy() == 0).all()
    assert (np.diff(ep) >= 0).all()
    for i, trial in enumerate(trials):
        sel = np.flatnonzero(ep == i)
        k = len(trial.times)
        assert sel.size == k and (np.diff(sel) == 1).all()

        def col(name):
            return np.asarray(rows.column(name).take(pa.array(sel)).to_pylist())

        np.testing.assert_allclose(col("observation.state"),
                                   trial.signals.astype(np.float32), **F32)
        joints = [brute_latest(trial.joint_times, t) for t in trial.times]
        np.testing.assert_allclose(col("observation.joint_positions"),
                                   trial.joint_positions[joints].astype(np.float32), **F32)
        commands = [brute_latest(trial.command_times, t) for t in trial.times]
        np.testing.assert_allclose(col("action"), trial.commands[commands].astype(np.float32),
                                   **F32)
        event_times = [e.time for e in trial.motor_events]
        states = [trial.motor_events[brute_latest(event_times, t)].state for t in trial.times]
        assert [MOTOR_STATE_NAMES[s] for s in col("motor_state")] == states
        assert (col("frame_index") == np.arange(k)).all()
        np.testing.assert_allclose(col("timestamp"), (np.arange(k) / 100).astype(np.float32),
                                   **F32)
        # the bus's own times, less the first, agree with them within LeRobot's tolerance
        assert np.abs(col("timestamp") - (trial.times - trial.times[0])).max() < 1e-4
        done, success = col("next.done"), col("next.success")
        assert done[-1] and not done[:-1].any()
        assert success[-1] == trial.outcome.success and not success[:-1].any()
    assert {t.outcome.success for t in trials} == {True, False}  # both outcomes are checked


def test_a_simulated_trial_exports_with_its_joints_and_commands_at_each_bus_time(
        aligned_trial, tmp_path):
    """A real trial's bus starts at 0.01 s, its joint and command logs at 0
    on the same 10 ms ticks: frame k takes their sample k + 1, logged at
    the same instant (whatever the float rounding of the two times)."""
    trial = aligned_trial
    done = export_lerobot([trial], tmp_path / "one")
    assert (done.fps, done.frames) == (100, len(trial.times))
    info = read_json(tmp_path / "one/meta/info.json")
    assert info["features"]["observation.state"]["shape"] == [19]
    assert info["features"]["observation.joint_positions"]["names"] == list(trial.joint_names)
    rows = data_table(tmp_path / "one")
    k = len(trial.times)
    assert trial.times[0] == pytest.approx(0.01) and trial.joint_times[0] == 0.0
    same = np.flatnonzero(np.isin(np.round(trial.joint_times, 6), np.round(trial.times, 6)))
    assert same[:k].tolist() == list(range(1, k + 1))
    np.testing.assert_array_equal(np.asarray(rows.column("observation.joint_positions")
                                             .to_pylist()),
                                  trial.joint_positions[1:k + 1].astype(np.float32))
    c = np.searchsorted(np.round(trial.command_times, 6), np.round(trial.times, 6))
    np.testing.assert_array_equal(np.asarray(rows.column("action").to_pylist()),
                                  trial.commands[c].astype(np.float32))
    side = read_json(tmp_path / "one/meta/isac_trials.json")["episodes"][0]
    assert side["first_bus_time_s"] == pytest.approx(0.01)
    assert side["outcome"]["success"] == trial.outcome.success
    assert rows.column("next.success").to_pylist()[-1] == trial.outcome.success


def test_a_sample_a_rounding_error_late_counts_as_at_the_bus_time():
    """The loggers share the simulator's clock, so a joint sample logged at
    the bus time t may read t + 1e-15: it is the sample at t, not the one
    before (real trial files have such pairs)."""
    bus = np.array([0.01, 0.02, 0.03])
    joints = np.array([0.0, 0.01, 0.02 + 4e-16, 0.03 + 9e-16, 0.04])
    assert latest_at_or_before(joints, bus).tolist() == [1, 2, 3]
    assert latest_at_or_before(np.array([0.0, 0.02]), np.array([0.0, 0.015, 0.025])).tolist() \
        == [0, 0, 1]
    # before the first sample: the first (recorded trials log from t = 0, before the bus)
    assert latest_at_or_before(np.array([0.5, 1.0]), np.array([0.1])).tolist() == [0]


def test_the_episode_rows_give_each_episodes_frames_and_its_stats(exported):
    out, trials = exported
    meta = pq.read_table(out / "meta/episodes/chunk-000/file-000.parquet").to_pylist()
    rows = data_table(out)
    start = 0
    for i, (row, trial) in enumerate(zip(meta, trials, strict=True)):
        k = len(trial.times)
        assert (row["episode_index"], row["length"]) == (i, k)
        assert row["tasks"] == ["reach for the pole and grasp it"]
        assert (row["dataset_from_index"], row["dataset_to_index"]) == (start, start + k)
        assert (row["data/chunk_index"], row["data/file_index"]) == (0, 0)
        assert (row["meta/episodes/chunk_index"], row["meta/episodes/file_index"]) == (0, 0)
        frames = rows.slice(start, k)
        assert set(frames.column("episode_index").to_pylist()) == {i}
        for name in FEATURES:
            values = np.asarray(frames.column(name).to_pylist())
            check_stats({s: row[f"stats/{name}/{s}"] for s in STATS}, values)
        start += k


def check_stats(stats, values):
    """LeRobot's stats of one feature against numpy's over its frames."""
    x = values.reshape(len(values), -1).astype(np.float64)
    assert stats["count"] == [len(values)]
    np.testing.assert_array_equal(stats["min"], x.min(axis=0))
    np.testing.assert_array_equal(stats["max"], x.max(axis=0))
    np.testing.assert_allclose(stats["mean"], x.mean(axis=0), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(stats["std"], x.std(axis=0), rtol=1e-12, atol=1e-12)
    for q in QUANTILES:
        np.testing.assert_allclose(stats[f"q{round(q * 100):02d}"], np.quantile(x, q, axis=0),
                                   rtol=1e-12, atol=1e-12)


def test_the_datasets_stats_are_numpys_over_every_frame(exported):
    out, trials = exported
    stats = read_json(out / "meta/stats.json")
    rows = data_table(out)
    assert set(stats) == set(FEATURES)
    for name in FEATURES:
        assert tuple(stats[name]) == STATS
        check_stats(stats[name], np.asarray(rows.column(name).to_pylist()))
    # the float32 state's stats are of the bus's values
    all_signals = np.concatenate([t.signals for t in trials])
    np.testing.assert_allclose(stats["observation.state"]["mean"], all_signals.mean(axis=0),
                               rtol=1e-6, atol=1e-6)
    assert len(stats["observation.state"]["q50"]) == 19 and len(stats["timestamp"]["min"]) == 1


def test_the_sidecar_names_each_episodes_trial(exported):
    out, trials = exported
    side = read_json(out / "meta/isac_trials.json")
    assert side["task"] == "reach for the pole and grasp it" and side["fps"] == 100
    assert side["motor_states"] == list(MOTOR_STATE_NAMES)
    assert [c["name"] for c in side["channels"]] == list(trials[0].channel_names)
    assert [e["trial_id"] for e in side["episodes"]] == sorted(f"cat{c:+d}_{r:02d}"
                                                               for c, r in TRIALS)
    for i, (e, t) in enumerate(zip(side["episodes"], trials, strict=True)):
        assert e["episode_index"] == i and e["frames"] == len(t.times)
        assert (e["category"], e["seed"], e["autonomous"]) == (t.category, t.seed, False)
        assert e["lean_deg"] == list(t.pole.lean_deg) and e["turn_deg"] == 0.0
        assert e["object"] == {"kind": "pole", "size": "20 mm radius",
                               "label": "pole, 20 mm radius"}
        assert e["outcome"]["success"] == t.outcome.success
        assert e["outcome"]["slip_m"] == t.outcome.slip_m
        assert e["draws"] == {"roll_deg": t.category + 0.5, "fixation_s": 0.4, "human": False}
        assert e["first_bus_time_s"] == 0.0


def test_the_task_names_the_object_all_trials_share(tmp_path):
    tubes = [exportable(0, r, kind="tube") for r in range(2)]
    assert export_lerobot(tubes, tmp_path / "a").task == "reach for the tube and grasp it"
    side = read_json(tmp_path / "a" / "meta/isac_trials.json")
    assert side["episodes"][0]["turn_deg"] == 12.0
    mixed = [exportable(0, 0), exportable(0, 1, kind="tube")]
    assert export_lerobot(mixed, tmp_path / "b").task == "reach for the object and grasp it"


def test_large_exports_put_whole_episodes_in_several_data_files(tmp_path):
    trials = [exportable(c, r) for c, r in TRIALS]
    done = export_lerobot(trials, tmp_path / "x", data_files_size_in_mb=0.1)
    out = tmp_path / "x"
    files = sorted((out / "data").glob("*/*.parquet"))
    assert done.data_files == len(files) > 1
    meta = pq.read_table(out / "meta/episodes/chunk-000/file-000.parquet").to_pylist()
    for row in meta:
        table = pq.read_table(out / "data" / f"chunk-{row['data/chunk_index']:03d}"
                              / f"file-{row['data/file_index']:03d}.parquet")
        index = table.column("index").to_numpy()
        assert row["dataset_from_index"] in index and row["dataset_to_index"] - 1 in index
        assert (table.column("episode_index").to_numpy()[
            (index >= row["dataset_from_index"]) & (index < row["dataset_to_index"])]
            == row["episode_index"]).all()
    assert data_table(out).column("index").to_pylist() == list(range(done.frames))


# ----------------------------------------------------------- refusals ----


def refused(capsys, argv, *words) -> str:
    """The command exits 2 with one line on stderr holding `words`."""
    assert cli(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("isac-smc: error: "), err
    assert all(w in err[0] for w in words), err[0]
    return err[0]


def nothing_written(parent, name="out"):
    return not (parent / name).exists() and not list(parent.glob(f".{name}.*"))


def test_an_existing_out_is_refused(dataset_folder, tmp_path, capsys):
    (tmp_path / "out").mkdir()
    refused(capsys, ["export", str(dataset_folder), "--out", str(tmp_path / "out")],
            "already exists")
    assert list((tmp_path / "out").iterdir()) == []
    with pytest.raises(ExportError, match="already exists"):
        export_lerobot(load_dataset(dataset_folder), tmp_path / "out")


def test_an_unknown_format_is_refused(dataset_folder, tmp_path, capsys):
    refused(capsys, ["export", str(dataset_folder), "--format", "rlds", "--out",
                     str(tmp_path / "out")], "--format", "rlds")
    assert nothing_written(tmp_path)


def test_an_empty_missing_or_unreadable_dataset_is_refused(tmp_path, capsys):
    (tmp_path / "empty").mkdir()
    refused(capsys, ["export", str(tmp_path / "empty"), "--out", str(tmp_path / "out")],
            "no trial files")
    refused(capsys, ["export", str(tmp_path / "nowhere"), "--out", str(tmp_path / "out")],
            "does not exist")
    bad = tmp_path / "bad"
    path = save_trial(exportable(0, 0), bad)
    save_trial(exportable(10, 0), bad)
    path.write_bytes(path.read_bytes()[:2000])
    refused(capsys, ["export", str(bad), "--out", str(tmp_path / "out")],
            "cat+0_00.h5", "truncated or corrupt", "--skip-invalid")
    assert nothing_written(tmp_path)
    assert cli(["export", str(bad), "--out", str(tmp_path / "out"), "--skip-invalid"]) == 0
    assert read_json(tmp_path / "out/meta/info.json")["total_episodes"] == 1
    assert "skipped trial file" in capsys.readouterr().err
    path.write_bytes(b"")
    (bad / "cat+10_00.h5").write_bytes(b"not hdf5")
    refused(capsys, ["export", str(bad), "--out", str(tmp_path / "out2")], "no valid trial")
    assert nothing_written(tmp_path, "out2")


def test_trials_whose_channel_tables_differ_are_refused(tmp_path, capsys):
    one, other = exportable(0, 0), exportable(10, 0)
    renamed = (Channel("arm_x_mm", "mm", "S1"), *other.channels[1:])
    other = other.replace(channels=renamed)
    with pytest.raises(ExportError, match="different channel tables"):
        export_lerobot([one, other], tmp_path / "out")
    folder = tmp_path / "mixed"
    save_trial(one, folder)
    save_trial(other, folder)
    with pytest.warns(UserWarning, match="left out of the manifest"):
        write_manifest(folder)  # it keeps the table most trials share (a tie: the first's)
    refused(capsys, ["export", str(folder), "--out", str(tmp_path / "out")],
            "cat+10_00.h5", "channel")
    assert nothing_written(tmp_path)
    with pytest.raises(ExportError, match="different joints"):
        export_lerobot([one, exportable(10, 0).replace(joint_names=JOINTS[::-1])],
                       tmp_path / "out")
    assert nothing_written(tmp_path)


def slowed(trial, factor):
    """The trial's every clock stretched: its bus at 100 / factor Hz."""
    from isac_drake.data.trial import MotorEvent

    return trial.replace(times=trial.times * factor, joint_times=trial.joint_times * factor,
                         command_times=trial.command_times * factor,
                         motor_events=tuple(MotorEvent(e.time * factor, e.state)
                                            for e in trial.motor_events))


def test_a_bus_rate_of_no_whole_number_of_frames_per_second_is_refused(tmp_path, capsys):
    folder = tmp_path / "slow"
    save_trial(slowed(exportable(0, 0), 3), folder)  # 33.3 Hz
    refused(capsys, ["export", str(folder), "--out", str(tmp_path / "out")],
            "33.3333 Hz", "no whole number of frames per second")
    assert nothing_written(tmp_path)
    # 50 Hz is whole, but one dataset has one rate
    with pytest.raises(ExportError, match="different rates: 50 fps .* 100 fps"):
        export_lerobot([exportable(0, 0), slowed(exportable(10, 0), 2)], tmp_path / "out")
    gap = exportable(0, 0)
    keep = np.r_[0:100, 101:len(gap.times)]
    gap = gap.replace(times=gap.times[keep], signals=gap.signals[keep])
    with pytest.raises(ExportError, match="not evenly spaced"):
        export_lerobot([gap], tmp_path / "out")
    with pytest.raises(ExportError, match="no motor commands"):
        export_lerobot([make_trial(0, 0)], tmp_path / "out")
    with pytest.raises(ExportError, match="no trials"):
        export_lerobot([], tmp_path / "out")
    assert nothing_written(tmp_path)


def test_without_pyarrow_the_export_says_how_to_install_it(dataset_folder, tmp_path, capsys,
                                                           monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "pyarrow", None)  # import pyarrow -> ImportError
    monkeypatch.setitem(sys.modules, "pyarrow.parquet", None)
    refused(capsys, ["export", str(dataset_folder), "--out", str(tmp_path / "out")],
            "needs pyarrow", "pip install 'isac_drake[export]'")
    assert nothing_written(tmp_path)


# ------------------------------------------------------ LeRobot itself ----


def test_lerobots_loader_reads_the_export_offline(tmp_path, monkeypatch):
    """LeRobotDataset(repo_id, root=DIR) with the Hub out of reach: its
    counts, an item's keys and shapes, its values, and a DataLoader batch.
    Over several data files, as a large export has."""
    monkeypatch.setenv("HF_HUB_OFFLINE", "1")
    monkeypatch.setenv("HF_HOME", str(tmp_path / "hf"))  # datasets' cache, not the user's
    pytest.importorskip("lerobot")
    import torch
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    trials = [exportable(c, r) for c, r in TRIALS]
    out = tmp_path / "isac_lerobot"
    done = export_lerobot(trials, out, data_files_size_in_mb=0.1)
    assert done.data_files > 1
    ds = LeRobotDataset("isac/test", root=out)
    frames = sum(len(t.times) for t in trials)
    assert (len(ds), ds.num_episodes, ds.fps) == (frames, len(TRIALS), 100)
    item = ds[len(trials[0].times) - 1]  # the first episode's last frame
    assert set(item) == {*FEATURES, "task"}
    assert item["task"] == "reach for the pole and grasp it"
    assert item["observation.state"].shape == (19,) and item["action"].shape == (7,)
    assert item["observation.joint_positions"].shape == (9,)
    assert item["observation.state"].dtype == torch.float32
    assert item["next.done"].item() is True and item["episode_index"].item() == 0
    first = sorted(trials, key=lambda t: t.trial_id)[0]
    assert item["next.success"].item() == first.outcome.success
    np.testing.assert_array_equal(item["observation.state"].numpy(),
                                  first.signals[-1].astype(np.float32))
    assert ds.meta.stats["observation.state"]["mean"].shape == (19,)
    batch = next(iter(torch.utils.data.DataLoader(ds, batch_size=16, shuffle=True)))
    assert batch["observation.state"].shape == (16, 19)
    assert batch["observation.joint_positions"].shape == (16, 9)
    assert batch["action"].shape == (16, 7)
    assert batch["motor_state"].shape == (16,) and batch["next.done"].dtype == torch.bool
    assert len(batch["task"]) == 16
    # action chunks, as ACT and Diffusion ask for them, pad past an episode's end
    chunked = LeRobotDataset("isac/test", root=out, delta_timestamps={"action": [0, 0.01, 0.02]})
    last = chunked[len(trials[0].times) - 1]
    assert last["action"].shape == (3, 7) and last["action_is_pad"].tolist() == [False, True,
                                                                                 True]


def test_the_python_api_exports_a_dataset_folder_and_refuses_an_existing_one(dataset_folder,
                                                                             tmp_path):
    import isac_drake as isac
    from isac_drake.errors import IsacError

    written = isac.export_lerobot(dataset_folder, tmp_path / "api")
    assert written.episodes == len(TRIALS) and written.fps == 100
    assert (tmp_path / "api" / "meta" / "info.json").is_file()
    with pytest.raises(IsacError, match="already exists"):
        isac.export_lerobot(dataset_folder, tmp_path / "api")
