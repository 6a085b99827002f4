
from wind_vector_estimator.core.rotor.recovery import RecoveryHold, default_recovery
from wind_vector_estimator.core.status import RotorStatus

OK, SAT, REV = int(RotorStatus.OK), int(RotorStatus.SATURATED), int(RotorStatus.REVERSE_FLOW)
CONV = int(RotorStatus.CONVERGING)


def test_short_ok_runs_after_a_flag_keep_the_flag_and_a_long_one_recovers():
    hold = RecoveryHold(3)
    seq = [OK, SAT, OK, OK, SAT, OK, OK, OK, OK, OK, REV, CONV, OK]
    assert [hold.apply(s) for s in seq] == \
        [OK, SAT, SAT, SAT, SAT, SAT, SAT, SAT, OK, OK, REV, CONV, REV]


def test_the_default_is_three_correlation_times():
    assert default_recovery(0.0) == 3
    assert default_recovery(0.9594) == 74
    assert default_recovery(1.0) == 3000  # capped, never infinite
