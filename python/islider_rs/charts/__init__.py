"""Charts of the mechanism's design space: kinematic dwell maps, maps and
line charts of sweep metrics. Every chart is written as PNG and SVG with
labelled axes and units, a colour bar with units, and a title stating the
drive, cylinder model and impact law ("kinematic" for kinematic maps).

    figure.py          matplotlib plumbing: figures, PNG + SVG, colours
                       (the reproduction's figures use it too)
    labels.py          the words on the charts, from the vocabulary tables
                       (units: islider_rs.display, the one display vocabulary)
    regions.py         filled contours and hatched infeasible regions
    kinematic_grid.py  dwell angles and rule codes over a grid (the core)
    kinematic_map.py   kinematic_map(): kinematic maps over two Params fields
                       (dwell_map, its old name, deprecated)
    sweep_charts.py    sweep_map(), line_chart(): charts of a sweep
                       (dynamic_map, sweep_map's old name, deprecated)
    cam.py             cam_comparison(): the slider's motion beside cam laws
    motor.py           motor_sizing(): torque–speed demand and load inertia
    loads_chart.py     loads(): the forces over the revolution, polar bearing loads
    motor_select.py    motor_selection(), utilisation_chart(): a motor selection's
                       candidates against their motors' zones, the best few's limits
    store.py           open_store(), chart_store(): charts of a store on disk
    study_charts.py    tolerance_histograms(), variance_share_chart(),
                       tornado(), pareto_front(): charts of the design studies
    run_chart.py       run_chart(), run_figure(): one run's traces and dwells
    linkage.py         mechanism_points(): the linkage's points, from the kinematics
    mechanism.py       mechanism(): the linkage drawn to scale at a crank angle
    drawings.py        conventions(), poses(): figures made of mechanism drawings
    animate.py         animate(): the linkage moving, from a simulate() run
    target_map.py      target_map(): target contours, where all targets are met

Matplotlib's object API only (no pyplot, no global state, no windows).
Physics stays in the Rust core: the kinematic numbers come from
:func:`islider_rs.dwell_map`, the dynamic ones from a sweep, the slider's
motion from :func:`islider_rs.kinematics` and the cam laws from
:func:`islider_rs.cam_law`.
"""

from ..display import set_display_units
from .animate import animate, frame_samples
from .cam import cam_comparison, cam_peaks
from .drawings import conventions, poses
from .kinematic_map import dwell_map, kinematic_map
from .linkage import LinkagePoints, mechanism_points
from .loads_chart import loads
from .mechanism import LinkageDrawing, mechanism
from .motor import motor_sizing
from .motor_select import motor_selection, utilisation_chart
from .run_chart import run_chart, run_figure
from .store import chart_store, open_store
from .study_charts import pareto_front, tolerance_histograms, tornado, variance_share_chart
from .sweep_charts import dynamic_map, line_chart, sweep_map
from .target_map import target_grid, target_intersections, target_map

__all__ = [
    "LinkageDrawing",
    "LinkagePoints",
    "animate",
    "conventions",
    "frame_samples",
    "mechanism",
    "mechanism_points",
    "poses",
    "run_chart",
    "run_figure",
    "set_display_units",
    "target_grid",
    "target_intersections",
    "target_map",
    "cam_comparison",
    "cam_peaks",
    "chart_store",
    "dwell_map",
    "dynamic_map",
    "kinematic_map",
    "line_chart",
    "loads",
    "motor_selection",
    "motor_sizing",
    "open_store",
    "pareto_front",
    "tolerance_histograms",
    "tornado",
    "utilisation_chart",
    "variance_share_chart",
    "sweep_map",
]
