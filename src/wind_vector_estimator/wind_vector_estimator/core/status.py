"""Status codes of the estimates (mirrored by the constants of wind_msgs).

The pure core cannot import the messages, so the codes live here as IntEnums and a
test asserts they equal ``wind_msgs.msg.RotorAirflow.STATUS_*`` and
``wind_msgs.msg.WindEstimate.STATUS_*``.
"""

from enum import IntEnum


class RotorStatus(IntEnum):
    """Per-rotor, per-sample status of the counter-torque and inflow estimate."""

    OK = 0
    SATURATED = 1       # |dC_Q/dJ| below the threshold: V_p poorly observable
    OUT_OF_RANGE = 2    # C_Q beyond the table's invertible range: J clamped
    STALLED = 3         # rotor speed below the minimum: V_p unobservable, reported 0
    INVALID_INPUT = 4   # non-finite/out-of-limit/out-of-order sample: observer not corrected
    REVERSE_FLOW = 5    # C_Q above the static value: airflow from behind, V_p clamped to 0
    CONVERGING = 6      # observer younger than five time constants of its slowest pole


#: Rotor statuses that carry no information at all: no wind estimate can be made
#: (stalled, invalid input) or the observer's start-up transient (converging), which
#: would teach the RLS a wrong angle that the dead zone then holds.
ROTOR_UNUSABLE = frozenset({RotorStatus.STALLED, RotorStatus.INVALID_INPUT,
                            RotorStatus.CONVERGING})

#: The one rotor status whose V_p is a measurement a fusion may use as data. The others
#: give no value: REVERSE_FLOW and OUT_OF_RANGE report a clamped V_p (only a bound is
#: known), SATURATED a V_p from a flat stretch of C_Q (poorly observable).
ROTOR_MEASURED = frozenset({RotorStatus.OK})


class WindStatus(IntEnum):
    """Status of a fused wind estimate."""

    OK = 0
    NO_AIRFLOW = 1   # |eta| <= delta: RLS dead zone, angle held
    DEGRADED = 2     # a rotor estimate is flagged; numbers given
    STALE = 3        # rotor samples missing: numbers held from the last estimate
    INVALID = 4      # no estimate possible
    PARTIAL = 5      # the rotors usable now observe fewer directions of the air velocity
                     # than the fused rotors can (variance 1e6 in the others)


#: Variance reported for a quantity the estimator cannot observe (finite by design,
#: so that no non-finite number is ever published) [unit of the quantity squared].
UNOBSERVED_VARIANCE = 1.0e6
