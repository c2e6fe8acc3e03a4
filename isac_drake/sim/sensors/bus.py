"""The sensor bus: every sensor's channels as one vector, with its table."""

from __future__ import annotations

from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Multiplexer

from isac_drake.data.trial import Channel


class SensorBus:
    """Concatenates a SensorSuite's sensor outputs into one vector, in the
    suite's sensor order. `channels` is the published table (name, unit, sensor id), the
    only thing downstream code should index by (select by name)."""

    def __init__(self, builder: DiagramBuilder, suite, name: str = "sensor_bus"):
        sensors = suite.sensors
        self.channels: tuple[Channel, ...] = tuple(c for s in sensors for c in s.channels)
        self.mux = builder.AddNamedSystem(name, Multiplexer([len(s.channels) for s in sensors]))
        for i, s in enumerate(sensors):
            builder.Connect(suite.GetOutputPort(s.name), self.mux.get_input_port(i))

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.channels)

    def index(self, name: str) -> int:
        try:
            return self.names.index(name)
        except ValueError:
            raise KeyError(f"no channel {name!r} on the sensor bus") from None

    def output_port(self):
        return self.mux.get_output_port(0)
