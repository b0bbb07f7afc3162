"""The interactive design explorer (``islider explore``, ``isl.explore(p)``):
a Panel app on the Rust core.

    (units: islider_rs.display, the one display vocabulary: mm, ms, rpm)
    state.py     the work without a user interface: a setting, one design's
                 evaluation, the kinematic map, the sweep, its files
    tasks.py     work off the event loop, the newest request winning
    controls.py  the widgets: design, drive, run options, motor limits
    views.py     the Bokeh figures, the metrics table, the drawing's PNG
    drawing.py   the mechanism drawn with Bokeh glyphs, to scale in mm
    hosts.py     the names a served explorer answers to (Host, Origin: 403)
    app.py       the app put together; explore() and serve()

Needs the optional dependency ``panel`` (``pip install islider_rs[explore]``).
"""

try:
    from .app import Explorer, explore, free_port, serve
except ModuleNotFoundError as exc:  # the optional dependency: say how to get it
    if exc.name not in ("panel", "bokeh", "tornado"):
        raise
    raise ModuleNotFoundError(
        f"the design explorer needs {exc.name} (not installed): pip install 'islider_rs[explore]'",
        name=exc.name,
    ) from None

__all__ = ["Explorer", "explore", "free_port", "serve"]
