"""S6, S7: the fingertip touch sensors."""

from __future__ import annotations

import numpy as np
from pydrake.multibody.plant import ContactResults
from pydrake.common.value import AbstractValue

from isac_drake.sensors.base import SampledSensor


def pad_normal_forces(contacts: ContactResults, pads) -> np.ndarray:
    """Total normal force [N] on each set of geometries in `pads`, in one
    pass over the contacts: point contacts, and hydroelastic ones projected
    on their area-weighted mean normal."""
    forces = np.zeros(len(pads))
    for i in range(contacts.num_point_pair_contacts()):
        info = contacts.point_pair_contact_info(i)
        pair = info.point_pair()
        for k, pad in enumerate(pads):
            if pair.id_A in pad or pair.id_B in pad:
                forces[k] += abs(float(np.dot(info.contact_force(), pair.nhat_BA_W)))
    for i in range(contacts.num_hydroelastic_contacts()):
        info = contacts.hydroelastic_contact_info(i)
        surface = info.contact_surface()
        for k, pad in enumerate(pads):
            if surface.id_M() in pad or surface.id_N() in pad:
                normal = sum(surface.area(f) * surface.face_normal(f)
                             for f in range(surface.num_faces()))
                norm = np.linalg.norm(normal)
                if norm > 0:
                    forces[k] += abs(float(np.dot(info.F_Ac_W().translational(), normal / norm)))
    return forces


class TouchSensors(SampledSensor):
    """Force-sensing resistors on fingertip pads (S6, S7: one channel per
    pad): the normal force pressing each pad.

    Noise: 0.05 N, with the FSR's turn-on threshold of 0.2 N (it reads 0
    below it) and saturation at 20 N (Interlink FSR 402 class).

    Input ports: contact_results (the plant's), noise. Output: measurement.
    """

    NOISE_STD = 0.05
    THRESHOLD_N = 0.2
    SATURATION_N = 20.0

    def __init__(self, channels, pad_geometries, period, noise_scale=1.0):
        """pad_geometries: per channel, the collision geometry ids of its pad."""
        super().__init__(channels, np.full(len(channels), self.NOISE_STD), period, noise_scale)
        self._pads = [set(p) for p in pad_geometries]
        self._contacts = self.DeclareAbstractInputPort(
            "contact_results", AbstractValue.Make(ContactResults()))

    def measure(self, context):
        return pad_normal_forces(self._contacts.Eval(context), self._pads)

    def corrupt(self, clean, z):
        noisy = np.clip(clean + self.noise_std * z, 0.0, self.SATURATION_N)
        return np.where(clean < self.THRESHOLD_N, 0.0, noisy)
