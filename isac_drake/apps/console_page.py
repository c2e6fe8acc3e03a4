"""The console's Meshcat page: read-outs at the top of the controls panel,
the console's buttons below them.

Meshcat appends each control to the end of the panel and cannot relabel a
button, so a read-out whose text changes is deleted and added again, and so
is every control below it: the panel keeps its order. Meshcat counts a
button's clicks from zero again when it is added again; the page keeps the
clicks before as an offset, so whoever reads the clicks sees one count per
button that only grows, as from a Meshcat that never re-added it.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class _Control:
    kind: str  # "label" (a read-out: a button nobody needs to press), "slider" or "button"
    name: str  # the label's text; the slider's or the button's name
    keycode: str = ""
    low: float = 0.0
    high: float = 0.0
    step: float = 0.0
    value: float = 0.0


class ConsolePage:
    """The controls panel of `meshcat`, in the order the controls were
    added. It stands in for the Meshcat where a command source adds its
    buttons and reads their clicks and the gamepad (AddButton,
    GetButtonClicks, GetGamepad)."""

    def __init__(self, meshcat):
        self._meshcat = meshcat
        self._controls: list[_Control] = []
        self._labels: dict[str, _Control] = {}  # by key
        self._sliders: dict[str, _Control] = {}  # by name
        self._clicks_before: dict[str, int] = {}  # by button, the clicks before its re-adds

    # ------------------------------------------------------- read-outs ----
    def label(self, key: str, text: str) -> None:
        """Shows `text` as the read-out `key` (a new one: below the controls
        so far)."""
        control = self._labels.get(key)
        if control is None:
            self._labels[key] = self._append(_Control("label", text))
        elif control.name != text:
            self._relabel(control, text)

    def slider(self, name: str, *, high: float, step: float = 0.1) -> None:
        """A numeric read-out from 0 to `high`, below the controls so far."""
        self._sliders[name] = self._append(_Control("slider", name, low=0.0, high=high, step=step))

    def set_value(self, name: str, value: float) -> None:
        control = self._sliders[name]
        value = min(control.high, max(control.low, round(float(value), 1)))
        if value != control.value:
            control.value = value
            self._meshcat.SetSliderValue(name, value)

    # ----------------------------------- what a command source calls ----
    def AddButton(self, name: str, keycode: str = "") -> None:  # noqa: N802 (Meshcat's name)
        self._append(_Control("button", name, keycode=keycode))

    def GetButtonClicks(self, name: str) -> int:  # noqa: N802
        return self._clicks_before.get(name, 0) + self._meshcat.GetButtonClicks(name)

    def GetGamepad(self):  # noqa: N802
        return self._meshcat.GetGamepad()

    # ---------------------------------------------------------------------
    def _append(self, control: _Control) -> _Control:
        self._controls.append(control)
        self._add(control)
        return control

    def _relabel(self, control: _Control, text: str) -> None:
        below = self._controls[self._controls.index(control):]
        for c in reversed(below):
            self._delete(c)
        control.name = text
        for c in below:
            self._add(c)

    def _add(self, c: _Control) -> None:
        if c.kind == "slider":
            self._meshcat.AddSlider(c.name, c.low, c.high, c.step, c.value)
        else:
            self._meshcat.AddButton(c.name, c.keycode)

    def _delete(self, c: _Control) -> None:
        if c.kind == "slider":
            self._meshcat.DeleteSlider(c.name)
            return
        if c.kind == "button":
            self._clicks_before[c.name] = self.GetButtonClicks(c.name)
        self._meshcat.DeleteButton(c.name)
