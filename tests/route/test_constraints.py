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
def test_layers_are_the_lowest_flyable_centres_above_the_pads(voxel, takeoff, below, n_layers):
    limits = FlightLimits(takeoff_height_m=takeoff, min_height_m=max(0.0, takeoff - below), max_height_m=6.0)
    band = limits.layers(voxel, n_layers)
    centre = lambda k: (k + 0.5) * voxel
    # take-off: the climb after `takeoff` is nothing or at least the smallest move, and no lower
    # layer above the pads' layer 0 would do
    flyable = lambda k: math.isclose(centre(k), takeoff, abs_tol=1e-9) or centre(k) - takeoff >= 0.2 - 1e-9
    assert band.takeoff_layer >= 1 and flyable(band.takeoff_layer)
    assert not any(flyable(k) for k in range(1, band.takeoff_layer))
    # minimum: the first centre at or above the minimum height, never the pads' layer
    assert band.min_layer >= 1 and centre(band.min_layer) >= limits.min_height_m - 1e-9
    assert band.min_layer == 1 or centre(band.min_layer - 1) < limits.min_height_m - 1e-9
    top = [k for k in range(n_layers) if centre(k) <= 6.0 + 1e-9][-1]
    assert band.max_layer == top
    assert band.landing_layer == band.min_layer <= band.takeoff_layer <= band.max_layer


@pytest.mark.parametrize(("voxel", "takeoff_m", "min_m"), [
    (0.2, 1.1, 0.5), (0.25, 1.125, 0.625), (0.3, 1.05, 0.75), (0.32, 0.8, 0.8), (0.4, 1.0, 0.6),
    (0.5, 1.25, 0.75), (0.6, 1.5, 0.9), (0.75, 1.125, 1.125), (1.0, 1.5, 1.5)])
def test_tello_layers_at_the_usual_voxel_sizes(voxel, takeoff_m, min_m):
    """0.25 m voxels climb to 1.125 m (32 cm above 0.8 m), not to 0.875 m (8 cm, below the SDK's 20 cm)."""
    band = TELLO.layers(voxel, 30)
    assert (band.takeoff_layer + 0.5) * voxel == pytest.approx(takeoff_m)
    assert (band.min_layer + 0.5) * voxel == pytest.approx(min_m)


@pytest.mark.parametrize("voxel", [0.2, 0.25, 0.3, 0.4, 0.5, 0.6, 0.75, 1.0])
@pytest.mark.parametrize("limits", [TELLO, THESIS], ids=["tello", "thesis"])
def test_the_first_climb_is_flyable_from_the_presets_and_the_real_take_off(limits, voxel):
    top = (limits.layers(voxel, 30).takeoff_layer + 0.5) * voxel
    own = top - limits.takeoff_height_m  # the thesis preset assumes 1 m (0.25 m voxels: 1.375 m, not 1.125 m)
    assert math.isclose(own, 0.0, abs_tol=1e-9) or own >= 0.2 - 1e-9
    real = top - 0.8  # a Tello takes off to 0.8 m whatever the preset assumes
    assert math.isclose(real, 0.0, abs_tol=1e-9) or real >= 0.2 - 1e-9


def test_diagonal_moves_need_voxels_a_go_can_fly():
    for connectivity in (18, 26):
        with pytest.raises(InvalidInputError, match=rf"too small for diagonal moves \(connectivity {connectivity}"):
            TELLO.with_connectivity(connectivity).layers(0.2, 30)
        with pytest.raises(InvalidInputError, match="too small for diagonal moves"):
            TELLO.check_voxel_size(0.21, connectivity)
        TELLO.with_connectivity(connectivity).layers(0.22, 30)
    TELLO.layers(0.2, 30)  # axis steps of 20 cm are fine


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
