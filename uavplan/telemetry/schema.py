"""The telemetry frame: one schema for every flight log, whatever file it was read from.

One row per state line received, ordered by receive time; a drone that went silent has
no rows for that time (a gap), never an invented value. Columns, in order:

======================  =========  ===================================================
column                  unit       meaning
======================  =========  ===================================================
``drone``               --         drone id (as text, ``"1"``)
``host``                --         sender IP of the state line
``seq``                 --         number of the line among this drone's lines (0, 1, …)
``t``                   s          receive time since the recording started, in drone
                                   (emulated) seconds: wall seconds × ``time_scale``
``monotonic``           s          :func:`time.monotonic` at reception
``wall``                s          :func:`time.time` at reception (Unix time)
SDK fields              SDK        ``mid``, ``pad_x``, ``pad_y``, ``pad_z`` (cm, the state
                                   string's mission-pad ``x, y, z``), ``pad_pitch``,
                                   ``pad_roll``, ``pad_yaw`` (``mpry``), ``pitch``,
                                   ``roll``, ``yaw`` (degrees), ``vgx``, ``vgy``, ``vgz``
                                   (dm/s), ``templ``, ``temph`` (°C), ``tof``, ``h`` (cm),
                                   ``bat`` (%), ``baro`` (m), ``time`` (s), ``agx``,
                                   ``agy``, ``agz`` (0.001 g)
``x``, ``y``, ``z``     m          position estimated from the state stream (dead
                                   reckoning, :mod:`uavplan.telemetry.odometry`), room frame
``x_true`` … ``z_true`` m          the emulator's true pose at the tick the line was sent
                                   (NaN for real drones)
``raw``                 --         the state line as received, without ``\\r\\n``
======================  =========  ===================================================

Times are kept to the microsecond and positions to the micrometre (:data:`DECIMALS`),
so that a frame survives any of the file formats unchanged (XLSX keeps 16 significant
digits).

The SDK's own ``x, y, z`` are the mission-pad coordinates (cm); they are renamed
``pad_x, pad_y, pad_z`` so that ``x, y, z`` can be the estimated position in metres
(design.md). The mission-pad fields are empty (``<NA>``) for a Tello without them.

>>> COLUMNS[:6]
('drone', 'host', 'seq', 't', 'monotonic', 'wall')
>>> "pad_x" in COLUMNS and COLUMNS[-1]
'raw'
"""

from __future__ import annotations

from typing import Any

#: column -> (pandas dtype, unit)
SCHEMA: dict[str, tuple[str, str]] = {
    "drone": ("str", ""),
    "host": ("str", ""),
    "seq": ("int64", ""),
    "t": ("float64", "s"),
    "monotonic": ("float64", "s"),
    "wall": ("float64", "s"),
    "mid": ("Int64", ""),
    "pad_x": ("Int64", "cm"),
    "pad_y": ("Int64", "cm"),
    "pad_z": ("Int64", "cm"),
    "pad_pitch": ("Int64", "degrees"),
    "pad_roll": ("Int64", "degrees"),
    "pad_yaw": ("Int64", "degrees"),
    "pitch": ("int64", "degrees"),
    "roll": ("int64", "degrees"),
    "yaw": ("int64", "degrees"),
    "vgx": ("int64", "dm/s"),
    "vgy": ("int64", "dm/s"),
    "vgz": ("int64", "dm/s"),
    "templ": ("int64", "°C"),
    "temph": ("int64", "°C"),
    "tof": ("int64", "cm"),
    "h": ("int64", "cm"),
    "bat": ("int64", "%"),
    "baro": ("float64", "m"),
    "time": ("int64", "s"),
    "agx": ("float64", "0.001 g"),
    "agy": ("float64", "0.001 g"),
    "agz": ("float64", "0.001 g"),
    "x": ("float64", "m"),
    "y": ("float64", "m"),
    "z": ("float64", "m"),
    "x_true": ("float64", "m"),
    "y_true": ("float64", "m"),
    "z_true": ("float64", "m"),
    "raw": ("str", ""),
}
COLUMNS: tuple[str, ...] = tuple(SCHEMA)
#: decimals kept of the float columns that are not SDK fields: microseconds and micrometres,
#: so that every value has at most 16 significant digits and survives XLSX (written with 16)
DECIMALS: dict[str, int] = {c: 6 for c in ("t", "monotonic", "wall", "x", "y", "z", "x_true", "y_true", "z_true")}
#: the state string's fields, renamed as in the frame
SDK_COLUMNS: tuple[str, ...] = COLUMNS[COLUMNS.index("mid"):COLUMNS.index("x")]
TRUE_COLUMNS = ("x_true", "y_true", "z_true")
ESTIMATE_COLUMNS = ("x", "y", "z")
#: columns of the garbled-line log (lines that did not parse)
GARBLED_COLUMNS = ("drone", "host", "t", "monotonic", "wall", "error", "raw")


def state_fields(state: Any) -> dict[str, int | float | None]:
    """The SDK columns of one parsed state (a :class:`~uavplan.sdk.TelloState`).

    >>> from uavplan.sdk import parse_state
    >>> s = parse_state("mid:-2;x:-200;y:-200;z:-200;mpry:0,0,1;pitch:0;roll:0;yaw:5;vgx:-5;vgy:0;vgz:0;"
    ...                 "templ:60;temph:63;tof:80;h:80;bat:87;baro:1.00;time:3;agx:0.00;agy:0.00;agz:-1000.00;")
    >>> f = state_fields(s)
    >>> f["pad_x"], f["pad_yaw"], f["vgx"], f["tof"]
    (-200, 1, -5, 80)
    """
    mpry = state.mpry if state.mpry is not None else (None, None, None)
    out: dict[str, int | float | None] = {
        "mid": state.mid, "pad_x": state.x, "pad_y": state.y, "pad_z": state.z,
        "pad_pitch": mpry[0], "pad_roll": mpry[1], "pad_yaw": mpry[2],
    }
    for name in SDK_COLUMNS[7:]:
        out[name] = getattr(state, name)
    return out


def conform(frame: Any) -> Any:
    """The frame with exactly :data:`COLUMNS`, in order and in their dtypes.

    Missing true-pose and estimate columns are added as NaN; any other missing column
    is an error that names it. Rows are sorted by receive time (stable), the index reset.

    Raises
    ------
    uavplan.errors.InvalidInputError
        A required column is missing or cannot take its dtype.
    """
    import numpy as np
    import pandas as pd

    from uavplan.errors import InvalidInputError

    frame = frame.copy()
    for name in TRUE_COLUMNS + ESTIMATE_COLUMNS:
        if name not in frame.columns:
            frame[name] = np.nan
    missing = [c for c in COLUMNS if c not in frame.columns]
    if missing:
        raise InvalidInputError(f"telemetry frame: missing column(s) {', '.join(missing)}")
    out = {}
    for name, (dtype, _unit) in SCHEMA.items():
        column = frame[name]
        try:
            if dtype == "str":
                column = column.astype(object).where(column.notna(), "").astype(str)
            elif dtype == "Int64":
                column = pd.to_numeric(column, errors="raise").astype("Int64")
            else:
                column = pd.to_numeric(column, errors="raise").astype(dtype)
                if name in DECIMALS:
                    column = column.round(DECIMALS[name])
        except (TypeError, ValueError) as exc:
            raise InvalidInputError(f"telemetry frame: column {name!r} is not {dtype}: {exc}") from None
        out[name] = column.reset_index(drop=True)
    result = pd.DataFrame(out)
    if len(result):
        result = result.sort_values(["monotonic", "drone", "seq"], kind="stable").reset_index(drop=True)
    return result


def empty_frame() -> Any:
    """A frame with no rows and the schema's columns and dtypes."""
    import pandas as pd

    return conform(pd.DataFrame({c: [] for c in COLUMNS}))


_NUM = {"type": "number"}
_XYZ = {"type": "array", "items": _NUM, "minItems": 3, "maxItems": 3}

#: JSON Schema of a flight's metadata (``meta.json``, the ``meta`` sheet of an XLSX, the
#: Parquet schema metadata): the fields the analysis reads are checked, others are kept as
#: they are (see :mod:`uavplan.telemetry.recorder` for the whole layout)
META_SCHEMA: dict = {
    "$schema": "https://json-schema.org/draft/2020-12/schema",
    "title": "uavplan.flight metadata",
    "type": "object",
    "properties": {
        "format": {"const": "uavplan.flight"},
        "version": {"type": "integer"},
        "label": {"type": ["string", "null"]},
        "time_scale": {"type": "number", "exclusiveMinimum": 0},
        "drones": {"type": "array", "items": {
            "type": "object", "required": ["id"],
            "properties": {"id": {"type": ["integer", "string"]},
                           "start": {"type": "array", "items": _NUM, "minItems": 4, "maxItems": 4}}}},
        "counts": {"type": "object", "additionalProperties": {
            "type": "object", "properties": {"lines": {"type": "integer", "minimum": 0},
                                             "garbled": {"type": "integer", "minimum": 0}}}},
        "plan": {"type": ["object", "null"],
                 "properties": {"limits": {"type": "object"}, "connectivity": {"type": ["integer", "null"]},
                                "drones": {"type": "array", "items": {
                                    "type": "object", "required": ["id"],
                                    "properties": {"id": {"type": ["integer", "string"]},
                                                   "status": {"type": "string"}},
                                    "if": {"properties": {"status": {"const": "planned"}}, "required": ["status"]},
                                    "then": {"required": ["length_m"], "properties": {"length_m": _NUM}}}}},
                 "if": {"type": "object", "properties": {"drones": {"minItems": 1}}, "required": ["drones"]},
                 "then": {"required": ["limits"]}},
        "mission": {"type": ["object", "null"], "properties": {
            "style": {"enum": ["thesis", "compact"]},
            "drones": {"type": ["object", "null"], "additionalProperties": {
                "type": ["object", "null"],
                "properties": {"commands": {"type": "array", "items": {"type": "string"}},
                               "start_m": _XYZ, "heading_deg": _NUM,
                               "waypoints_m": {"type": ["array", "null"], "items": _XYZ},
                               "send_times": {"type": ["array", "null"], "items": _NUM}}}}}},
    },
}

#: columns a true-pose table (``truth.csv``) must have
TRUTH_REQUIRED = ("drone", "monotonic", "x", "y", "z")
