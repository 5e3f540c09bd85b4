"""The header every map and room file of the project starts with: ``format`` and ``version``."""

from __future__ import annotations

from typing import Any

from uavplan.errors import MapFormatError


def check_format(data: Any, fmt: str, version: int | None, source: str | None) -> None:
    """Raise unless ``data`` is a JSON object of format ``fmt`` and version ``version``
    (``None``: any version)."""
    if not isinstance(data, dict):
        raise MapFormatError("the top level must be a JSON object", source)
    if data.get("format") != fmt:
        raise MapFormatError(f"expected {fmt!r}, found {data.get('format')!r}", source, "format")
    if version is not None and data.get("version") != version:
        raise MapFormatError(f"unsupported version {data.get('version')!r} (this reader knows {version})",
                             source, "version")
