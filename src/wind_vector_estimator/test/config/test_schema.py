"""One source of truth for what a parameter allows: the schema and the core agree."""

import math

import pytest

from wind_vector_estimator.config.build import pipeline_config, rotor_setup
from wind_vector_estimator.config.loading import load_params_file
from wind_vector_estimator.config.schema import (
    FUSION,
    FUSION_NODE,
    OBSERVER,
    OBSERVER_NODE,
    PLAYER_NODE,
    RIG,
    ROTOR,
    check_value,
)
from wind_vector_estimator.core.validation import ConfigError

#: Parameters that set a core config field: (section, prefix, node).
CORE_BACKED = [
    (RIG, "", "/fusion", ["sample_period", "air_density", "restart_jump",
                          "forgetting_factor"]),
    (ROTOR, "rotor1.", "/rotor1/observer", ["inertia", "viscous_friction", "coulomb_friction",
                                            "torque_constant", "diameter", "current_noise_std",
                                            "max_current", "max_speed"]),
    (OBSERVER, "", "/rotor1/observer", ["min_speed", "saturation_slope",
                                        "torque_coefficient_std", "max_gap", "max_speed_jump"]),
    (FUSION, "", "/fusion", ["dead_zone", "sensitivity_gain", "sensitivity_phase",
                             "initial_covariance", "min_cosine", "notch_bandwidth",
                             "stale_timeout", "torque_coefficient_correlation"]),
]


def build(values, node):
    if node == "/fusion":  # both methods accept it
        for method in ("vector", "paper_rls"):
            pipeline_config({**values, "notch_enabled": True, "method": method})
        return None
    return rotor_setup(values, "rotor1")


def edges(spec):
    """Values at and just beyond the ends of the spec's interval."""
    iv = spec.interval
    out = []
    for end, is_open, sign in ((iv.low, iv.low_open, -1), (iv.high, iv.high_open, 1)):
        if end is None:
            continue
        step = max(abs(end), 1.0) * 1e-9
        inside = end - sign * step if is_open else end
        outside = end if is_open else end + sign * step
        out += [(inside, True), (outside, False)]
    return out


@pytest.mark.parametrize("section,prefix,node,names", CORE_BACKED,
                         ids=[c[2] + ":" + c[3][0] for c in CORE_BACKED])
def test_what_the_schema_allows_the_core_accepts_and_the_reverse(paper_params, section,
                                                                 prefix, node, names):
    """Defect: the schema allowed e.g. forgetting_factor in [0, 1] and the core refused
    0 and 1 with a message that did not name the parameter."""
    base = load_params_file(paper_params, node)
    for name in names:
        spec = section[name]
        assert spec.interval is not None, name
        for value, allowed in edges(spec):
            value = type(spec.default)(value) if isinstance(spec.default, float) else value
            values = {**base, prefix + name: float(value)}
            if allowed:
                check_value(spec, prefix + name, float(value))
                try:
                    build(values, node)
                except ConfigError as exc:  # only a relation between parameters may refuse
                    assert "time constant" in str(exc) or "poles" in str(exc), exc
            else:
                with pytest.raises(ConfigError, match=rf"parameter '{prefix}{name}' = "):
                    build(values, node)


def test_every_parameter_is_documented_with_unit_and_default():
    for table in (RIG, ROTOR, OBSERVER, OBSERVER_NODE, FUSION, FUSION_NODE, PLAYER_NODE):
        for spec in table.values():
            assert spec.description and "[" in spec.doc()
            check_value(spec, spec.name, spec.default)  # defaults pass their own checks
    assert [s.name for s in ROTOR.values() if s.required] == [
        "axis", "inertia", "viscous_friction", "coulomb_friction", "torque_constant", "diameter"]
    assert "restart_jump" in RIG and "restart_jump" not in OBSERVER


def test_a_nan_is_refused_by_name():
    with pytest.raises(ConfigError, match=r"parameter 'dead_zone' = nan"):
        check_value(FUSION["dead_zone"], "dead_zone", math.nan)
