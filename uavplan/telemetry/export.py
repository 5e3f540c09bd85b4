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

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from uavplan.errors import InvalidInputError
from uavplan.telemetry.recorder import GARBLED_FILE, META_FILE, STATE_FILE, TRUTH_FILE
from uavplan.telemetry.schema import DECIMALS, GARBLED_COLUMNS, SCHEMA, TRUE_COLUMNS, conform

_META_KEY = b"uavplan.flight"
_GARBLED_KEY = b"uavplan.garbled"
_CHUNK = 30000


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


def _read_csv(path: Path, columns: dict[str, str]) -> Any:
    """Read a CSV written by the recorder; a last line cut short by a crash is left out."""
    import io

    import pandas as pd

    data = path.read_bytes()
    if data and not data.endswith(b"\n"):
        data = data[:data.rfind(b"\n") + 1]
    strings = {c: str for c, dtype in columns.items() if dtype == "str"}
    return pd.read_csv(io.BytesIO(data), dtype=strings, keep_default_na=False, na_values={c: [""] for c in columns
                                                                               if columns[c] != "str"},
                       **_exact_floats())


def _empty_garbled() -> Any:
    import pandas as pd

    return pd.DataFrame({c: pd.Series([], dtype="float64" if c in ("t", "monotonic", "wall") else "str")
                         for c in GARBLED_COLUMNS})


def _conform_garbled(frame: Any) -> Any:
    import pandas as pd

    if frame is None or len(frame) == 0:
        return _empty_garbled()
    out = {}
    for c in GARBLED_COLUMNS:
        col = frame[c] if c in frame.columns else pd.Series([np.nan] * len(frame))
        if c in ("t", "monotonic", "wall"):
            out[c] = pd.to_numeric(col).astype("float64").round(6).reset_index(drop=True)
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
    if not path.is_file():
        return None
    return pd.read_csv(path, dtype={"drone": str}, **_exact_floats())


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
        raise FileNotFoundError(f"no flight log at {path}")
    try:
        if path.is_dir() or path.name == STATE_FILE:
            return _read_folder(path if path.is_dir() else path.parent)
        suffix = path.suffix.lower()
        if suffix == ".xlsx":
            return _read_xlsx(path)
        if suffix == ".parquet":
            return _read_parquet(path)
        if suffix == ".csv":
            return FlightLog(conform(_read_csv(path, {c: d for c, (d, _) in SCHEMA.items()})), {}, _empty_garbled(),
                             path)
    except InvalidInputError as exc:
        raise InvalidInputError(f"flight log {path}: {exc}") from None
    raise InvalidInputError(f"flight log {path}: not a flight folder, .csv, .xlsx or .parquet")


def _read_folder(folder: Path) -> FlightLog:
    state = folder / STATE_FILE
    if not state.is_file():
        raise InvalidInputError(f"no {STATE_FILE} in the flight folder")
    meta = {}
    if (folder / META_FILE).is_file():
        try:
            meta = json.loads((folder / META_FILE).read_text())
        except json.JSONDecodeError as exc:
            raise InvalidInputError(f"{META_FILE} is not JSON ({exc})") from None
    frame = _read_csv(state, {c: d for c, (d, _) in SCHEMA.items()})
    truth = read_truth(folder)
    if truth is not None:
        frame = attach_truth(frame, truth)
    garbled = None
    if (folder / GARBLED_FILE).is_file():
        garbled = _read_csv(folder / GARBLED_FILE, {c: "str" if c not in ("t", "monotonic", "wall") else "float64"
                                                    for c in GARBLED_COLUMNS})
    return FlightLog(conform(frame), meta, _conform_garbled(garbled), folder)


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

    import pandas as pd

    try:
        sheets = pd.read_excel(path, sheet_name=None, engine="openpyxl",
                               dtype={c: str for c, (d, _) in SCHEMA.items() if d == "str"})
    except (ValueError, OSError, KeyError, zipfile.BadZipFile) as exc:
        raise InvalidInputError(f"not a readable workbook ({exc})") from None
    if "telemetry" not in sheets:
        raise InvalidInputError("no sheet 'telemetry'")
    meta = {}
    if "meta" in sheets and len(sheets["meta"]):
        text = "".join(str(v) for v in sheets["meta"]["meta_json"].fillna(""))
        meta = json.loads(text) if text else {}
    return FlightLog(conform(sheets["telemetry"]), meta, _conform_garbled(sheets.get("garbled")), path)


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

    try:
        table = pq.read_table(path)
    except (pa.ArrowInvalid, OSError) as exc:
        raise InvalidInputError(f"not a readable Parquet file ({exc})") from None
    raw = (table.schema.metadata or {}).get(_META_KEY)
    meta = json.loads(raw) if raw else {}
    garbled = None
    if (table.schema.metadata or {}).get(_GARBLED_KEY):
        import io

        import pandas as pd

        garbled = pd.read_json(io.StringIO(table.schema.metadata[_GARBLED_KEY].decode()), orient="split",
                               dtype={c: str for c in GARBLED_COLUMNS if c not in ("t", "monotonic", "wall")})
    return FlightLog(conform(table.to_pandas()), meta, _conform_garbled(garbled), path)


def load_frame(path: str | Path) -> Any:
    """The telemetry frame of a flight log (shortcut for ``read_flight(path).frame``)."""
    return read_flight(path).frame
