"""Watching a simulation: Meshcat in the browser or Meldis over LCM, set up
by Drake's VisualizationConfig (ApplyVisualizationConfig) inside the
station, where the plant and SceneGraph are (make_station(visualization=))."""

from __future__ import annotations

from dataclasses import dataclass

from pydrake.geometry import Meshcat
from pydrake.lcm import DrakeLcmParams
from pydrake.multibody.meshcat import ContactVisualizer, ContactVisualizerParams
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.lcm import ApplyLcmBusConfig, LcmBuses
from pydrake.visualization import ApplyVisualizationConfig, VisualizationConfig

VISUALIZERS = ("none", "meshcat", "meldis")
# Meshcat's contact arrows: ApplyVisualizationConfig draws them at Drake's
# default 10 N per meter (a 5 N grip: a 50 cm arrow, ten hands long) and
# cannot be told otherwise, so Meshcat gets its own ContactVisualizer.
CONTACT_NEWTONS_PER_METER = 100.0

_meshcat = None


@dataclass(frozen=True)
class Visualization:
    """What to show (Drake's VisualizationConfig) and where: `meshcat`, or
    None for LCM messages to Meldis (contact forces included)."""

    config: VisualizationConfig
    meshcat: Meshcat | None = None


def meshcat_instance() -> Meshcat:
    """One Meshcat server per process (localhost), started on first use."""
    global _meshcat
    if _meshcat is None:
        from pydrake.geometry import StartMeshcat
        _meshcat = StartMeshcat()
    return _meshcat


def _config(**changes) -> VisualizationConfig:
    # No inertia ellipsoids (extra geometry, of no use here); no Meshcat
    # made behind our back (meshcat_instance() is the one).
    return VisualizationConfig(publish_inertia=False, enable_meshcat_creation=False, **changes)


def meshcat_visualization(meshcat: Meshcat, publish_period_s: float | None = None) -> Visualization:
    """Illustration (and hidden proximity geometry) and contact forces in `meshcat`."""
    period = {} if publish_period_s is None else {"publish_period": publish_period_s}
    return Visualization(_config(publish_contacts=False, **period), meshcat)


def visualization(visualize: str) -> Visualization | None:
    """The visualization of a `visualize` choice (one of VISUALIZERS):
    none -> None; meshcat -> this process's Meshcat (its URL printed);
    meldis -> LCM, for `python -m pydrake.visualization.meldis`."""
    if visualize not in VISUALIZERS:
        raise ValueError(f"unknown visualizer {visualize!r}; choose one of {', '.join(VISUALIZERS)}")
    if visualize == "none":
        return None
    if visualize == "meldis":
        return Visualization(_config())
    meshcat = meshcat_instance()
    print(f"Meshcat: {meshcat.web_url()}", flush=True)
    return meshcat_visualization(meshcat)


def apply_visualization(builder: DiagramBuilder, vis: Visualization, *, plant, scene_graph) -> None:
    """Adds the visualizers of `vis` to `builder` (the one holding `plant`
    and `scene_graph`)."""
    if vis.meshcat is None:
        ApplyVisualizationConfig(vis.config, builder, plant=plant, scene_graph=scene_graph)
        return
    # Meshcat only: the LCM bus is Drake's null one (no messages at all).
    buses = ApplyLcmBusConfig({"default": DrakeLcmParams(lcm_url=LcmBuses.kLcmUrlMemqNull)},
                              builder)
    ApplyVisualizationConfig(vis.config, builder, lcm_buses=buses, plant=plant,
                             scene_graph=scene_graph, meshcat=vis.meshcat)
    ContactVisualizer.AddToBuilder(builder, plant, vis.meshcat, ContactVisualizerParams(
        publish_period=vis.config.publish_period, newtons_per_meter=CONTACT_NEWTONS_PER_METER))
