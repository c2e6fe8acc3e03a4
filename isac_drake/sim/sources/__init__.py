"""Command sources that drive the station: the scripted operator
(operator.py), the autonomy (autonomy.py: the learned motor program) and the
person's console (console.py). They share ports: sensor_bus in;
hand_pose_command, finger_command, motor_state, motor_command out; and
their helpers: motion.py (poses, min-jerk, the ramped approach) and
state_groups.py (discrete state as named groups)."""
