"""A LeafSystem's discrete state as named groups, as in Drake's LeafSystem
tutorial: one DeclareDiscreteState group per vector (a pose, a force) and
a `namedview` for a group of named scalars, no index constants."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
from pydrake.common.containers import NamedViewBase
from pydrake.systems.framework import DiscreteValues, LeafSystem


class StateGroups:
    """Declares the groups `initial` names (name -> initial value: an array,
    or a namedview of one) on `system`. `read(context)` gives every group of
    a context (read-only arrays and views), `mutable(discrete_state)` the
    writable ones of an update's DiscreteValues (which the update starts as
    a copy of the context's)."""

    def __init__(self, system: LeafSystem, **initial):
        self._system = system
        self._groups = {}
        for name, value in initial.items():
            view = type(value) if isinstance(value, NamedViewBase) else None
            array = np.array(value[:] if view else value, dtype=float)
            self._groups[name] = (system.DeclareDiscreteState(array), view)

    def index(self, name: str):
        return self._groups[name][0]

    def tickets(self, *names) -> set:
        """The cache tickets of the named groups (an output's prerequisites)."""
        return {self._system.discrete_state_ticket(self.index(n)) for n in names}

    def read(self, context) -> SimpleNamespace:
        return self._wrap(lambda i: context.get_discrete_state(i).get_value())

    def mutable(self, discrete_state: DiscreteValues) -> SimpleNamespace:
        return self._wrap(discrete_state.get_mutable_value)

    def _wrap(self, value_of) -> SimpleNamespace:
        return SimpleNamespace(**{name: view(value_of(i)) if view else value_of(i)
                                  for name, (i, view) in self._groups.items()})
