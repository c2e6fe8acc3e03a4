# The scenario of diagrams/autonomous_reflex.svg: one autonomous reach-and-grasp
# trial of ISAC. The diagram is the teleop station (plant, controller, sensors
# S1-S7, bus) driven by the autonomous source instead of the operator, with
# the supervisory SMC classifier and the recorder:
#
#   station.sensor_bus -> autonomy, supervisor, recorder
#   autonomy.motor_state -> supervisor -> correction_command -> autonomy
#
# The autonomous source plays the SMC model's motor program and fires its
# learned events; the supervisor classifies every pre-grasp episode with the
# model's classifier. This file is loaded over diagrams/teleop_trial.yaml
# (plant, sensors, pole, outcome, ...: as there) and names only what an
# autonomous run changes.
autonomy:
  reflex: true                 # act on the verdicts (--no-reflex: record them only)
  method: !DecideByEstimate {} # the misalignment estimate's 90 % interval against the
                               # acceptance windows learned from the teaching outcomes
                               # (smc/reflex/) | !DecideByS1Rule {} (minus S1's own orientation)
                               # | !DecideByClassifier {name: lag0, correction: category,
                               # templates: pooled}: one of the paper's classifiers (lag0,
                               # maxlag, corr_less_auto, svd, mlp); correction category: a
                               # confident misaligned verdict rolls back by it, estimate: all
                               # but a confident "aligned" roll back by the model's roll
                               # estimate, then are checked again; templates pooled over the
                               # teaching positions, or blended from the 3 nearest to the
                               # fixation target
  axes: [roll, pitch, yaw]     # what the estimate's verdict may correct (of those the model
                               # finds observable)
  min_score: 0.5               # a classifier's verdict below it: low confidence
  max_retries: 3               # re-approaches after a misaligned verdict
  verdict_timeout_s: 0.1       # the grasp waits this long for a verdict
  roll_error_std_deg: 1.0      # execution error around a fixed reach error (--rolls, sweeps)
  reach_error:                 # a reach's error when the run fixes none (a trial's draw):
    roll_deg: [-20.0, 20.0]    # wrist roll about the approach axis, uniform [lo, hi]
    pitch_yaw_scale: 1.0       # pitch, yaw: gaussian, x the operator's spread; the position
                               # error is the perception's own (the camera's)
  approach_timeout_factor: 3.0 # stop an approach that felt nothing after 3x its learned time
  misalignment: wrist          # where the reach error goes: wrist (commanded to the autonomy's own
                               # wrist at an upright pole: a diagnostic, S1 reports it) | lean (the
                               # pole leans by it, hidden: diagrams/lean_world.yaml)
  aim: !AimUpright {}          # the reach aims at the pole taken as upright | !AimCameraLean {}
                               # (along the head camera's fit of its axis) | !AimOracle {} (the
                               # true lean: a bound)
servo: !VisualServo {}         # the reach closes on what the head camera sees
                               # (!OpenLoopServo {}: to the fixation estimate)
max_duration_s: 25.0           # a corrected trial re-approaches: it takes longer
