"""A LeafSystem's discrete state as named groups, as in Drake's LeafSystem
tutorial: one DeclareDiscreteState group per vector (a pose, a force) and
a `namedview` for a group of named scalars, no index constants."""

from __future__ import annotations

import numpy as np
from pydrake.common.containers import NamedViewBase
from pydrake.systems.framework import DiscreteValues, LeafSystem


class StateGroups:
    """Declares the groups `initial` names (name -> initial value: an array,
    or a namedview of one) on `system`. `read(context)` gives the groups of
    a context (read-only arrays and views), `mutable(discrete_state)` the
    writable ones of an update's DiscreteValues (which the update starts as
    a copy of the context's), each as an attribute, fetched when first used
    (a source updated at 100 Hz reads two or three of its groups)."""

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

    def read(self, context) -> "_Groups":
        return _Groups(self._groups, lambda i: context.get_discrete_state(i).get_value())

    def mutable(self, discrete_state: DiscreteValues) -> "_Groups":
        return _Groups(self._groups, discrete_state.get_mutable_value)


class _Groups:
    """The groups of one context or update, by attribute, each fetched once."""

    def __init__(self, groups: dict, value_of):
        self._groups_ = groups
        self._value_of_ = value_of

    def __getattr__(self, name):  # only for the groups not fetched yet
        try:
            index, view = self._groups_[name]
        except KeyError:
            raise AttributeError(f"no state group {name!r}") from None
        value = self._value_of_(index)
        value = view(value) if view else value
        setattr(self, name, value)
        return value
