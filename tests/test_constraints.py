"""FlightLimits: the presets, the layers they allow, the separation inflation, bad values."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from uavplan.constraints import PRESETS, TELLO, THESIS, FlightLimits, resolve_limits
from uavplan.errors import InvalidInputError


def test_tello_preset_is_the_sdk_and_table_i():
    assert (TELLO.takeoff_height_m, TELLO.min_height_m, TELLO.max_height_m) == (0.8, 0.5, 6.0)
    assert (TELLO.min_move_m, TELLO.cruise_speed_m_s) == (0.2, 0.5)
    assert (TELLO.separation_horizontal_m, TELLO.separation_vertical_m) == (0.5, 0.5)
    assert (TELLO.support_below, TELLO.connectivity) == (False, 6)


def test_thesis_preset_is_the_original_planner():
    assert (THESIS.takeoff_height_m, THESIS.min_height_m, THESIS.support_below) == (1.0, 0.75, True)
    band = THESIS.layers(0.5, 4)
    # it climbed to the 1.25 m layer and landed from the 0.75 m layer (thesis-original README)
    assert ((band.takeoff_layer + 0.5) * 0.5, (band.landing_layer + 0.5) * 0.5) == (1.25, 0.75)
    assert resolve_limits("thesis") is THESIS and set(PRESETS) == {"tello", "thesis"}


@given(st.sampled_from([0.2, 0.25, 0.3, 0.4, 0.5, 0.75, 1.0]), st.floats(0.2, 3.0), st.floats(0.0, 0.2),
       st.integers(40, 60))
def test_layers_are_the_first_centres_at_or_above_the_heights(voxel, takeoff, below, n_layers):
    limits = FlightLimits(takeoff_height_m=takeoff, min_height_m=max(0.0, takeoff - below), max_height_m=6.0)
    band = limits.layers(voxel, n_layers)
    centre = lambda k: (k + 0.5) * voxel
    for layer, height in ((band.takeoff_layer, limits.takeoff_height_m), (band.min_layer, limits.min_height_m)):
        assert centre(layer) >= height - 1e-9
        assert layer == 0 or centre(layer - 1) < height - 1e-9
    top = [k for k in range(n_layers) if centre(k) <= 6.0 + 1e-9][-1]
    assert band.max_layer == top


@pytest.mark.parametrize("voxel", [0.2, 0.25, 0.3, 1 / 3, 0.4, 0.5, 0.6, 1.0])
@pytest.mark.parametrize("sep", [0.0, 0.3, 0.5, 1.0])
def test_separation_voxels_leave_exactly_the_separated_offsets(voxel, sep):
    limits = FlightLimits(separation_horizontal_m=sep, separation_vertical_m=sep / 2)
    rh, rv = limits.separation_voxels(voxel)
    # offsets d along one axis that are NOT far enough apart: d * voxel < separation
    close_h = [d for d in range(0, 20) if d * voxel < sep - 1e-9]
    close_v = [d for d in range(0, 20) if d * voxel < sep / 2 - 1e-9]
    assert rh == max(close_h, default=0) and rv == max(close_v, default=0)


@pytest.mark.parametrize(("kwargs", "words"), [
    ({"min_height_m": 2.0, "takeoff_height_m": 2.5, "max_height_m": 1.0}, "min_height_m 2.0 is above"),
    ({"takeoff_height_m": 0.3}, "below min_height_m"),
    ({"takeoff_height_m": 7.0}, "above max_height_m"),
    ({"cruise_speed_m_s": 0.0}, "cruise_speed_m_s must be positive"),
    ({"separation_vertical_m": -0.1}, "must not be negative"),
    ({"min_move_m": "0.2"}, "must be a number"),
    ({"max_height_m": math.nan}, "must be a number"),
    ({"connectivity": 8}, "connectivity"),
])
def test_bad_limits_are_errors(kwargs, words):
    with pytest.raises(InvalidInputError, match=words):
        FlightLimits(**kwargs)


def test_limits_that_do_not_fit_the_room():
    with pytest.raises(InvalidInputError, match=r"smaller than the smallest move of 0\.2 m"):
        TELLO.layers(0.15, 40)
    with pytest.raises(InvalidInputError, match=r"take-off height 0\.8 m needs layer 2"):
        TELLO.layers(0.5, 2)
    with pytest.raises(InvalidInputError, match="unknown flight limits"):
        resolve_limits("dji")


def test_dict_round_trip_and_unknown_fields():
    lim = TELLO.with_connectivity(26)
    assert FlightLimits.from_dict(lim.to_dict()) == lim
    with pytest.raises(InvalidInputError, match="unknown field"):
        FlightLimits.from_dict({**lim.to_dict(), "speed": 1}, "plan.json")
