"""Flight logs in and out: the flight folder, XLSX and Parquet, all read into one schema.

:func:`read_flight` takes a flight folder (``state.csv`` + ``meta.json``, see
:mod:`uavplan.telemetry.recorder`), its ``state.csv``, an ``.xlsx`` or a ``.parquet``
written by :func:`write_xlsx` / :func:`write_parquet`, and returns a :class:`FlightLog`
whose ``frame`` has exactly the columns and dtypes of :mod:`uavplan.telemetry.schema`,
whatever the source: a round trip through any of the formats gives the same frame.
The emulator's true pose (``truth.csv``) is joined into ``x_true, y_true, z_true``: each
row gets the true pose of the last tick sent at or before it was received.

XLSX (what the thesis's save button wrote, Fig. 55) holds the sheets ``telemetry``,
``garbled`` and ``meta`` (the metadata as JSON, split over rows of at most 30 000
characters, Excel's cell limit being 32 767). Parquet keeps the metadata and the garbled
lines as JSON under the keys ``uavplan.flight`` and ``uavplan.garbled`` of the file's
schema metadata.
"""

from __future__ import annotations

import errno
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from uavplan.errors import InvalidInputError, MapFormatError
from uavplan.telemetry.recorder import GARBLED_FILE, META_FILE, STATE_FILE, TRUTH_FILE
from uavplan.telemetry.schema import (
    DECIMALS,
    GARBLED_COLUMNS,
    META_SCHEMA,
    SCHEMA,
    TRUE_COLUMNS,
    TRUTH_REQUIRED,
    conform,
)
from uavplan.validation import check_schema, parse_json_text, read_json_file

_META_KEY = b"uavplan.flight"
_GARBLED_KEY = b"uavplan.garbled"
_CHUNK = 30000
_STATE_DTYPES = {c: d for c, (d, _) in SCHEMA.items()}
#: columns a state.csv must have (the true pose and the estimate may be missing)
_STATE_REQUIRED = tuple(c for c in SCHEMA if c not in TRUE_COLUMNS + ("x", "y", "z"))


@dataclass
class FlightLog:
    """A flight as read back.

    Attributes
    ----------
    frame : pandas.DataFrame
        The telemetry frame (:mod:`uavplan.telemetry.schema`).
    meta : dict
        The metadata (``meta.json``), ``{}`` when the source had none.
    garbled : pandas.DataFrame
        Lines that did not parse (:data:`~uavplan.telemetry.schema.GARBLED_COLUMNS`).
    source : Path
    """

    frame: Any
    meta: dict = field(default_factory=dict)
    garbled: Any = None
    source: Path | None = None

    @property
    def drones(self) -> list[str]:
        """Drone ids (text), in the metadata's order, else in order of appearance."""
        ids = [str(d["id"]) for d in self.meta.get("drones", [])]
        return ids or list(dict.fromkeys(self.frame["drone"]))

    def starts(self) -> dict[str, tuple]:
        """drone id -> take-off pad (x, y, z, yaw) from the metadata."""
        return {str(d["id"]): tuple(d.get("start", (0.0, 0.0, 0.0, 0.0))) for d in self.meta.get("drones", [])}

    def drone(self, drone: Any) -> Any:
        """The rows of one drone (a view of ``frame``)."""
        return self.frame[self.frame["drone"] == str(drone)]


def _exact_floats() -> dict:
    """``read_csv`` options that read floats back exactly (pandas 3 does so by default)."""
    import pandas as pd

    return {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}


def _read_csv(path: Path, columns: dict[str, str], required: tuple[str, ...] = ()) -> Any:
    """Read a CSV written by the recorder; a last line cut short by a crash is left out.

    Every problem is a :class:`~uavplan.errors.MapFormatError` naming ``path``: an empty or
    binary file, text that is not UTF-8 or not CSV, a header without the ``required`` columns.
    """
    import io

    import pandas as pd

    source = str(path)
    data = path.read_bytes()
    if not data.strip():
        raise MapFormatError("the file is empty (no header line)", source)
    if b"\x00" in data:
        raise MapFormatError("not a CSV text file (it holds NUL bytes: a binary file?)", source)
    try:
        data.decode("utf-8")
    except UnicodeDecodeError:
        raise MapFormatError("not UTF-8 text (a binary file?)", source) from None
    if not data.endswith(b"\n"):
        data = data[:data.rfind(b"\n") + 1]
        if not data.strip():
            raise MapFormatError("the header line is cut short (no line end)", source)
    strings = {c: str for c, dtype in columns.items() if dtype == "str"}
    try:
        frame = pd.read_csv(io.BytesIO(data), dtype=strings, keep_default_na=False,
                            na_values={c: [""] for c in columns if columns[c] != "str"}, **_exact_floats())
    except (pd.errors.ParserError, pd.errors.EmptyDataError, ValueError) as exc:
        raise MapFormatError(f"not a readable CSV ({' '.join(str(exc).split())[:160]})", source) from None
    missing = [c for c in required if c not in frame.columns]
    if missing:
        raise MapFormatError(f"missing column(s) {', '.join(missing)} (a cut or foreign header?)", source)
    return frame


def _conform(frame: Any, source: str) -> Any:
    """:func:`~uavplan.telemetry.schema.conform`, its errors naming ``source``."""
    try:
        return conform(frame)
    except InvalidInputError as exc:
        raise MapFormatError(str(exc).removeprefix("telemetry frame: "), source) from None


def _check_meta(meta: Any, source: str) -> dict:
    """The metadata checked against :data:`~uavplan.telemetry.schema.META_SCHEMA`."""
    check_schema(meta, META_SCHEMA, source)
    return meta


def _empty_garbled() -> Any:
    import pandas as pd

    return pd.DataFrame({c: pd.Series([], dtype="float64" if c in ("t", "monotonic", "wall") else "str")
                         for c in GARBLED_COLUMNS})


def _conform_garbled(frame: Any, source: str | None = None) -> Any:
    import pandas as pd

    if frame is None or len(frame) == 0:
        return _empty_garbled()
    out = {}
    for c in GARBLED_COLUMNS:
        col = frame[c] if c in frame.columns else pd.Series([np.nan] * len(frame))
        if c in ("t", "monotonic", "wall"):
            try:
                col = pd.to_numeric(col)
            except (TypeError, ValueError):
                raise MapFormatError(f"column {c!r} of the garbled lines is not a number", source) from None
            out[c] = col.astype("float64").round(6).reset_index(drop=True)
        else:
            out[c] = col.astype(object).where(col.notna(), "").astype(str).reset_index(drop=True)
    return pd.DataFrame(out)


def attach_truth(frame: Any, truth: Any) -> Any:
    """``frame`` with ``x_true, y_true, z_true`` from a true-pose table (drone, monotonic, x, y, z …).

    Each row takes the pose of the last tick at or before its receive time (the tick
    that sent it); rows before the first tick of their drone stay NaN.
    """
    out = frame.copy()
    values = np.full((len(out), 3), np.nan)
    for drone, rows in out.groupby("drone", sort=False).indices.items():
        part = truth[truth["drone"].astype(str) == str(drone)].sort_values("monotonic", kind="stable")
        if part.empty:
            continue
        # both sides to the microsecond, as the frame keeps it (rounding keeps the order)
        mono = np.round(part["monotonic"].to_numpy(float), DECIMALS["monotonic"])
        idx = np.searchsorted(mono, np.round(out["monotonic"].to_numpy(float)[rows], DECIMALS["monotonic"]),
                              side="right") - 1
        ok = idx >= 0
        xyz = part[["x", "y", "z"]].to_numpy(float)
        values[rows[ok]] = xyz[idx[ok]]
    for i, name in enumerate(TRUE_COLUMNS):
        out[name] = values[:, i]
    return out


def read_truth(folder: str | Path) -> Any:
    """The true-pose table of a flight folder (``None`` when it has none: a real flight)."""
    import pandas as pd

    path = Path(folder) / TRUTH_FILE
    if not path.exists():
        return None
    if path.is_dir():
        raise MapFormatError("is a folder, not a file", str(path))
    truth = _read_csv(path, {"drone": "str"}, TRUTH_REQUIRED)
    for c in TRUTH_REQUIRED[1:]:
        try:
            truth[c] = pd.to_numeric(truth[c]).astype(float)
        except (TypeError, ValueError):
            raise MapFormatError(f"column {c!r} is not a number on every line", str(path)) from None
    return truth


def read_flight(path: str | Path) -> FlightLog:
    """Read a flight folder, its ``state.csv``, an ``.xlsx`` or a ``.parquet`` (see the module notes).

    Raises
    ------
    FileNotFoundError
        Nothing at ``path``.
    uavplan.errors.InvalidInputError
        A file that is not a flight log (the message names the file and what is wrong).
    """
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(errno.ENOENT, "no flight log there", str(path))
    try:
        if path.is_dir() or path.name == STATE_FILE:
            return _read_folder(path if path.is_dir() else path.parent)
        suffix = path.suffix.lower()
        if suffix == ".xlsx":
            return _read_xlsx(path)
        if suffix == ".parquet":
            return _read_parquet(path)
        if suffix == ".csv":
            return FlightLog(_conform(_read_csv(path, _STATE_DTYPES), str(path)), {}, _empty_garbled(), path)
    except MapFormatError as exc:
        if exc.path is None:
            raise MapFormatError(str(exc), str(path)) from None
        raise
    except InvalidInputError as exc:
        raise InvalidInputError(f"flight log {path}: {exc}") from None
    raise MapFormatError("not a flight folder, .csv, .xlsx or .parquet", str(path))


def _read_folder(folder: Path) -> FlightLog:
    state = folder / STATE_FILE
    if not state.is_file():
        raise MapFormatError(f"no {STATE_FILE} in the flight folder" if not state.exists()
                             else f"{STATE_FILE} is a folder, not a file", str(folder))
    meta = {}
    if (folder / META_FILE).exists():
        meta_file = str(folder / META_FILE)
        meta = _check_meta(read_json_file(meta_file, "flight metadata"), meta_file)
    frame = _read_csv(state, _STATE_DTYPES, _STATE_REQUIRED)
    truth = read_truth(folder)
    if truth is not None:
        frame = attach_truth(frame, truth)
    garbled = None
    garbled_file = folder / GARBLED_FILE
    if garbled_file.exists():
        if garbled_file.is_dir():
            raise MapFormatError("is a folder, not a file", str(garbled_file))
        garbled = _read_csv(garbled_file, {c: "str" if c not in ("t", "monotonic", "wall") else "float64"
                                           for c in GARBLED_COLUMNS}, ("raw",))
    return FlightLog(_conform(frame, str(state)), meta, _conform_garbled(garbled, str(garbled_file)), folder)


def write_xlsx(log: FlightLog, path: str | Path) -> Path:
    """Write the flight as an Excel workbook (sheets ``telemetry``, ``garbled``, ``meta``)."""
    import pandas as pd

    path = Path(path)
    text = json.dumps(log.meta, default=str)
    chunks = [text[i:i + _CHUNK] for i in range(0, len(text), _CHUNK)] or [""]
    with pd.ExcelWriter(path, engine="openpyxl") as writer:
        log.frame.to_excel(writer, sheet_name="telemetry", index=False)
        _conform_garbled(log.garbled).to_excel(writer, sheet_name="garbled", index=False)
        pd.DataFrame({"meta_json": chunks}).to_excel(writer, sheet_name="meta", index=False)
    return path


def _read_xlsx(path: Path) -> FlightLog:
    import zipfile
    from xml.etree import ElementTree

    import pandas as pd
    from openpyxl.utils.exceptions import InvalidFileException

    source = str(path)
    try:
        sheets = pd.read_excel(path, sheet_name=None, engine="openpyxl",
                               dtype={c: str for c, (d, _) in SCHEMA.items() if d == "str"})
    except (ValueError, KeyError, zipfile.BadZipFile, InvalidFileException, ElementTree.ParseError) as exc:
        raise MapFormatError(f"not a readable workbook ({' '.join(str(exc).split())[:160]})", source) from None
    if "telemetry" not in sheets:
        raise MapFormatError("no sheet 'telemetry'", source)
    meta = {}
    if "meta" in sheets and len(sheets["meta"]):
        sheet = sheets["meta"]
        if "meta_json" not in sheet.columns:
            raise MapFormatError("the sheet 'meta' has no column 'meta_json'", source)
        text = "".join(str(v) for v in sheet["meta_json"].fillna(""))
        if text.strip():
            where = f"{source} (sheet 'meta')"
            meta = _check_meta(parse_json_text(text, where, "sheet 'meta'"), where)
    return FlightLog(_conform(sheets["telemetry"], f"{source} (sheet 'telemetry')"), meta,
                     _conform_garbled(sheets.get("garbled"), f"{source} (sheet 'garbled')"), path)


def write_parquet(log: FlightLog, path: str | Path) -> Path:
    """Write the frame as Parquet, the metadata in the file's schema metadata."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    path = Path(path)
    table = pa.Table.from_pandas(log.frame, preserve_index=False)
    metadata = dict(table.schema.metadata or {})
    metadata[_META_KEY] = json.dumps(log.meta, default=str).encode()
    metadata[_GARBLED_KEY] = _conform_garbled(log.garbled).to_json(orient="split", index=False).encode()
    pq.write_table(table.replace_schema_metadata(metadata), path)
    return path


def _read_parquet(path: Path) -> FlightLog:
    import pyarrow as pa
    import pyarrow.parquet as pq

    source = str(path)
    try:
        table = pq.read_table(path)
    except (pa.ArrowInvalid, OSError) as exc:
        raise MapFormatError(f"not a readable Parquet file ({' '.join(str(exc).split())[:160]})", source) from None
    raw = (table.schema.metadata or {}).get(_META_KEY)
    meta = {}
    if raw:
        where = f"{source} (metadata {_META_KEY.decode()})"
        meta = _check_meta(parse_json_text(raw.decode("utf-8", errors="replace"), where, "flight metadata"), where)
    garbled = None
    if (table.schema.metadata or {}).get(_GARBLED_KEY):
        import io

        import pandas as pd

        garbled = pd.read_json(io.StringIO(table.schema.metadata[_GARBLED_KEY].decode()), orient="split",
                               dtype={c: str for c in GARBLED_COLUMNS if c not in ("t", "monotonic", "wall")})
    return FlightLog(_conform(table.to_pandas(), source), meta, _conform_garbled(garbled, source), path)


def load_frame(path: str | Path) -> Any:
    """The telemetry frame of a flight log (shortcut for ``read_flight(path).frame``)."""
    return read_flight(path).frame
