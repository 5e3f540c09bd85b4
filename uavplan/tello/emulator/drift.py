"""Drift between the motion a drone believes it flies and the motion it really flies.

The drone's state (``yaw``, ``vgx``…) reports its *nominal* motion; its *true* pose
drifts away from it by a seeded random walk in position, a heading drift (random walk
plus a constant rate) that turns every later move, and a random error in the length of
each move. Dead reckoning from the state string therefore accumulates the error that
Reibán (2021, section IX) measured as RMSE per axis; the emulator logs the true pose so
that the error can be measured. All parameters zero (the default) make the true pose the
nominal pose exactly.

>>> Drift().exact, Drift(position=2.0).exact
(True, False)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from uavplan.errors import InvalidInputError
from uavplan.sdk.kinematics import Pose
from uavplan.tello.emulator.spec import parse_options


@dataclass(frozen=True)
class Drift:
    """Drift parameters; every one zero means an exact run.

    Attributes
    ----------
    position : float
        Horizontal random walk [cm/√s] (per axis, while airborne).
    vertical : float
        Vertical random walk [cm/√s].
    heading : float
        Heading random walk [degrees/√s].
    heading_rate : float
        Constant heading drift [degrees/s].
    scale : float
        Standard deviation of the relative length error of each move (0.02 = 2 %).
    """

    position: float = 0.0
    vertical: float = 0.0
    heading: float = 0.0
    heading_rate: float = 0.0
    scale: float = 0.0

    def __post_init__(self) -> None:
        for name in ("position", "vertical", "heading", "scale"):
            if getattr(self, name) < 0:
                raise InvalidInputError(f"drift {name} must be >= 0, got {getattr(self, name)}")

    @property
    def exact(self) -> bool:
        return not any((self.position, self.vertical, self.heading, self.heading_rate, self.scale))

    @classmethod
    def parse(cls, text: str) -> Drift:
        """From ``"position=2,heading=0.5"`` (the ``--drift`` option); empty means exact."""
        return parse_options(text, cls, "--drift")


def rotate_cw(x: float, y: float, degrees: float) -> tuple[float, float]:
    """Rotate the vector (x, y) clockwise (seen from above, z up) by ``degrees``."""
    if degrees == 0.0:
        return x, y
    a = math.radians(degrees)
    c, s = math.cos(a), math.sin(a)
    return (x * c + y * s, -x * s + y * c)


class TruePose:
    """Integrates the true pose from increments of the nominal pose.

    Parameters
    ----------
    drift : Drift
    rng : numpy.random.Generator
        The drone's own generator (drift is reproducible for a seed).
    """

    def __init__(self, drift: Drift, rng: np.random.Generator) -> None:
        self.drift = drift
        self.rng = rng
        self.x = self.y = self.z = 0.0
        self.yaw_offset = 0.0
        self.length_factor = 1.0

    def new_move(self) -> None:
        """A new move starts: draw its length error."""
        if self.drift.scale:
            self.length_factor = 1.0 + self.drift.scale * float(self.rng.standard_normal())

    def advance(self, before: Pose, after: Pose, dt: float, airborne: bool) -> None:
        """Move the true pose by the nominal increment ``before`` -> ``after`` over ``dt`` s."""
        d = self.drift
        dx, dy = rotate_cw(after.x - before.x, after.y - before.y, self.yaw_offset)
        dz = after.z - before.z
        if self.length_factor != 1.0:
            dx, dy, dz = dx * self.length_factor, dy * self.length_factor, dz * self.length_factor
        self.x += dx
        self.y += dy
        self.z += dz
        if airborne and dt > 0 and not d.exact:
            root = math.sqrt(dt)
            if d.position:
                wx, wy = self.rng.standard_normal(2)
                self.x += d.position * root * float(wx)
                self.y += d.position * root * float(wy)
            if d.vertical:
                self.z += d.vertical * root * float(self.rng.standard_normal())
            self.yaw_offset += d.heading_rate * dt
            if d.heading:
                self.yaw_offset += d.heading * root * float(self.rng.standard_normal())
        if after.z <= 0.0:  # resting on the floor: no height error
            self.z = 0.0
        self.z = max(self.z, 0.0)

    def pose(self, nominal: Pose) -> Pose:
        """The true pose (the true yaw is the nominal one plus the heading drift)."""
        return Pose(self.x, self.y, self.z, nominal.yaw + self.yaw_offset)
