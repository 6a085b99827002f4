"""Declare the stack's parameters on an rclpy node from the specs of ``config.schema``."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.exceptions import (
    InvalidParameterTypeException,
    InvalidParameterValueException,
    ParameterUninitializedException,
)
from rclpy.node import Node
from rclpy.parameter import Parameter

from wind_vector_estimator.config.schema import ParamSpec, check_value
from wind_vector_estimator.core.validation import ConfigError

_TYPES = {
    "bool": Parameter.Type.BOOL, "int": Parameter.Type.INTEGER,
    "double": Parameter.Type.DOUBLE, "string": Parameter.Type.STRING,
    "double[]": Parameter.Type.DOUBLE_ARRAY, "string[]": Parameter.Type.STRING_ARRAY,
    "int[]": Parameter.Type.INTEGER_ARRAY,
}


def descriptor(spec: ParamSpec, name: str) -> ParameterDescriptor:
    """Read-only descriptor with the spec's type, description and (closed hull of the)
    range; open ends and unbounded ranges are checked by :func:`check_value`."""
    d = ParameterDescriptor(name=name, type=_TYPES[spec.kind].value, description=spec.doc(),
                            read_only=True)
    iv = spec.interval
    bounded = iv is not None and iv.low is not None and iv.high is not None \
        and math.isfinite(iv.low) and math.isfinite(iv.high)
    if bounded and spec.kind == "double":
        d.floating_point_range = [FloatingPointRange(from_value=float(iv.low),
                                                     to_value=float(iv.high))]
    elif bounded and spec.kind == "int":
        d.integer_range = [IntegerRange(from_value=int(iv.low), to_value=int(iv.high))]
    if spec.choices:
        d.additional_constraints = f"one of: {', '.join(spec.choices)}"
    return d


def declare(node: Node, specs: Mapping[str, ParamSpec]) -> dict[str, Any]:
    """Declare ``specs`` (keyed by full name) and return their values by full name.

    Raises ConfigError naming the parameter and what is allowed, instead of rclpy's
    exceptions, when a params file gives a wrong type or an out-of-range value.
    """
    values = {}
    for full, spec in specs.items():
        if node.has_parameter(full):  # declared before (by type only: not set, the default)
            try:
                values[full] = node.get_parameter(full).value
            except ParameterUninitializedException:
                values[full] = spec.default
            continue
        default = _TYPES[spec.kind] if spec.default == [] or spec.required else spec.default
        try:
            node.declare_parameter(full, default, descriptor(spec, full))
            value = node.get_parameter(full).value
        except ParameterUninitializedException:
            if spec.required:
                raise spec.missing(full) from None
            value = spec.default
        except InvalidParameterTypeException:
            raise ConfigError(f"parameter '{full}' has the wrong type: expected {spec.kind} "
                              f"({spec.doc()}); note that 1 is an integer, write 1.0") from None
        except InvalidParameterValueException:
            raise ConfigError(f"parameter '{full}': out of range, {spec.doc()}") from None
        values[full] = check_value(spec, full, list(value) if isinstance(value, (list, tuple))
                                   or hasattr(value, "tolist") else value)
    return values
