"""Reading a user's JSON file safely, and checking it against a JSON Schema.

Every reader of the package's file formats (rooms, maps, plans, flight metadata) goes
through :func:`read_json_file` and :func:`check_schema`, so that every kind of bad file
ends in one :class:`~uavplan.errors.InvalidInputError` whose message names the file and
the field (a JSON path such as ``drones[2].start``), never in a traceback. The schemas
themselves are plain JSON Schema (draft 2020-12) dictionaries, checked by ``jsonschema``.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
from pathlib import Path
from typing import Any

from uavplan.errors import MapFormatError

#: the largest JSON file read [bytes]; rooms, maps and plans of any useful size are far smaller
MAX_JSON_BYTES = 64 * 1024 * 1024
#: the deepest nesting of arrays and objects accepted (a room's deepest is about 5)
MAX_JSON_DEPTH = 32


def _depth_ok(text: str, limit: int) -> bool:
    """True when brackets outside strings nest at most ``limit`` deep (checked before parsing,
    so that a hostile file cannot exhaust the parser's recursion)."""
    depth = 0
    in_string = escaped = False
    for ch in text:
        if in_string:
            if escaped:
                escaped = False
            elif ch == "\\":
                escaped = True
            elif ch == '"':
                in_string = False
        elif ch == '"':
            in_string = True
        elif ch in "[{":
            depth += 1
            if depth > limit:
                return False
        elif ch in "]}":
            depth -= 1
    return True


def _reject_constant(name: str) -> Any:
    raise ValueError(f"{name} is not a number JSON allows")


def _finite_float(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise ValueError(f"{text} is too large for a number")
    return value


def read_json_file(path: str | os.PathLike, what: str = "file") -> Any:
    """Parse the JSON file at ``path``; every problem is a :class:`MapFormatError` naming it.

    Refused: a missing file, a folder, an unreadable or non-UTF-8 file, a file over
    :data:`MAX_JSON_BYTES`, nesting deeper than :data:`MAX_JSON_DEPTH`, ``NaN`` or
    ``Infinity`` literals, and anything that is not JSON. ``what`` names the kind of file in
    the message (``"room file"``, ``"plan file"``).
    """
    source = os.fspath(path)
    text = read_text_file(source, what, MAX_JSON_BYTES, allow_nul=True)
    return parse_json_text(text, source, what)


def parse_json_text(text: str, source: str | None, what: str = "file") -> Any:
    """Parse JSON text with the limits of :func:`read_json_file`."""
    if not text.strip():
        raise MapFormatError(f"{what} is empty", source)
    if not _depth_ok(text, MAX_JSON_DEPTH):
        raise MapFormatError(f"{what} nests arrays or objects deeper than {MAX_JSON_DEPTH} levels", source)
    try:
        return json.loads(text, parse_constant=_reject_constant, parse_float=_finite_float)
    except ValueError as exc:
        detail = exc.msg if isinstance(exc, json.JSONDecodeError) else str(exc)
        where = f" (line {exc.lineno}, column {exc.colno})" if isinstance(exc, json.JSONDecodeError) else ""
        raise MapFormatError(f"not valid JSON: {detail}{where}", source) from None
    except RecursionError:  # pragma: no cover - guarded by the depth check
        raise MapFormatError(f"{what} nests too deeply", source) from None


def json_path(parts: Any) -> str:
    """``["drones", 2, "start"]`` -> ``"drones[2].start"`` (the top level is ``"(top level)"``)."""
    out = ""
    for part in parts:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out or "(top level)"


def _describe(error: Any) -> str:
    """One short sentence for a jsonschema error (its own message quotes the whole instance)."""
    v, kw = error.validator, error.validator_value
    inst = error.instance
    shown = repr(inst) if len(repr(inst)) <= 40 else type(inst).__name__
    if v == "type":
        names = kw if isinstance(kw, list) else [kw]
        return f"expected {' or '.join(names)}, found {shown}"
    if v == "required":
        missing = [k for k in kw if isinstance(inst, dict) and k not in inst]
        return f"missing required field {missing[0]!r}" if missing else "missing a required field"
    if v == "additionalProperties":
        extra = sorted(k for k in inst if k not in error.schema.get("properties", {})) if isinstance(inst, dict) else []
        return f"unknown field {extra[0]!r}" if extra else "unknown field"
    if v in ("minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum"):
        word = {"minimum": "at least", "maximum": "at most",
                "exclusiveMinimum": "greater than", "exclusiveMaximum": "less than"}[v]
        return f"must be {word} {kw}, found {shown}"
    if v in ("minItems", "maxItems"):
        word = "at least" if v == "minItems" else "at most"
        return f"must have {word} {kw} items, found {len(inst) if hasattr(inst, '__len__') else shown}"
    if v == "enum":
        return f"must be one of {', '.join(map(repr, kw))}, found {shown}"
    if v == "const":
        return f"must be {kw!r}, found {shown}"
    if v == "minLength":
        return "must not be empty"
    if v == "pattern":
        return f"must match {kw!r}, found {shown}"
    return error.message if len(error.message) <= 120 else f"fails the {v!r} rule"


def check_schema(data: Any, schema: dict, source: str | None) -> None:
    """Raise a :class:`MapFormatError` naming ``source`` and the JSON path of the first problem
    when ``data`` does not satisfy ``schema`` (a JSON Schema dictionary)."""
    import jsonschema

    validator_cls = jsonschema.validators.validator_for(schema)
    validator = validator_cls(schema)
    errors = sorted(validator.iter_errors(data), key=lambda e: (len(e.absolute_path), list(map(str, e.absolute_path))))
    if errors:
        first = errors[0]
        path = list(first.absolute_path)
        # a missing or unknown member is named by its own path (drones[0].goal_cell)
        inst = first.instance
        if first.validator == "required" and isinstance(inst, dict):
            missing = [k for k in first.validator_value if k not in inst]
            path += missing[:1]
        elif first.validator == "additionalProperties" and isinstance(inst, dict):
            extra = sorted(k for k in inst if k not in first.schema.get("properties", {}))
            path += extra[:1]
        raise MapFormatError(_describe(first), source, json_path(path))


def finite(value: Any, name: str, source: str | None = None) -> float:
    """``value`` as a finite float, or a :class:`MapFormatError` naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise MapFormatError(f"expected a number, found {value!r}", source, name)
    f = float(value)
    if not math.isfinite(f):
        raise MapFormatError(f"expected a finite number, found {value!r}", source, name)
    return f


def check_output_file(path: str | os.PathLike, what: str = "output file") -> Path:
    """``path`` as a :class:`Path` when a file can be written there, else a :class:`MapFormatError`.

    Refused before anything is computed: a folder, a path whose folder does not exist or is
    not a folder. ``what`` names the option in the message (``"--out"``).
    """
    p = Path(os.fspath(path))
    if p.is_dir():
        raise MapFormatError(f"{what} is a folder, not a file", str(p))
    parent = p.parent
    if not parent.exists():
        raise MapFormatError(f"{what}: the folder {parent} does not exist", str(p))
    if not parent.is_dir():
        raise MapFormatError(f"{what}: {parent} is not a folder", str(p))
    return p


def check_output_dir(path: str | os.PathLike, what: str = "output folder") -> Path:
    """``path`` as a :class:`Path` when it is a folder or can be made one (it and any missing
    parents), else a :class:`MapFormatError` (a file in the way)."""
    p = Path(os.fspath(path))
    for q in (p, *p.parents):
        if q.exists():
            if not q.is_dir():
                raise MapFormatError(f"{what}: {q} is a file, not a folder", str(p))
            break
    return p


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder and
    :func:`os.replace`, so that the file is either the old one or the whole new one."""
    with atomic_path(path) as tmp:
        Path(tmp).write_bytes(data)


def atomic_write_text(path: str | os.PathLike, text: str) -> None:
    """:func:`atomic_write_bytes` for UTF-8 text."""
    atomic_write_bytes(path, text.encode("utf-8"))


class atomic_path:
    """``with atomic_path(target) as tmp:`` write ``tmp`` (same folder, hidden name); on a clean
    exit it replaces ``target`` at once, on an exception it is removed and ``target`` untouched.

    The temporary name keeps the target's suffix, so that writers that choose the format by
    the suffix (matplotlib's ``savefig``, pandas) still do.
    """

    def __init__(self, target: str | os.PathLike) -> None:
        self.target = Path(os.fspath(target))
        self.tmp: Path | None = None

    def __enter__(self) -> Path:
        import tempfile

        fd, name = tempfile.mkstemp(prefix=f".{self.target.name}.", suffix=f".tmp{self.target.suffix}",
                                    dir=self.target.parent)
        os.close(fd)
        self.tmp = Path(name)
        return self.tmp

    def __exit__(self, exc_type: Any, exc: Any, tb: Any) -> None:
        assert self.tmp is not None
        if exc_type is None:
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(self.tmp, 0o666 & ~umask)
            os.replace(self.tmp, self.target)
        else:
            with contextlib.suppress(OSError):
                self.tmp.unlink()


#: the largest text map read [bytes] (the largest MovingAI benchmark maps are some tens of MB)
MAX_TEXT_BYTES = 256 * 1024 * 1024


def read_text_file(path: str | os.PathLike, what: str = "file", max_bytes: int = MAX_TEXT_BYTES,
                   allow_nul: bool = False) -> str:
    """The UTF-8 text of ``path``; a missing file, a folder, a file over ``max_bytes`` or one that
    is not UTF-8 text (or, unless ``allow_nul``, holds NUL bytes) is a :class:`MapFormatError` naming it."""
    source = os.fspath(path)
    p = Path(source)
    if not p.exists():
        raise MapFormatError(f"{what} not found", source)
    if p.is_dir():
        raise MapFormatError(f"{what} is a folder, not a file", source)
    try:
        size = p.stat().st_size
        if size > max_bytes:
            raise MapFormatError(f"{what} of {size} bytes exceeds the {max_bytes}-byte limit", source)
        raw = p.read_bytes()
    except OSError as exc:
        raise MapFormatError(f"cannot read the {what}: {exc.strerror or exc}", source) from None
    if b"\x00" in raw and not allow_nul:
        raise MapFormatError(f"{what} is not text (it holds NUL bytes)", source)
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise MapFormatError(f"{what} is not UTF-8 text (a binary file?)", source) from None
