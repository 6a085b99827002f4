from wind_vector_estimator.config.schema import FUSION, OBSERVER
from wind_vector_estimator.ros.runtime.components import (
    FUSION as FUSION_COMPONENT,
)
from wind_vector_estimator.ros.runtime.components import (
    component,
    registry,
    stack_nodes,
)


def test_the_estimator_registers_its_nodes_by_name():
    found = registry()
    assert {"observer", "fusion", "wind_player"} <= set(found)
    assert found["fusion"] == FUSION_COMPONENT
    assert found["observer"].per_rotor


def test_stack_nodes_list_what_each_node_declares():
    nodes = stack_nodes("/uav1", ["front", "rear"])
    assert set(OBSERVER) <= nodes["/uav1/front/observer"]
    assert "front.inertia" in nodes["/uav1/front/observer"]
    assert "rear.inertia" not in nodes["/uav1/front/observer"]
    assert set(FUSION) <= nodes["/uav1/fusion"] and "rear.axis" in nodes["/uav1/fusion"]


def test_an_unknown_component_names_what_is_installed():
    import pytest

    from wind_vector_estimator.core.validation import ConfigError

    with pytest.raises(ConfigError, match=r"no node component 'simulatr' is installed .*fusion"):
        component("simulatr")
