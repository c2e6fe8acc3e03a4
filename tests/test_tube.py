"""The square tube (sim/objects/tube.py): its section against the standard's
table, its pose (the lean times the turn), the hand's misalignment with it
wrapped to its symmetry, the checks a scenario gets, and a grasp judged by
the contact physics."""

from dataclasses import replace

import numpy as np
import pytest
from pydrake.geometry import SceneGraph
from pydrake.math import RollPitchYaw, RotationMatrix
from pydrake.multibody.plant import MultibodyPlant

from isac_drake.sim.configs import OpenLoopServo, ScenePerception, Tube
from isac_drake.sim.objects import add_object, object_kind
from isac_drake.sim.objects.tube import STOCK, area_m2, half_extent_m, wrap_turn_deg
from isac_drake.sim.robot import hand_opening
from isac_drake.sim.scenario import ScenarioError, load_scenario, scenario_from_yaml


@pytest.mark.parametrize("stock, kg_per_m", [("20x20x2", 1.05), ("25x25x2", 1.36),
                                             ("30x30x2", 1.68), ("40x40x2", 2.31)])
def test_the_section_weighs_what_the_standard_tabulates(stock, kg_per_m):
    """EN 10219-2's tabulated masses per metre (7850 kg/m^3)."""
    assert 7850 * area_m2(stock) == pytest.approx(kg_per_m, abs=0.006)


def test_the_surface_reaches_half_the_side_at_a_face_and_the_corner_at_45():
    assert half_extent_m("30x30x2", 0.0) == pytest.approx(0.015)
    # the corner: (side/2 - r) sqrt 2 + r, r = 2 x wall
    assert half_extent_m("30x30x2", 45.0) == pytest.approx(0.011 * np.sqrt(2) + 0.004)
    assert half_extent_m("30x30x2", -30.0) == pytest.approx(half_extent_m("30x30x2", 30.0))


def test_the_turn_turns_about_the_axis_and_the_lean_tilts_it():
    upright = object_kind(Tube(position=[0.5, -0.2, 1.0], turn_deg=30.0))
    X = upright.pose()
    np.testing.assert_allclose(X.translation(), [0.5, -0.2, 1.0])
    np.testing.assert_allclose(X.rotation().col(2), [0, 0, 1], atol=1e-12)
    # a face normal turned by -30 deg about z: +turn is the yaw an unturned hand has
    np.testing.assert_allclose(X.rotation().col(0), [np.cos(np.radians(30)),
                                                     -np.sin(np.radians(30)), 0], atol=1e-12)
    leaning = object_kind(Tube(position=[0.5, -0.2, 1.0], turn_deg=30.0, lean_deg=[10.0, 0.0]))
    # the lean tilts the axis as the pole's (+roll: the top towards +y); the grasp point stays
    axis = leaning.pose().rotation().col(2)
    assert axis[1] > 0 and np.degrees(np.arccos(axis[2])) == pytest.approx(10.0)
    np.testing.assert_allclose(leaning.grasp_point(), [0.5, -0.2, 1.0])


@pytest.mark.parametrize("turn", [-40.0, -10.0, 0.0, 25.0])
def test_an_unturned_hand_meets_the_turn_as_its_yaw(turn):
    kind = object_kind(Tube(turn_deg=turn))
    np.testing.assert_allclose(kind.misalignment_deg(RotationMatrix()), [0, 0, turn], atol=1e-9)
    # a hand yawed by 90 deg meets the same square: the yaw wraps
    R = RotationMatrix(RollPitchYaw(0, 0, np.radians(90.0)))
    assert kind.misalignment_deg(R)[2] == pytest.approx(turn, abs=1e-9)


def test_the_wrap_keeps_a_turn_within_the_symmetry():
    assert [wrap_turn_deg(a) for a in (50.0, -50.0, 45.0, -45.0, 130.0)] == pytest.approx(
        [-40.0, 40.0, -45.0, -45.0, 40.0])


def test_the_hand_opening_is_read_from_its_model():
    """The palm's posts 46 mm apart (a 3 mm clearance each side of the 40 mm
    pole) and the open fingertips 43 mm past the palm (scripts/generate_models.py)."""
    hand = hand_opening()
    assert hand.channel_width_m == pytest.approx(0.046)
    assert hand.finger_reach_m == pytest.approx(0.043)


@pytest.mark.parametrize("text, message", [
    ("object: !Tube {stock: 50x50x2}\n", "object.stock 50x50x2: the hand cannot close around "
     "a 50 mm side .*46 mm wide.*43 mm past the palm"),
    ("object: !Tube {stock: 3x3}\n", "object.stock must be one of 20x20x2"),
    ("object: !Tube {turn_deg: 45}\n", r"object.turn_deg must lie within .*\[-45, 45\)"),
    ("object: !Tube {lean_deg: [25, 0]}\n", "object.lean_deg must be"),
    ("object: !Tube {turn_drawn: true, turn_deg: 5}\n",
     "object.turn_deg is 5 but object.turn_drawn draws the turn: give one of them"),
])
def test_a_bad_tube_is_refused_when_the_scenario_loads(text, message):
    with pytest.raises(ScenarioError, match=message) as info:
        scenario_from_yaml(text, "my.yaml")
    assert "\n" not in str(info.value)


def test_every_stock_size_but_the_widest_fits_the_hand():
    assert [s for s in STOCK if object_kind(Tube(stock=s)).problems()] == ["50x50x2"]


def test_the_model_is_the_rounded_square_of_its_section():
    plant, scene_graph = MultibodyPlant(0.0), SceneGraph()  # the plant keeps no reference
    plant.RegisterAsSourceForSceneGraph(scene_graph)
    kind = object_kind(Tube(stock="30x30x2"))
    instance = add_object(plant, kind)
    plant.Finalize()
    body = plant.GetBodyByName(kind.body, instance)
    assert len(plant.GetCollisionGeometriesForBody(body)) == 6  # 2 boxes, 4 corners
    mass = body.default_mass()
    assert mass == pytest.approx(1.68 * 0.8, abs=0.01)


@pytest.fixture(scope="module")
def tube_trial():
    from isac_drake.sim.trial_diagrams import run_trial

    base = load_scenario()
    scenario = replace(base, object=Tube(stock="25x25x2", turn_deg=10.0),
                       perception=ScenePerception())
    return run_trial(scenario, 0, 7, trial_id="tube")


def test_a_tube_grasp_is_judged_by_the_contact_physics_and_recorded(tube_trial, tmp_path):
    from isac_drake.data.trial_file import load_trial, save_trial

    assert tube_trial.outcome.success and min(tube_trial.outcome.pad_forces_n) > 1.0
    assert "!Tube" in tube_trial.scenario_text
    back = load_trial(save_trial(tube_trial, tmp_path))
    assert back.pole.kind == "tube" and back.pole.turn_deg == 10.0
    np.testing.assert_array_equal(back.signals, tube_trial.signals)


def test_a_drawn_turn_is_the_seeds_uniform_over_the_symmetry_and_the_pole_draws_none():
    from isac_drake.sim.objects import standing_for_trial

    base = load_scenario()
    scenario = replace(base, object=Tube(turn_drawn=True))
    turns = [standing_for_trial(scenario, seed).object.turn_deg for seed in range(400)]
    assert all(-45.0 <= t < 45.0 for t in turns)
    assert np.histogram(turns, bins=4, range=(-45, 45))[0].min() > 70  # 100 each, uniform
    again = standing_for_trial(scenario, 7).object
    assert again.turn_deg == turns[7] and not again.turn_drawn
    assert scenario.object.turn_drawn and scenario.object.turn_deg == 0.0  # a copy changed
    assert standing_for_trial(base, 7) is base


@pytest.fixture(scope="module")
def drawn_tube_trial():
    from isac_drake.sim.trial_diagrams import run_trial

    scenario = replace(load_scenario(), object=Tube(turn_drawn=True),
                       perception=ScenePerception(), servo=OpenLoopServo())
    return scenario, run_trial(scenario, 0, 3, trial_id="drawn")


def test_a_trial_records_the_turn_it_drew_and_stands_it_again_from_its_own_scenario(
        drawn_tube_trial):
    """The trial's file holds the turn drawn (a label's source on a jig) and
    a scenario that stands the tube at it: the same trial again, bit for bit;
    a resumed batch expects that scenario of the trial's seed."""
    from isac_drake.runs.planning import TrialSpec
    from isac_drake.runs.runner import _recorded_scenario
    from isac_drake.sim.objects import standing_for_trial
    from isac_drake.sim.scenario import scenario_to_yaml
    from isac_drake.sim.trial_diagrams import run_trial

    scenario, trial = drawn_tube_trial
    drawn = standing_for_trial(scenario, 3).object.turn_deg
    assert trial.pole.turn_deg == drawn != 0.0 and trial.pole.symmetry_deg == 90.0
    own = scenario_from_yaml(trial.scenario_text)
    assert own.object.turn_deg == drawn and not own.object.turn_drawn
    np.testing.assert_array_equal(run_trial(own, 0, 3, trial_id="again").signals, trial.signals)
    spec = TrialSpec("drawn", 0, 0, 3, None)
    assert _recorded_scenario(scenario_to_yaml(scenario), spec, trial) == trial.scenario_text


def test_a_file_without_the_kind_reads_as_the_pole(tube_trial, tmp_path):
    import h5py

    from isac_drake.data.trial_file import load_trial, save_trial

    path = save_trial(tube_trial, tmp_path)
    with h5py.File(path, "a") as f:
        for name in ("kind", "turn_deg"):
            del f["pole"].attrs[name]
    back = load_trial(path)
    assert back.pole.kind == "pole" and back.pole.turn_deg == 0.0


def test_a_model_records_the_object_and_refuses_trials_of_two(tmp_path):
    from synthetic_trials import make_trial

    from isac_drake.data.trial import PoleRecord
    from isac_drake.smc.model import LearningError, check_object, learn
    from isac_drake.smc.model_file import load_model, save_model

    def on(kind, size, trial):
        record = PoleRecord(true_xy=(0.5, -0.2), found=True, estimate_xy=(0.5, -0.2),
                            radius_m=0.015, grasp_height=1.0, source="scene", kind=kind,
                            size=size)
        return replace(trial, pole=record)

    trials = [make_trial(c, r) for c in (0, 10, -10) for r in range(3)]
    tube = [on("tube", "30x30x2", t) for t in trials]
    model = learn(tube, signal_set="ft6")
    assert model.taught_on == "tube, 30x30x2"
    back = load_model(save_model(model, tmp_path / "m.h5"))
    assert back.taught_on == "tube, 30x30x2"
    with pytest.raises(Exception, match="taught on the tube, 30x30x2; this scenario's object "
                                        "is the pole, 20 mm radius"):
        check_object(back, "pole, 20 mm radius", "m.h5")
    check_object(back, "tube, 30x30x2", "m.h5")  # the same object: no complaint
    mixed = tube[:6] + [on("tube", "40x40x2", t) for t in trials[6:]]
    with pytest.raises(LearningError, match=r"different objects \(6 on the tube, 30x30x2; "
                                            r"3 on the tube, 40x40x2\)"):
        learn(mixed, signal_set="ft6")


def test_an_older_model_file_was_taught_on_the_pole(tmp_path):
    import h5py
    from synthetic_trials import make_trial

    from isac_drake.smc.model import learn
    from isac_drake.smc.model_file import load_model, save_model

    path = save_model(learn([make_trial(c, r) for c in (0, 10, -10) for r in range(3)],
                            signal_set="ft6"), tmp_path / "m.h5")
    with h5py.File(path, "a") as f:
        del f.attrs["taught_on"]
    assert load_model(path).taught_on == "pole, 20 mm radius"


@pytest.mark.parametrize("turn_deg", [-45.0, -20.0, 30.0])
def test_an_orbit_keeps_the_hand_pointing_at_the_axis_from_a_turned_direction(turn_deg):
    from isac_drake.sim.motion import approach_axis, orbited_about_axis

    centre = np.array([0.45, -0.2])
    level = np.array([0.36, -0.2, 1.0, 0.1, 0.0, 0.0])  # 9 cm in front, rolled 0.1 rad
    out = orbited_about_axis(level, centre, np.radians(turn_deg))
    to_axis = np.array([*centre, out[2]]) - out[:3]
    assert np.linalg.norm(to_axis[:2]) == pytest.approx(0.09)  # as far from the axis
    assert out[2] == pytest.approx(1.0)  # at the same height
    axis = approach_axis(out[3:])
    assert np.cross(axis, to_axis) == pytest.approx(np.zeros(3), abs=1e-12)  # still at it
    assert np.degrees(np.arctan2(axis[1], axis[0])) == pytest.approx(turn_deg)
    assert out[3] == pytest.approx(0.1)  # the wrist's roll about its own axis is kept


def test_the_reach_map_checks_orbits_about_the_axis():
    """At the region's centre the arm meets turns of +/-15 deg by orbiting,
    and not -45: the orbit swings the arm across its own body
    (scripts/reach_map.py --turns prints the maps)."""
    from isac_drake.sim.scenario.reachability import reachable

    face = object_kind(Tube()).near_face_m()
    assert reachable(0.425, -0.225, 1.0, near_face_m=face, turns_deg=(-15.0, 0.0, 15.0))
    assert not reachable(0.425, -0.225, 1.0, near_face_m=face, turns_deg=(-45.0,))


@pytest.mark.parametrize("meets_turn", [True, False])
def test_the_oracle_orbits_to_meet_the_tubes_turn_or_keeps_its_approach(smc_model, meets_turn):
    """At the region's centre (where the arm orbits +/-30 deg) a tube turned by
    20 deg: orbiting, the first reach ends with the hand's yaw relative to the
    tube near 0; keeping its approach, near the turn (the recorder's truth)."""
    from isac_drake.data.reach import ReachSpec
    from isac_drake.sim.configs import AimOracle
    from isac_drake.sim.scenario import AUTONOMOUS_SCENARIO
    from isac_drake.sim.trial_diagrams import run_autonomous_trial

    scenario = load_scenario(default=AUTONOMOUS_SCENARIO)
    scenario.object = Tube(position=[0.425, -0.225, 1.0], turn_deg=20.0)
    scenario.autonomy.misalignment = "lean"
    scenario.autonomy.aim = AimOracle(meets_turn=meets_turn)
    assert not AimOracle().meets_turn  # by default the hand keeps its approach
    trial = run_autonomous_trial(scenario, smc_model, ReachSpec(0.0, 0.0, 0.0), seed=4,
                                 reflex=False)
    assert trial.draws["reached"] and trial.draws["orbit_deg"] == (-20.0 if meets_turn else 0.0)
    yaw = trial.draws["actual_yaw_deg"]
    assert abs(yaw - (0.0 if meets_turn else 20.0)) < 4.0
