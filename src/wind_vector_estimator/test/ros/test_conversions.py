import math

from wind_msgs.msg import MotorState
from wind_vector_estimator.ros.conversions import motor_sample


def test_a_motor_state_gives_the_estimators_sample_with_an_unknown_voltage_as_nan():
    msg = MotorState(current=6.25, angular_velocity=900.5, angle=12.0, voltage=15.5)
    assert motor_sample(msg) == (6.25, 900.5, 12.0, 15.5)
    default = motor_sample(MotorState(current=0.5, angular_velocity=261.8))
    assert default[:3] == (0.5, 261.8, 0.0) and math.isnan(default[3])  # 0: unknown
