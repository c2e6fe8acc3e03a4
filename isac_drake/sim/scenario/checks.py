"""The checks of a scenario's values once it is loaded (isac_drake.sim.scenario
loads it and raises ScenarioError with these problems): ranges, periods, the
simulator settings, the pole region and what perceives it, the autonomy."""

import dataclasses as dc

from pydrake.systems.analysis import GetIntegrationSchemes, SimulatorConfig

from isac_drake.sim.objects import object_kind
from isac_drake.sim.sensors.bus import SENSORS
from isac_drake.sim.supervisor_method import method_problems


def scenario_problems(s) -> list[str]:
    """What is wrong with the values of a loaded scenario (s: a
    scenario.Scenario), one sentence each with the key's path; [] if
    nothing."""
    problems = []
    for name in (e.key for e in SENSORS):
        cfg = getattr(s.sensors, name)
        if not cfg.rate_hz > 0:
            problems.append(f"sensors.{name}.rate_hz must be > 0, not {cfg.rate_hz}")
        if cfg.noise_scale < 0:
            problems.append(f"sensors.{name}.noise_scale must be >= 0")
    ft = s.sensors.force_torque
    if min(ft.bias_scale, ft.drift_scale, ft.tare_s) < 0:
        problems.append("sensors.force_torque.bias_scale, drift_scale and tare_s must be >= 0")
    for f in dc.fields(s.operator):
        value = getattr(s.operator, f.name)
        if isinstance(value, list) and (len(value) != 2 or value[0] > value[1]):
            problems.append(f"operator.{f.name} must be a range [lo, hi], not {value}")
    object_problems = object_kind(s.object).problems()
    problems += object_problems
    for name in ("control_period_s", "finger_control_period_s", "operator_period_s",
                 "max_duration_s"):
        if not getattr(s, name) > 0:
            problems.append(f"{name} must be > 0")
    problems += _simulator_problems(s.simulator_config)
    if not object_problems:  # the reach checks need the object's own dimensions
        problems += _world_problems(s)
    a = s.autonomy
    problems += method_problems(a.method)
    if not -1.0 <= a.min_score <= 1.0:
        problems.append(f"autonomy.min_score must be within [-1, 1] (a correlation), "
                        f"not {a.min_score}")
    bad_axes = [x for x in a.axes if x not in ("roll", "pitch", "yaw")]
    if bad_axes or len(set(a.axes)) != len(a.axes):
        problems.append(f"autonomy.axes must name each of roll, pitch, yaw at most once, "
                        f"not {list(a.axes)}")
    r = a.reach_error
    if len(r.roll_deg) != 2 or r.roll_deg[0] > r.roll_deg[1] or max(map(abs, r.roll_deg)) > 45:
        problems.append(f"autonomy.reach_error.roll_deg must be a range [lo, hi] within "
                        f"+/-45 deg, not {r.roll_deg}")
    if r.pitch_yaw_scale < 0 or a.roll_error_std_deg < 0:
        problems.append("autonomy.reach_error.pitch_yaw_scale and autonomy.roll_error_std_deg "
                        "must be >= 0")
    if a.max_retries < 0:
        problems.append("autonomy.max_retries must be >= 0")
    if not a.verdict_timeout_s > 0 or not a.approach_timeout_factor > 1:
        problems.append("autonomy.verdict_timeout_s must be > 0 and "
                        "autonomy.approach_timeout_factor > 1")
    return problems


def _lean_problems(s) -> list[str]:
    """The autonomy's misalignment mode and aim, and the leans they ask of the
    object (sim/objects)."""
    limit = object_kind(s.object).lean_limit_deg
    problems = []
    a = s.autonomy
    if a.misalignment not in ("wrist", "lean"):
        problems.append(f"autonomy.misalignment must be 'wrist' or 'lean', not {a.misalignment!r}")
    if a.aim.knows_the_lean and a.misalignment != "lean":
        problems.append("autonomy.aim !AimOracle aims along the pole's true lean: it needs "
                        "autonomy.misalignment 'lean'")
    elif a.aim.fits_the_lean and not s.perception.renders:
        problems.append(f"autonomy.aim !AimCameraLean needs perception !CameraPerception (the "
                        f"head camera fits the pole's axis), not !{type(s.perception).__name__}")
    if a.misalignment == "lean" and max(map(abs, a.reach_error.roll_deg)) > limit:
        problems.append(f"autonomy.reach_error.roll_deg leans the pole (autonomy.misalignment: "
                        f"lean): it must lie within +/-{limit:g} deg, not "
                        f"{list(a.reach_error.roll_deg)}")
    return problems


def _world_problems(s) -> list[str]:
    """The pole region and lean, the teaching layout, perception and the camera."""
    problems = _lean_problems(s)
    region = s.object.region
    if len(region.center) != 2 or len(region.size) != 2:
        problems.append("object.region.center and object.region.size must have 2 numbers (x, y)")
    elif min(region.size) < 0:
        problems.append(f"object.region.size must be >= 0, not {region.size}")
    t = s.teaching
    if t.layout not in ("grid", "fixed"):
        problems.append(f"teaching.layout must be 'grid' or 'fixed', not {t.layout!r}")
    if t.jig_pitch_std_deg < 0:
        problems.append(f"teaching.jig_pitch_std_deg must be >= 0, not {t.jig_pitch_std_deg}")
    if t.misalignment not in ("wrist", "lean"):
        problems.append(f"teaching.misalignment must be 'wrist' or 'lean', not {t.misalignment!r}")
    if len(t.grid) != 2 or min(t.grid) < 1:
        problems.append(f"teaching.grid must be [rows, columns] with at least one teaching "
                        f"position, not {t.grid}")
    if not s.camera.rate_hz > 0:
        problems.append(f"camera.rate_hz must be > 0, not {s.camera.rate_hz}")
    if min(s.camera.noise_scale, s.camera.calibration_scale, s.camera.optical_roll_scale) < 0:
        problems.append("camera.noise_scale, calibration_scale and optical_roll_scale must be >= 0")
    problems += _servo_problems(s)
    if not problems and len(s.object.position) == 3:
        # IK on the arm: only once the rest is sound
        from isac_drake.sim.scenario.reachability import reach_problems
        problems += reach_problems(s)
        if s.servo.sees_the_hand:
            from isac_drake.sim.vision.marker_view import marker_problems
            problems += marker_problems(s, near_face_m=object_kind(s.object).near_face_m())
    return problems


def _servo_problems(s) -> list[str]:
    problems = []
    v = s.servo
    if not v.sees_the_hand:
        return problems
    if not s.perception.renders:
        problems.append(f"servo !VisualServo needs perception !CameraPerception (the head "
                        f"camera sees the hand), not !{type(s.perception).__name__}; or set "
                        f"servo: !OpenLoopServo {{}}")
    if not v.rate_hz > 0:
        problems.append(f"servo.rate_hz must be > 0, not {v.rate_hz}")
    if not 0.0 < v.gain < 2.0:
        problems.append(f"servo.gain must be within (0, 2), not {v.gain}: the servo's "
                        f"error scales by 1 - gain per frame, so it does not shrink at 0 and "
                        f"grows from 2 on")
    if v.hold_s < 0:
        problems.append(f"servo.hold_s must be >= 0, not {v.hold_s}")
    return problems


def _simulator_problems(c: SimulatorConfig) -> list[str]:
    problems = []
    if c.integration_scheme not in GetIntegrationSchemes():
        problems.append(f"simulator_config.integration_scheme must be one of "
                        f"{', '.join(GetIntegrationSchemes())}, not {c.integration_scheme!r}")
    if not c.max_step_size > 0 or not c.accuracy > 0:
        problems.append("simulator_config.max_step_size and simulator_config.accuracy must be > 0")
    if c.start_time != 0.0:
        problems.append("simulator_config.start_time must be 0 (a trial starts at t = 0)")
    if c.target_realtime_rate < 0:
        problems.append("simulator_config.target_realtime_rate must be >= 0")
    return problems
