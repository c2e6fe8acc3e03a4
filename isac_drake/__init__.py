"""isac_drake: the ISAC humanoid in Drake, learning sensory-motor coordination
from teleoperation."""

__version__ = "0.1.0"
