"""`isac-smc export --video`: the head camera's video, observation.images.head,
as LeRobot v3 stores videos; read back with PyAV.

The encoding and the tables are tested with synthetic frames (cheap); one
simulated trial is exported with the real rendering (~25 s: the trial
simulated again and its camera rendered at each of its 834 bus samples),
and a trial whose file was altered is refused (its frames stubbed out: the
refusal comes from the simulation alone).

av and pyarrow are imported unconditionally: both are in the [test] extra."""

from __future__ import annotations

import json

import av
import numpy as np
import pyarrow.parquet as pq
import pytest

from isac_drake.data.dataset import write_manifest
from isac_drake.data.lerobot_export import VIDEO_KEY, ExportError, export_lerobot
from isac_drake.data.trial_file import save_trial
from test_export_lerobot import FEATURES, TRIALS, exportable

H, W = 48, 64
VIDEO_DIR = f"videos/{VIDEO_KEY}"


def cli(argv) -> int:
    from isac_drake.apps import cli as command_line

    return command_line.main(argv)


def read_json(path):
    return json.loads(path.read_text())


def decoded(path) -> list[np.ndarray]:
    with av.open(str(path)) as f:
        return [frame.to_ndarray(format="rgb24") for frame in f.decode(video=0)]


def episodes_table(out):
    return pq.read_table(out / "meta/episodes/chunk-000/file-000.parquet").to_pylist()


def grey(trial, *, shape=(H, W)):
    """Synthetic frames: a trial's frame k is a grey level of its episode
    with a horizontal ramp of k (so that frames differ)."""
    level = 40 + 50 * (abs(trial.category) // 10) + 30 * (trial.seed % 2)
    for k in range(len(trial.times)):
        frame = np.full((*shape, 3), level, dtype=np.uint8)
        frame[:, : (k % shape[1]), 0] = 255
        yield frame


def level_of(frames) -> float:
    return float(np.median(np.stack(frames)[..., 1]))


# ------------------------------------------------- the encoding itself ----


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    trials = sorted((exportable(c, r) for c, r in TRIALS), key=lambda t: t.trial_id)
    out = tmp_path_factory.mktemp("video") / "isac_video"
    done = export_lerobot(trials, out, video=grey, video_files_size_in_mb=0.001)
    return out, trials, done


def test_the_video_is_lerobots_v3_feature_and_files(synthetic):
    out, trials, done = synthetic
    info = read_json(out / "meta/info.json")
    assert info["video_path"] == ("videos/{video_key}/chunk-{chunk_index:03d}/"
                                  "file-{file_index:03d}.mp4")
    f = info["features"]
    assert list(f) == [*FEATURES[:2], VIDEO_KEY, *FEATURES[2:]]
    ft = f[VIDEO_KEY]
    assert ft["dtype"] == "video" and ft["shape"] == [H, W, 3]
    assert ft["names"] == ["height", "width", "channels"]
    assert ft["info"] == {"video.height": H, "video.width": W,
                          "video.codec": {"libsvtav1": "av1", "libx264": "h264",
                                          "mpeg4": "mpeg4"}[done.video_codec],
                          "video.pix_fmt": "yuv420p", "video.is_depth_map": False,
                          "video.fps": 100, "video.channels": 3, "has_audio": False}
    # the data files hold no video column
    assert pq.read_schema(out / "data/chunk-000/file-000.parquet").names == list(FEATURES)
    assert done.video_files == len(trials)  # a tiny size limit: one episode per file
    files = sorted(p.relative_to(out).as_posix() for p in (out / "videos").rglob("*.mp4"))
    assert files == [f"{VIDEO_DIR}/chunk-000/file-{n:03d}.mp4" for n in range(len(trials))]


def test_each_episodes_row_says_where_its_frames_are(synthetic):
    out, trials, _ = synthetic
    for row, trial in zip(episodes_table(out), trials):
        k = len(trial.times)
        assert row[f"{VIDEO_DIR}/chunk_index"] == 0
        path = out / VIDEO_DIR / f"chunk-000/file-{row[f'{VIDEO_DIR}/file_index']:03d}.mp4"
        frames = decoded(path)
        start = round(row[f"{VIDEO_DIR}/from_timestamp"] * 100)
        assert row[f"{VIDEO_DIR}/to_timestamp"] == pytest.approx((start + k) / 100)
        assert len(frames) >= start + k
        mine = frames[start:start + k]
        assert mine[0].shape == (H, W, 3)
        assert abs(level_of(mine) - level_of(list(grey(trial)))) <= 3
        assert np.asarray(row[f"stats/{VIDEO_KEY}/mean"]).shape == (3, 1, 1)
        assert row[f"stats/{VIDEO_KEY}/count"] == [k]


def test_episodes_share_a_file_up_to_its_size_and_are_timed_in_it(tmp_path):
    trials = sorted((exportable(c, r) for c, r in TRIALS), key=lambda t: t.trial_id)
    done = export_lerobot(trials, tmp_path / "one", video=grey)
    assert done.video_files == 1
    rows = episodes_table(tmp_path / "one")
    frames = decoded(tmp_path / "one" / VIDEO_DIR / "chunk-000/file-000.mp4")
    lengths = [len(t.times) for t in trials]
    assert len(frames) == sum(lengths)
    starts = np.concatenate([[0], np.cumsum(lengths)[:-1]]) / 100
    assert [r[f"{VIDEO_DIR}/from_timestamp"] for r in rows] == pytest.approx(starts.tolist())
    assert [r[f"{VIDEO_DIR}/to_timestamp"] for r in rows] == pytest.approx(
        (starts + np.array(lengths) / 100).tolist())
    with av.open(str(tmp_path / "one" / VIDEO_DIR / "chunk-000/file-000.mp4")) as f:
        stream = f.streams.video[0]
        pts = [float(fr.pts * fr.time_base) for fr in f.decode(video=0)]
        assert int(stream.base_rate) == 100
    np.testing.assert_allclose(pts, np.arange(len(frames)) / 100, atol=1e-6)


def test_the_videos_stats_are_per_channel_in_0_1_and_exact(tmp_path):
    trials = [exportable(0, 0)]
    export_lerobot(trials, tmp_path / "s", video=grey)
    s = read_json(tmp_path / "s/meta/stats.json")[VIDEO_KEY]
    pixels = np.stack(list(grey(trials[0]))).astype(float) / 255  # (k, H, W, 3)
    per_channel = pixels.reshape(-1, 3)
    np.testing.assert_allclose(np.asarray(s["mean"])[:, 0, 0], per_channel.mean(0), atol=1e-12)
    np.testing.assert_allclose(np.asarray(s["std"])[:, 0, 0], per_channel.std(0), atol=1e-9)
    np.testing.assert_allclose(np.asarray(s["max"])[:, 0, 0], per_channel.max(0))
    for q in ("q01", "q50", "q99"):
        np.testing.assert_allclose(np.asarray(s[q])[:, 0, 0],
                                   np.quantile(per_channel, int(q[1:]) / 100, axis=0),
                                   atol=1e-12)
    assert s["count"] == [len(trials[0].times)]


def test_too_few_frames_or_frames_of_another_shape_write_nothing(tmp_path):
    trial = exportable(0, 0)

    def short(t):
        return list(grey(t))[:-1]

    def mixed(t):
        frames = list(grey(t))
        frames[3] = frames[3][:, :-2]
        return frames

    for source, said in ((short, "video frames for its"), (mixed, "frame 3 is")):
        with pytest.raises(ExportError, match=said):
            export_lerobot([trial], tmp_path / "out", video=source)
        assert list(tmp_path.iterdir()) == []


def test_video_without_pyav_is_refused_in_one_line(tmp_path, capsys, monkeypatch):
    import sys

    folder = tmp_path / "ds"
    save_trial(exportable(0, 0), folder)
    write_manifest(folder)
    monkeypatch.setitem(sys.modules, "av", None)  # import av -> ImportError
    assert cli(["export", str(folder), "--out", str(tmp_path / "out"), "--video"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "needs PyAV" in err
    assert "pip install 'isac_drake[export]'" in err
    assert not (tmp_path / "out").exists()


def test_an_autonomous_trial_is_refused_for_video(tmp_path, capsys):
    folder = tmp_path / "ds"
    trial = exportable(0, 0)
    save_trial(trial.replace(draws={**trial.draws, "reflex": True}), folder)  # autonomous
    write_manifest(folder)
    assert cli(["export", str(folder), "--out", str(tmp_path / "out"), "--video"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "teleoperated trials only" in err
    assert not (tmp_path / "out").exists()


# ---------------------------------------------- a trial simulated again ----


@pytest.fixture(scope="module")
def simulated_export(aligned_trial, tmp_path_factory):
    """The aligned fixture trial (its scenario's perception renders: the
    station has the head camera), saved and exported with --video."""
    folder = tmp_path_factory.mktemp("sim_ds")
    save_trial(aligned_trial, folder)
    write_manifest(folder)
    out = tmp_path_factory.mktemp("sim_out") / "isac_video"
    assert cli(["export", str(folder), "--format", "lerobot", "--out", str(out),
                "--video"]) == 0
    return out, aligned_trial


def test_a_simulated_trials_video_has_a_frame_per_bus_sample(simulated_export):
    from isac_drake.sim.vision.head_camera import HEIGHT, WIDTH

    out, trial = simulated_export
    from isac_drake.sim.scenario import scenario_from_yaml

    assert scenario_from_yaml(trial.scenario_text).perception.renders  # a camera in the station
    frames = decoded(out / VIDEO_DIR / "chunk-000/file-000.mp4")
    assert len(frames) == len(trial.times)
    assert frames[0].shape == (HEIGHT, WIDTH, 3)
    info = read_json(out / "meta/info.json")
    assert info["features"][VIDEO_KEY]["shape"] == [HEIGHT, WIDTH, 3]
    assert info["features"][VIDEO_KEY]["info"]["video.fps"] == info["fps"] == 100
    (row,) = episodes_table(out)
    assert (row[f"{VIDEO_DIR}/chunk_index"], row[f"{VIDEO_DIR}/file_index"]) == (0, 0)
    assert row[f"{VIDEO_DIR}/from_timestamp"] == 0.0
    assert row[f"{VIDEO_DIR}/to_timestamp"] == pytest.approx(len(trial.times) / 100)
    # the scene moves: the arm comes into view as it reaches
    assert np.abs(frames[-1].astype(int) - frames[0].astype(int)).mean() > 5


def test_the_frames_are_the_cameras_images_at_the_bus_times(simulated_export):
    """Decoded frames against the camera rendered straight from the trial
    simulated again: equal up to the codec's loss."""
    from isac_drake.apps.trial_video import head_camera_frames

    out, trial = simulated_export
    frames = decoded(out / VIDEO_DIR / "chunk-000/file-000.mp4")
    first = next(iter(head_camera_frames(trial)))
    assert np.abs(frames[0].astype(int) - first.astype(int)).mean() < 4


def test_a_trial_whose_signals_were_altered_is_refused_as_not_reproducing(
        aligned_trial, tmp_path, capsys, monkeypatch):
    from isac_drake.sim.vision.render_scene import RenderScene

    # the refusal comes from the simulation; no need to render
    monkeypatch.setattr(RenderScene, "render_color",
                        lambda self, q: np.zeros((H, W, 3), dtype=np.uint8))
    signals = aligned_trial.signals.copy()
    signals[100, 0] += 1e-9
    folder = tmp_path / "ds"
    save_trial(aligned_trial.replace(signals=signals), folder)
    write_manifest(folder)
    assert cli(["export", str(folder), "--out", str(tmp_path / "out"), "--video"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert f"trial {aligned_trial.trial_id} does not simulate again as recorded" in err[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ds"]
