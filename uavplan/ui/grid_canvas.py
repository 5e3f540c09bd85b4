"""A clickable grid of cells drawn as one image on an ipympl canvas.

The builder's layer editor (Reibán 2021, Fig. 48: the room built from fixed-size blocks).
A grid of 400 ipywidgets buttons is slow to draw in the browser and cannot be painted by
dragging; here the whole layer is one RGBA image composed with numpy (cells, grid lines,
pad marks) and drawn pixel for pixel with ``Figure.figimage`` (no resampling: about
10 ms for a 20 × 20 layer), and ipympl's canvas sends the mouse events back with their
pixel coordinates. x grows to the right, y upwards, as on the room's floor plan.

Examples
--------
>>> import numpy as np
>>> grid = GridCanvas((4, 3), cell_px=10, margin_px=20)
>>> grid.cell_at_logical(20 + 35, 20 + 5)  # 35 px right of the margin, 5 px above it
(3, 0)
>>> grid.cell_at_logical(5, 5) is None  # in the margin
True
>>> codes = np.zeros((4, 3), np.uint8); codes[1, 2] = BLOCK
>>> img = grid.compose(codes, scale=1.0)
>>> img.shape  # (rows = y, columns = x, RGBA), with the closing grid lines
(31, 41, 4)
>>> tuple(img[25, 15, :3]) == PALETTE[BLOCK][:3]  # cell (1, 2): row 2 from the bottom
True
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from uavplan.ui._figure import interactive_figure

#: cell codes
FREE, BLOCK, BELOW = 0, 1, 2
PALETTE = {
    FREE: (255, 255, 255, 255),
    BLOCK: (90, 90, 90, 255),
    BELOW: (222, 222, 222, 255),  # free here, occupied in the layer below (a guide)
}
GRID_LINE = (190, 190, 190, 255)
PAD_COLOURS = {"start": (44, 160, 44, 255), "goal": (214, 39, 40, 255), "both": (148, 103, 189, 255)}

Cell = tuple[int, int]


class GridCanvas:
    """An ``nx`` × ``ny`` grid of cells that reports presses, drags and releases.

    Parameters
    ----------
    shape : (nx, ny)
        Cells along x (columns, left to right) and y (rows, bottom to top).
    cell_px : int, optional
        Side of a cell [CSS pixels]; by default the grid fits in about 420 pixels.
    margin_px : int
        Space left and below for the index labels [CSS pixels].
    on_press, on_drag : callable(cell), optional
        Called with ``(i, j)`` when the left button goes down on a cell, and for every
        new cell the pointer enters while the button is held.
    on_release : callable(), optional
        Called when the button goes up or the pointer leaves the canvas during a stroke.
    on_hover : callable(cell or None), optional
        Called when the pointer moves to another cell (None: off the grid).

    Attributes
    ----------
    widget : ipympl Canvas
        The DOM widget to place in a layout.
    """

    def __init__(self, shape: tuple[int, int], cell_px: int | None = None, margin_px: int = 22, *,
                 on_press: Callable | None = None, on_drag: Callable | None = None,
                 on_release: Callable | None = None, on_hover: Callable | None = None) -> None:
        self.nx, self.ny = (int(n) for n in shape)
        self.cell_px = int(cell_px or max(8, min(44, 420 // max(self.nx, self.ny))))
        self.margin_px = int(margin_px)
        self.on_press, self.on_drag, self.on_release, self.on_hover = on_press, on_drag, on_release, on_hover
        self.width_px = self.margin_px + self.nx * self.cell_px + 2
        self.height_px = self.margin_px + self.ny * self.cell_px + 2
        self.figure, self.widget = interactive_figure(self.width_px, self.height_px)
        # A background that is not quite opaque makes every frame a full one (matplotlib's web
        # canvas sends diffs only between opaque frames), so a frame may be pushed at once
        # after each edit: should the browser drop one that had not finished loading, the
        # next one still holds the whole grid.
        self.figure.patch.set_alpha(0.99)
        for css in (f"uavplan-grid-size-{self.nx}x{self.ny}", f"uavplan-grid-cell-{self.cell_px}",
                    f"uavplan-grid-margin-{self.margin_px}"):
            self.widget.add_class(css)  # the geometry, for a browser test to click cells
        self._codes = np.zeros((self.nx, self.ny), np.uint8)
        self._pads: dict[Cell, str] = {}
        self._image = None
        self._stroke = False
        self._hover: Cell | None = None
        self._labels()
        for name, handler in (("button_press_event", self._pressed), ("motion_notify_event", self._moved),
                              ("button_release_event", self._released), ("figure_leave_event", self._left)):
            self.figure.canvas.mpl_connect(name, handler)
        self.redraw()

    # -- geometry -------------------------------------------------------------------------------
    def cell_at_logical(self, x: float, y: float) -> Cell | None:
        """The cell under the point ``(x, y)`` [CSS pixels from the bottom-left corner], or None."""
        i = math.floor((x - self.margin_px) / self.cell_px)
        j = math.floor((y - self.margin_px) / self.cell_px)
        return (i, j) if 0 <= i < self.nx and 0 <= j < self.ny else None

    def cell_centre_px(self, cell: Cell) -> tuple[float, float]:
        """Centre of a cell [CSS pixels from the *top-left* corner], where a browser clicks it."""
        i, j = cell
        x = self.margin_px + (i + 0.5) * self.cell_px
        y = self.margin_px + (j + 0.5) * self.cell_px
        return x, self.height_px - y

    def _scale(self) -> float:
        """Physical pixels per CSS pixel (the browser's device pixel ratio, as ipympl applies it)."""
        return self.figure.bbox.width / self.width_px

    def _cell_of_event(self, event) -> Cell | None:
        if event.x is None or event.y is None:
            return None
        s = self._scale()
        return self.cell_at_logical(event.x / s, event.y / s)

    # -- drawing ----------------------------------------------------------------------------------
    def compose(self, codes: np.ndarray, scale: float = 1.0) -> np.ndarray:
        """The RGBA image of the grid [rows = y from the bottom, columns = x], lines included."""
        cp = max(2, round(self.cell_px * scale))
        lut = np.zeros((256, 4), np.uint8)
        for code, colour in PALETTE.items():
            lut[code] = colour
        img = np.empty((self.ny * cp + 1, self.nx * cp + 1, 4), np.uint8)
        img[:-1, :-1] = np.repeat(np.repeat(lut[codes.T], cp, axis=0), cp, axis=1)
        lo, hi = round(cp * 0.3), max(round(cp * 0.7), round(cp * 0.3) + 1)
        for (i, j), kind in self._pads.items():
            if 0 <= i < self.nx and 0 <= j < self.ny:
                img[j * cp + lo:j * cp + hi, i * cp + lo:i * cp + hi] = PAD_COLOURS[kind]
        img[::cp, :] = GRID_LINE
        img[:, ::cp] = GRID_LINE
        return img

    def set_cells(self, codes: np.ndarray, pads: dict[Cell, str] | None = None) -> None:
        """Show ``codes`` (``(nx, ny)`` of FREE, BLOCK, BELOW) and optional pad marks, and redraw."""
        codes = np.asarray(codes, np.uint8)
        if codes.shape != (self.nx, self.ny):
            raise ValueError(f"grid of {self.nx} x {self.ny} cells: got codes of shape {codes.shape}")
        pads = self._pads if pads is None else dict(pads)
        if np.array_equal(codes, self._codes) and pads == self._pads and self._image is not None:
            return
        self._codes = codes.copy()
        self._pads = pads
        self.redraw()

    @property
    def codes(self) -> np.ndarray:
        """The cell codes shown (a copy)."""
        return self._codes.copy()

    def redraw(self) -> None:
        """Compose the image at the current pixel ratio and send it to the browser now.

        The frame goes out at once (``draw``, not ``draw_idle``, which would wait for the
        browser to ask for it, behind whatever the kernel handles next). ipympl's front end
        replaces an image that has not finished loading by the next one; frames here are
        always full ones (see ``__init__``), so the last one shows everything.
        """
        s = self._scale()
        img = self.compose(self._codes, s)
        x0 = y0 = round(self.margin_px * s)
        if self._image is None or self._image.get_array().shape != img.shape:
            if self._image is not None:
                self._image.remove()
            self._image = self.figure.figimage(img, x0, y0, origin="lower")
        else:
            self._image.set_data(img)
        self.figure.canvas.draw()

    def _labels(self) -> None:
        step = 1 if max(self.nx, self.ny) <= 10 else 5
        w, h, m, c = self.width_px, self.height_px, self.margin_px, self.cell_px
        for i in range(0, self.nx, step):
            self.figure.text((m + (i + 0.5) * c) / w, (m - 4) / h, str(i), ha="center", va="top", fontsize=7)
        for j in range(0, self.ny, step):
            self.figure.text((m - 4) / w, (m + (j + 0.5) * c) / h, str(j), ha="right", va="center", fontsize=7)
        self.figure.text((m + self.nx * c) / w, 1 / h, "x →", ha="right", va="bottom", fontsize=7, color="#666")
        self.figure.text(1 / w, (m + self.ny * c) / h, "y ↑", ha="left", va="top", fontsize=7, color="#666")

    # -- events -----------------------------------------------------------------------------------
    def _pressed(self, event) -> None:
        if getattr(event, "button", 1) not in (1, None):
            return
        cell = self._cell_of_event(event)
        if cell is None:
            return
        self._stroke = True
        self._hover = cell
        if self.on_press:
            self.on_press(cell)

    def _moved(self, event) -> None:
        cell = self._cell_of_event(event)
        if cell == self._hover:
            return
        self._hover = cell
        if self.on_hover:
            self.on_hover(cell)
        if self._stroke and cell is not None and self.on_drag:
            self.on_drag(cell)

    def _released(self, event) -> None:
        if self._stroke:
            self._stroke = False
            if self.on_release:
                self.on_release()

    def _left(self, event) -> None:
        self._hover = None
        if self.on_hover:
            self.on_hover(None)
        self._released(event)

    # -- what a browser sends, for tests ---------------------------------------------------------------
    def send_mouse(self, kind: str, cell: Cell) -> None:
        """Feed the canvas the browser message ``kind`` (``"button_press"``, ``"motion_notify"``
        or ``"button_release"``) at the centre of ``cell``, through ipympl's own handler, as
        the front end does (pixels from the top-left corner, times the pixel ratio)."""
        x, y = self.cell_centre_px(cell)
        s = self._scale()
        message = {"type": kind, "x": x * s, "y": y * s, "button": 0,
                   "buttons": 0 if kind == "button_release" else 1, "modifiers": [], "guiEvent": {}}
        self.widget.manager.handle_json(message)
