"""The channel sets of the paper's Table 2 (which sensors a classifier uses).

Pure Python: no pydrake.
"""

from __future__ import annotations

from collections.abc import Sequence

from isac_drake.errors import UnknownNameError

__all__ = ["FT6", "SIGNAL_SETS", "signal_set"]


FT6 = ("force_x", "force_y", "force_z", "torque_x", "torque_y", "torque_z")

SIGNAL_SETS: dict[str, tuple[str, ...] | None] = {
    "ft6": FT6,
    "ft6+z": FT6 + ("arm_z",),
    "ft6+yz": FT6 + ("arm_y", "arm_z"),
    "ft6+xyz": FT6 + ("arm_x", "arm_y", "arm_z"),
    "salient": None,
    "all": None,
}
"""The channel sets of the paper's Table 2, by name.

ft6: the 6-axis force-torque signals ("6 Dimension").
ft6+z: plus the arm's Z position ("7 Dimension").
ft6+xyz: plus the arm's X, Y and Z positions ("9 Dimension"). The text says
    the 9-dimensional set adds "both the Y- and Z-positions", but 6 + 2 = 8;
    9 dimensions need three more signals, so this set takes the whole arm
    position X, Y, Z.
ft6+yz: the text's literal reading (8 dimensions), for comparison.
salient: the channels found salient for the episode (`select_salient`);
    `signal_set` needs them passed in.
all: every channel of the bus.
"""


def signal_set(name: str, channel_names: Sequence[str],
               salient: Sequence[str] | None = None) -> list[str]:
    """The channels of the signal set `name` (see `SIGNAL_SETS`), checked
    against `channel_names` (the channels available).

    Raises KeyError for an unknown set name or for a channel of the set that
    is not among `channel_names`, and ValueError for "salient" without the
    `salient` list. "all" is `channel_names`; "salient" keeps channel order.
    """
    channel_names = list(channel_names)
    if name not in SIGNAL_SETS:
        raise UnknownNameError(f"unknown signal set {name!r}; the sets are {', '.join(SIGNAL_SETS)}")
    if name == "all":
        return channel_names
    if name == "salient":
        if salient is None:
            raise ValueError("signal set 'salient' needs the salient channels (salient=...)")
        wanted = list(salient)
        wanted.sort(key=lambda c: channel_names.index(c) if c in channel_names else -1)
    else:
        wanted = list(SIGNAL_SETS[name])
    missing = [c for c in wanted if c not in channel_names]
    if missing:
        raise UnknownNameError(f"signal set {name!r} needs channel(s) {', '.join(map(repr, missing))}, "
                       f"which are not among {', '.join(channel_names)}")
    return wanted
