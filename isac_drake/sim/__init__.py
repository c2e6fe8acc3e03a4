"""The simulation (pydrake): scenario, robot, controller, perception, the
station, its sensors, the command sources, the supervisor, the recorder and
the trial diagrams. Never imports runs, studies or apps."""
