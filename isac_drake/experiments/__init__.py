"""Studies built from the simulation and the SMC core."""
