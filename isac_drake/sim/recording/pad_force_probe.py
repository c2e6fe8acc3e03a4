"""The simulator's truth from the contacts, beside the sensors: the pads'
true normal forces during the holding test, which judge the grasp
(`isac_drake.data.grasp`), and when the robot first touched the object."""

from __future__ import annotations

from pydrake.common.value import AbstractValue
from pydrake.geometry import QueryObject
from pydrake.multibody.plant import ContactResults
from pydrake.systems.framework import LeafSystem

from isac_drake.data.grasp import PADS
from isac_drake.data.motor import MotorState
from isac_drake.sim.sensors.touch import pad_normal_forces, pad_owner


class PadForceProbe(LeafSystem):
    """The true normal force on each pad (finger_1, finger_2, thumb), for
    judging the holding test: not a sensor (no noise, not on the bus).
    Computed only while the motor state is HOLD (zeros otherwise), since
    that is all the verdict needs and contact results are costly to read.

    Input ports: motor_state, contact_results (the plant's), query_object
        (SceneGraph's). Output ports: pad_forces (3) [N].
    """

    def __init__(self, pad_geometries: dict):
        super().__init__()
        self._owner = pad_owner([pad_geometries[f] for f in PADS])
        self._motor = self.DeclareVectorInputPort("motor_state", 1)
        self._contacts = self.DeclareAbstractInputPort(
            "contact_results", AbstractValue.Make(ContactResults()))
        self._query = self.DeclareAbstractInputPort(
            "query_object", AbstractValue.Make(QueryObject()))
        self.DeclareVectorOutputPort("pad_forces", len(PADS), self._calc)

    def _calc(self, context, output):
        if self._motor.Eval(context)[0] != MotorState.HOLD:
            output.SetZero()
            return
        output.set_value(pad_normal_forces(
            self._contacts.Eval(context), self._owner, len(PADS), self._query.Eval(context)))


_BEFORE_GRASP = (MotorState.FIXATION, MotorState.SERVO, MotorState.APPROACH, MotorState.STOP)


class FirstContactProbe(LeafSystem):
    """When the robot first touched the object, before its first grasp: the
    simulator's truth (not a sensor), for the check that nothing the robot
    knows before contact tells the misalignment (smc/reflex/pre_contact.py).
    A contact is any contact pair or surface of the plant's results between
    one of the robot's geometries and one of the object's, however light.

    Input ports: motor_state, contact_results (the plant's).
    State: [time of the first contact, -1 until then] [s], checked at
    `period` until it is found or the first grasp begins.
    """

    def __init__(self, *, robot_geometries, object_geometries, period: float):
        super().__init__()
        self._robot, self._object = set(robot_geometries), set(object_geometries)
        self._motor = self.DeclareVectorInputPort("motor_state", 1)
        self._contacts = self.DeclareAbstractInputPort(
            "contact_results", AbstractValue.Make(ContactResults()))
        self._first = self.DeclareDiscreteState([-1.0])
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)

    def first_contact_s(self, context) -> float | None:
        """The first contact's time [s], None if none came before the grasp."""
        t = context.get_discrete_state(self._first).get_value()[0]
        return float(t) if t >= 0 else None

    def _update(self, context, discrete_state):
        if (context.get_discrete_state(self._first).get_value()[0] >= 0
                or round(self._motor.Eval(context)[0]) not in _BEFORE_GRASP):
            return
        if self._touching(self._contacts.Eval(context)):
            discrete_state.get_mutable_vector(self._first).SetAtIndex(0, context.get_time())

    def _touching(self, contacts: ContactResults) -> bool:
        points = (contacts.point_pair_contact_info(i).point_pair()
                  for i in range(contacts.num_point_pair_contacts()))
        surfaces = (contacts.hydroelastic_contact_info(i).contact_surface()
                    for i in range(contacts.num_hydroelastic_contacts()))
        pairs = [(p.id_A, p.id_B) for p in points] + [(c.id_M(), c.id_N()) for c in surfaces]
        return any({a, b} & self._robot and {a, b} & self._object for a, b in pairs)
