"""Trial files and datasets: round trip, manifest, atomic writes, validation."""

from __future__ import annotations

import json
import os
import warnings

import h5py
import numpy as np
import pytest

from isac_drake.data import atomic
from isac_drake.data.dataset import Dataset, load_dataset, write_manifest
from isac_drake.data.errors import DatasetError, TrialFileError
from isac_drake.data.trial import Channel, MotorEvent, Outcome, Trial
from isac_drake.data.trial_file import FORMAT_VERSION, load_trial, save_trial

CHANNELS = (
    Channel("wrist_fx", "N", "S1"),
    Channel("elbow_q", "rad", "S3"),
    Channel("palm_pressure", "kPa", "S5"),
)


def make_trial(trial_id="cat+10_0003", *, category=10, success=True, seed=7, channels=CHANNELS):
    """A small synthetic trial: 3 channels, 50 samples, 3 motor events."""
    rng = np.random.default_rng(seed)
    k = 50
    times = np.cumsum(rng.uniform(0.001, 0.02, k))
    return Trial(
        trial_id=trial_id,
        times=times,
        signals=rng.normal(size=(k, len(channels))) * 1e3,
        channels=tuple(channels),
        motor_events=(
            MotorEvent(0.0, "reach"),
            MotorEvent(0.31, "grasp"),
            MotorEvent(0.6, "pull"),
        ),
        category=category,
        outcome=Outcome(
            success=success,
            slip_m=0.0012345678901234,
            grip_force_n=12.5,
            pad_forces_n=(1.0 / 3.0, 2.5, 8.75),
            pad_names=("index", "middle", "thümb"),
            pull_force_n=4.2,
        ),
        joint_times=times[::5].copy(),
        joint_positions=rng.normal(size=(10, 4)),
        joint_names=("shoulder", "elbow", "wrist_roll", "finger"),
        seed=seed,
        scenario_text="pole at 0.45 m\nroll=+10°",
        draws={"gain": 0.75, "delay_s": 0.125, "noise": 1e-9},
    )


def assert_same(a: Trial, b: Trial) -> None:
    for name in ("times", "signals", "joint_times", "joint_positions"):
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype == np.float64 and x.shape == y.shape, name
        assert x.tobytes() == y.tobytes(), name  # bit-identical
    for name in ("trial_id", "channels", "motor_events", "category", "outcome",
                 "joint_names", "seed", "scenario_text", "draws"):
        assert getattr(a, name) == getattr(b, name), name
    assert type(b.outcome.success) is bool
    assert isinstance(b.outcome.pad_forces_n, tuple)
    assert isinstance(b.outcome.pad_names, tuple)
    assert isinstance(b.channels, tuple) and isinstance(b.joint_names, tuple)
    assert list(b.draws) == list(a.draws)


def test_round_trip_is_exact(tmp_path):
    trial = make_trial()
    path = save_trial(trial, tmp_path)
    assert path == tmp_path / "cat+10_0003.h5"
    assert_same(trial, load_trial(path))
    with h5py.File(path) as f:  # the documented layout
        assert f.attrs["format"] == "isac_drake.trial"
        assert f.attrs["format_version"] == FORMAT_VERSION
        assert f["signals"].compression == "gzip"
        assert f["motor_events/state"].asstr()[()].tolist() == ["reach", "grasp", "pull"]
        assert f["outcome"].attrs["pad_forces_n"].shape == (3,)


def test_round_trip_empty_tuples_and_draws(tmp_path):
    trial = make_trial().replace(
        outcome=Outcome(success=False, slip_m=0.1, grip_force_n=0.0),
        draws={},
        joint_times=np.zeros(0),
        joint_positions=np.zeros((0, 4)),
        scenario_text="",
    )
    back = load_trial(save_trial(trial, tmp_path))
    assert_same(trial, back)
    assert back.outcome.success is False


def test_the_first_contact_round_trips_and_a_file_without_it_has_none(tmp_path):
    import dataclasses

    trial = make_trial()
    assert trial.outcome.first_contact_s is None
    touched = trial.replace(outcome=dataclasses.replace(trial.outcome, first_contact_s=0.4375))
    back = load_trial(save_trial(touched, tmp_path / "a"))
    assert back.outcome.first_contact_s == 0.4375
    path = save_trial(trial, tmp_path / "b")  # none recorded: no attribute, read as None
    with h5py.File(path) as f:
        assert "first_contact_s" not in f["outcome"].attrs
    assert load_trial(path).outcome.first_contact_s is None


def test_flags_among_the_draws_are_bools_and_float_flags_read_as_them(tmp_path):
    trial = make_trial().replace(draws={"roll_deg": 3.5, "reflex": True, "drawn": 0.0,
                                        "max_retries": 2.0})
    assert trial.draws["drawn"] is False  # a 0/1 flag is its truth value
    path = save_trial(trial, tmp_path)
    with h5py.File(path) as f:
        attrs = f["operator"].attrs
        assert attrs["reflex"].dtype == np.bool_ and attrs["drawn"].dtype == np.bool_
        assert attrs["max_retries"].dtype == np.float64
    assert load_trial(path).draws == {"roll_deg": 3.5, "reflex": True, "drawn": False,
                                      "max_retries": 2.0}
    with h5py.File(path, "a") as f:  # a file with its flags as float64 0/1
        for name in ("reflex", "drawn"):
            f["operator"].attrs[name] = np.float64(trial.draws[name])
    back = load_trial(path).draws
    assert back["reflex"] is True and back["drawn"] is False and back["max_retries"] == 2.0


def test_manifest_contents(tmp_path):
    for i, (cat, ok) in enumerate([(0, True), (0, False), (10, True), (-10, False), (10, True)]):
        save_trial(make_trial(f"t{i:03d}", category=cat, success=ok, seed=i), tmp_path)
    path = write_manifest(tmp_path)
    m = json.loads(path.read_text())
    assert m["format_version"] == FORMAT_VERSION
    assert m["channels"] == [{"name": c.name, "unit": c.unit, "sensor": c.sensor} for c in CHANNELS]
    assert m["n_trials"] == 5 and m["n_successes"] == 3
    assert m["category_counts"] == {"-10": 1, "0": 2, "10": 2}
    assert m["success_counts"] == {"-10": 0, "0": 1, "10": 2}
    assert m["trials"] == [f"t{i:03d}.h5" for i in range(5)]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["manifest.json"] + m["trials"]

    d = load_dataset(tmp_path)
    assert isinstance(d, Dataset) and len(d) == 5 and d.problems == []
    assert d.channels == CHANNELS and d.folder == tmp_path
    assert [f"{t.trial_id}.h5" for t in d] == m["trials"]
    assert {c: len(v) for c, v in d.by_category().items()} == {-10: 1, 0: 2, 10: 2}
    assert d.completed_ids() == {f"t{i:03d}" for i in range(5)}
    assert_same(make_trial("t002", category=10, seed=2), d[2])


def test_refuses_overwrite(tmp_path):
    path = save_trial(make_trial(), tmp_path)
    before = path.read_bytes()
    with pytest.raises(FileExistsError, match="cat\\+10_0003.h5"):
        save_trial(make_trial(seed=99), tmp_path)
    assert path.read_bytes() == before


@pytest.mark.parametrize("bad", ["", "../x", "a/b", ".hidden", "-x", "a b", "x\0", "é", "CON", 3])
def test_rejects_unsafe_ids(tmp_path, bad):
    with pytest.raises(ValueError, match="trial_id"):
        save_trial(make_trial(trial_id=bad), tmp_path)
    assert list(tmp_path.iterdir()) == []


def test_refuses_invalid_trial(tmp_path):
    t = make_trial()
    t.signals[3, 1] = np.nan
    with pytest.raises(ValueError, match="NaN.*elbow_q.*sample 3"):
        save_trial(t, tmp_path)
    assert list(tmp_path.iterdir()) == []


def test_interrupted_write_leaves_nothing(tmp_path, monkeypatch):
    real = h5py.Group.create_dataset
    calls = []

    def interrupt(self, *args, **kwargs):
        calls.append(args)
        if len(calls) == 4:
            raise KeyboardInterrupt
        return real(self, *args, **kwargs)

    monkeypatch.setattr(h5py.Group, "create_dataset", interrupt)
    with pytest.raises(KeyboardInterrupt):
        save_trial(make_trial(), tmp_path)
    assert not (tmp_path / "cat+10_0003.h5").exists()
    assert list(tmp_path.iterdir()) == []

    monkeypatch.setattr(h5py.Group, "create_dataset", real)
    assert_same(make_trial(), load_trial(save_trial(make_trial(), tmp_path)))


def test_interrupt_at_rename_and_leftover_tmp_ignored(tmp_path, monkeypatch):
    def interrupt(*args):
        raise KeyboardInterrupt

    monkeypatch.setattr(atomic.os, "replace", interrupt)
    with pytest.raises(KeyboardInterrupt):
        save_trial(make_trial(), tmp_path)
    assert list(tmp_path.iterdir()) == []
    monkeypatch.undo()
    # a temp file left by a killed process is ignored by readers
    (tmp_path / ".cat+10_0004.h5.abc123.tmp").write_bytes(b"\x89HDF partial")
    save_trial(make_trial(), tmp_path)
    assert len(load_dataset(tmp_path, on_error="raise")) == 1
    write_manifest(tmp_path)
    assert json.loads((tmp_path / "manifest.json").read_text())["trials"] == ["cat+10_0003.h5"]


def test_atomic_write_replaces_or_refuses_and_cleans_up(tmp_path):
    path = atomic.write_text_atomic(tmp_path / "sub" / "a.txt", "one")
    assert path.read_text() == "one"  # the folder was created
    atomic.write_text_atomic(path, "two")
    assert path.read_text() == "two"
    with pytest.raises(FileExistsError, match="a.txt"):
        atomic.atomic_write(path, lambda tmp: tmp.write_text("three"), overwrite=False)

    def fail(tmp):
        tmp.write_text("half")
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        atomic.atomic_write(path, fail)
    assert path.read_text() == "two" and [p.name for p in path.parent.iterdir()] == ["a.txt"]


def test_write_json_atomic_turns_nan_and_inf_into_null(tmp_path):
    data = {"a": 1.5, 3: {"b": float("nan"), "c": -np.inf}}
    path = atomic.write_json_atomic(tmp_path / "r.json", data)
    assert path.read_text() == '{\n "a": 1.5,\n "3": {\n  "b": null,\n  "c": null\n }\n}\n'
    path = atomic.write_json_atomic(tmp_path / "l.json", {"x": [1.0, float("nan"), (np.inf,)]})
    assert json.loads(path.read_text()) == {"x": [1.0, None, [None]]}


def test_atomic_files_get_the_permissions_of_an_ordinary_file(tmp_path):
    old = os.umask(0o022)
    try:
        path = atomic.write_text_atomic(tmp_path / "shared.txt", "x")
    finally:
        os.umask(old)
    assert path.stat().st_mode & 0o777 == 0o644  # not mkstemp's owner-only 0600


# ------------------------------------------------------------ bad files ----


def corrupt_truncated(path):
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])


def corrupt_garbage(path):
    path.write_bytes(np.random.default_rng(0).bytes(5000))


def corrupt_version(path):
    with h5py.File(path, "r+") as f:
        f.attrs["format_version"] = 99


def corrupt_format(path):
    with h5py.File(path, "r+") as f:
        del f.attrs["format"]


def corrupt_nan(path):
    with h5py.File(path, "r+") as f:
        f["signals"][7, 2] = np.nan


def corrupt_inf_joints(path):
    with h5py.File(path, "r+") as f:
        f["joint_positions"][2, 1] = -np.inf


def corrupt_nan_operator(path):
    with h5py.File(path, "r+") as f:
        f["operator"].attrs["delay_s"] = np.nan


def corrupt_missing_field(path):
    with h5py.File(path, "r+") as f:
        del f["joint_times"]


def corrupt_missing_outcome_attr(path):
    with h5py.File(path, "r+") as f:
        del f["outcome"].attrs["slip_m"]


def corrupt_shape(path):
    with h5py.File(path, "r+") as f:
        del f["times"]
        f["times"] = np.arange(49.0)


def corrupt_times_order(path):
    with h5py.File(path, "r+") as f:
        f["times"][10] = f["times"][9]


def corrupt_id(path):
    with h5py.File(path, "r+") as f:
        f.attrs["trial_id"] = "other"


BAD_CASES = {
    "truncated": (corrupt_truncated, r"truncated or corrupt"),
    "garbage": (corrupt_garbage, r"truncated or corrupt"),
    "version": (corrupt_version, r"format version.*version 99.*reads version 1"),
    "format": (corrupt_format, r"not an isac_drake trial file"),
    "nan": (corrupt_nan, r"NaN in signals, channel 'palm_pressure', sample 7"),
    "inf": (corrupt_inf_joints, r"-inf in joint_positions, joint 'elbow', sample 2"),
    "nan_operator": (corrupt_nan_operator, r"NaN in operator/delay_s"),
    "missing": (corrupt_missing_field, r"missing field 'joint_times'"),
    "missing_outcome": (corrupt_missing_outcome_attr, r"missing field 'outcome/slip_m'"),
    "shape": (corrupt_shape, r"shape mismatch"),
    "order": (corrupt_times_order, r"times not strictly increasing: sample 10"),
    "id": (corrupt_id, r"does not match the file name"),
}


@pytest.mark.parametrize("case", list(BAD_CASES))
def test_bad_file_raises_trial_file_error(tmp_path, case):
    corrupt, pattern = BAD_CASES[case]
    path = save_trial(make_trial(), tmp_path)
    corrupt(path)
    with pytest.raises(TrialFileError, match=pattern) as info:
        load_trial(path)
    assert "cat+10_0003.h5" in str(info.value)
    assert info.value.path == path
    assert isinstance(info.value, DatasetError)


def test_missing_channel(tmp_path):
    for i in range(3):
        save_trial(make_trial(f"t{i}", seed=i), tmp_path)
    save_trial(make_trial("t9", channels=CHANNELS[:2]).replace(signals=np.ones((50, 2))), tmp_path)
    # without a manifest: compared to the other trials
    with pytest.raises(TrialFileError, match="t9.h5.*missing channel.*palm_pressure.*other trials"):
        load_dataset(tmp_path, on_error="raise")
    # with a manifest: compared to its channel table (t9 is left out of it)
    with pytest.warns(UserWarning, match="t9.h5"):
        write_manifest(tmp_path)
    d = load_dataset(tmp_path, on_error="skip")
    assert [t.trial_id for t in d] == ["t0", "t1", "t2"]
    assert len(d.problems) == 1
    assert "missing channel(s) palm_pressure (compared to manifest.json)" in str(d.problems[0])


def test_dataset_with_good_and_bad_files(tmp_path):
    for i in range(4):
        save_trial(make_trial(f"g{i}", seed=i), tmp_path)
    for name, (corrupt, _) in [("b_nan", BAD_CASES["nan"]), ("b_trunc", BAD_CASES["truncated"])]:
        corrupt(save_trial(make_trial(name), tmp_path))
    with pytest.warns(UserWarning) as record:
        d = load_dataset(tmp_path)
    messages = " ".join(str(w.message) for w in record)
    assert "b_nan.h5" in messages and "b_trunc.h5" in messages
    assert [t.trial_id for t in d] == ["g0", "g1", "g2", "g3"]
    assert [p.path.name for p in d.problems] == ["b_nan.h5", "b_trunc.h5"]
    assert d.completed_ids() == {"g0", "g1", "g2", "g3"}

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert len(load_dataset(tmp_path, on_error="skip").problems) == 2
    with pytest.raises(TrialFileError, match="b_nan.h5"):
        load_dataset(tmp_path, on_error="raise")
    with pytest.raises(ValueError, match="on_error"):
        load_dataset(tmp_path, on_error="ignore")


def test_manifest_listing_vanished_file(tmp_path):
    for i in range(2):
        save_trial(make_trial(f"t{i}", seed=i), tmp_path)
    write_manifest(tmp_path)
    (tmp_path / "t1.h5").unlink()
    d = load_dataset(tmp_path, on_error="skip")
    assert len(d) == 1 and "t1.h5" in str(d.problems[0]) and "missing" in str(d.problems[0])


def test_folder_errors(tmp_path):
    with pytest.raises(DatasetError, match="does not exist"):
        load_dataset(tmp_path / "nope")
    with pytest.raises(DatasetError, match="no trial files"):
        load_dataset(tmp_path)
    corrupt_garbage(tmp_path / "x.h5")
    with pytest.raises(DatasetError, match="no valid trial.*x.h5"):
        load_dataset(tmp_path, on_error="skip")


def test_manifest_wrong_version(tmp_path):
    save_trial(make_trial(), tmp_path)
    path = write_manifest(tmp_path)
    m = json.loads(path.read_text())
    m["format_version"] = 2
    path.write_text(json.dumps(m))
    with pytest.raises(DatasetError, match="manifest.json.*version 2.*reads version 1"):
        load_dataset(tmp_path)
    path.write_text("{not json")
    with pytest.raises(DatasetError, match="manifest.json.*unreadable"):
        load_dataset(tmp_path)
