"""Replaying a recorded trial from its stored joint positions (`isac-smc
replay`): no physics, the robot and the pole are only drawn, at the recorded
times, to Meshcat, to Meldis over LCM, or into a self-contained HTML page
(Meshcat's static HTML with the animation)."""

from __future__ import annotations

import time

import numpy as np
from pydrake.geometry import DrakeVisualizer, MeshcatVisualizer, MeshcatVisualizerParams, Role
from pydrake.systems.framework import DiagramBuilder

from isac_drake.apps.scene_view import add_drawn_scene, frame_hand_and_pole, show_pole_estimate
from isac_drake.data.trial import Trial
from isac_drake.sim.scenario import Pole, ScenarioError, scenario_from_yaml

REPLAY_TARGETS = ("meshcat", "meldis", "html")


def trial_object(trial: Trial):
    """Where the trial's object stood (its scenario's `object`; the default
    pole if unreadable)."""
    try:
        return scenario_from_yaml(trial.scenario_text).object
    except ScenarioError:
        return Pole()


def joint_order(plant, isac, trial: Trial) -> list[int]:
    """Where each of the trial's joints sits in the plant's positions; a
    ValueError if the trial's joints are not the robot model's."""
    names = [plant.get_joint(j).name() for j in plant.GetJointIndices(isac)
             if plant.get_joint(j).num_positions() == 1]
    missing = [n for n in trial.joint_names if n not in names]
    if missing or len(trial.joint_names) != plant.num_positions(isac):
        raise ValueError(f"trial {trial.trial_id}: its joints ({', '.join(trial.joint_names)}) "
                         "are not this robot model's")
    return [plant.GetJointByName(n, isac).position_start() for n in trial.joint_names]


class TrialReplay:
    """The scene of a trial (ISAC + pole, no physics) and a visualizer.

    target: "meshcat" or "html" (both need `meshcat`), or "meldis" (needs
    `lcm`, a DrakeLcm). In Meshcat, the camera looks at the hand and the
    pole as the console's does."""

    def __init__(self, trial: Trial, target: str, *, meshcat=None, lcm=None):
        if target not in REPLAY_TARGETS:
            raise ValueError(f"replay target must be one of {', '.join(REPLAY_TARGETS)}")
        self.trial = trial
        builder = DiagramBuilder()
        pole = trial_object(trial)
        plant, scene_graph, handles = add_drawn_scene(builder, pole)
        self.plant, self.isac = plant, handles.isac
        self._order = joint_order(plant, self.isac, trial)
        if target == "meldis":
            DrakeVisualizer.AddToBuilder(builder, scene_graph, lcm)
        else:
            self.visualizer = MeshcatVisualizer.AddToBuilder(
                builder, scene_graph, meshcat, MeshcatVisualizerParams(role=Role.kIllustration))
            frame_hand_and_pole(meshcat, pole)
            if trial.pole is not None and trial.pole.found:
                show_pole_estimate(meshcat, trial.pole.estimate_xy,
                                   grasp_height=trial.pole.grasp_height,
                                   radius=trial.pole.radius_m)
        self.meshcat = meshcat
        self.diagram = builder.Build()
        self.diagram.set_name("replay")
        self.context = self.diagram.CreateDefaultContext()
        self._plant_context = plant.GetMyMutableContextFromRoot(self.context)

    def show(self, i: int) -> None:
        """Draws joint sample i at its recorded time."""
        q = np.zeros(self.plant.num_positions())
        q[self._order] = self.trial.joint_positions[i]
        self.plant.SetPositions(self._plant_context, q)
        self.context.SetTime(float(self.trial.joint_times[i]))
        self.diagram.ForcedPublish(self.context)

    def play(self, speed: float = 1.0, fps: float = 30.0, sleep=time.sleep) -> int:
        """Draws the trial at `speed` x real time, about `fps` frames per
        second of wall time; returns the number of frames drawn."""
        times = self.trial.joint_times
        step = max(1, int(round(speed / (fps * np.median(np.diff(times))))) if len(times) > 1 else 1)
        frames = list(range(0, len(times), step))
        if frames[-1] != len(times) - 1:
            frames.append(len(times) - 1)
        start = time.perf_counter()
        for i in frames:
            wait = (times[i] - times[0]) / speed - (time.perf_counter() - start)
            if wait > 0:
                sleep(wait)
            self.show(i)
        return len(frames)

    def html(self, fps: float = 30.0) -> str:
        """A self-contained HTML page that plays the trial (Meshcat's static
        HTML with the recorded animation)."""
        self.visualizer.StartRecording(set_transforms_while_recording=False)
        times = self.trial.joint_times
        step = max(1, int(round(1.0 / (fps * np.median(np.diff(times)))))) if len(times) > 1 else 1
        for i in range(0, len(times), step):
            self.show(i)
        self.visualizer.StopRecording()
        self.visualizer.PublishRecording()
        return self.meshcat.StaticHtml()
