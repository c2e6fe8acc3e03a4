"""The SMC signal steps (episodes, features, normalization, salience,
characteristic signals, signal sets) on synthetic trials (fast; no
simulation, no pydrake).

The synthetic dataset: see synthetic_trials.py.
"""

from __future__ import annotations

import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from isac_drake.data.trial import MotorEvent
from isac_drake.smc.signals.characteristic import characteristic_signals
from isac_drake.smc.signals.episodes import (
    EpisodeSequenceError, check_sequences, default_lengths, episode_states, episodes,
    rational_factors, resample_episode, smooth)
from isac_drake.smc.signals.features import prepare
from isac_drake.smc.signals.normalization import energy_normalize
from isac_drake.smc.signals.salience import salience_report, salience_scores, select_salient
from isac_drake.smc.signals.signal_sets import FT6, signal_set

from synthetic_trials import (
    CONSTANT_CHANNEL, NAMES, RANDOM_CHANNEL, STATES, make_trial, template)


@pytest.fixture(scope="module")
def trials():
    return [make_trial(c, r) for c in (0, 10, -10) for r in range(8)]


# ---------------------------------------------------------------- episodes

def test_episodes_cut_at_motor_events(trials):
    t = trials[0]
    eps = episodes(t)
    assert [e.state for e in eps] == list(STATES)
    assert [e.index for e in eps] == list(range(len(STATES)))
    assert sum(e.n_samples for e in eps) == t.times.size  # first event at t=0
    starts = [ev.time for ev in t.motor_events] + [np.inf]
    for p, e in enumerate(eps):
        assert e.signals.shape == (e.times.size, len(NAMES))
        assert np.all(e.times >= starts[p] - 1e-9) and np.all(e.times < starts[p + 1] - 1e-9)
        np.testing.assert_array_equal(e.signals, t.signals[np.isin(t.times, e.times)])
    # the last episode runs to the end of the trial
    assert eps[-1].times[-1] == t.times[-1]
    assert episode_states(t) == STATES


def test_episode_boundary_sample_on_an_event_belongs_to_the_new_episode():
    times = np.arange(10) * 0.1  # 0.30000000000000004 etc.
    t = make_trial(0, 0).replace(
        times=times, signals=np.arange(10.0)[:, None] * np.ones((1, len(NAMES))),
        motor_events=(MotorEvent(0.0, "approach"), MotorEvent(0.3, "stop"),
                      MotorEvent(0.3, "grasp"), MotorEvent(0.7, "hold")))
    eps = episodes(t)
    assert [e.n_samples for e in eps] == [3, 0, 4, 3]
    assert eps[2].signals[0, 0] == 3.0 and eps[3].signals[0, 0] == 7.0


def test_episodes_reject_unordered_events():
    t = make_trial(0, 0)
    bad = t.replace(motor_events=(MotorEvent(0.0, "fixation"), MotorEvent(1.0, "servo"),
                                  MotorEvent(0.5, "approach")))
    with pytest.raises(ValueError, match="time order"):
        episodes(bad)


def test_check_sequences_names_the_odd_trial(trials):
    assert check_sequences(trials) == STATES
    odd = make_trial(10, 99, states=("fixation", "servo", "approach", "grasp", "hold",
                                     "release"))
    with pytest.raises(EpisodeSequenceError) as err:
        check_sequences(trials[:5] + [odd] + trials[5:])
    msg = str(err.value)
    assert isinstance(err.value, ValueError)
    assert odd.trial_id in msg
    assert "fixation -> servo -> approach -> grasp -> hold -> release" in msg
    assert " -> ".join(STATES) in msg  # the majority sequence
    assert trials[0].trial_id not in msg
    with pytest.raises(EpisodeSequenceError, match=re.escape(odd.trial_id)):
        prepare(trials + [odd], "approach")


# ---------------------------------------------------------------- resampling

def test_rational_factors():
    assert rational_factors(100, 150) == (3, 2)
    assert rational_factors(150, 100) == (2, 3)
    assert rational_factors(37, 37) == (1, 1)
    assert rational_factors(97, 100) == (100, 97)
    with pytest.raises(ValueError, match="1 sample"):
        rational_factors(1, 10)
    with pytest.raises(ValueError, match="K_p"):
        rational_factors(10, 1)


@settings(max_examples=60, deadline=None)
@given(k=st.integers(2, 300), K_p=st.integers(2, 300), n=st.integers(1, 3),
       c=st.floats(-1e3, 1e3, allow_nan=False))
def test_resample_length_and_constant(k, K_p, n, c):
    x = np.full((k, n), c)
    y = resample_episode(x, K_p)
    assert y.shape == (K_p, n)
    np.testing.assert_allclose(y, c, rtol=1e-9, atol=1e-9)
    U, D = rational_factors(k, K_p)
    assert U * k == D * K_p and np.gcd(U, D) == 1


def test_resample_keeps_the_shape_of_a_smooth_signal():
    k, K_p = 83, 200
    u = np.arange(k) / k
    y = resample_episode(np.sin(2 * np.pi * u), K_p)
    v = np.arange(K_p) / K_p  # output sample i sits at input position i*k/K_p
    inner = slice(10, -10)
    np.testing.assert_allclose(y[inner], np.sin(2 * np.pi * v)[inner], atol=0.02)
    assert resample_episode(np.arange(5.0), 5).tolist() == [0, 1, 2, 3, 4]
    # a ramp comes out exactly, at the output positions i*k/K_p
    ramp = resample_episode(np.column_stack([3.0 - 0.5 * np.arange(k), np.full(k, 9.81)]), K_p)
    np.testing.assert_allclose(ramp[:, 0], 3.0 - 0.5 * np.arange(K_p) * k / K_p, atol=1e-9)
    assert np.all(ramp[:, 1] == 9.81)


def test_resample_rejects_too_short_episodes():
    with pytest.raises(ValueError, match="at least 2"):
        resample_episode(np.ones((1, 3)), 10)
    with pytest.raises(ValueError, match="at least 2"):
        resample_episode(np.ones((0, 3)), 10)


def test_default_lengths_are_median_episode_lengths(trials):
    counts = np.array([[e.n_samples for e in episodes(t)] for t in trials])
    assert default_lengths(trials) == tuple(int(round(m)) for m in np.median(counts, axis=0))


# ---------------------------------------------------------------- smoothing

def test_smooth_preserves_length_and_attenuates_white_noise():
    rng = np.random.default_rng(0)
    x = rng.normal(size=(3, 4000))
    y = smooth(x, axis=-1)
    assert y.shape == x.shape
    assert np.std(y) < 0.6 * np.std(x)
    # along axis 0 as well
    assert smooth(x.T, axis=0).shape == x.T.shape
    np.testing.assert_allclose(smooth(x.T, axis=0), y.T)


def test_smooth_keeps_a_cubic_and_short_signals():
    t = np.linspace(-1, 1, 50)
    cubic = 2 * t**3 - t**2 + 0.5 * t + 3
    np.testing.assert_allclose(smooth(cubic), cubic, atol=1e-10)
    short = np.array([1.0, 5.0, -2.0])
    np.testing.assert_array_equal(smooth(short), short)
    assert smooth(np.arange(6.0)).shape == (6,)


# ---------------------------------------------------------------- energy normalization

@settings(max_examples=80, deadline=None)
@given(x=hnp.arrays(np.float64, hnp.array_shapes(min_dims=2, max_dims=2, min_side=1, max_side=40),
                    elements=st.floats(-1e6, 1e6, allow_nan=False, allow_subnormal=False)),
       center=st.booleans())
def test_energy_normalize_unit_norm_or_zero(x, center):
    y = energy_normalize(x, axis=-1, center=center)
    assert y.shape == x.shape and np.all(np.isfinite(y))
    norms = np.linalg.norm(y, axis=-1)
    assert np.all(np.isclose(norms, 1.0) | (norms == 0.0))
    if not center:
        nonzero = np.any(x != 0, axis=-1)
        np.testing.assert_allclose(norms[nonzero], 1.0)
        assert np.all(norms[~nonzero] == 0.0)
        # same direction as x
        np.testing.assert_allclose(y * np.linalg.norm(x, axis=-1, keepdims=True), x,
                                   atol=1e-6 * (1 + np.abs(x).max()))


def test_energy_normalize_zero_safe_and_centering():
    x = np.array([[0.0] * 5, [9.81] * 5, [1.0, 2.0, 3.0, 4.0, 5.0]])
    y = energy_normalize(x, axis=-1, center=True)
    assert np.all(y[:2] == 0.0)
    assert np.isclose(np.linalg.norm(y[2]), 1.0) and np.isclose(y[2].mean(), 0.0)
    y = energy_normalize(x, axis=-1, center=False)
    assert np.all(y[0] == 0.0)
    np.testing.assert_allclose(y[1], 1 / np.sqrt(5))
    # along axis 0 of an episode's (k, N) samples
    np.testing.assert_allclose(energy_normalize(x.T, axis=0, center=True),
                               energy_normalize(x, center=True).T)


# ---------------------------------------------------------------- prepare

def test_prepare_shapes_and_factors(trials):
    d = prepare(trials, "approach")
    p = STATES.index("approach")
    assert d.state == "approach" and d.index == p
    assert d.K_p == default_lengths(trials)[p]
    assert d.X.shape == (len(trials), len(NAMES), d.K_p)
    assert d.y.tolist() == [t.category for t in trials]
    assert d.trial_ids == tuple(t.trial_id for t in trials)
    assert d.channel_names == NAMES
    for t, k, (U, D) in zip(trials, d.lengths, d.factors):
        assert k == episodes(t)[p].n_samples
        assert (U, D) == rational_factors(k, d.K_p)

    d2 = prepare(trials, p, K_p=64, channels=["force_z", "arm_x"], smooth=False)
    assert d2.X.shape == (len(trials), 2, 64) and d2.channel_names == ("force_z", "arm_x")
    assert not d2.smoothed
    # only the episode's own samples are used
    e = episodes(trials[3])[p]
    np.testing.assert_allclose(
        d2.X[3, 0], resample_episode(e.signals[:, NAMES.index("force_z")], 64))
    # by index (negative too) and by name give the same
    np.testing.assert_array_equal(prepare(trials, -1).X, prepare(trials, "release").X)


def test_prepare_errors(trials):
    with pytest.raises(KeyError, match="no_such_channel"):
        prepare(trials, "approach", channels=["force_x", "no_such_channel"])
    with pytest.raises(KeyError, match="'reach'"):
        prepare(trials, "reach")
    short = trials[0].replace(trial_id="too_short", motor_events=tuple(
        MotorEvent(e.time if e.state != "grasp" else trials[0].motor_events[3].time + 0.005,
                   e.state) for e in trials[0].motor_events))
    with pytest.raises(ValueError, match="too_short"):
        prepare([short] + trials[1:], "stop")


# ---------------------------------------------------------------- salience

def test_salience_ranks_consistent_channels_above_random(trials):
    d = prepare(trials, "approach")
    scores = salience_scores(d.X, d.y)
    assert scores.shape == (len(NAMES),) and np.all(np.isfinite(scores))
    s = dict(zip(NAMES, scores))
    assert s[CONSTANT_CHANNEL] == 0.0
    assert s[RANDOM_CHANNEL] < 0.3
    for name in ("force_x", "force_z", "torque_y", "arm_z"):
        assert s[name] > 0.8 > s[RANDOM_CHANNEL]
    selected = select_salient(scores, NAMES)
    assert RANDOM_CHANNEL not in selected and CONSTANT_CHANNEL not in selected
    assert "force_x" in selected
    assert list(selected) == [n for n in NAMES if n in selected]  # channel order
    assert select_salient(scores, NAMES, threshold=2.0) == ()


def test_salience_of_pure_noise_is_near_zero():
    rng = np.random.default_rng(1)
    X = rng.normal(size=(12, 3, 100))
    X[:, 1] = np.sin(np.linspace(0, 3, 100)) + 0.01 * X[:, 1]
    scores = salience_scores(X, np.repeat([0, 10, -10], 4))
    assert abs(scores[0]) < 0.15 and scores[1] > 0.99 and abs(scores[2]) < 0.15
    with pytest.raises(ValueError, match="2 or more"):
        salience_scores(X[:3], [0, 10, -10])


def test_salience_report(trials):
    rep = salience_report(trials)
    assert list(rep) == list(STATES)
    for state, r in rep.items():
        assert set(r["scores"]) == set(NAMES)
        assert all(r["scores"][c] >= 0.5 for c in r["selected"])
        assert RANDOM_CHANNEL not in r["selected"]
    rep = salience_report(trials, only=["approach", 3], K_p={"approach": 50},
                            channels=FT6, threshold=0.9)
    assert list(rep) == ["approach", "stop"] and rep["approach"]["K_p"] == 50
    assert set(rep["stop"]["scores"]) == set(FT6)


# ---------------------------------------------------------------- characteristic signals

def test_characteristic_signals_recover_the_templates(trials):
    d = prepare(trials, "approach")
    chi = characteristic_signals(d.X, d.y, center=True)
    assert list(chi) == [0, 10, -10]
    u = np.arange(d.K_p) / d.K_p
    for c, x in chi.items():
        assert x.shape == (len(NAMES), d.K_p)
        norms = np.linalg.norm(x, axis=-1)
        for j, name in enumerate(NAMES):
            if name == CONSTANT_CHANNEL:
                assert norms[j] == 0.0
                continue
            assert np.isclose(norms[j], 1.0)
            if name == RANDOM_CHANNEL:
                continue
            ref = template(c, j, d.index, u)
            assert np.corrcoef(x[j], ref)[0, 1] > 0.95, (c, name)
    # uncentred: the mean divided by its norm
    chi_raw = characteristic_signals(d.X, d.y, center=False)
    m = d.X[d.y == 10].mean(axis=0)
    np.testing.assert_allclose(chi_raw[10], m / np.linalg.norm(m, axis=-1, keepdims=True))


# ---------------------------------------------------------------- signal sets

def test_signal_sets():
    assert signal_set("ft6", NAMES) == list(FT6)
    assert signal_set("ft6+z", NAMES) == list(FT6) + ["arm_z"]
    assert signal_set("ft6+xyz", NAMES) == list(FT6) + ["arm_x", "arm_y", "arm_z"]
    assert len(signal_set("ft6+xyz", NAMES)) == 9
    assert signal_set("all", NAMES) == list(NAMES)
    assert signal_set("salient", NAMES, salient=["torque_x", "arm_z"]) == ["arm_z", "torque_x"]
    with pytest.raises(KeyError, match="'ft7'"):
        signal_set("ft7", NAMES)
    with pytest.raises(ValueError, match="salient"):
        signal_set("salient", NAMES)
    with pytest.raises(KeyError, match="arm_z"):
        signal_set("ft6+z", [n for n in NAMES if n != "arm_z"])
    with pytest.raises(KeyError, match="bogus"):
        signal_set("salient", NAMES, salient=["bogus"])


# ------------------------------------------------- fitted inside the split

def _corrupted(trial, channel: str, stretch: float, rng):
    """`trial` with its 'stop' episode `stretch` times longer (the later events
    moved) and `channel` replaced by huge noise."""
    from dataclasses import replace

    events = list(trial.motor_events)
    i = [e.state for e in events].index("stop")
    grow = (stretch - 1) * (events[i + 1].time - events[i].time)
    moved = events[:i + 1] + [MotorEvent(e.time + grow, e.state) for e in events[i + 1:]]
    dt = trial.times[1] - trial.times[0]
    times = np.arange(0.0, trial.times[-1] + grow + dt / 2, dt)
    signals = np.stack([np.interp(times, trial.times, s) for s in trial.signals.T], axis=1)
    signals[:, NAMES.index(channel)] = 1e6 * rng.standard_normal(len(times))
    return replace(trial, times=times, signals=signals, motor_events=tuple(moved))


def test_k_p_and_salient_channels_come_from_the_training_trials_only(trials):
    from isac_drake.smc.evaluation import random_splits
    from isac_drake.smc.signals.split_features import fit_splits

    y = np.array([t.category for t in trials])
    splits = random_splits(y, 5, 3, n_splits=2, seed=1)
    sets = ("ft6", "salient")
    before = fit_splits(trials, "stop", splits, set_names=sets)
    assert "force_x" in before[0].salient
    rng = np.random.default_rng(0)
    test0 = set(splits[0].test.tolist())
    changed = [_corrupted(t, "force_x", 3.0, rng) if i in test0 else t
               for i, t in enumerate(trials)]
    after = fit_splits(changed, "stop", splits, set_names=sets)
    assert after[0].K_p == before[0].K_p and after[0].salient == before[0].salient
    assert after[0].signal_sets == before[0].signal_sets
    np.testing.assert_array_equal(after[0].X[splits[0].train], before[0].X[splits[0].train])
    assert after[0].X.shape == (len(trials), len(NAMES), before[0].K_p)
    # the same change, seen by a protocol that fits on all trials, moves both
    assert prepare(changed, "stop").K_p > prepare(trials, "stop").K_p
    every = prepare(changed, "stop")
    assert "force_x" not in select_salient(salience_scores(every.X, every.y), NAMES)
    # and split 1, which trains on some of the changed trials, sees them
    assert set(splits[1].train.tolist()) & test0
    assert (after[1].K_p, after[1].salient) != (before[1].K_p, before[1].salient)


def test_fit_splits_refuses_a_split_without_salient_channels(trials):
    from isac_drake.smc.evaluation import random_splits
    from isac_drake.smc.signals.split_features import EmptySignalSetError, fit_splits

    y = np.array([t.category for t in trials])
    splits = random_splits(y, 5, 3, n_splits=1, seed=0)
    with pytest.raises(EmptySignalSetError, match="no channel is salient"):
        fit_splits(trials, "stop", splits, set_names=("salient",), salience_threshold=1.01)
    assert fit_splits(trials, "stop", splits, set_names=("ft6",),
                      salience_threshold=1.01)[0].salient == ()
