"""Watching a simulation: Meshcat in the browser or Meldis over LCM."""

from __future__ import annotations

from pydrake.geometry import DrakeVisualizer, MeshcatVisualizer
from pydrake.lcm import DrakeLcm
from pydrake.multibody.meshcat import ContactVisualizer, ContactVisualizerParams
from drake import lcmt_contact_results_for_viz
from pydrake.multibody.plant import ContactResultsToLcmSystem
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.lcm import LcmInterfaceSystem, LcmPublisherSystem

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
        # The plant lives inside the station, so wire its contact results to
        # LCM ourselves (what ConnectContactResultsToDrakeVisualizer does).
        to_lcm = builder.AddNamedSystem("contact_results_to_lcm", ContactResultsToLcmSystem(plant))
        publisher = builder.AddNamedSystem("contact_results_publisher", LcmPublisherSystem.Make(
            "CONTACT_RESULTS", lcmt_contact_results_for_viz, lcm, publish_period=1 / 32.0,
            use_cpp_serializer=True))
        builder.Connect(contacts, to_lcm.get_input_port())
        builder.Connect(to_lcm.get_output_port(), publisher.get_input_port())
