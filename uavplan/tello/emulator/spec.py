"""``key=value,key=value`` option strings of the command line (``--drift``, ``--faults``)."""

from __future__ import annotations

from dataclasses import fields

from uavplan.errors import InvalidInputError


def parse_options(text: str, cls: type, option: str, aliases: dict[str, str] | None = None):
    """Build the dataclass ``cls`` from ``"key=value,…"``; the error names ``option`` and the key.

    >>> from dataclasses import dataclass
    >>> @dataclass(frozen=True)
    ... class P:
    ...     a: float = 0.0
    ...     b: float = 1.0
    >>> parse_options("a=2, b=0.5", P, "--p")
    P(a=2.0, b=0.5)
    """
    known = {f.name: f for f in fields(cls)}
    aliases = aliases or {}
    values = {}
    for item in filter(None, (part.strip() for part in (text or "").split(","))):
        key, sep, raw = item.partition("=")
        key = aliases.get(key.strip(), key.strip())
        if not sep or key not in known:
            names = ", ".join(sorted(set(known) | set(aliases)))
            raise InvalidInputError(f"{option}: {item!r} is not key=value with a key among {names}")
        try:
            values[key] = float(raw)
        except ValueError:
            raise InvalidInputError(f"{option}: {key}={raw.strip()!r} is not a number") from None
    return cls(**values)
