"""Command sources that drive the station: the scripted operator, the
autonomy (the learned motor program) and the person's console. They share
ports: sensor_bus in; hand_pose_command, finger_command, motor_state,
motor_command out."""
