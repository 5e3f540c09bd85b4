"""What the sweep and CBS explorers share: the control bar, a typed step, the picture, saving.

A subclass gives the number of steps, :meth:`_StepExplorer.draw` (one step on matplotlib
axes) and :meth:`_StepExplorer._show_step` (its labels); this base keeps the step in a
:class:`~uavplan.ui._stepper.StepControls`, checks a step typed into the *go to* field (a
bad entry is reported and changes nothing), renders the picture as a PNG (a figure that
pyplot never sees) and saves animations and stills with :mod:`uavplan.viz.animation`.
"""

from __future__ import annotations

import html
import io
import math
import numbers
from pathlib import Path
from typing import Any

from uavplan.errors import InvalidInputError
from uavplan.ui._common import Callbacks, WidgetMixin, button, html_widget, message_html
from uavplan.ui._stepper import StepControls, Stepping


def parse_whole(text: Any, what: str, low: int, high: int) -> int:
    """``text`` as a whole number in ``low .. high``; raises InvalidInputError naming ``what`` otherwise."""
    raw = str(text).strip()
    try:
        value = float(raw) if raw else math.nan
    except ValueError:
        raise InvalidInputError(f"{what}: {raw[:40]!r} is not a whole number") from None
    if not math.isfinite(value) or value != int(value):
        raise InvalidInputError(f"{what}: {raw[:40]!r} is not a whole number")
    k = int(value)
    if not low <= k <= high:
        raise InvalidInputError(f"{what} {k} is out of range: {low} to {high}")
    return k


class _StepExplorer(Stepping, WidgetMixin):
    """The base of :class:`SweepExplorer`, :class:`CBSExplorer` and :class:`SamplingExplorer` (see the module
    docstring)."""

    css = "uavplan-step-explorer"
    layout = (1, 1)
    figsize = (6.0, 6.0)

    def _build(self, n_steps: int, speed: float, body: Any) -> None:
        """Make the widgets; ``body(image)`` gives the rows between the message and the export row."""
        import ipywidgets as w

        c = self.css
        self.changed = Callbacks()
        self.stepper = StepControls(n_steps, speed=speed, css_prefix=f"{c}-step")
        self.step_input = w.Text(value="0", description="go to", continuous_update=False,
                                 layout=w.Layout(width="130px"), style={"description_width": "40px"})
        self.step_input.add_class(f"{c}-goto")
        self.message = html_widget(f"{c}-message")
        self.image = w.Image(format="png", layout=w.Layout(max_width=f"{int(self.figsize[0] * 100)}px"))
        self.image.add_class(f"{c}-image")
        self.export_path = w.Text(value=f"{c.rsplit('-', 1)[-1]}.gif", description="file",
                                  layout=w.Layout(width="260px"), style={"description_width": "30px"})
        self.gif_button = button("Save animation", f"{c}-save-gif", icon="film")
        self.still_button = button("Save this step", f"{c}-save-still", icon="image")
        self.export_message = html_widget(f"{c}-export-message")
        self.step_input.observe(lambda ch: self._typed_step(ch["new"]), names="value")
        self.gif_button.on_click(lambda _: self._export("gif"))
        self.still_button.on_click(lambda _: self._export("still"))
        self.stepper.on_step(lambda k: self._refresh())
        self.widget = w.VBox([w.HBox([self.stepper.widget, self.step_input]), self.message, *body(self.image),
                              w.HBox([self.export_path, self.gif_button, self.still_button]), self.export_message])
        self.widget.add_class(c)
        self._refresh()

    # -- stepping (n_steps, k, go_to, forward, back, to_end, to_start: Stepping) ------------------------
    def on_step(self, listener) -> None:
        """Call ``listener(k)`` after every change of the step."""
        self.changed.add(listener)

    # -- pictures ------------------------------------------------------------------------------
    def draw(self, ax: Any, k: int) -> Any:  # pragma: no cover - given by the subclasses
        raise NotImplementedError

    def png(self, k: int | None = None, dpi: int = 80) -> bytes:
        """Step ``k`` (default: the one shown) as PNG bytes."""
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        fig = Figure(figsize=self.figsize, dpi=dpi)
        FigureCanvasAgg(fig)
        axes = fig.subplots(*self.layout, squeeze=False)
        self.draw(axes[0, 0] if self.layout == (1, 1) else axes, self.k if k is None else k)
        fig.tight_layout()
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=dpi)
        return buf.getvalue()

    def save_animation(self, path: str | Path, *, fps: float = 2.0, max_frames: int = 120, dpi: int = 70) -> Path:
        """Every step (at most ``max_frames``, evenly spread) as an animated GIF (or MP4 with ffmpeg)."""
        from uavplan.viz.animation import frame_indices, save_animation

        return save_animation(self.draw, frame_indices(self.n_steps, max_frames), path, fps=fps, layout=self.layout,
                              figsize=self.figsize, dpi=dpi)

    def save_still(self, path: str | Path, k: int | None = None, *, dpi: int = 100) -> Path:
        """Step ``k`` (default: the one shown) as an image (PNG, SVG, PDF or JPEG by suffix)."""
        from uavplan.viz.animation import save_still

        k = self.k if k is None else k
        if isinstance(k, bool) or not isinstance(k, numbers.Integral) or not 0 <= k < self.n_steps:
            raise InvalidInputError(f"step {k!r} is out of range: 0 to {self.n_steps - 1}")
        return save_still(self.draw, int(k), path, layout=self.layout, figsize=self.figsize, dpi=dpi)

    # -- internals -----------------------------------------------------------------------------
    def _show_step(self) -> None:  # pragma: no cover - given by the subclasses
        raise NotImplementedError

    def _counters_table(self, rows: list[tuple[str, str]]) -> str:
        """Keep ``rows`` (name, value) as the step's counters and return them as an HTML table (each value
        cell keyed by its name, ``data-key``)."""
        self._counters = rows
        body = "".join(f'<tr><th style="text-align:left;padding-right:8px">{html.escape(name)}</th>'
                       f'<td data-key="{html.escape(name)}">{html.escape(value)}</td></tr>' for name, value in rows)
        return f"<table>{body}</table>"

    def _show_phase(self, title: str, detail: str) -> None:
        """The phase label: ``title`` in bold over ``detail``."""
        self.phase_label.value = (f"<b>{html.escape(title)}</b><br><span style='font-size:90%'>"
                                  f"{html.escape(detail)}</span>")

    def _refresh(self) -> None:
        self._show_step()
        if str(self.step_input.value).strip() != str(self.k):
            self._quiet_entry(self.step_input, str(self.k))
        if self.render:
            self.image.value = self.png()
        self.changed(self.k)

    def _quiet_entry(self, entry: Any, value: str) -> None:
        self._quiet = True
        try:
            entry.value = value
        finally:
            self._quiet = False

    def _typed_step(self, text: str) -> None:
        if getattr(self, "_quiet", False):
            return
        try:
            k = parse_whole(text, "step", 0, self.n_steps - 1)
        except InvalidInputError as exc:
            self.message.value = message_html(f"{exc}; still showing step {self.k}", "error")
            return
        self.message.value = ""
        self.stepper.go(k)

    def _export(self, kind: str) -> None:
        path = str(self.export_path.value).strip()
        try:
            if kind == "gif":
                out = self.save_animation(path)
            else:
                out = self.save_still(Path(path).with_suffix(".png"))
        except (InvalidInputError, OSError) as exc:
            self.export_message.value = message_html(str(exc), "error")
            return
        self.export_message.value = message_html(f"saved {out}", "ok")
