"""A matplotlib figure on an interactive ipympl canvas, made without pyplot.

The widgets draw into figures that pyplot never sees, so the notebook's inline backend
does not display them a second time at the end of a cell, and no global backend is
switched. The canvas is an ipywidgets ``DOMWidget`` (``ipympl.backend_nbagg.Canvas``):
it sends mouse events to Python and shows the figure's PNG (diffs after the first).
"""

from __future__ import annotations


def interactive_figure(width_px: int, height_px: int, *, dpi: int = 100, toolbar: bool = False):
    """A ``(figure, canvas)`` pair of ``width_px`` × ``height_px`` logical pixels.

    Parameters
    ----------
    width_px, height_px : int
        Size of the figure [CSS pixels].
    toolbar : bool
        Show ipympl's toolbar (pan, zoom, save); the header and footer are always hidden.

    Returns
    -------
    matplotlib.figure.Figure, ipympl.backend_nbagg.Canvas
    """
    import warnings

    import matplotlib

    before = matplotlib.rcParams._get_backend_or_none()
    from ipympl.backend_nbagg import Canvas, FigureManager
    from matplotlib.figure import Figure

    if matplotlib.rcParams._get_backend_or_none() != before:
        # importing ipympl's backend makes it pyplot's backend; a widget must not change how the
        # user's own plt figures are shown (inline stays inline, Agg stays Agg)
        import matplotlib.pyplot as plt

        plt.switch_backend(before if before is not None else matplotlib.rcsetup._auto_backend_sentinel)

    fig = Figure(figsize=(width_px / dpi, height_px / dpi), dpi=dpi)
    canvas = Canvas(fig)
    with warnings.catch_warnings():
        # ipympl 0.9-0.10's Toolbar passes its canvas on to traitlets, which warns about it
        warnings.filterwarnings("ignore", "Passing unrecognized arguments", DeprecationWarning)
        FigureManager(canvas, 0)  # gives the canvas the manager that turns browser messages into mpl events
    canvas.header_visible = False
    canvas.footer_visible = False
    canvas.resizable = False
    canvas.toolbar_visible = "fade-in-fade-out" if toolbar else False
    canvas.capture_scroll = False
    # Before a browser shows the canvas, ipympl keeps a PNG of every draw in ``_data_url``,
    # without the ``data:image/png;base64,`` prefix its front end needs (a broken image that
    # stops the view from starting). Off: the browser asks for a full frame when it connects.
    canvas.syncing_data_url = False
    return fig, canvas
