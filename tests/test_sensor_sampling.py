"""Drake's C++ systems sample a SelectionSensor exactly as the Python
SensorSuite samples the same sensor: same clean value, same noise, same
instants, bit for bit."""

import numpy as np
import pytest
from pydrake.common import RandomGenerator
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, TrajectorySource, ZeroOrderHold
from pydrake.trajectories import PiecewisePolynomial

from isac_drake.data.trial import Channel
from isac_drake.sim.sensors.base import SensorModel
from isac_drake.sim.sensors.sampling import SelectionSensor, add_sensor_systems

CHANNELS = tuple(Channel(f"c{i}", "rad", "S9") for i in range(2))
NUM_STATES, PICK, STD = 5, (3, 1), np.array([0.01, 0.02])


class InPython(SensorModel):
    """The same sensor as `selection()`, sampled by the SensorSuite."""

    inputs = ("isac_state",)

    def measure(self, read):
        return read("isac_state")[list(PICK)]


def selection(rate_hz):
    return SelectionSensor("picked", CHANNELS, STD, state_indices=PICK, rate_hz=rate_hz)


def _samples(sensor, *, seed=3, t_end=0.5):
    """(times, values) the sensor's output logged every 5 ms, its input a
    smooth 5-vector in time."""
    builder = DiagramBuilder()
    t = np.linspace(0.0, t_end, 11)
    x = np.vstack([np.sin((k + 1) * t) for k in range(NUM_STATES)])
    state = builder.AddSystem(TrajectorySource(PiecewisePolynomial.CubicShapePreserving(t, x)))
    systems = add_sensor_systems(builder, [sensor], num_states=NUM_STATES,
                                 sources={"isac_state": state.get_output_port()})
    log = LogVectorOutput(systems.outputs[sensor.name], builder, 0.005)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    diagram.SetRandomContext(simulator.get_mutable_context(), RandomGenerator(seed))
    simulator.AdvanceTo(t_end)
    data = log.FindLog(simulator.get_context())
    return data.sample_times(), data.data(), diagram


@pytest.mark.parametrize("rate_hz", [100.0, 40.0])
def test_selection_sensor_samples_as_the_python_suite_does(rate_hz):
    times, cpp, diagram = _samples(selection(rate_hz))
    times_py, py, _ = _samples(InPython("picked", CHANNELS, STD, rate_hz=rate_hz))
    np.testing.assert_array_equal(times, times_py)
    np.testing.assert_array_equal(cpp, py)
    # Held between samples: a new value only after the sensor's own instants
    # (a log at t records the state before t's updates: the next log shows it).
    changes = times[1:][np.any(cpp[:, 1:] != cpp[:, :-1], axis=0)] - 0.005
    np.testing.assert_allclose(np.mod(changes + 1e-9, 1.0 / rate_hz), 0.0, atol=1e-6)
    assert len(changes) == pytest.approx(0.5 * rate_hz, abs=1)
    assert isinstance(diagram.GetSubsystemByName("picked"), ZeroOrderHold)


def test_selection_sensor_noise_has_its_standard_deviation():
    _, clean, _ = _samples(SelectionSensor("picked", CHANNELS, np.zeros(2), state_indices=PICK,
                                           rate_hz=100.0), t_end=2.0)
    _, noisy, _ = _samples(selection(100.0), t_end=2.0)
    residual = (noisy - clean)[:, ::2]  # one per sample (logged at twice the rate)
    np.testing.assert_allclose(residual.std(axis=1), STD, rtol=0.25)
    assert np.all(np.abs(residual.mean(axis=1)) < 3 * STD / np.sqrt(residual.shape[1]) + 1e-12)
