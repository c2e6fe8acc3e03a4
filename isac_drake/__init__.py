"""isac_drake: the ISAC humanoid in Drake, learning sensory-motor coordination
from teleoperation.

    import isac_drake as isac

    teaching = isac.run_teleop("demo/teleop", layout="fixed", trials_per_roll=3)
    model = isac.learn(teaching, out="demo/smc.h5")
    runs = isac.run_autonomous(model, "demo/autonomous", trials=3, poles="fixed")

The functions are those of `isac_drake.api` (docs/api.md). Importing the
package loads neither Drake nor the learning core: each function imports
what it needs when it is called.
"""

__version__ = "0.1.0"

from isac_drake.api import (  # noqa: E402  (after __version__, which the layers read)
    export_lerobot, learn, load_dataset, load_model, load_scenario, load_trial, run_autonomous,
    run_teleop, simulate_trial)

__all__ = ["__version__", "load_scenario", "simulate_trial", "run_teleop", "learn",
           "load_model", "run_autonomous", "load_trial", "load_dataset", "export_lerobot"]
