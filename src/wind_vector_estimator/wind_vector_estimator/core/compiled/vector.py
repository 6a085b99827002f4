"""The linear vector fusion (w = 1, psi = 0 for every rotor), compiled: one sample after
the other, the arithmetic of :mod:`..fusion.vector` (its docstring has the equations).

Per sample, with the rotors used now (status OK) and x_i = sigma_i w_i a_i::

    R = lambda R + (1 - lambda) eps I + sum_i w_i a_i a_i'      S = lambda S + sum_i w_i z_i a_i
    D = lambda D + sum_i w_i (z_i - a_i . q_prev) a_i
    V_S = lambda^2 V_S + lambda sum_i rho_i (c_i x_i' + x_i c_i') + sum_i x_i x_i'
    c_i = lambda rho_i c_i + x_i       m_i = lambda m_i + mu_i w_i a_i
    q = R^-1 S     Cov q = R^-1 (V_S + M R_m M') R^-1 (+ d d' where the lag d = R^-1 D
    fails the gate d' (2 Cov q + floor)^-1 d <= LAG_GATE)

R^-1 through its Cholesky factor R = L L' (backward stable as LAPACK's, also for the badly
conditioned R of rotors that observe only a plane)::

    l00 = sqrt(r00)   l10 = r01 / l00   l20 = r02 / l00
    l11 = sqrt(r11 - l10^2)   l21 = (r12 - l20 l10) / l11   l22 = sqrt(r22 - l20^2 - l21^2)
    R^-1 = L^-T L^-1

and the lag test's (2 Cov q + floor)^-1 by cofactors (2 Cov q may be indefinite by
rounding where a direction is unobserved). A sample with no rotor
used keeps R, S, D, V_S and m, moves the noise memories on (c_i = rho_i c_i) and holds
the last numbers (DEGRADED, or INVALID when no rotor has any information). The outputs
(:meth:`..fusion.vector.VectorFusion._publish`): the observed part of q and Cov q, the
unobserved directions (the projector U of each sample's used rotors, and the rank they
span, from a table by the mask of those rotors) at 1e6; speed, airflow angle in the
plane (b, p), azimuth, elevation and their variances; PARTIAL and NO_AIRFLOW as there.

The kernel allocates nothing (:data:`.coefficients.NO_REFCOUNT_JIT`): the caller gives
the state, the table, the outputs and the scratch arrays.
"""

from __future__ import annotations

import math

import numba

from wind_vector_estimator.core.compiled.coefficients import NO_REFCOUNT_JIT

UNOBSERVED = 1.0e6
LAG_GATE = 14.0
MIN_VARIANCE = 1e-8
# WindStatus values (core.status)
_OK, _NO_AIRFLOW, _DEGRADED, _INVALID, _PARTIAL = 0, 1, 2, 4, 5


@numba.njit(**NO_REFCOUNT_JIT)
def _cholesky_inverse(M, out):
    """out = M^-1 = L^-T L^-1 of positive definite 3x3 M; returns L's entries."""
    l00 = math.sqrt(M[0, 0])
    l10, l20 = M[0, 1] / l00, M[0, 2] / l00
    l11 = math.sqrt(M[1, 1] - l10 * l10)
    l21 = (M[1, 2] - l20 * l10) / l11
    l22 = math.sqrt(M[2, 2] - l20 * l20 - l21 * l21)
    a, d, f = 1.0 / l00, 1.0 / l11, 1.0 / l22
    b = -l10 * a * d
    e = -l21 * d * f
    c = -(l20 * a + l21 * b) * f
    out[0, 0] = a * a + b * b + c * c
    out[0, 1] = out[1, 0] = b * d + c * e
    out[0, 2] = out[2, 0] = c * f
    out[1, 1] = d * d + e * e
    out[1, 2] = out[2, 1] = e * f
    out[2, 2] = f * f
    return l00, l10, l20, l11, l21, l22


@numba.njit(**NO_REFCOUNT_JIT)
def _cholesky_solve(L, b, x):
    """x = M^-1 b by the two triangular solves with M's factor L."""
    l00, l10, l20, l11, l21, l22 = L
    y0 = b[0] / l00
    y1 = (b[1] - l10 * y0) / l11
    y2 = (b[2] - l20 * y0 - l21 * y1) / l22
    x[2] = y2 / l22
    x[1] = (y1 - l21 * x[2]) / l11
    x[0] = (y0 - l10 * x[1] - l20 * x[2]) / l00


@numba.njit(**NO_REFCOUNT_JIT)
def _quadratic(g, C):
    """g' C g of a 3x3 C."""
    total = 0.0
    for i in range(3):
        row = 0.0
        for j in range(3):
            row = row + C[i, j] * g[j]
        total = total + g[i] * row
    return total


@numba.njit(**NO_REFCOUNT_JIT)
def _direction(v, C, H, hidden, g):
    """(azimuth, elevation, their variances) of the air's direction u = -v / |v| from the
    observed covariance C and, if ``hidden``, the unobserved part H added (capped), as
    base.direction (``g``: scratch for the gradients)."""
    qx, qy, qz = -v[0], -v[1], -v[2]
    h2 = qx * qx + qy * qy
    r2 = h2 + qz * qz
    if h2 <= 1e-12:
        el = (math.copysign(0.5 * math.pi, qz) if r2 > 1e-12 else 0.0)
        return 0.0, el, UNOBSERVED, UNOBSERVED
    h = math.sqrt(h2)
    g[0], g[1], g[2] = -qy / h2, qx / h2, 0.0
    var_az = min(_quadratic(g, C), UNOBSERVED)
    if hidden:
        var_az = min(var_az + min(_quadratic(g, H), UNOBSERVED), UNOBSERVED)
    g[0], g[1], g[2] = -qx * qz / (h * r2), -qy * qz / (h * r2), h / r2
    var_el = min(_quadratic(g, C), UNOBSERVED)
    if hidden:
        var_el = min(var_el + min(_quadratic(g, H), UNOBSERVED), UNOBSERVED)
    return math.atan2(qy, qx), math.atan2(qz, h), var_az, var_el


@numba.njit(**NO_REFCOUNT_JIT)
def _product(X, Y, out):
    """out = X Y of 3x3 matrices."""
    for a in range(3):
        for b in range(3):
            out[a, b] = X[a, 0] * Y[0, b] + X[a, 1] * Y[1, b] + X[a, 2] * Y[2, b]


#: Scratch of :func:`run`: 3x3 matrices (WORK_MATRICES, 3, 3), 3-vectors
#: (WORK_VECTORS, 3), per-rotor numbers (WORK_ROTOR_ROWS, N).
WORK_MATRICES, WORK_VECTORS, WORK_ROTOR_ROWS = 10, 5, 2


@numba.njit(**NO_REFCOUNT_JIT)
def _slot(mask, known, count, hint):
    """Index of ``mask`` among known[:count], trying ``hint`` first; -1 if absent."""
    if hint >= 0 and known[hint] == mask:
        return hint
    for j in range(count):
        if known[j] == mask:
            return j
    return -1


@numba.njit(**NO_REFCOUNT_JIT)
def run(start, status, z, var, noise_var, mu, rho, measured, unusable, A, r_model, lam, eps,
        q, R, S, VS, c, m, D, known, ranks, projectors, count, geometry_rank, dead_zone,
        plane, held, work, vectors, rotor_work, use,
        o_status, o_mask, o_speed, o_angle, o_vel, o_cov, o_var_v, o_var_a, o_az, o_el,
        o_var_az, o_var_el):
    """The samples k >= ``start`` of arrays (N, n) (rotor i's samples in row i) in turn (see
    the module docstring; ``r_model``: the rotors' model-error correlation r of R_m); the
    state q, R, S, VS, c, m, D updated in place. The unobserved directions of the used
    rotors ``mask`` (bit i: rotor i) come from a table: known[j] a mask, ranks[j] the
    rank its rotors span, projectors[j] (3, 3) the projector U on the directions they do
    not, for j < ``count``. ``plane`` (2, 3) the basis (b, p) of the angle's plane, or
    (0, 3) for none; ``held`` the speed, angle, velocity (3), azimuth and elevation of the
    sample before (for held ones), updated in place; ``work``, ``vectors``,
    ``rotor_work`` (:data:`WORK_MATRICES`, ... rows) and ``use`` (N,) scratch; the outputs
    o_* (n, ...) written. Returns n, or the first sample whose mask is not in the table
    (nothing of it done: add its mask and call again from there)."""
    N, n = status.shape
    Rinv, cov, inner, tmp, full = work[0], work[1], work[2], work[3], work[4]
    T, Tinv, P, H, cov_o = work[5], work[6], work[7], work[8], work[9]
    lag, qp, vel, g, msum = vectors[0], vectors[1], vectors[2], vectors[3], vectors[4]
    x, w = rotor_work[0], rotor_work[1]
    slot = -1
    for k in range(start, n):
        mask = 0
        for i in range(N):
            use[i] = measured[status[i, k]]
            if use[i]:
                mask |= 1 << i
        if mask != 0:
            slot = _slot(mask, known, count, slot)
            if slot < 0:
                return k
        if mask == 0:
            for i in range(N):
                for j in range(3):
                    c[i, j] = rho[i, k] * c[i, j]
            every = True
            for i in range(N):
                every = every and unusable[status[i, k]]
            o_status[k] = _INVALID if every else _DEGRADED
            o_mask[k] = 0
            o_speed[k], o_angle[k] = held[0], held[1]
            o_vel[k, 0], o_vel[k, 1], o_vel[k, 2] = held[2], held[3], held[4]
            o_az[k], o_el[k] = held[5], held[6]
            for j in range(9):
                o_cov[k, j] = UNOBSERVED if j % 4 == 0 else 0.0
            o_var_v[k] = o_var_a[k] = o_var_az[k] = o_var_el[k] = UNOBSERVED
            continue
        U = projectors[slot]
        rank = ranks[slot]
        # the rows of the used rotors
        for i in range(N):
            if use[i]:
                w[i] = 1.0 / max(var[i, k], MIN_VARIANCE)
                x[i] = math.sqrt(noise_var[i, k]) * w[i]
            else:
                w[i] = 0.0
                x[i] = 0.0
        # the sums over the used rotors, rotor by rotor (each sum in the rotors' order):
        # S, D (index a), R, C X' + X C' (with the noise memories before this sample),
        # X X' (entries ab = 00, 01, 02, 11, 12, 22)
        s0 = s1 = s2 = d0 = d1 = d2 = 0.0
        r00 = r01 = r02 = r11 = r12 = r22 = 0.0
        x00 = x01 = x02 = x11 = x12 = x22 = 0.0
        v00 = v01 = v02 = v11 = v12 = v22 = 0.0
        for i in range(N):
            if not use[i]:
                continue
            a0, a1, a2 = A[i, 0], A[i, 1], A[i, 2]
            c0, c1, c2 = c[i, 0], c[i, 1], c[i, 2]
            wi, xi, zi = w[i], x[i], z[i, k]
            wz = wi * zi
            e = wi * (zi - (a0 * q[0] + a1 * q[1] + a2 * q[2]))
            s0 += wz * a0
            s1 += wz * a1
            s2 += wz * a2
            d0 += e * a0
            d1 += e * a1
            d2 += e * a2
            w0, w1, w2 = wi * a0, wi * a1, wi * a2
            r00 += w0 * a0
            r01 += w0 * a1
            r02 += w0 * a2
            r11 += w1 * a1
            r12 += w1 * a2
            r22 += w2 * a2
            rx = rho[i, k] * xi
            x00 += rx * (c0 * a0 + c0 * a0)
            x01 += rx * (c0 * a1 + c1 * a0)
            x02 += rx * (c0 * a2 + c2 * a0)
            x11 += rx * (c1 * a1 + c1 * a1)
            x12 += rx * (c1 * a2 + c2 * a1)
            x22 += rx * (c2 * a2 + c2 * a2)
            xx = xi * xi
            y0, y1, y2 = xx * a0, xx * a1, xx * a2
            v00 += y0 * a0
            v01 += y0 * a1
            v02 += y0 * a2
            v11 += y1 * a1
            v12 += y1 * a2
            v22 += y2 * a2
        S[0], S[1], S[2] = lam * S[0] + s0, lam * S[1] + s1, lam * S[2] + s2
        D[0], D[1], D[2] = lam * D[0] + d0, lam * D[1] + d1, lam * D[2] + d2
        prior = (1.0 - lam) * eps
        R[0, 0] = lam * R[0, 0] + prior + r00
        R[1, 1] = lam * R[1, 1] + prior + r11
        R[2, 2] = lam * R[2, 2] + prior + r22
        R[0, 1] = R[1, 0] = lam * R[0, 1] + r01
        R[0, 2] = R[2, 0] = lam * R[0, 2] + r02
        R[1, 2] = R[2, 1] = lam * R[1, 2] + r12
        lam2 = lam * lam
        VS[0, 0] = lam2 * VS[0, 0] + lam * x00 + v00
        VS[1, 1] = lam2 * VS[1, 1] + lam * x11 + v11
        VS[2, 2] = lam2 * VS[2, 2] + lam * x22 + v22
        VS[0, 1] = VS[1, 0] = lam2 * VS[0, 1] + lam * x01 + v01
        VS[0, 2] = VS[2, 0] = lam2 * VS[0, 2] + lam * x02 + v02
        VS[1, 2] = VS[2, 1] = lam2 * VS[1, 2] + lam * x12 + v12
        # the memories, then sum_i m_i and sum_i m_i m_i' (entries 00, 01, 02, 11, 12, 22)
        ms0 = ms1 = ms2 = 0.0
        o00 = o01 = o02 = o11 = o12 = o22 = 0.0
        for i in range(N):
            for j in range(3):
                c[i, j] = lam * rho[i, k] * c[i, j] + x[i] * A[i, j]
                m[i, j] = lam * m[i, j] + (mu[i, k] * w[i] * A[i, j] if use[i] else 0.0)
            m0, m1, m2 = m[i, 0], m[i, 1], m[i, 2]
            ms0 += m0
            ms1 += m1
            ms2 += m2
            o00 += m0 * m0
            o01 += m0 * m1
            o02 += m0 * m2
            o11 += m1 * m1
            o12 += m1 * m2
            o22 += m2 * m2
        msum[0], msum[1], msum[2] = ms0, ms1, ms2
        L = _cholesky_inverse(R, Rinv)
        _cholesky_solve(L, S, q)
        # Cov q = R^-1 (V_S + M R_m M') R^-1, symmetrised; with R_m = (1 - r) I + r 1 1':
        # M R_m M' = (1 - r) sum_i m_i m_i' + r (sum_i m_i)(sum_i m_i)'
        own = (o00, o01, o02, o01, o11, o12, o02, o12, o22)
        for a in range(3):
            for b in range(3):
                inner[a, b] = VS[a, b] + ((1.0 - r_model) * own[3 * a + b]
                                          + r_model * msum[a] * msum[b])
        _product(Rinv, inner, tmp)
        _product(tmp, Rinv, full)
        for a in range(3):
            for b in range(3):
                cov[a, b] = 0.5 * (full[a, b] + full[b, a])
        for a in range(3):
            lag[a] = Rinv[a, 0] * D[0] + Rinv[a, 1] * D[1] + Rinv[a, 2] * D[2]
        for a in range(3):
            for b in range(3):
                T[a, b] = 2.0 * cov[a, b]
            T[a, a] += MIN_VARIANCE
        c00 = T[1, 1] * T[2, 2] - T[1, 2] * T[1, 2]
        c01 = T[0, 2] * T[1, 2] - T[0, 1] * T[2, 2]
        c02 = T[0, 1] * T[1, 2] - T[0, 2] * T[1, 1]
        det = T[0, 0] * c00 + T[0, 1] * c01 + T[0, 2] * c02
        Tinv[0, 0], Tinv[0, 1], Tinv[0, 2] = c00 / det, c01 / det, c02 / det
        Tinv[1, 0], Tinv[2, 0] = Tinv[0, 1], Tinv[0, 2]
        Tinv[1, 1] = (T[0, 0] * T[2, 2] - T[0, 2] * T[0, 2]) / det
        Tinv[1, 2] = Tinv[2, 1] = (T[0, 1] * T[0, 2] - T[0, 0] * T[1, 2]) / det
        Tinv[2, 2] = (T[0, 0] * T[1, 1] - T[0, 1] * T[0, 1]) / det
        if _quadratic(lag, Tinv) > LAG_GATE:
            for a in range(3):
                for b in range(3):
                    cov[a, b] += lag[a] * lag[b]
        # outputs: the observed part, the unobserved directions at 1e6
        hidden = rank < 3
        if hidden:
            for a in range(3):
                for b in range(3):
                    P[a, b] = (1.0 if a == b else 0.0) - U[a, b]
                    H[a, b] = UNOBSERVED * U[a, b]
            _product(P, cov, tmp)
            _product(tmp, P, cov_o)
            for a in range(3):
                qp[a] = q[a] - (U[a, 0] * q[0] + U[a, 1] * q[1] + U[a, 2] * q[2])
        else:
            for a in range(3):
                qp[a] = q[a]
                for b in range(3):
                    cov_o[a, b] = cov[a, b]
                    H[a, b] = 0.0
        for a in range(3):
            for b in range(3):
                o_cov[k, 3 * a + b] = cov_o[a, b] + H[a, b]
        speed = math.sqrt(qp[0] * qp[0] + qp[1] * qp[1] + qp[2] * qp[2])
        for a in range(3):
            vel[a] = -qp[a]
        if speed > 0.0:
            for a in range(3):
                g[a] = qp[a] / speed
            var_v = min(_quadratic(g, cov_o) + _quadratic(g, H), UNOBSERVED)
        else:
            var_v = UNOBSERVED
        alpha, var_a = 0.0, UNOBSERVED
        if plane.shape[0] == 2:
            px = qp[0] * plane[0, 0] + qp[1] * plane[0, 1] + qp[2] * plane[0, 2]
            py = qp[0] * plane[1, 0] + qp[1] * plane[1, 1] + qp[2] * plane[1, 2]
            r2 = px * px + py * py
            if r2 >= 1e-12:
                for a in range(3):
                    g[a] = (-py * plane[0, a] + px * plane[1, a]) / r2
                alpha = math.atan2(py, px)
                var_a = min(_quadratic(g, cov_o) + _quadratic(g, H), UNOBSERVED)
        az, el, var_az, var_el = _direction(vel, cov_o, H, hidden, g)
        st = _OK
        if rank < geometry_rank:
            st, var_v = _PARTIAL, UNOBSERVED
        elif speed <= dead_zone:
            st = _NO_AIRFLOW
            var_a = var_az = var_el = UNOBSERVED
        o_status[k], o_mask[k] = st, mask
        o_speed[k], o_angle[k] = speed, alpha
        o_vel[k, 0], o_vel[k, 1], o_vel[k, 2] = vel[0], vel[1], vel[2]
        o_var_v[k], o_var_a[k] = var_v, var_a
        o_az[k], o_el[k], o_var_az[k], o_var_el[k] = az, el, var_az, var_el
        held[0], held[1], held[2], held[3], held[4] = speed, alpha, vel[0], vel[1], vel[2]
        held[5], held[6] = az, el
    return n
