"""Command sources that drive the station: the scripted operator
(operator.py), the autonomy (autonomy.py: the learned motor program; draws.py:
what its trial draws) and the
person's console (console.py). They share ports: sensor_bus in;
hand_pose_command, finger_command, motor_state, motor_command out
(command_outputs.py); and sim's motion.py and state_groups.py.

May import sim's top, sensors/ and vision/ (tests/test_layers.py).
"""
