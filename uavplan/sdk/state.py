"""The Tello EDU state string, parsed and formatted.

The drone sends one line about 10 times a second to port 8890 of the computer that sent
``command`` (Reibán 2021, section VIII). EDU firmware always starts it with the
mission-pad fields; with detection off they read ``mid:-2;x:-200;y:-200;z:-200;mpry:0,0,0;``:

``mid:-2;x:-200;y:-200;z:-200;mpry:0,0,0;pitch:0;roll:0;yaw:0;vgx:0;vgy:0;vgz:0;templ:60;``
``temph:63;tof:10;h:0;bat:87;baro:123.45;time:0;agx:0.00;agy:0.00;agz:-1000.00;\\r\\n``

Units (SDK 2.0 guide, and what real drones send): angles in degrees, ``vgx/vgy/vgz`` in
dm/s, temperatures in °C, ``tof`` and ``h`` in cm (``tof`` is 10 on the ground and 6553
when invalid), ``bat`` in %, ``baro`` in metres (absolute), ``time`` in motor-on seconds,
``agx/agy/agz`` in thousandths of g (``agz`` about −1000 at rest).

Velocity frame (as the emulator writes it, after real drones: ``vgx`` is negative when
flying forward): the frame fixed at take-off with x pointing back, y left and z down, so
``vgx = -v_forward``, ``vgy = +v_left``, ``vgz = -v_up``. :func:`world_velocity` turns it
back into the take-off frame (x forward, y left, z up) in cm/s.

:func:`parse_state` is strict (every field present, every value a number of its type):
a garbled line raises :class:`StateParseError`, which the receiver counts and skips.

>>> line = ("mid:-2;x:-200;y:-200;z:-200;mpry:0,0,0;pitch:0;roll:0;yaw:0;vgx:0;vgy:0;vgz:0;"
...         "templ:60;temph:63;tof:10;h:0;bat:87;baro:123.45;time:0;agx:0.00;agy:0.00;agz:-1000.00;\\r\\n")
>>> s = parse_state(line)
>>> s.bat, s.baro, s.agz, s.mid
(87, 123.45, -1000.0, -2)
>>> format_state(s) == line
True
"""

from __future__ import annotations

import re
from dataclasses import asdict, dataclass, fields

from uavplan.errors import InvalidInputError

#: field -> (type, SDK unit, meaning), in the order the drone sends them
STATE_FIELDS: dict[str, tuple[type, str, str]] = {
    "mid": (int, "", "mission pad id (-2 detection off, -1 none seen)"),
    "x": (int, "cm", "x from the mission pad"),
    "y": (int, "cm", "y from the mission pad"),
    "z": (int, "cm", "z from the mission pad"),
    "mpry": (tuple, "degrees", "pitch, roll, yaw relative to the mission pad"),
    "pitch": (int, "degrees", "pitch"),
    "roll": (int, "degrees", "roll"),
    "yaw": (int, "degrees", "yaw, clockwise positive"),
    "vgx": (int, "dm/s", "velocity x (negative flying forward)"),
    "vgy": (int, "dm/s", "velocity y"),
    "vgz": (int, "dm/s", "velocity z (negative climbing)"),
    "templ": (int, "°C", "lowest temperature"),
    "temph": (int, "°C", "highest temperature"),
    "tof": (int, "cm", "time-of-flight distance to the floor (10 landed, 6553 invalid)"),
    "h": (int, "cm", "height"),
    "bat": (int, "%", "battery"),
    "baro": (float, "m", "barometric altitude"),
    "time": (int, "s", "motor-on time"),
    "agx": (float, "0.001 g", "acceleration x"),
    "agy": (float, "0.001 g", "acceleration y"),
    "agz": (float, "0.001 g", "acceleration z (about -1000 at rest)"),
}
PAD_FIELDS = ("mid", "x", "y", "z", "mpry")
_INT = re.compile(r"-?[0-9]+")
_FLOAT = re.compile(r"-?[0-9]+(?:\.[0-9]+)?")


class StateParseError(InvalidInputError):
    """A state line that is not a valid state string (the message says which field)."""


@dataclass(frozen=True, slots=True)
class TelloState:
    """One state line, typed, in the SDK's units (see :data:`STATE_FIELDS`).

    The mission-pad fields are ``None`` for a line without them (a non-EDU Tello).
    """

    pitch: int
    roll: int
    yaw: int
    vgx: int
    vgy: int
    vgz: int
    templ: int
    temph: int
    tof: int
    h: int
    bat: int
    baro: float
    time: int
    agx: float
    agy: float
    agz: float
    mid: int | None = None
    x: int | None = None
    y: int | None = None
    z: int | None = None
    mpry: tuple[int, int, int] | None = None

    def as_dict(self) -> dict:
        """The fields as a dict (``mpry`` stays a tuple)."""
        return asdict(self)

    @property
    def height_m(self) -> float:
        """``h`` in metres."""
        return self.h / 100.0


_REQUIRED = tuple(f.name for f in fields(TelloState) if f.name not in PAD_FIELDS)
_REQUIRED_ORDER = tuple(k for k in STATE_FIELDS if k not in PAD_FIELDS)  # == _REQUIRED (a test checks it)


def _number(key: str, text: str, kind: type) -> int | float:
    if kind is int:
        if not _INT.fullmatch(text):
            raise StateParseError(f"state field {key!r}: {text!r} is not an integer")
        return int(text)
    if not _FLOAT.fullmatch(text):
        raise StateParseError(f"state field {key!r}: {text!r} is not a number")
    return float(text)


def _canonical_pattern() -> re.Pattern:
    i, f = r"(-?[0-9]+)", r"(-?[0-9]+(?:\.[0-9]+)?)"
    pads = rf"(?:mid:{i};x:{i};y:{i};z:{i};mpry:{i},{i},{i};)?"
    body = "".join(f"{k}:{f if STATE_FIELDS[k][0] is float else i};" for k in _REQUIRED_ORDER)
    return re.compile(pads + body + r"[\r\n\x00]*")


def parse_state(line: str | bytes) -> TelloState:
    """Parse one state line (bytes or text, with or without the trailing ``\\r\\n``).

    A line in the drone's own field order is read by one regular expression; any other
    (fields in another order, extra fields of other firmware) by the field-by-field path,
    which gives the same result and says what is wrong with a garbled line.

    Raises
    ------
    StateParseError
        If the line is not ASCII, a part is not ``key:value``, a key repeats, a value is
        not a number of the field's type, or a field is missing. Unknown extra fields
        (other firmware) are accepted and ignored.
    """
    if isinstance(line, bytes):
        try:
            line = line.decode("ascii")
        except UnicodeDecodeError:
            raise StateParseError("state line is not ASCII text") from None
    m = _CANONICAL.fullmatch(line)
    if m is None:
        return parse_state_fields(line)
    g = m.groups()
    v = [int(x) for x in g[7:18]]
    pads = {} if g[0] is None else {"mid": int(g[0]), "x": int(g[1]), "y": int(g[2]), "z": int(g[3]),
                                    "mpry": (int(g[4]), int(g[5]), int(g[6]))}
    return TelloState(*v, float(g[18]), int(g[19]), float(g[20]), float(g[21]), float(g[22]), **pads)


def parse_state_fields(line: str) -> TelloState:
    """The field-by-field reading of :func:`parse_state` (any field order, extra fields)."""
    body = line.rstrip("\r\n\x00")
    if not body.endswith(";"):
        raise StateParseError("state line does not end with ';' (cut short?)")
    values: dict = {}
    for part in body[:-1].split(";"):
        key, sep, text = part.partition(":")
        if not sep or not key:
            raise StateParseError(f"state part {part!r} is not key:value")
        if key in values:
            raise StateParseError(f"state field {key!r} appears twice")
        spec = STATE_FIELDS.get(key)
        if spec is None:
            if not key.isidentifier():
                raise StateParseError(f"state key {key!r} is not a field name")
            values[key] = None
            continue
        if key == "mpry":
            angles = text.split(",")
            if len(angles) != 3:
                raise StateParseError(f"state field 'mpry': {text!r} is not three angles")
            values[key] = tuple(_number(key, a, int) for a in angles)
        else:
            values[key] = _number(key, text, spec[0])
    missing = [k for k in _REQUIRED if k not in values]
    pads = [k for k in PAD_FIELDS if k in values]
    if missing:
        raise StateParseError(f"state line misses field(s) {', '.join(missing)}")
    if pads and len(pads) != len(PAD_FIELDS):
        raise StateParseError(f"state line has only part of the mission-pad fields ({', '.join(pads)})")
    return TelloState(**{k: values[k] for k in _REQUIRED}, **{k: values[k] for k in pads})


_CANONICAL = _canonical_pattern()


def format_state(state: TelloState) -> str:
    """The state string of ``state`` as the drone sends it, ending with ``;\\r\\n``.

    ``baro`` and the accelerations are written with two decimals, like real drones.
    """
    parts = []
    if state.mid is not None:
        m = state.mpry or (0, 0, 0)
        parts.append(f"mid:{state.mid};x:{state.x};y:{state.y};z:{state.z};mpry:{m[0]},{m[1]},{m[2]};")
    parts.append(
        f"pitch:{state.pitch};roll:{state.roll};yaw:{state.yaw};vgx:{state.vgx};vgy:{state.vgy};vgz:{state.vgz};"
        f"templ:{state.templ};temph:{state.temph};tof:{state.tof};h:{state.h};bat:{state.bat};"
        f"baro:{state.baro:.2f};time:{state.time};agx:{state.agx:.2f};agy:{state.agy:.2f};agz:{state.agz:.2f};\r\n"
    )
    return "".join(parts)


def world_velocity(state: TelloState) -> tuple[float, float, float]:
    """Velocity in the take-off frame (x forward, y left, z up), in cm/s.

    The inverse of the sign convention documented above: ``(-vgx, vgy, -vgz) * 10``.

    >>> s = parse_state("pitch:0;roll:0;yaw:0;vgx:-5;vgy:0;vgz:-2;templ:60;temph:63;tof:80;h:80;"
    ...                 "bat:87;baro:1.00;time:3;agx:0.00;agy:0.00;agz:-1000.00;")
    >>> world_velocity(s)
    (50.0, 0.0, 20.0)
    """
    return (-10.0 * state.vgx, 10.0 * state.vgy, -10.0 * state.vgz)


def sdk_velocity(forward: float, left: float, up: float) -> tuple[int, int, int]:
    """``(vgx, vgy, vgz)`` in dm/s for a velocity in the take-off frame in cm/s (rounded).

    >>> sdk_velocity(50.0, 0.0, 20.0)
    (-5, 0, -2)
    """
    return (round(-forward / 10.0), round(left / 10.0), round(-up / 10.0))
