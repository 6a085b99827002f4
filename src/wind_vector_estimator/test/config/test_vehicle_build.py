"""The vehicle parameters: rotor positions and spins, drag areas, the thrust table."""

import pytest

from wind_vector_estimator.config.build import drag_config, rotor_geometry, rotor_setup
from wind_vector_estimator.core.validation import ConfigError

ROTOR = {"inertia": 7.2e-5, "viscous_friction": 6.0e-6, "coulomb_friction": 1.5e-3,
         "torque_constant": 30.2e-3, "diameter": 0.2}


def values(**extra):
    out = {"rotor_names": ["rotor1", "rotor2"]}
    for i, axis in ((1, [0.0, 0.0, 1.0]), (2, [1.0, 0.0, 1.0])):
        out[f"rotor{i}.axis"] = axis
        out.update({f"rotor{i}.{k}": v for k, v in ROTOR.items()})
    out.update(extra)
    return out


def test_no_positions_means_no_wrench_and_no_drag_areas_no_force():
    assert rotor_geometry(values(), ["rotor1", "rotor2"]) is None
    assert drag_config(values()) is None


def test_positions_spins_and_axes_make_the_geometry():
    g = rotor_geometry(values(**{"rotor1.position": [0.2, 0.0, 0.0], "rotor1.spin": 1,
                                 "rotor2.position": [-0.2, 0.0, 0.0], "rotor2.spin": -1}),
                       ["rotor1", "rotor2"])
    assert g.names == ("rotor1", "rotor2") and g.spins == (1, -1)
    assert g.axes[1] == pytest.approx((2 ** -0.5, 0.0, 2 ** -0.5))
    assert drag_config(values(drag_areas=[0.01, 0.02, 0.03])).drag_areas == (0.01, 0.02, 0.03)


@pytest.mark.parametrize("extra, match", [
    ({"rotor1.position": [0.2, 0.0, 0.0]}, r"parameter 'rotor1.spin' = 0"),
    ({"rotor1.position": [0.2, 0.0], "rotor1.spin": 1}, r"parameter 'rotor1.position'"),
    ({"rotor1.position": [0.2, 0.0, 0.0], "rotor1.spin": 1}, r"parameter 'rotor2.position'"),
    ({"rotor1.position": [0.2, 0.0, 500.0], "rotor1.spin": 1,
      "rotor2.position": [0.0, 0.0, 0.0], "rotor2.spin": 1},
     r"parameter 'rotor1.position\[2\]' = 500"),
    ({"rotor1.spin": 2}, r"parameter 'rotor1.spin' = 2"),
])
def test_bad_vehicle_parameters_fail_naming_the_parameter(extra, match):
    with pytest.raises(ConfigError, match=match):
        rotor_geometry(values(**extra), ["rotor1", "rotor2"])


def test_bad_drag_areas_name_the_parameter():
    with pytest.raises(ConfigError, match=r"parameter 'drag_areas\[0\]' = -0.1"):
        drag_config(values(drag_areas=[-0.1, 0.0, 0.0]))


def test_rotor_setup_carries_the_thrust_table_and_its_std():
    setup = rotor_setup(values(thrust_coefficient_std=1e-3), "rotor1")
    assert setup.thrust.thrust_coefficient is not None      # the UIUC table has C_F
    assert setup.thrust.thrust_coefficient_std == 1e-3
    assert setup.thrust.counter_torque_variance > 0.0        # the observer's error
