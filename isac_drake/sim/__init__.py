"""The simulation (pydrake). Never imports runs, studies or apps.

At the top, the shared ground: configs (the scenario's structs), robot,
motion (hand poses, min-jerk, the ramped approach), state_groups (discrete
state as named groups), control, the station, the supervisor (and
supervisor_method: what the scenario's autonomy.method asks of it),
visualization and the trial diagrams. Subpackages, each importing only the
top and the ones listed (tests/test_layers.py):
    sensors/   the paper's Table 1 and the sensor bus          (nothing else)
    vision/    what the head sees: the head, its camera, fixation, the servo
                                                              (nothing else)
    objects/   the objects ISAC grasps, one module a kind, and their registry
                                                              (vision)
    scenario/  the scenario's loader, its checks and the reach map
                                                     (objects, sensors, vision)
    sources/   the command sources: operator, autonomy, console (sensors, vision)
    recording/ the trial's record: the recorder and the pads' true forces
                                         (sensors, sources, vision, objects)
"""
