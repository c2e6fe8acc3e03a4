"""Sensor LeafSystems (the paper's Table 1) and the sensor bus."""
