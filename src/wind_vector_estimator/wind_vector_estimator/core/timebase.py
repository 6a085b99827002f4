"""Sample time from a stamp: the one conversion every node, log and replay uses.

A stamp is (sec, nanosec); the core takes float seconds. Using the same expression
everywhere makes a logged time column reproduce the nodes' numbers exactly.
"""

import numpy as np

NS_PER_S = 1_000_000_000


def seconds(sec: int, nanosec: int) -> float:
    """Float seconds of a stamp, exactly as the observer node computes it."""
    return sec + nanosec * 1e-9


def seconds_from_ns(ns: int) -> float:
    sec, nanosec = divmod(ns, NS_PER_S)
    return seconds(sec, nanosec)


def seconds_from_ns_array(ns):
    """:func:`seconds_from_ns` over an array of int64 stamps [ns] (the same floats)."""
    sec, nanosec = np.divmod(np.asarray(ns, dtype=np.int64), NS_PER_S)
    return sec + nanosec * 1e-9
