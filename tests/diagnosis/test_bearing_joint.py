"""The elastic-bearing candidate calibrates the rail over the joints with dynamic cars
(docs/diagnosis.md, "Elastic bearings under a continuous rail")."""
import pytest

from trainbridge.diagnosis.candidates import RAIL_TRANSITION_MIN_M, Context, apply, library
from trainbridge.diagnosis.generator import nominal_dict
from trainbridge.scenario import load_scenario


def _names(sc):
    return [p.name for p in library(Context.of(sc))["elastic_bearings"].params]


def test_planar_cars_calibrate_the_rail_transition_with_the_bearings():
    sc = load_scenario(nominal_dict("planar", n_cars=2))
    assert _names(sc) == ["stiffness_N_per_m", "rail_transition_m"]
    ctx = Context.of(sc)
    cand = library(ctx)["elastic_bearings"]
    with_rail = apply(sc, cand, {"stiffness_N_per_m": 1.2e8, "rail_transition_m": 1.5}, ctx)
    assert with_rail.effects("elastic_bearings")[0]["stiffness_N_per_m"] == 1.2e8
    assert with_rail.effects("track_transition")[0]["length_m"] == 1.5
    stepped = apply(sc, cand, {"stiffness_N_per_m": 1.2e8, "rail_transition_m": 0.5 * RAIL_TRANSITION_MIN_M}, ctx)
    assert stepped.effects("track_transition") == []


@pytest.mark.parametrize("change", ["moving_force", "nominal_transition"])
def test_no_rail_parameter_where_there_is_no_step_to_strike_or_the_rail_is_given(change):
    if change == "moving_force":
        sc = load_scenario(nominal_dict("moving_force", n_cars=2))
    else:
        d = nominal_dict("planar", n_cars=2)
        d["effects"]["track_transition"] = [{"length_m": 2.0}]
        sc = load_scenario(d)
    assert _names(sc) == ["stiffness_N_per_m"]
