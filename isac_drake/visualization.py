"""Watching a simulation: Meshcat in the browser or Meldis over LCM."""

from __future__ import annotations

from pydrake.geometry import DrakeVisualizer, MeshcatVisualizer
from pydrake.lcm import DrakeLcm
from pydrake.multibody.meshcat import ContactVisualizer, ContactVisualizerParams
from pydrake.multibody.plant import ConnectContactResultsToDrakeVisualizer
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.lcm import LcmInterfaceSystem

VISUALIZERS = ("none", "meshcat", "meldis")

_meshcat = None


def meshcat_instance():
    """One Meshcat server per process (localhost), started on first use."""
    global _meshcat
    if _meshcat is None:
        from pydrake.geometry import StartMeshcat
        _meshcat = StartMeshcat()
    return _meshcat


def add_visualization(builder: DiagramBuilder, station, visualize: str) -> None:
    """meshcat: illustration and contact forces in Meshcat (URL printed).
    meldis: DrakeVisualizer messages (with contact forces) over LCM, for
    `python -m pydrake.visualization.meldis`."""
    if visualize not in VISUALIZERS:
        raise ValueError(f"unknown visualizer {visualize!r}; choose one of {', '.join(VISUALIZERS)}")
    if visualize == "none":
        return
    plant = station.GetSubsystemByName("plant")
    scene_graph = station.GetSubsystemByName("scene_graph")
    query = station.GetOutputPort("query_object")
    contacts = station.GetOutputPort("contact_results")
    if visualize == "meshcat":
        meshcat = meshcat_instance()
        MeshcatVisualizer.AddToBuilder(builder, query, meshcat)
        ContactVisualizer.AddToBuilder(builder, contacts, meshcat,
                                       ContactVisualizerParams(newtons_per_meter=100.0))
        print(f"Meshcat: {meshcat.web_url()}", flush=True)
    else:
        lcm = DrakeLcm()
        builder.AddNamedSystem("lcm", LcmInterfaceSystem(lcm))
        DrakeVisualizer.AddToBuilder(builder, query, lcm)
        ConnectContactResultsToDrakeVisualizer(builder, plant, scene_graph, contacts, lcm)
