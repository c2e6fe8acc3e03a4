"""The objects ISAC grasps: one module a kind, and one registry.

A kind's module holds everything that knows the kind's dimensions: its
model, its pose (where it stands, how it leans), its grasp point, its
symmetry, the hand's misalignment with it and what the head camera fits
of it. The scenario names the object with a config struct of
sim/configs.py (`object:`); `object_kind(scenario.object)` gives the
kind's class around it, the only place the struct's type is looked at.

    pole.py   the paper's pole (models/pole.sdf)
    tube.py   a square steel tube of a stock size, turned about its axis

What the simulation asks a kind (PoleKind is the reference):
    name, size            its name and size in a trial file ("pole", "20 mm
                          radius"; "tube", "30x30x2")
    model_text, body      its SDFormat model and the body the hand grasps
    symmetry_deg          the turn about its axis that looks the same (None:
                          every turn; 90 for a square)
    lean_deg              the object's lean [roll, pitch] (sim/objects/pole.py)
    turn_deg              its turn about its own axis (0 for the pole)
    lean_limit_deg        the largest lean a scenario may give it
    reach_turns_deg       the orbits about its axis the reach map checks
                          (sim/motion.orbited_about_axis; (0,) for the pole)
    drawn(rng)            its config as one trial stands it (what the
                          scenario draws per trial, drawn from rng)
    pose()                X_WO of the model's link
    grasp_point()         where the grasp centres [x y z]
    near_face_m()         how far in front of the grasp point, along the
                          approach, the palm meets the object
    misalignment_deg(R_WH)  the hand's [roll, pitch, yaw] relative to it
    camera_fit(depth, intrinsics, X_WC, height=, slope_guess=)
                          the camera's fit of it in one depth image
    problems()            what is wrong with its scenario settings
"""

from __future__ import annotations

import copy

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex

from isac_drake.sim.configs import Pole, Tube
from isac_drake.sim.objects.pole import PoleKind
from isac_drake.sim.objects.tube import TubeKind
from isac_drake.sim.robot import add_model_text

KINDS: dict[type, type] = {Pole: PoleKind, Tube: TubeKind}


def object_kind(config):
    """The kind of the scenario's object (its config struct), around it."""
    kind = KINDS.get(type(config))
    if kind is None:
        raise TypeError(f"no object kind is registered for {type(config).__name__} "
                        f"(sim/objects KINDS: {', '.join(k.__name__ for k in KINDS)})")
    return kind(config)


TURN_STREAM = 0x7E  # the drawn turn's seed stream: no other draw of the trial moves


def standing_for_trial(scenario, seed: int):
    """The scenario with its object as the trial `seed` stands it (the
    kind's drawn(): a tube's drawn turn); the scenario itself when the
    object draws nothing."""
    config = object_kind(scenario.object).drawn(np.random.default_rng([int(seed), TURN_STREAM]))
    if config is scenario.object:
        return scenario
    out = copy.deepcopy(scenario)
    out.object = config
    return out


def add_object(plant: MultibodyPlant, kind, *, welded: bool = True) -> ModelInstanceIndex:
    """Adds the kind's model to `plant`: welded to the world at kind.pose(),
    or free (welded=False: a render scene poses it)."""
    instance = add_model_text(plant, kind.model_text)
    if welded:
        plant.WeldFrames(plant.world_frame(), plant.GetFrameByName(kind.body, instance),
                         kind.pose())
    return instance
