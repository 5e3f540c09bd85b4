"""Start and goal entry for every drone, checked as you type (Reibán 2021, Fig. 49).

One row per drone: its id, take-off pad, landing pad (floor cells ``i, j``) and the
address of the drone (its router reservation, Table II, or an emulated drone's loopback
address). Every field is checked on each keystroke by
:func:`uavplan.ui.entries.check_entries`: a pad outside the room, on a block, or shared
by two drones, a malformed address; the message shows next to the field, and
:meth:`DroneSetup.tasks` refuses to hand out drones until every row is valid.

Examples
--------
>>> from uavplan.world.voxel_map import VoxelMap
>>> setup = DroneSetup(VoxelMap.from_voxels((6, 6, 4), [(1, 1, 0)], 0.5), drones=2)
>>> setup.valid, [(t.id, t.start_cell, t.goal_cell) for t in setup.tasks()]
(True, [(1, (0, 0), (5, 0)), (2, (0, 5), (5, 5))])
>>> setup.set(1, "start", "1, 1")
>>> setup.valid, setup.errors
(False, {(1, 'start'): '(1, 1) is on a block'})
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from uavplan.errors import InvalidInputError
from uavplan.ui._common import Callbacks, WidgetMixin, button, html_widget, message_html
from uavplan.ui.entries import FIELDS, DroneEntry, check_entries, describe_errors, parse_cell, parse_host, parse_id


class DroneRow:
    """The text fields and error labels of one drone."""

    def __init__(self, entry: DroneEntry, on_edit) -> None:
        import ipywidgets as w

        width = {"id": "70px", "start": "110px", "goal": "110px", "host": "150px"}
        self.inputs = {}
        self.messages = {}
        for field in FIELDS:
            inp = w.Text(value=getattr(entry, field), continuous_update=True, layout=w.Layout(width=width[field]),
                         placeholder={"id": "1", "start": "i, j", "goal": "i, j", "host": "192.168.100.11"}[field])
            inp.add_class(f"uavplan-setup-{field}")
            inp.observe(lambda ch: on_edit(), names="value")
            self.inputs[field] = inp
            self.messages[field] = html_widget(f"uavplan-setup-{field}-error")
        cells = [w.VBox([self.inputs[f], self.messages[f]], layout=w.Layout(width="210px" if f != "id" else "120px"))
                 for f in FIELDS]
        self.widget = w.HBox(cells)
        self.widget.add_class("uavplan-setup-row")

    @property
    def entry(self) -> DroneEntry:
        return DroneEntry(*(self.inputs[f].value for f in FIELDS))


class DroneSetup(WidgetMixin):
    """A row per drone (id, start pad, goal pad, host), validated as you type.

    Parameters
    ----------
    room : EnvironmentBuilder or VoxelMap
        With a builder, the rows are checked again after every edit of the room, its grid
        marks the pads, and the valid drones are saved with the room.
    drones : int or iterable of DroneTask / dict / (id, start, goal)
        How many drones (default pads along the room's two short sides) or the drones.
    hosts : iterable of str, optional
        Their addresses; default the emulator's ``127.0.0.11``, ``.12``, ... (the thesis's
        router used ``192.168.100.11`` ...).
    check_hosts : bool
        Validate the host column (turn off when only planning).

    Attributes
    ----------
    widget : ipywidgets.VBox
    rows : list of DroneRow
    """

    def __init__(self, room: Any, drones: int | Iterable[Any] = 4, hosts: Iterable[str] | None = None, *,
                 check_hosts: bool = True) -> None:
        import ipywidgets as w

        from uavplan.tello.addresses import fleet_addresses
        from uavplan.world.rooms import DroneTask

        self._builder = room if hasattr(room, "grid") else None
        self._voxel_map = None if self._builder is not None else room
        self.check_hosts = check_hosts
        self.changed = Callbacks()
        if isinstance(drones, int):
            tasks = default_tasks(self.voxel_map.shape, drones)
        else:
            tasks = [DroneTask.coerce(d) for d in drones]
        hosts = list(hosts) if hosts is not None else fleet_addresses(max(1, len(tasks)))
        self.rows: list[DroneRow] = []
        self.header = w.HBox([w.HTML(f"<b>{t}</b>", layout=w.Layout(width=wd)) for t, wd in
                              (("drone", "120px"), ("start pad (i, j)", "210px"), ("goal pad (i, j)", "210px"),
                               ("host address", "210px"))])
        self.rows_box = w.VBox()
        self.add_button = button("Add drone", "uavplan-setup-add", icon="plus")
        self.remove_button = button("Remove last", "uavplan-setup-remove", icon="minus")
        self.summary = html_widget("uavplan-setup-summary")
        self.add_button.on_click(lambda _: self.add_drone())
        self.remove_button.on_click(lambda _: self.remove_drone())
        self.widget = w.VBox([self.header, self.rows_box, w.HBox([self.add_button, self.remove_button]),
                              self.summary])
        self.widget.add_class("uavplan-setup")
        self._quiet = True
        for n, t in enumerate(tasks):
            host = hosts[n] if n < len(hosts) else ""
            self._add_row(DroneEntry(str(t.id), f"{t.start_cell[0]}, {t.start_cell[1]}",
                                     f"{t.goal_cell[0]}, {t.goal_cell[1]}", host))
        self._quiet = False
        if self._builder is not None:
            self._builder.on_change(lambda _: self.validate())
        self.validate()

    # -- state --------------------------------------------------------------------------------------
    @property
    def voxel_map(self):
        return self._builder.voxel_map if self._builder is not None else self._voxel_map

    @property
    def entries(self) -> list[DroneEntry]:
        return [r.entry for r in self.rows]

    @property
    def errors(self) -> dict[tuple[int, str], str]:
        """``{(row, field): message}`` for every invalid field (empty when all are valid)."""
        return self._errors

    @property
    def valid(self) -> bool:
        return not self._errors and bool(self.rows)

    def messages(self) -> list[str]:
        """The problems as lines naming the row, the drone and the field."""
        if not self.rows:
            return ["add at least one drone"]
        return describe_errors(self._errors, self.entries)

    def on_change(self, listener) -> None:
        """Call ``listener(setup)`` after every check (each keystroke, each room edit)."""
        self.changed.add(listener)

    # -- editing ------------------------------------------------------------------------------------
    def set(self, row: int, field: str, text: str) -> None:
        """Type ``text`` into a field (``"id"``, ``"start"``, ``"goal"`` or ``"host"``) of a row."""
        if field not in FIELDS:
            raise InvalidInputError(f"field must be one of {FIELDS}, got {field!r}")
        self.rows[row].inputs[field].value = str(text)

    def add_drone(self, drone_id: Any = None, start: str = "", goal: str = "", host: str | None = None) -> None:
        """Add a row (default id: the next number; default host: the next emulator address)."""
        from uavplan.tello.addresses import fleet_addresses

        n = len(self.rows)
        if drone_id is None:
            used = {str(e.id).strip() for e in self.entries}
            drone_id = next(str(k) for k in range(n + 1, n + 100) if str(k) not in used)
        if host is None:
            host = fleet_addresses(n + 1)[-1] if n + 1 < 200 else ""
        self._add_row(DroneEntry(str(drone_id), start, goal, host))

    def remove_drone(self, row: int = -1) -> None:
        """Remove a row (the last by default)."""
        if not self.rows:
            raise InvalidInputError("there is no drone to remove")
        self.rows.pop(row)
        self.rows_box.children = tuple(r.widget for r in self.rows)
        self.validate()

    def _add_row(self, entry: DroneEntry) -> None:
        row = DroneRow(entry, self.validate)
        self.rows.append(row)
        self.rows_box.children = tuple(r.widget for r in self.rows)
        self.validate()

    # -- checking -----------------------------------------------------------------------------------
    def validate(self) -> bool:
        """Check every row now; updates the messages next to the fields. True when all are valid."""
        if getattr(self, "_quiet", False):
            self._errors = {}
            return False
        entries = self.entries
        self._errors = check_entries(entries, self.voxel_map, hosts=self.check_hosts)
        for n, row in enumerate(self.rows):
            for field in FIELDS:
                text = self._errors.get((n, field), "")
                row.messages[field].value = message_html(text, "error") if text else ""
                row.inputs[field].layout.border = "1px solid #b00020" if text else ""
        if self.valid:
            self.summary.value = message_html(f"{len(self.rows)} drones ready to plan", "ok")
        else:
            lines = self.messages()
            self.summary.value = message_html(f"fix {len(lines)} entr{'y' if len(lines) == 1 else 'ies'} "
                                              "before planning", "error")
        if self._builder is not None:
            self._show_pads(entries)
            self._builder.drones = tuple(self.tasks()) if self.valid else ()
        self.changed(self)
        return self.valid

    def _show_pads(self, entries: list[DroneEntry]) -> None:
        starts, goals = [], []
        for e in entries:
            for text, out in ((e.start, starts), (e.goal, goals)):
                try:
                    out.append(parse_cell(text))
                except InvalidInputError:
                    pass
        self._builder.show_pads(starts, goals)

    def tasks(self) -> list:
        """The drones as :class:`~uavplan.world.rooms.DroneTask` (raises while an entry is invalid)."""
        from uavplan.world.rooms import DroneTask

        if not self.valid:
            raise InvalidInputError("the drone entries are not valid: " + "; ".join(self.messages()))
        return [DroneTask(parse_id(e.id), parse_cell(e.start), parse_cell(e.goal)) for e in self.entries]

    def hosts(self) -> dict:
        """drone id -> host address (raises while an entry is invalid)."""
        if not self.check_hosts:
            raise InvalidInputError("this setup does not check host addresses (check_hosts=False)")
        return {t.id: parse_host(e.host) for t, e in zip(self.tasks(), self.entries)}


def default_tasks(shape: tuple[int, ...], count: int) -> list:
    """``count`` drones spread along the room's y side: start at ``x = 0``, goal at the far x side.

    >>> [(t.start_cell, t.goal_cell) for t in default_tasks((6, 6, 4), 4)]
    [((0, 0), (5, 0)), ((0, 2), (5, 2)), ((0, 3), (5, 3)), ((0, 5), (5, 5))]
    """
    from uavplan.world.rooms import DroneTask

    nx, ny = shape[:2]
    if count < 1:
        raise InvalidInputError(f"need at least one drone, got {count}")
    if count > ny:
        raise InvalidInputError(f"{count} drones do not fit along the {ny} cells of the room's y side")
    js = [round(n * (ny - 1) / (count - 1)) if count > 1 else 0 for n in range(count)]
    return [DroneTask(n + 1, (0, j), (nx - 1, j)) for n, j in enumerate(js)]
