"""Live supervision of a flight in a notebook: four heights and the trajectories (Reibán 2021, Fig. 55).

The thesis's supervisor showed five plots while the drones flew, four heights (cm against
s) and one trajectory plot, with a button that saved the odometry as CSV and XLSX.
:class:`LiveSupervisor` does that for a :class:`~uavplan.telemetry.recorder.FlightRecorder`:

* a background thread redraws the figure every ``interval`` seconds (0.2 s: five times a
  second) from the recorder's rows, so the kernel stays free: other cells run while the
  drones fly;
* with the ipympl backend (``%matplotlib widget``) the figure is the interactive canvas and
  each redraw is a ``draw_idle``; with any other backend (a headless run under nbclient,
  a plain Agg kernel) it falls back to a PNG that is re-rendered and replaced in place
  (a display with a ``display_id``);
* a drone that goes silent keeps its last curve and its panel says for how long it has
  been silent; the other panels keep updating;
* :meth:`~LiveSupervisor.stop` (or :meth:`~LiveSupervisor.stop_when` a flight's ``done``
  event) ends the thread cleanly after one last redraw; the save button (and
  :meth:`~LiveSupervisor.save`) writes the odometry as CSV and XLSX.

Only the supervisor's own thread touches the figure while it runs; matplotlib is not
thread-safe, so do not draw on :attr:`~LiveSupervisor.figure` from elsewhere meanwhile.
"""

from __future__ import annotations

import io
import math
import threading
import time
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from uavplan.viz.flight import DARK, drone_colour

#: a drone whose last line is older than this is shown as silent [drone s]
SILENT_AFTER_S = 1.0


def interactive_backend() -> bool:
    """Whether matplotlib draws on an interactive widget canvas (ipympl) in this kernel."""
    import matplotlib

    name = matplotlib.get_backend().lower()
    return "ipympl" in name or name in ("widget", "module://ipympl.backend_nbagg")


class LiveSupervisor:
    """Five live plots of a recording flight and a save button (see the module notes).

    Parameters
    ----------
    recorder : FlightRecorder
        The flight's recorder (its rows, odometry included, are what is plotted).
    references : mapping drone id -> Reference or (n, 3) path, optional
        Planned routes, drawn in white on the trajectory plot.
    interval : float
        Wall seconds between redraws (0.2: five per second).
    room : (x0, y0, x1, y1), optional
        The floor shown on the trajectory plot [m].
    mode : {"auto", "interactive", "image"}
        The drawing route; ``auto`` picks ``interactive`` under ipympl, else ``image``.
    display : callable, optional
        How to show the widgets (default :func:`IPython.display.display`); tests pass their own.
    dpi : int
        Resolution of the PNG in image mode.
    """

    def __init__(self, recorder: Any, references: Mapping[Any, Any] | None = None, *, interval: float = 0.2,
                 room: tuple[float, float, float, float] | None = None, mode: str = "auto",
                 display: Callable[..., Any] | None = None, dpi: int = 60, title: str = "") -> None:
        if mode not in ("auto", "interactive", "image"):
            raise ValueError(f"mode must be 'auto', 'interactive' or 'image', got {mode!r}")
        self.recorder = recorder
        self.references = {str(k): v for k, v in (references or {}).items()}
        self.interval = float(interval)
        self.room = room
        self.mode = ("interactive" if interactive_backend() else "image") if mode == "auto" else mode
        self.dpi = dpi
        self.title = title
        self._display = display
        self.drones = list(recorder.drones)
        self._data = {d: {k: [] for k in ("t", "x", "y", "z", "height_cm")} for d in self.drones}
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._done: Callable[[], bool] | None = None
        self._thread: threading.Thread | None = None
        #: redraws so far, and their wall times (for the update rate)
        self.frames = 0
        self.frame_times: list[float] = []
        self._loop_frames: int | None = None
        self.errors: list[BaseException] = []
        self.saved: dict | None = None
        self.last_png: bytes | None = None
        self._handle: Any = None
        self._build()

    # ---------------------------------------------------------------- figure
    def _build(self) -> None:
        n = max(len(self.drones), 1)
        if self.mode == "interactive":
            import matplotlib.pyplot as plt

            with plt.ioff():
                self.figure = plt.figure(figsize=(11, 1.6 * max(n, 3) + 0.8))
        else:
            from matplotlib.backends.backend_agg import FigureCanvasAgg
            from matplotlib.figure import Figure

            self.figure = Figure(figsize=(11, 1.6 * max(n, 3) + 0.8), dpi=self.dpi)
            FigureCanvasAgg(self.figure)
        grid = self.figure.add_gridspec(n, 2, width_ratios=(1.3, 1.0), hspace=0.45, wspace=0.18)
        first = self.figure.add_subplot(grid[0, 0])
        self.height_axes = [first] + [self.figure.add_subplot(grid[i, 0], sharex=first) for i in range(1, n)]
        for ax in self.height_axes[:-1]:
            ax.tick_params(labelbottom=False)
        self.trajectory_ax = self.figure.add_subplot(grid[:, 1])
        self._height_lines, self._track_lines, self._heads, self._labels = {}, {}, {}, {}
        for i, drone in enumerate(self.drones):
            ax = self.height_axes[i]
            (self._height_lines[drone],) = ax.plot([], [], color=drone_colour(i), lw=1.5)
            self._labels[drone] = ax.text(0.0, 1.03, f"drone {drone}", transform=ax.transAxes, fontsize=9)
            ax.set_ylabel("cm")
            ax.grid(alpha=0.3)
        self.height_axes[-1].set_xlabel("t [s]")
        ax = self.trajectory_ax
        ax.set_facecolor(DARK)
        for ref in self.references.values():
            path = np.asarray(getattr(ref, "path", ref), dtype=float)
            ax.plot(path[:, 0], path[:, 1], color="white", lw=1.2, ls="--")
        for i, drone in enumerate(self.drones):
            (self._track_lines[drone],) = ax.plot([], [], color=drone_colour(i), lw=1.6, label=f"drone {drone}")
            (self._heads[drone],) = ax.plot([], [], "o", color=drone_colour(i), ms=5)
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.legend(fontsize=7, loc="upper right")
        ax.set_title(self.title or "trajectories (odometry), plan in white", fontsize=9)
        if self.room is not None:
            ax.set_xlim(self.room[0], self.room[2])
            ax.set_ylim(self.room[1], self.room[3])
        self._dynamic = [*self._height_lines.values(), *self._labels.values(), *self._track_lines.values(),
                         *self._heads.values()]
        self._background: Any = None
        self._limits: tuple | None = None
        self._blit = self.mode == "image"
        self._set_animated(self._blit)

    def _set_animated(self, on: bool) -> None:
        """Animated artists are left out of a full draw: the background is drawn once, they on top."""
        for artist in self._dynamic:
            artist.set_animated(on)

    def _pull(self) -> None:
        for drone in self.drones:
            store = self._data[drone]
            new = self.recorder.snapshot(drone, since=len(store["t"]))
            for k, v in new.items():
                store[k].extend(v)

    def _update_artists(self) -> tuple:
        """Give the lines and labels the data pulled so far; the axis limits they need."""
        self._pull()
        t_max = 1.0
        for drone in self.drones:
            d = self._data[drone]
            if d["t"]:
                t_max = max(t_max, d["t"][-1])
            self._height_lines[drone].set_data(d["t"], d["height_cm"])
            self._track_lines[drone].set_data(d["x"], d["y"])
            self._heads[drone].set_data(d["x"][-1:], d["y"][-1:])
            age = self.recorder.age(drone)
            state = "no state yet" if not d["t"] else (f"silent for {age:.1f} s" if age > SILENT_AFTER_S else
                                                       f"{d['height_cm'][-1]} cm")
            self._labels[drone].set_text(f"drone {drone}: {state}")
        top = max((max(d["height_cm"], default=0) for d in self._data.values()), default=0)
        # limits grow in steps, so that the drawn background stays valid for a while
        t_lim = 10.0 * math.ceil(1.05 * t_max / 10.0)
        h_lim = 50.0 * math.ceil(1.15 * max(top, 100) / 50.0)
        track = self.room
        if track is None:
            xs = [v for d in self._data.values() for v in d["x"]] or [0.0]
            ys = [v for d in self._data.values() for v in d["y"]] or [0.0]
            step = lambda v, up: 0.5 * (math.ceil(v / 0.5) if up else math.floor(v / 0.5))
            track = (step(min(xs) - 0.2, False), step(min(ys) - 0.2, False), step(max(xs) + 0.2, True),
                     step(max(ys) + 0.2, True))
        return (t_lim, h_lim, tuple(track))

    def _apply_limits(self, limits: tuple) -> None:
        t_lim, h_lim, (x0, y0, x1, y1) = limits
        for ax in self.height_axes:
            ax.set_xlim(0.0, t_lim)
            ax.set_ylim(-5.0, h_lim)
        self.trajectory_ax.set_xlim(x0, x1)
        self.trajectory_ax.set_ylim(y0, y1)

    def _draw(self) -> None:
        with self._lock:
            limits = self._update_artists()
            if limits != self._limits:
                self._apply_limits(limits)
                self._limits = limits
                self._background = None
            if self.mode == "interactive":
                self.figure.canvas.draw_idle()
            else:
                self._show_image()
            self.frames += 1
            self.frame_times.append(time.monotonic())

    def _render(self) -> None:
        """Draw the figure into its Agg buffer: the background once per set of limits, then the data."""
        canvas = self.figure.canvas
        if not self._blit:
            canvas.draw()
            return
        if self._background is None:
            canvas.draw()  # everything but the animated artists
            self._background = canvas.copy_from_bbox(self.figure.bbox)
        canvas.restore_region(self._background)
        for artist in self._dynamic:
            artist.axes.draw_artist(artist)

    def _png(self) -> bytes:
        from PIL import Image

        self._render()
        canvas = self.figure.canvas
        width, height = canvas.get_width_height(physical=True)
        buf = io.BytesIO()
        Image.frombuffer("RGBA", (width, height), canvas.buffer_rgba(), "raw", "RGBA", 0, 1).save(
            buf, format="png", compress_level=1)
        return buf.getvalue()

    def _show_image(self) -> None:
        png = self._png()
        if self._handle is not None:
            from IPython.display import Image

            self._handle.update(Image(data=png, format="png"))
        self.last_png = png

    # ---------------------------------------------------------------- widgets
    def _widgets(self) -> Any:
        import ipywidgets as w

        self.save_button = w.Button(description="Save CSV + XLSX", icon="save", tooltip="write the odometry")
        self.status = w.HTML(value="")
        self.save_button.on_click(lambda _b: self.save())
        controls = w.HBox([self.save_button, self.status])
        if self.mode == "interactive":
            self.figure.canvas.header_visible = False
            return w.VBox([self.figure.canvas, controls])
        return controls

    def show(self) -> LiveSupervisor:
        """Display the plots and the save button (called by :meth:`start`)."""
        show = self._display
        if show is None:
            from IPython.display import display as show
        controls = self._widgets()
        if self.mode == "image":
            from IPython.display import Image

            self._handle = show(Image(data=self._png(), format="png"), display_id=True)
        show(controls)
        return self

    # --------------------------------------------------------------- running
    def start(self) -> LiveSupervisor:
        """Show the plots and start redrawing in the background (returns at once)."""
        if self._thread is not None:
            return self
        self.show()
        self._thread = threading.Thread(target=self._run, name="uavplan-live-supervisor", daemon=True)
        self._thread.start()
        return self

    def _run(self) -> None:
        due = time.monotonic()
        while not self._stop.is_set():
            try:
                self._draw()
            except Exception as exc:  # a drawing error must not kill the supervision
                self.errors.append(exc)
            if self._done is not None and self._done():
                break
            # a fixed rate: the next redraw is due one interval after the last was due, not after it ended
            due += self.interval
            now = time.monotonic()
            if due < now - self.interval:  # far behind (a slow redraw): start the schedule afresh
                due = now
            self._stop.wait(max(0.0, due - now))
        self._loop_frames = self.frames
        try:
            with self._lock:  # the last state, after the flight, as a whole figure (savefig shows it all)
                self._set_animated(False)
                self._blit = False
            self._draw()
        except Exception as exc:
            self.errors.append(exc)
        self._set_status(f"stopped after {self.frames} updates ({self.rate():.1f} per second)")

    def stop_when(self, done: threading.Event | Callable[[], bool]) -> LiveSupervisor:
        """Stop by itself when ``done`` is set (a flight's ``done`` event) or returns True."""
        self._done = done.is_set if isinstance(done, threading.Event) else done
        return self

    def stop(self, timeout: float = 10.0) -> None:
        """Stop redrawing after one last redraw; waits for the thread (idempotent)."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout)

    def wait(self, timeout: float | None = None) -> bool:
        """Wait until the supervision has stopped; whether it has."""
        if self._thread is None:
            return True
        self._thread.join(timeout)
        return not self._thread.is_alive()

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def rate(self) -> float:
        """Measured redraws per second while it ran (the final redraw after the flight left out)."""
        times = self.frame_times[:self._loop_frames] if self._loop_frames is not None else self.frame_times
        if len(times) < 2:
            return 0.0
        return (len(times) - 1) / (times[-1] - times[0])

    def _set_status(self, text: str) -> None:
        status = getattr(self, "status", None)
        if status is not None:
            status.value = text

    def save(self) -> dict:
        """Write the odometry as CSV and XLSX (Fig. 55's button); the files written."""
        files = self.recorder.export(xlsx=True, parquet=False)
        self.saved = files
        self._set_status("saved " + ", ".join(str(p) for p in files.values()))
        return files

    def __enter__(self) -> LiveSupervisor:
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()
