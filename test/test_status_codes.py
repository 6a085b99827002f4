"""The core's status enums and the message constants are the same numbers."""

from wind_msgs.msg import RotorAirflow, WindEstimate
from wind_vector_estimator.core.status import RotorStatus, WindStatus


def test_rotor_status_codes_match_the_message():
    for s in RotorStatus:
        assert getattr(RotorAirflow, f"STATUS_{s.name}") == s.value
    assert len([n for n in dir(RotorAirflow) if n.startswith("STATUS_")]) == len(RotorStatus)


def test_wind_status_codes_match_the_message():
    for s in WindStatus:
        assert getattr(WindEstimate, f"STATUS_{s.name}") == s.value
    assert len([n for n in dir(WindEstimate) if n.startswith("STATUS_")]) == len(WindStatus)
