"""A rotor estimator's run of regular samples, compiled: what ``RotorEstimator.process``
does for a sample one period after the last one that is usable and no jump.

Per sample k, from the estimator's state (t_last, t_good, the observer's s, last angle,
last input, the recovery hold's count and flag):

1. the gate (:mod:`..rotor.gate`): t finite, -restart_jump <= t - t_last <= max_gap,
   round((t - t_last) / T) = 1; finite values within the limits (a known bus voltage
   for the electrical power input); the measured speed (in angle mode the angle
   increment since t_good over the time since then) within max_speed_jump of the
   observer's prediction. The first sample that fails any of these ends the run (the
   caller gives it to ``process``, which handles every other case);
2. the observer's correction and prediction (eqs. 13-15, :mod:`.observer`);
3. the inflow (eqs. 16-17, :func:`.coefficients.inflow_rows`), CONVERGING until the
   settling time, and the recovery hold (:mod:`..rotor.recovery`).

The operations on each sample are those of the per-sample path, in its order. Only the
order between samples differs, where nothing depends on it: by blocks of :data:`BLOCK`
samples, the gate and the observer run over the block, then the inflow (of two samples
at a time), then the statuses.
"""

from __future__ import annotations

import math

import numba

from wind_vector_estimator.core.compiled.coefficients import NO_REFCOUNT_JIT, inflow_rows
from wind_vector_estimator.core.compiled.observer import drive_torque, row, update

_OK, _SATURATED, _OUT_OF_RANGE, _STALLED, _REVERSE_FLOW, _CONVERGING = 0, 1, 2, 3, 5, 6

#: Layout of the state vector passed in and out.
STATE = ("t_last", "t_good", "last_angle", "last_input", "hold_since", "hold_flag")
#: Layout of the settings vector.
SETTINGS = ("max_current", "max_speed", "max_gap", "max_speed_jump", "restart_jump",
            "sample_period", "settling_time", "t_init", "recovery", "angle_mode",
            "needs_voltage")
#: Samples per block: the observer runs over a block, then the inflow, then the status
#: (a block's rows stay in the L1 cache between the passes).
BLOCK = 256


@numba.njit(**NO_REFCOUNT_JIT)
def regular_run(k0, t, current, angular_velocity, angle, voltage, state, s, out, status,
                settings, drive, T, hu, hy, W, M, inflow_constants, levels, cubic, cubic_off,
                smooth, smooth_off, guess, guess_off, measured, measured_off, own, pair,
                own_value, pair_value, smoothed, data_gap, max_iterations, tolerance,
                edge_tolerance, hints, new):
    """Process samples k0, k0 + 1, ... while each is regular (see the module docstring);
    returns the index of the first sample not processed. ``state`` (:data:`STATE`), the
    observer state ``s`` and the map's segment ``hints`` are updated in place; ``out``
    (10, n) receives the float fields of RotorEstimate after its status (Q_hat,
    omega_hat, V_p, ...) and ``status`` (n,) the status; ``new`` is scratch of the length
    of ``s``.

    By blocks of :data:`BLOCK` samples: the gate and the observer (which depend on the
    previous sample), then the inflow of each sample (which depends only on its Q_hat and
    omega_hat: :func:`.coefficients.inflow_rows`, two samples at a time), then the status
    with the recovery hold (which depends on the previous status)."""
    t_last, t_good, last_angle, last_input = state[0], state[1], state[2], state[3]
    since, flag = state[4], state[5]
    max_current, max_speed, max_gap, max_jump = settings[0], settings[1], settings[2], \
        settings[3]
    restart_jump, period, settling_time, t_init = settings[4], settings[5], settings[6], \
        settings[7]
    recovery = settings[8]
    angle_mode, needs_voltage = settings[9] != 0.0, settings[10] != 0.0
    order = len(s)
    size = len(t)
    k = k0
    while k < size:
        start = k
        end = min(size, k + BLOCK)
        # 1. gate and observer: Q_hat, omega_hat into out[0], out[1]
        while k < end:
            tk = t[k]
            if not math.isfinite(tk):
                break
            dt = tk - t_last
            steps = dt / period
            # a new run, a gap or a rejected stamp is process()'s (round(steps) == 1 here)
            if dt < -restart_jump or dt > max_gap or not (steps > 0.5 and steps < 1.5):
                break
            i_k, w_k, a_k, v_k = current[k], angular_velocity[k], angle[k], voltage[k]
            a_use = a_k if angle_mode else 0.0
            v_use = v_k if needs_voltage else 1.0
            if not (math.isfinite(i_k) and math.isfinite(w_k) and math.isfinite(a_use)
                    and abs(i_k) <= max_current and abs(w_k) <= max_speed
                    and v_use > 0.0 and math.isfinite(v_use)):
                break
            measured_speed = (a_k - last_angle) / (tk - t_good) if angle_mode else w_k
            if not abs(measured_speed - row(W, order - 2, s)) <= max_jump:
                break
            if angle_mode:
                y = a_k - last_angle
                last_angle = a_k
            else:
                y = w_k
            u = drive_torque(i_k, w_k, v_k, drive)
            omega, q, _ = update(s, new, u, y, T, hu, hy, W, M)
            last_input = u
            t_good = tk
            t_last = tk
            out[0, k], out[1, k] = q, omega
            k += 1
        # 2. the inflow of each sample (its status into status[])
        inflow_rows(out, status, start, k, inflow_constants, levels, cubic, cubic_off,
                    smooth, smooth_off, guess, guess_off, measured, measured_off, own, pair,
                    own_value, pair_value, smoothed, data_gap, max_iterations, tolerance,
                    edge_tolerance, hints)
        # 3. CONVERGING until the settling time, the recovery hold
        for j in range(start, k):
            st = status[j]
            if st != _STALLED and t[j] - t_init < settling_time:
                st = _CONVERGING
            if st in (_SATURATED, _OUT_OF_RANGE, _REVERSE_FLOW):
                since, flag = 0.0, float(st)
            else:
                since += 1.0
                if st == _OK and since <= recovery:
                    st = int(flag)
            status[j] = st
        if k < end:  # a sample that is not regular
            break
    state[0], state[1], state[2], state[3], state[4], state[5] = \
        t_last, t_good, last_angle, last_input, since, flag
    return k
