"""The sensors wired into a diagram: Drake's C++ systems sample what they
can express, one SensorSuite (Python) samples the rest.

A `SelectionSensor` reads a selection of the ISAC state with white noise
added: Drake's `MatrixGain` selects, `Adder` adds the noise and
`ZeroOrderHold` samples and holds, with no Python per sample. Every other
sensor needs Python: a pose turned into roll-pitch-yaw (S1), a reaction
force taken out of the plant's list (S3), ray casts (S4-S5), contact
results (S6-S7); Drake has no system that does those.

The noise: one `RandomSource` per rate, as many standard-normal samples
as that rate's sensors use in all, in sensor order; each sensor reads its
own slice (`MatrixGain`s select them). So a sensor's noise does not depend
on which system samples it.
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass

import numpy as np
from pydrake.common import RandomDistribution
from pydrake.systems.framework import DiagramBuilder, OutputPort
from pydrake.systems.primitives import Adder, MatrixGain, RandomSource, ZeroOrderHold

from isac_drake.sim.sensors.base import SensorModel, SensorSuite


class SelectionSensor(SensorModel):
    """A sensor whose clean reading is ISAC's state at `state_indices`, with
    additive white gaussian noise (SensorModel's `corrupt`). Sampled by
    Drake's C++ systems (`add_sensor_systems`)."""

    inputs = ("isac_state",)

    def __init__(self, name, channels, noise_std, *, state_indices, rate_hz, noise_scale=1.0):
        super().__init__(name, channels, noise_std, rate_hz=rate_hz, noise_scale=noise_scale)
        self.state_indices = np.asarray(state_indices, dtype=int)
        assert self.state_indices.shape == (len(self.channels),)

    def measure(self, read) -> np.ndarray:
        return read("isac_state")[self.state_indices]


@dataclass
class SensorSystems:
    """What `add_sensor_systems` added: the SensorSuite "sensors" (None when
    every sensor is a SelectionSensor) and each sensor's held, noisy output."""

    suite: SensorSuite | None
    outputs: dict[str, OutputPort]


def _selector(rows: int, cols: int, columns, gains=None) -> np.ndarray:
    m = np.zeros((rows, cols))
    m[np.arange(rows), np.asarray(columns, dtype=int)] = 1.0 if gains is None else gains
    return m


def add_sensor_systems(builder: DiagramBuilder, sensors, *, num_states: int,
                       sources: dict[str, OutputPort]) -> SensorSystems:
    """Adds the sensors' systems and their noise, wired to `sources` (the
    plant's ports by SensorSuite input name: isac_state, reaction_forces,
    contact_results, query_object)."""
    sensors = tuple(sensors)
    python = [s for s in sensors if not isinstance(s, SelectionSensor)]
    suite = None
    if python:
        suite = builder.AddNamedSystem("sensors", SensorSuite(python, num_states))
        for name, port in sources.items():
            if suite.HasInputPort(name):
                builder.Connect(port, suite.GetInputPort(name))
    outputs = {s.name: suite.GetOutputPort(s.name) for s in python}
    by_period = defaultdict(list)
    for s in sensors:
        by_period[s.period].append(s)
    suite_rates = 0
    for k, (period, members) in enumerate(by_period.items()):
        size = sum(s.noise_size for s in members)
        noise = builder.AddNamedSystem(
            f"sensor_noise_{k}", RandomSource(RandomDistribution.kGaussian, size, period))
        slices, start = {}, 0
        for s in members:
            slices[s.name] = np.arange(start, start + s.noise_size)
            start += s.noise_size
        mine = [s for s in members if not isinstance(s, SelectionSensor)]
        if mine:
            _feed_suite(builder, noise.get_output_port(0), suite.GetInputPort(f"noise_{suite_rates}"),
                        np.concatenate([slices[s.name] for s in mine]), size=size)
            suite_rates += 1
        for s in members:
            if isinstance(s, SelectionSensor):
                outputs[s.name] = _add_selection_sensor(
                    builder, s, state=sources["isac_state"], noise=noise.get_output_port(0),
                    noise_columns=slices[s.name], num_states=num_states, noise_size=size)
    return SensorSystems(suite, {s.name: outputs[s.name] for s in sensors})


def _feed_suite(builder, noise: OutputPort, port, columns, *, size: int) -> None:
    """The suite's noise input: the whole source, or the suite's slices of it."""
    if len(columns) == size:
        builder.Connect(noise, port)
        return
    pick = builder.AddSystem(MatrixGain(_selector(len(columns), size, columns)))
    builder.Connect(noise, pick.get_input_port())
    builder.Connect(pick.get_output_port(), port)


def _add_selection_sensor(builder, s: SelectionSensor, *, state, noise, noise_columns,
                          num_states: int, noise_size: int) -> OutputPort:
    """clean (MatrixGain) + std x its noise (MatrixGain), held (ZeroOrderHold)."""
    n = len(s.channels)
    clean = builder.AddNamedSystem(f"{s.name}_select", MatrixGain(
        _selector(n, num_states, s.state_indices)))
    scaled = builder.AddNamedSystem(f"{s.name}_noise", MatrixGain(
        _selector(n, noise_size, noise_columns, s.noise_std)))
    total = builder.AddNamedSystem(f"{s.name}_sum", Adder(2, n))
    hold = builder.AddNamedSystem(s.name, ZeroOrderHold(s.period, n))
    builder.Connect(state, clean.get_input_port())
    builder.Connect(noise, scaled.get_input_port())
    builder.Connect(clean.get_output_port(), total.get_input_port(0))
    builder.Connect(scaled.get_output_port(), total.get_input_port(1))
    builder.Connect(total.get_output_port(), hold.get_input_port())
    return hold.get_output_port()
