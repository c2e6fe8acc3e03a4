"""S6, S7: the fingertip touch sensors."""

from __future__ import annotations

import numpy as np
from pydrake.multibody.plant import ContactResults
from pydrake.common.value import AbstractValue

from isac_drake.sensors.base import SampledSensor
from isac_drake.trial import Channel


def pad_normal_force(contacts: ContactResults, pad_geometries) -> float:
    """Total normal force [N] on the given geometries: point contacts, and
    hydroelastic ones projected on their area-weighted mean normal."""
    total = 0.0
    for i in range(contacts.num_point_pair_contacts()):
        info = contacts.point_pair_contact_info(i)
        pair = info.point_pair()
        if pair.id_A in pad_geometries or pair.id_B in pad_geometries:
            total += abs(float(np.dot(info.contact_force(), pair.nhat_BA_W)))
    for i in range(contacts.num_hydroelastic_contacts()):
        info = contacts.hydroelastic_contact_info(i)
        surface = info.contact_surface()
        if surface.id_M() in pad_geometries or surface.id_N() in pad_geometries:
            normal = sum(surface.area(f) * surface.face_normal(f) for f in range(surface.num_faces()))
            norm = np.linalg.norm(normal)
            if norm > 0:
                total += abs(float(np.dot(info.F_Ac_W().translational(), normal / norm)))
    return total


class TouchSensor(SampledSensor):
    """A force-sensing resistor on a fingertip pad: the normal force pressing
    the pad.

    Noise: 0.05 N, with the FSR's turn-on threshold of 0.2 N (it reads 0
    below it) and saturation at 20 N (Interlink FSR 402 class).

    Input ports: contact_results (the plant's), noise. Output: measurement (1).
    """

    NOISE_STD = np.array([0.05])
    THRESHOLD_N = 0.2
    SATURATION_N = 20.0

    def __init__(self, channel: Channel, pad_geometries, period, noise_scale=1.0):
        super().__init__((channel,), self.NOISE_STD, period, noise_scale)
        self._pads = set(pad_geometries)
        self._contacts = self.DeclareAbstractInputPort(
            "contact_results", AbstractValue.Make(ContactResults()))

    def measure(self, context):
        return np.array([pad_normal_force(self._contacts.Eval(context), self._pads)])

    def corrupt(self, clean, z):
        if clean[0] < self.THRESHOLD_N:
            return np.zeros(1)
        return np.clip(clean + self.noise_std * z, 0.0, self.SATURATION_N)
