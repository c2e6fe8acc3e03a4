"""A recorded trial as one Rerun recording (`isac-smc replay TRIAL --rerun
OUT.rrd`, docs/rerun.md): the bus channels, the motor events, the robot's
and the object's bodies with their shapes, the supervisor's decisions and
the visual servo's frames, all on the timeline `sim_time` (the trial's
simulated time, in seconds).

Entities:

    bus/<sensor>/<channel>             Scalars, one row per bus sample
    motor/events                       TextLog, one row per motor-state change
    world/<model>/<body>               Transform3D (the body in the world), one
                                       row per joint sample
    world/<model>/<body>/<geometry>    its shape, static (Boxes3D, Cylinders3D,
                                       Ellipsoids3D, Capsules3D or Asset3D)
    supervisor/decisions               TextLog, one row per decision
    supervisor/estimate_deg/<axis>     Scalars (and half_width_deg/<axis>,
                                       correction_deg/<axis>)
    servo/<field>[/<component>]        Scalars, one row per camera frame
    trial/info                         TextDocument, static: the trial's
                                       id, category, outcome and draws
    warnings                           TextLog, static: a shape not drawn

Needs rerun-sdk (pip install 'isac_drake[rerun]'); the bodies need pydrake,
through the replay's drawn scene (apps/replay.py).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from isac_drake.data.trial import Trial
from isac_drake.errors import IsacError

EXTRA_NAME = "rerun"
TIMELINE = "sim_time"
AXES = ("roll", "pitch", "yaw")
SERVO_FIELDS = {"found": (), "marker_xyz": ("x", "y", "z"), "marker_fk_xyz": ("x", "y", "z"),
                "uv": ("u", "v"), "pixels": (), "correction_xy": ("x", "y"), "residual_m": ()}


class RerunError(IsacError):
    """The recording cannot be written (rerun-sdk missing): one line, exit 2."""


def _rerun():
    try:
        import rerun as rr
    except ImportError:
        raise RerunError("--rerun needs rerun-sdk, which is not installed: "
                         f"pip install 'isac_drake[{EXTRA_NAME}]'") from None
    return rr


@dataclass(frozen=True)
class Written:
    """What `write_rerun` wrote."""

    path: Path
    channels: int
    motor_events: int
    bodies: int
    geometries: int
    decisions: int
    servo_frames: int
    warnings: tuple[str, ...]


def _part(name: str) -> str:
    """A name as one part of an entity path (Rerun's escaping of '/' etc.)."""
    import rerun as rr

    return rr.escape_entity_path_part(name)


def _time(rr, times) -> list:
    return [rr.TimeColumn(TIMELINE, duration=np.asarray(times, dtype=float))]


def _scalars(rec, rr, path: str, times, values) -> None:
    rec.send_columns(path, indexes=_time(rr, times),
                     columns=rr.Scalars.columns(scalars=np.asarray(values, dtype=float)))


def _log_bus(rec, rr, trial: Trial) -> None:
    for j, c in enumerate(trial.channels):
        path = f"bus/{_part(c.sensor)}/{_part(c.name)}"
        rec.log(path, rr.SeriesLines(names=f"{c.name} [{c.unit}]"), static=True)
        _scalars(rec, rr, path, trial.times, trial.signals[:, j])


def _log_motor_events(rec, rr, trial: Trial) -> None:
    events = trial.motor_events
    if not events:
        return
    rec.send_columns("motor/events", indexes=_time(rr, [e.time for e in events]),
                     columns=rr.TextLog.columns(text=[e.state for e in events],
                                                level=["INFO"] * len(events)))


def _decision_text(d) -> str:
    words = [d.verdict or ("low confidence" if d.low_confidence else "confident"),
             f"category {d.category:+d}"]
    if d.estimate_deg:
        est = ", ".join(f"{a} {v:+.1f}" for a, v in zip(AXES, d.estimate_deg))
        if d.half_width_deg:
            est += " (+/- " + ", ".join(f"{v:.1f}" for v in d.half_width_deg) + ")"
        words.append(f"estimate {est} deg")
    else:
        words.append(f"roll estimate {d.roll_estimate_deg:+.1f} deg")
    if d.axis_verdicts:
        words.append("axes " + ", ".join(f"{a} {v}" for a, v in zip(AXES, d.axis_verdicts)))
    words.append(f"correction roll {d.correction_deg:+.1f}, pitch {d.pitch_correction_deg:+.1f}, "
                 f"yaw {d.yaw_correction_deg:+.1f} deg")
    return "; ".join(words)


def _log_decisions(rec, rr, trial: Trial) -> None:
    ds = trial.decisions
    if not ds:
        return
    times = [d.time for d in ds]
    rec.send_columns("supervisor/decisions", indexes=_time(rr, times),
                     columns=rr.TextLog.columns(text=[_decision_text(d) for d in ds],
                                                level=["INFO"] * len(ds)))
    # A decision from a file without the per-axis estimate has its roll only.
    est = np.array([d.estimate_deg if d.estimate_deg else (d.roll_estimate_deg, np.nan, np.nan)
                    for d in ds], dtype=float)
    half = np.array([d.half_width_deg if d.half_width_deg else (np.nan,) * 3 for d in ds],
                    dtype=float)
    corr = np.array([(d.correction_deg, d.pitch_correction_deg, d.yaw_correction_deg)
                     for d in ds], dtype=float)
    for name, table in (("estimate_deg", est), ("half_width_deg", half), ("correction_deg", corr)):
        for k, axis in enumerate(AXES):
            _scalars(rec, rr, f"supervisor/{name}/{axis}", times, table[:, k])


def _log_servo(rec, rr, trial: Trial) -> int:
    servo = trial.servo
    if servo is None or not servo.frames:
        return 0
    frames = servo.frames
    times = [f.time for f in frames]
    for name, parts in SERVO_FIELDS.items():
        values = np.array([getattr(f, name) for f in frames], dtype=float).reshape(len(frames), -1)
        for k, part in enumerate(parts or ("",)):
            path = f"servo/{name}" + (f"/{part}" if part else "")
            _scalars(rec, rr, path, times, values[:, k])
    return len(frames)


# ------------------------------------------------------------ the bodies ----


def _shape_archetype(rr, shape, color):
    """The Rerun archetype drawing a Drake shape in its geometry's frame, and
    a scale for the frame (a mesh's); None for a kind not mapped."""
    from pydrake.geometry import Box, Capsule, Convex, Cylinder, Ellipsoid, Mesh, Sphere

    if isinstance(shape, Box):
        return rr.Boxes3D(half_sizes=[np.array(shape.size()) / 2], colors=[color],
                          fill_mode="solid"), None
    if isinstance(shape, Cylinder):  # both: centred, along z
        return rr.Cylinders3D(lengths=[shape.length()], radii=[shape.radius()], colors=[color],
                              fill_mode="solid"), None
    if isinstance(shape, Sphere):
        return rr.Ellipsoids3D(half_sizes=[[shape.radius()] * 3], colors=[color],
                               fill_mode="solid"), None
    if isinstance(shape, Ellipsoid):
        return rr.Ellipsoids3D(half_sizes=[[shape.a(), shape.b(), shape.c()]], colors=[color],
                               fill_mode="solid"), None
    if isinstance(shape, Capsule):  # Drake's along z centred; Rerun's from the origin along z
        return rr.Capsules3D(lengths=[shape.length()], radii=[shape.radius()],
                             translations=[[0, 0, -shape.length() / 2]], colors=[color]), None
    if isinstance(shape, (Mesh, Convex)) and shape.source().is_path():
        return (rr.Asset3D(path=str(shape.source().path()), albedo_factor=color),
                np.asarray(shape.scale3(), dtype=float))
    return None, None


def _transform_columns(rr, X_list):
    translations = np.array([X.translation() for X in X_list])
    # Drake's quaternion is (w, x, y, z); Rerun's xyzw.
    quats = np.array([X.rotation().ToQuaternion().wxyz() for X in X_list])
    return rr.Transform3D.columns(translation=translations, quaternion=quats[:, [1, 2, 3, 0]])


def _log_bodies(rec, rr, trial: Trial) -> tuple[int, int, list[str]]:
    """The bodies of the trial's scene, posed from its joint positions (the
    replay's plant); returns (bodies, geometries drawn, warnings)."""
    from pydrake.geometry import Role
    from pydrake.multibody.tree import BodyIndex
    from pydrake.systems.framework import DiagramBuilder

    from isac_drake.apps.replay import joint_order, trial_object
    from isac_drake.apps.scene_view import add_drawn_scene

    builder = DiagramBuilder()
    plant, scene_graph, handles = add_drawn_scene(builder, trial_object(trial))
    order = joint_order(plant, handles.isac, trial)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    inspector = scene_graph.model_inspector()

    bodies, paths = [], {}
    for i in range(plant.num_bodies()):
        body = plant.get_body(BodyIndex(i))
        world = body.index() == plant.world_body().index()
        if world and not plant.GetVisualGeometriesForBody(body):
            continue
        model = plant.GetModelInstanceName(body.model_instance())
        paths[body.index()] = f"world/{_part(model)}/{_part(body.name())}"
        bodies.append(body)

    warnings, drawn = [], 0
    for body in bodies:
        for gid in plant.GetVisualGeometriesForBody(body):
            shape = inspector.GetShape(gid)
            props = inspector.GetProperties(gid, Role.kIllustration)
            rgba = (props.GetPropertyOrDefault("phong", "diffuse", None)
                    if props is not None else None)
            color = ([rgba.r(), rgba.g(), rgba.b(), rgba.a()] if rgba is not None
                     else [0.7, 0.7, 0.7, 1.0])
            archetype, scale = _shape_archetype(rr, shape, color)
            name = _part(inspector.GetName(gid).split("::")[-1] or f"geometry_{gid.get_value()}")
            if archetype is None:
                warnings.append(f"{paths[body.index()]}/{name}: a {type(shape).__name__} "
                                "is not drawn (no Rerun shape for it)")
                continue
            path = f"{paths[body.index()]}/{name}"
            X_BG = inspector.GetPoseInFrame(gid)
            q = X_BG.rotation().ToQuaternion().wxyz()
            rec.log(path, rr.Transform3D(translation=X_BG.translation(),
                                         quaternion=[q[1], q[2], q[3], q[0]],
                                         scale=scale), static=True)
            rec.log(path, archetype, static=True)
            drawn += 1

    poses = {b.index(): [] for b in bodies}
    q = plant.GetPositions(plant_context).copy()
    for row in trial.joint_positions:
        q[order] = row
        plant.SetPositions(plant_context, q)
        for b in bodies:
            poses[b.index()].append(plant.EvalBodyPoseInWorld(plant_context, b))
    for b in bodies:
        if b.index() == plant.world_body().index():  # what is welded to the world, fixed
            rec.log(paths[b.index()], rr.Transform3D(translation=[0.0, 0.0, 0.0]), static=True)
            continue
        rec.send_columns(paths[b.index()], indexes=_time(rr, trial.joint_times),
                         columns=_transform_columns(rr, poses[b.index()]))
    return len(bodies), drawn, warnings


def _info_text(trial: Trial) -> str:
    o = trial.outcome
    lines = [f"# {trial.trial_id}", "",
             f"- {'autonomous' if trial.autonomous else 'teleoperated'}, category "
             f"{trial.category:+d} deg, seed {trial.seed}",
             f"- outcome: {'success' if o.success else 'failure'}, slip {o.slip_m * 1000:.1f} mm, "
             f"grip {o.grip_force_n:.1f} N"]
    if trial.pole is not None:
        lines.append(f"- object: {trial.pole.object_label}")
    if trial.draws:
        lines.append("- draws: " + ", ".join(f"{k} {v}" for k, v in sorted(trial.draws.items())))
    return "\n".join(lines)


def write_rerun(trial: Trial, out: str | Path) -> Written:
    """Writes `trial` as one Rerun recording at `out` (an .rrd, replaced if
    it exists: the caller refuses one), atomically: a failed write leaves
    nothing under that name."""
    from isac_drake.data.atomic import atomic_write

    rr = _rerun()
    counts = {}

    def write(tmp: Path) -> None:
        rec = rr.RecordingStream("isac_drake", recording_id=trial.trial_id)
        rec.save(str(tmp))
        rec.log("trial/info", rr.TextDocument(_info_text(trial), media_type="text/markdown"),
                static=True)
        _log_bus(rec, rr, trial)
        _log_motor_events(rec, rr, trial)
        _log_decisions(rec, rr, trial)
        counts["servo"] = _log_servo(rec, rr, trial)
        counts["bodies"], counts["drawn"], counts["warnings"] = _log_bodies(rec, rr, trial)
        if counts["warnings"]:  # once each, not per frame
            rec.log("warnings", rr.TextLog("\n".join(counts["warnings"]), level="WARN"),
                    static=True)
        rec.flush()
        rec.disconnect()

    path = atomic_write(out, write)
    return Written(path=path, channels=len(trial.channels), motor_events=len(trial.motor_events),
                   bodies=counts["bodies"], geometries=counts["drawn"],
                   decisions=len(trial.decisions), servo_frames=counts["servo"],
                   warnings=tuple(counts["warnings"]))
