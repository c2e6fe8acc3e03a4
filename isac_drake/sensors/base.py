"""The common shape of our sensors: sample at a rate, add noise, hold."""

from __future__ import annotations

import numpy as np
from pydrake.common import RandomDistribution
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import RandomSource

from isac_drake.trial import Channel


class SampledSensor(LeafSystem):
    """Samples `measure(context)` every `period` seconds, corrupts it with
    noise and holds the result until the next sample, so the sensor costs
    nothing on the plant's steps in between.

    Input ports (besides a subclass's own):
        noise: standard-normal samples, one per channel (wire a RandomSource
            of the same period with `add_noise_source`; its seed comes from
            the Context, so `SetRandomContext` makes trials reproducible).
    Output ports:
        measurement: the held, noisy sample, one element per channel.
    """

    def __init__(self, channels: tuple[Channel, ...], noise_std, period: float,
                 noise_scale: float = 1.0):
        super().__init__()
        self.channels = tuple(channels)
        self.period = float(period)
        n = len(self.channels)
        self.noise_std = np.asarray(noise_std, dtype=float) * noise_scale
        assert self.noise_std.shape == (n,)
        self._noise = self.DeclareVectorInputPort("noise", n)
        state = self.DeclareDiscreteState(n)
        self.DeclarePeriodicDiscreteUpdateEvent(self.period, 0.0, self._sample)
        self.DeclareStateOutputPort("measurement", state)

    def measure(self, context) -> np.ndarray:
        """The noiseless value at the context's time."""
        raise NotImplementedError

    def corrupt(self, clean: np.ndarray, z: np.ndarray) -> np.ndarray:
        """Default: additive white gaussian noise."""
        return clean + self.noise_std * z

    def _sample(self, context, discrete_state):
        z = self._noise.Eval(context)
        discrete_state.set_value(self.corrupt(self.measure(context), z))


def add_noise_source(builder: DiagramBuilder, sensor: SampledSensor) -> RandomSource:
    noise = builder.AddNamedSystem(
        f"{sensor.get_name()}_noise",
        RandomSource(RandomDistribution.kGaussian, len(sensor.channels), sensor.period))
    builder.Connect(noise.get_output_port(0), sensor.GetInputPort("noise"))
    return noise
