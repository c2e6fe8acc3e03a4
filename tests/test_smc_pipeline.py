"""isac_drake.smc.pipeline on synthetic trials (fast; no simulation, no pydrake).

The synthetic dataset: every trial has the seven motor states with random
durations, sampled at 100 Hz. In each episode a channel follows a smooth
template of (category, channel, episode) evaluated at the warped episode
phase u in [0, 1) (a per-trial duration and a mild non-linear warp), plus
white noise; "proximity_2" is instead a smooth random signal drawn anew for
every trial (uninformative) and "touch_1" is exactly constant.
"""

from __future__ import annotations

import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from isac_drake.smc import pipeline as P
from isac_drake.data.trial import Channel, MotorEvent, Outcome, Trial

BUS = (
    [(n, "m", "S1") for n in ("arm_x", "arm_y", "arm_z")]
    + [(n, "rad", "S1") for n in ("arm_roll", "arm_pitch", "arm_yaw")]
    + [(n, "rad", "S2") for n in ("finger_1", "finger_2", "thumb")]
    + [(n, "N", "S3") for n in ("force_x", "force_y", "force_z")]
    + [(n, "N m", "S3") for n in ("torque_x", "torque_y", "torque_z")]
    + [("proximity_1", "m", "S4"), ("proximity_2", "m", "S5"),
       ("touch_1", "N", "S6"), ("touch_2", "N", "S7")])
CHANNELS = tuple(Channel(*c) for c in BUS)
NAMES = tuple(c.name for c in CHANNELS)
STATES = P.MOTOR_STATES
DURATIONS = {  # (min, max) [s]
    "fixation": (0.3, 0.5), "servo": (1.0, 1.5), "approach": (0.8, 1.4), "stop": (0.2, 0.4),
    "grasp": (0.5, 0.8), "hold": (0.5, 0.8), "release": (0.4, 0.6)}
DT = 0.01
RANDOM_CHANNEL = "proximity_2"
CONSTANT_CHANNEL = "touch_1"
NOISE = 0.05


def template(category: int, channel: int, episode: int, u: np.ndarray) -> np.ndarray:
    """A smooth signal on u in [0, 1], fixed by (category, channel, episode);
    different categories give clearly different shapes."""
    rng = np.random.default_rng([abs(category) * 2 + (category < 0), channel, episode])
    a = rng.normal(size=3)
    ph = rng.uniform(0, 2 * np.pi, size=3)
    return 2.0 + sum(a[i] * np.sin(np.pi * (i + 1) * u + ph[i]) for i in range(3))


def make_trial(category: int, r: int, states=STATES, noise=NOISE) -> Trial:
    rng = np.random.default_rng([7, abs(category) * 2 + (category < 0), r])
    dur = [rng.uniform(*DURATIONS[s]) for s in states]
    starts = np.concatenate([[0.0], np.cumsum(dur)])
    times = np.arange(0.0, starts[-1], DT)
    signals = np.empty((times.size, len(CHANNELS)))
    for p in range(len(states)):
        m = (times >= starts[p] - 1e-9) & (times < starts[p + 1] - 1e-9)
        u = (times[m] - starts[p]) / dur[p]
        u = u ** rng.uniform(0.9, 1.1)  # a mild non-linear warp on top of the duration
        for j in range(len(CHANNELS)):
            signals[m, j] = template(category, j, p, u)
    signals += noise * rng.normal(size=signals.shape)
    # An uninformative channel: a smooth signal drawn anew for every trial.
    jr = NAMES.index(RANDOM_CHANNEL)
    f = rng.uniform(0.5, 3.0, size=4)
    signals[:, jr] = sum(rng.normal() * np.sin(2 * np.pi * f[i] * times + rng.uniform(0, 6))
                         for i in range(4))
    signals[:, NAMES.index(CONSTANT_CHANNEL)] = 0.25
    events = tuple(MotorEvent(float(t), s) for t, s in zip(starts[:-1], states))
    return Trial(
        trial_id=f"cat{category:+d}_{r:02d}", times=times, signals=signals, channels=CHANNELS,
        motor_events=events, category=category,
        outcome=Outcome(success=category == 0, slip_m=0.0, grip_force_n=0.0),
        joint_times=times[:1], joint_positions=np.zeros((1, 1)), joint_names=("j",),
        seed=r, scenario_text="")


@pytest.fixture(scope="module")
def trials():
    return [make_trial(c, r) for c in (0, 10, -10) for r in range(8)]


# ---------------------------------------------------------------- episodes

def test_episodes_cut_at_motor_events(trials):
    t = trials[0]
    eps = P.episodes(t)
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
    assert P.episode_states(t) == STATES


def test_episode_boundary_sample_on_an_event_belongs_to_the_new_episode():
    times = np.arange(10) * 0.1  # 0.30000000000000004 etc.
    t = make_trial(0, 0).replace(
        times=times, signals=np.arange(10.0)[:, None] * np.ones((1, len(NAMES))),
        motor_events=(MotorEvent(0.0, "approach"), MotorEvent(0.3, "stop"),
                      MotorEvent(0.3, "grasp"), MotorEvent(0.7, "hold")))
    eps = P.episodes(t)
    assert [e.n_samples for e in eps] == [3, 0, 4, 3]
    assert eps[2].signals[0, 0] == 3.0 and eps[3].signals[0, 0] == 7.0


def test_episodes_reject_unordered_events():
    t = make_trial(0, 0)
    bad = t.replace(motor_events=(MotorEvent(0.0, "fixation"), MotorEvent(1.0, "servo"),
                                  MotorEvent(0.5, "approach")))
    with pytest.raises(ValueError, match="time order"):
        P.episodes(bad)


def test_check_sequences_names_the_odd_trial(trials):
    assert P.check_sequences(trials) == STATES
    odd = make_trial(10, 99, states=("fixation", "servo", "approach", "grasp", "hold",
                                     "release"))
    with pytest.raises(P.EpisodeSequenceError) as err:
        P.check_sequences(trials[:5] + [odd] + trials[5:])
    msg = str(err.value)
    assert isinstance(err.value, ValueError)
    assert odd.trial_id in msg
    assert "fixation -> servo -> approach -> grasp -> hold -> release" in msg
    assert " -> ".join(STATES) in msg  # the majority sequence
    assert trials[0].trial_id not in msg
    with pytest.raises(P.EpisodeSequenceError, match=re.escape(odd.trial_id)):
        P.prepare(trials + [odd], "approach")


# ---------------------------------------------------------------- resampling

def test_rational_factors():
    assert P.rational_factors(100, 150) == (3, 2)
    assert P.rational_factors(150, 100) == (2, 3)
    assert P.rational_factors(37, 37) == (1, 1)
    assert P.rational_factors(97, 100) == (100, 97)
    with pytest.raises(ValueError, match="1 sample"):
        P.rational_factors(1, 10)
    with pytest.raises(ValueError, match="K_p"):
        P.rational_factors(10, 1)


@settings(max_examples=60, deadline=None)
@given(k=st.integers(2, 300), K_p=st.integers(2, 300), n=st.integers(1, 3),
       c=st.floats(-1e3, 1e3, allow_nan=False))
def test_resample_length_and_constant(k, K_p, n, c):
    x = np.full((k, n), c)
    y = P.resample_episode(x, K_p)
    assert y.shape == (K_p, n)
    np.testing.assert_allclose(y, c, rtol=1e-9, atol=1e-9)
    U, D = P.rational_factors(k, K_p)
    assert U * k == D * K_p and np.gcd(U, D) == 1


def test_resample_keeps_the_shape_of_a_smooth_signal():
    k, K_p = 83, 200
    u = np.arange(k) / k
    y = P.resample_episode(np.sin(2 * np.pi * u), K_p)
    v = np.arange(K_p) / K_p  # output sample i sits at input position i*k/K_p
    inner = slice(10, -10)
    np.testing.assert_allclose(y[inner], np.sin(2 * np.pi * v)[inner], atol=0.02)
    assert P.resample_episode(np.arange(5.0), 5).tolist() == [0, 1, 2, 3, 4]
    # a ramp comes out exactly, at the output positions i*k/K_p
    ramp = P.resample_episode(np.column_stack([3.0 - 0.5 * np.arange(k), np.full(k, 9.81)]), K_p)
    np.testing.assert_allclose(ramp[:, 0], 3.0 - 0.5 * np.arange(K_p) * k / K_p, atol=1e-9)
    assert np.all(ramp[:, 1] == 9.81)


def test_resample_rejects_too_short_episodes():
    with pytest.raises(ValueError, match="at least 2"):
        P.resample_episode(np.ones((1, 3)), 10)
    with pytest.raises(ValueError, match="at least 2"):
        P.resample_episode(np.ones((0, 3)), 10)


def test_default_lengths_are_median_episode_lengths(trials):
    counts = np.array([[e.n_samples for e in P.episodes(t)] for t in trials])
    assert P.default_lengths(trials) == tuple(int(round(m)) for m in np.median(counts, axis=0))


# ---------------------------------------------------------------- smoothing

def test_smooth_preserves_length_and_attenuates_white_noise():
    rng = np.random.default_rng(0)
    x = rng.normal(size=(3, 4000))
    y = P.smooth(x, axis=-1)
    assert y.shape == x.shape
    assert np.std(y) < 0.6 * np.std(x)
    # along axis 0 as well
    assert P.smooth(x.T, axis=0).shape == x.T.shape
    np.testing.assert_allclose(P.smooth(x.T, axis=0), y.T)


def test_smooth_keeps_a_cubic_and_short_signals():
    t = np.linspace(-1, 1, 50)
    cubic = 2 * t**3 - t**2 + 0.5 * t + 3
    np.testing.assert_allclose(P.smooth(cubic), cubic, atol=1e-10)
    short = np.array([1.0, 5.0, -2.0])
    np.testing.assert_array_equal(P.smooth(short), short)
    assert P.smooth(np.arange(6.0)).shape == (6,)


# ---------------------------------------------------------------- energy normalization

@settings(max_examples=80, deadline=None)
@given(x=hnp.arrays(np.float64, hnp.array_shapes(min_dims=2, max_dims=2, min_side=1, max_side=40),
                    elements=st.floats(-1e6, 1e6, allow_nan=False, allow_subnormal=False)),
       center=st.booleans())
def test_energy_normalize_unit_norm_or_zero(x, center):
    y = P.energy_normalize(x, axis=-1, center=center)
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
    y = P.energy_normalize(x, axis=-1, center=True)
    assert np.all(y[:2] == 0.0)
    assert np.isclose(np.linalg.norm(y[2]), 1.0) and np.isclose(y[2].mean(), 0.0)
    y = P.energy_normalize(x, axis=-1, center=False)
    assert np.all(y[0] == 0.0)
    np.testing.assert_allclose(y[1], 1 / np.sqrt(5))
    # along axis 0 of an episode's (k, N) samples
    np.testing.assert_allclose(P.energy_normalize(x.T, axis=0), P.energy_normalize(x).T)


# ---------------------------------------------------------------- prepare

def test_prepare_shapes_and_factors(trials):
    d = P.prepare(trials, "approach")
    p = STATES.index("approach")
    assert d.state == "approach" and d.index == p
    assert d.K_p == P.default_lengths(trials)[p]
    assert d.X.shape == (len(trials), len(NAMES), d.K_p)
    assert d.y.tolist() == [t.category for t in trials]
    assert d.trial_ids == tuple(t.trial_id for t in trials)
    assert d.channel_names == NAMES
    for t, k, (U, D) in zip(trials, d.lengths, d.factors):
        assert k == P.episodes(t)[p].n_samples
        assert (U, D) == P.rational_factors(k, d.K_p)

    d2 = P.prepare(trials, p, K_p=64, channels=["force_z", "arm_x"], smooth=False)
    assert d2.X.shape == (len(trials), 2, 64) and d2.channel_names == ("force_z", "arm_x")
    assert not d2.smoothed
    # only the episode's own samples are used
    e = P.episodes(trials[3])[p]
    np.testing.assert_allclose(
        d2.X[3, 0], P.resample_episode(e.signals[:, NAMES.index("force_z")], 64))
    # by index (negative too) and by name give the same
    np.testing.assert_array_equal(P.prepare(trials, -1).X, P.prepare(trials, "release").X)


def test_prepare_errors(trials):
    with pytest.raises(KeyError, match="no_such_channel"):
        P.prepare(trials, "approach", channels=["force_x", "no_such_channel"])
    with pytest.raises(KeyError, match="'reach'"):
        P.prepare(trials, "reach")
    short = trials[0].replace(trial_id="too_short", motor_events=tuple(
        MotorEvent(e.time if e.state != "grasp" else trials[0].motor_events[3].time + 0.005,
                   e.state) for e in trials[0].motor_events))
    with pytest.raises(ValueError, match="too_short"):
        P.prepare([short] + trials[1:], "stop")


# ---------------------------------------------------------------- salience

def test_salience_ranks_consistent_channels_above_random(trials):
    d = P.prepare(trials, "approach")
    scores = P.salience_scores(d.X, d.y)
    assert scores.shape == (len(NAMES),) and np.all(np.isfinite(scores))
    s = dict(zip(NAMES, scores))
    assert s[CONSTANT_CHANNEL] == 0.0
    assert s[RANDOM_CHANNEL] < 0.3
    for name in ("force_x", "force_z", "torque_y", "arm_z"):
        assert s[name] > 0.8 > s[RANDOM_CHANNEL]
    selected = P.select_salient(scores, NAMES)
    assert RANDOM_CHANNEL not in selected and CONSTANT_CHANNEL not in selected
    assert "force_x" in selected
    assert list(selected) == [n for n in NAMES if n in selected]  # channel order
    assert P.select_salient(scores, NAMES, threshold=2.0) == ()


def test_salience_of_pure_noise_is_near_zero():
    rng = np.random.default_rng(1)
    X = rng.normal(size=(12, 3, 100))
    X[:, 1] = np.sin(np.linspace(0, 3, 100)) + 0.01 * X[:, 1]
    scores = P.salience_scores(X, np.repeat([0, 10, -10], 4))
    assert abs(scores[0]) < 0.15 and scores[1] > 0.99 and abs(scores[2]) < 0.15
    with pytest.raises(ValueError, match="2 or more"):
        P.salience_scores(X[:3], [0, 10, -10])


def test_salience_report(trials):
    rep = P.salience_report(trials)
    assert list(rep) == list(STATES)
    for state, r in rep.items():
        assert set(r["scores"]) == set(NAMES)
        assert all(r["scores"][c] >= 0.5 for c in r["selected"])
        assert RANDOM_CHANNEL not in r["selected"]
    rep = P.salience_report(trials, only=["approach", 3], K_p={"approach": 50},
                            channels=P.FT6, threshold=0.9)
    assert list(rep) == ["approach", "stop"] and rep["approach"]["K_p"] == 50
    assert set(rep["stop"]["scores"]) == set(P.FT6)


# ---------------------------------------------------------------- characteristic signals

def test_characteristic_signals_recover_the_templates(trials):
    d = P.prepare(trials, "approach")
    chi = P.characteristic_signals(d.X, d.y)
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
    chi_raw = P.characteristic_signals(d.X, d.y, center=False)
    m = d.X[d.y == 10].mean(axis=0)
    np.testing.assert_allclose(chi_raw[10], m / np.linalg.norm(m, axis=-1, keepdims=True))


# ---------------------------------------------------------------- signal sets

def test_signal_sets():
    assert P.signal_set("ft6", NAMES) == list(P.FT6)
    assert P.signal_set("ft6+z", NAMES) == list(P.FT6) + ["arm_z"]
    assert P.signal_set("ft6+xyz", NAMES) == list(P.FT6) + ["arm_x", "arm_y", "arm_z"]
    assert len(P.signal_set("ft6+xyz", NAMES)) == 9
    assert P.signal_set("all", NAMES) == list(NAMES)
    assert P.signal_set("salient", NAMES, salient=["torque_x", "arm_z"]) == ["arm_z", "torque_x"]
    with pytest.raises(KeyError, match="'ft7'"):
        P.signal_set("ft7", NAMES)
    with pytest.raises(ValueError, match="salient"):
        P.signal_set("salient", NAMES)
    with pytest.raises(KeyError, match="arm_z"):
        P.signal_set("ft6+z", [n for n in NAMES if n != "arm_z"])
    with pytest.raises(KeyError, match="bogus"):
        P.signal_set("salient", NAMES, salient=["bogus"])
