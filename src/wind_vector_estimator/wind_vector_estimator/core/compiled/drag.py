"""The drag force of the air on the body and its covariance (eqs. D1-D3), compiled.

Row by row, the arithmetic of :mod:`..vehicle.drag` (its docstring has the equations):
g0 = |v| v, the force K g0 (eq. D1); the mean square error of K g(v) for v ~ N(v, S)
by eq. D2 where |v|^2 >= ratio tr S and |v| > 0, else by eq. D3 over the antithetic
pairs v +- w_s, w_s = S^(1/2) z_s; K MSE K; capped as :func:`..vehicle.covariance.capped`
(D C D, D = diag(min(1, sqrt(cap / C_ii))), the capped variances set to the cap).

S^(1/2) is the symmetric root V diag(sqrt(max(lambda, 0))) V' of (S + S') / 2, the
eigen-decomposition by cyclic Jacobi rotations (:func:`symmetric_root`): the one root
that does not depend on the eigenvectors' signs or on the basis of a repeated
eigenvalue, so every machine (and the numpy reference, through LAPACK's eigh) has the
same points, to rounding. A rotation of the pair (p, q) (Rutishauser's form, t = tan of the angle
that zeroes a_pq, the smaller root)::

    theta = (a_qq - a_pp) / (2 a_pq),  t = sign(theta) / (|theta| + sqrt(theta^2 + 1))
    c = 1 / sqrt(t^2 + 1),  s = t c,  tau = s / (1 + c)
    a_pp -= t a_pq,  a_qq += t a_pq,  a_pq = 0
    a_rp, a_rq = a_rp - s (a_rq + tau a_rp), a_rq + s (a_rp - tau a_rq)   (r the third)

and the same on the columns p, q of V. An off-diagonal a_pq is left (set to 0) once
|a_pq| <= u sqrt(|a_pp a_qq|) (u = 2^-53, the unit roundoff: it no longer changes the
eigenvalues, relatively); the sweeps end when one rotates nothing (3 to 5 sweeps, at
most :data:`SWEEPS`). It agrees with numpy's eigh-based root to rounding times the root's
own conditioning: about eps sqrt(lambda_max / lambda_min) relative (1e-15 to 1e-12 for
the covariances of a fusion; for a singular S, whose zero eigenvalues any solver returns
as +-eps lambda_max, up to sqrt(eps) ~ 1e-8), which is what two correct eigen-solvers
differ by; the kernel itself gives the same bits on every run (IEEE operations in a
fixed order, no fastmath), online and offline.

The kernels allocate nothing (:data:`.coefficients.NO_REFCOUNT_JIT`): the caller gives
the outputs and a scratch array.
"""

from __future__ import annotations

import math

import numba

from wind_vector_estimator.core.compiled.coefficients import NO_REFCOUNT_JIT

#: At most this many Jacobi sweeps (the 3x3 rotations converge quadratically: 3 to 5).
SWEEPS = 30
#: The unit roundoff 2^-53.
_U = 2.0 ** -53
# matrices of the scratch array: Jacobi's A and V (J S in eq. D2), the root, H_k S (3), S,
# H_k (3)
_A, _V, _R, _HS, _S, _H = 0, 1, 2, 3, 6, 7
#: The shape of the kernels' scratch array of 3x3 matrices.
WORK_SHAPE = (10, 3, 3)
#: Rows of the kernels' scratch array per pair of points (``pairs``, (PAIR_ROWS, P)).
PAIR_ROWS = 7


@numba.njit(**NO_REFCOUNT_JIT)
def _rotate(work, p, q, r):
    """One Jacobi rotation zeroing a[p, q] of a = work[0] (symmetric, both triangles
    kept), v = work[1] rotated alike; returns whether it rotated."""
    apq = work[_A, p, q]
    app, aqq = work[_A, p, p], work[_A, q, q]
    if not abs(apq) > _U * math.sqrt(abs(app) * abs(aqq)):
        work[_A, p, q] = work[_A, q, p] = 0.0
        return False
    theta = (aqq - app) / (2.0 * apq)
    if abs(theta) > 1e150:   # theta^2 would overflow: t = 1 / (2 theta) to rounding
        t = 0.5 / theta
    else:
        t = 1.0 / (abs(theta) + math.sqrt(theta * theta + 1.0))
        if theta < 0.0:
            t = -t
    c = 1.0 / math.sqrt(t * t + 1.0)
    s = t * c
    tau = s / (1.0 + c)
    work[_A, p, p] = app - t * apq
    work[_A, q, q] = aqq + t * apq
    work[_A, p, q] = work[_A, q, p] = 0.0
    arp, arq = work[_A, r, p], work[_A, r, q]
    work[_A, r, p] = work[_A, p, r] = arp - s * (arq + tau * arp)
    work[_A, r, q] = work[_A, q, r] = arq + s * (arp - tau * arq)
    for i in range(3):
        vip, viq = work[_V, i, p], work[_V, i, q]
        work[_V, i, p] = vip - s * (viq + tau * vip)
        work[_V, i, q] = viq + s * (vip - tau * viq)
    return True


@numba.njit(**NO_REFCOUNT_JIT)
def symmetric_root(work):
    """work[2] = S^(1/2) = V diag(sqrt(max(lambda, 0))) V' of the symmetric part of the
    3x3 S in work[6] (cyclic Jacobi, see the module docstring); work[0] and work[1] are
    scratch (the eigenvalues end on work[0]'s diagonal, the eigenvectors in work[1]'s
    columns). A non-finite S gives a NaN root."""
    finite = True
    for i in range(3):
        for j in range(3):
            work[_A, i, j] = 0.5 * (work[_S, i, j] + work[_S, j, i])
            work[_V, i, j] = 1.0 if i == j else 0.0
            finite = finite and math.isfinite(work[_S, i, j])
    if not finite:
        for i in range(3):
            for j in range(3):
                work[_R, i, j] = math.nan
        return
    for _ in range(SWEEPS):
        rotated = _rotate(work, 0, 1, 2)
        rotated = _rotate(work, 0, 2, 1) or rotated
        rotated = _rotate(work, 1, 2, 0) or rotated
        if not rotated:
            break
    r0 = math.sqrt(max(work[_A, 0, 0], 0.0))
    r1 = math.sqrt(max(work[_A, 1, 1], 0.0))
    r2 = math.sqrt(max(work[_A, 2, 2], 0.0))
    for i in range(3):
        for j in range(i, 3):
            work[_R, i, j] = work[_R, j, i] = (
                work[_V, i, 0] * r0 * work[_V, j, 0] + work[_V, i, 1] * r1 * work[_V, j, 1]
                + work[_V, i, 2] * r2 * work[_V, j, 2])




@numba.njit(**NO_REFCOUNT_JIT)
def _second_order(v0, v1, v2, s, work, out, row):
    """Eq. D2 without K into out[row] (3, 3): v = (v0, v1, v2), S in work[6], s = |v|
    > 0 (H_k into work[7 + k], then H_k S into work[3 + k])."""
    vel = (v0, v1, v2)
    s3 = s * s * s
    for i in range(3):
        for m in range(3):
            # the v_k (d_im / s - v_i v_m / s^3) part of H_k[i, m]
            common = (1.0 / s if i == m else 0.0) - vel[i] * vel[m] / s3
            for k in range(3):
                work[_H + k, i, m] = vel[k] * common
    for k in range(3):   # + (v_i d_mk + v_m d_ik) / s
        for i in range(3):
            work[_H + k, i, k] += vel[i] / s
            work[_H + k, k, i] += vel[i] / s
    for k in range(3):
        for i in range(3):
            for j in range(3):
                work[_HS + k, i, j] = (work[_H + k, i, 0] * work[_S, 0, j]
                                       + work[_H + k, i, 1] * work[_S, 1, j]
                                       + work[_H + k, i, 2] * work[_S, 2, j])
    # J S, J_ki = s d_ki + v_k v_i / s (into work[0], free in this branch)
    for k in range(3):
        for j in range(3):
            acc = 0.0
            for i in range(3):
                acc += ((s if i == k else 0.0) + vel[k] * vel[i] / s) * work[_S, i, j]
            work[_A, k, j] = acc
    for k in range(3):
        bk = 0.5 * (work[_HS + k, 0, 0] + work[_HS + k, 1, 1] + work[_HS + k, 2, 2])
        for m in range(k, 3):
            tr = 0.0
            for i in range(3):
                for j in range(3):
                    tr += work[_HS + k, i, j] * work[_HS + m, j, i]
            bm = 0.5 * (work[_HS + m, 0, 0] + work[_HS + m, 1, 1] + work[_HS + m, 2, 2])
            jsj = 0.0   # (J S J')_km
            for j in range(3):
                jsj += work[_A, k, j] * ((s if j == m else 0.0) + vel[m] * vel[j] / s)
            out[row, k, m] = out[row, m, k] = jsj + 0.5 * tr + bk * bm


@numba.njit(**NO_REFCOUNT_JIT)
def _over_points(v0, v1, v2, g0, g1, g2, half, work, pairs, out, row):
    """Eq. D3 without K into out[row] (3, 3): the sums over the pairs v +- w_s,
    w_s = S^(1/2) z_s (the root in work[2], ``half`` (3, P) the z_s), as
    ``..vehicle.drag._over_points``. First per pair (a loop the compiler vectorises)
    w_s, s+^2 + s-^2, s+^2 - s-^2 and s+ - s-, s+ + s- into ``pairs`` (7, P), then the sums
    (in order: no reassociation)."""
    vv = v0 * v0 + v1 * v1 + v2 * v2
    r00, r01, r02 = work[_R, 0, 0], work[_R, 0, 1], work[_R, 0, 2]
    r10, r11, r12 = work[_R, 1, 0], work[_R, 1, 1], work[_R, 1, 2]
    r20, r21, r22 = work[_R, 2, 0], work[_R, 2, 1], work[_R, 2, 2]
    P = half.shape[1]
    for n in range(P):
        z0, z1, z2 = half[0, n], half[1, n], half[2, n]
        w0 = r00 * z0 + r01 * z1 + r02 * z2
        w1 = r10 * z0 + r11 * z1 + r12 * z2
        w2 = r20 * z0 + r21 * z1 + r22 * z2
        vw = v0 * w0 + v1 * w1 + v2 * w2
        base = vv + (w0 * w0 + w1 * w1 + w2 * w2)
        plus2 = base + 2.0 * vw
        minus2 = base - 2.0 * vw
        minus2 = minus2 if minus2 > 0.0 else 0.0
        plus, minus = math.sqrt(plus2), math.sqrt(minus2)
        pairs[0, n], pairs[1, n], pairs[2, n] = w0, w1, w2
        pairs[3, n] = plus2 + minus2
        pairs[4, n] = plus2 - minus2
        pairs[5, n] = plus - minus
        pairs[6, n] = plus + minus
    a2 = a1 = 0.0
    b20 = b21 = b22 = b10 = b11 = b12 = 0.0
    c00 = c01 = c02 = c11 = c12 = c22 = 0.0
    for n in range(P):
        w0, w1, w2 = pairs[0, n], pairs[1, n], pairs[2, n]
        e2, d2, d1 = pairs[3, n], pairs[4, n], pairs[5, n]
        a2 += e2
        a1 += pairs[6, n]
        b20 += d2 * w0
        b21 += d2 * w1
        b22 += d2 * w2
        b10 += d1 * w0
        b11 += d1 * w1
        b12 += d1 * w2
        e0, e1 = e2 * w0, e2 * w1
        c00 += e0 * w0
        c01 += e0 * w1
        c02 += e0 * w2
        c11 += e1 * w1
        c12 += e1 * w2
        c22 += e2 * w2 * w2
    vel, g, b2, b1 = (v0, v1, v2), (g0, g1, g2), (b20, b21, b22), (b10, b11, b12)
    c = ((c00, c01, c02), (c01, c11, c12), (c02, c12, c22))
    M = 2.0 * P
    for i in range(3):
        for j in range(i, 3):
            total = (a2 * (vel[i] * vel[j]) - a1 * (vel[i] * g[j] + g[i] * vel[j])
                     + M * (g[i] * g[j]) + (vel[i] * b2[j] + b2[i] * vel[j])
                     - (g[i] * b1[j] + b1[i] * g[j]) + c[i][j])
            out[row, i, j] = out[row, j, i] = total / M


@numba.njit(**NO_REFCOUNT_JIT)
def drag_kernel(velocity, covariance, k, half, ratio, cap, work, pairs, force, out):
    """``DragModel.force`` into ``force`` (M, 3) [N] and ``out`` (M, 3, 3) [N^2] of
    ``velocity`` (M, 3) [m/s] and ``covariance`` (M, 9) row-major [m^2/s^2]: ``k`` (3,)
    = rho c / 2, ``half`` (3, P) the first half of the standard points of eq. D3,
    ``ratio`` the switch to eq. D2 (|v|^2 >= ratio tr S), ``cap`` the unobserved
    variance, ``work`` (:data:`WORK_SHAPE`) and ``pairs`` (:data:`PAIR_ROWS`, P) scratch.
    A row whose force is not finite gets 0 N, and it or a row whose covariance is not
    finite ``cap`` I."""
    for row in range(velocity.shape[0]):
        v0, v1, v2 = velocity[row, 0], velocity[row, 1], velocity[row, 2]
        speed2 = v0 * v0 + v1 * v1 + v2 * v2
        speed = math.sqrt(speed2)
        g0, g1, g2 = speed * v0, speed * v1, speed * v2
        for i in range(3):
            for j in range(3):
                work[_S, i, j] = covariance[row, 3 * i + j]
        trace = work[_S, 0, 0] + work[_S, 1, 1] + work[_S, 2, 2]
        if speed2 >= ratio * trace and speed2 > 0.0:
            _second_order(v0, v1, v2, speed, work, out, row)
        else:
            symmetric_root(work)
            _over_points(v0, v1, v2, g0, g1, g2, half, work, pairs, out, row)
        force[row, 0], force[row, 1], force[row, 2] = k[0] * g0, k[1] * g1, k[2] * g2
        over = False
        for i in range(3):
            for j in range(3):
                out[row, i, j] = out[row, i, j] * k[i] * k[j]
            over = over or out[row, i, i] > cap
        if over:   # covariance.capped: D C D, D = diag(min(1, sqrt(cap / C_ii)))
            d0, d1, d2 = (math.sqrt(cap / out[row, 0, 0]) if out[row, 0, 0] > cap else 1.0,
                          math.sqrt(cap / out[row, 1, 1]) if out[row, 1, 1] > cap else 1.0,
                          math.sqrt(cap / out[row, 2, 2]) if out[row, 2, 2] > cap else 1.0)
            d = (d0, d1, d2)
            for i in range(3):
                for j in range(3):
                    if i == j:
                        out[row, i, i] = cap if out[row, i, i] > cap else out[row, i, i]
                    else:
                        out[row, i, j] = out[row, i, j] * d[i] * d[j]
        # numbers that are not finite (the fusion gives none): force 0, it or a covariance
        # not finite the unobserved variance (as ..vehicle.drag.DragModel._kernel says)
        finite_f = (math.isfinite(force[row, 0]) and math.isfinite(force[row, 1])
                    and math.isfinite(force[row, 2]))
        finite = finite_f
        for i in range(3):
            for j in range(3):
                finite = finite and math.isfinite(out[row, i, j])
        if not finite_f:
            force[row, 0] = force[row, 1] = force[row, 2] = 0.0
        if not finite:
            for i in range(3):
                for j in range(3):
                    out[row, i, j] = cap if i == j else 0.0


@numba.njit(**NO_REFCOUNT_JIT)
def repeats(velocity, covariance, fresh):
    """fresh[k] = False where row k of ``velocity`` (M, 3) and ``covariance`` (M, 9) equals
    row k - 1 (every entry ==: a held sample), else True; returns how many are fresh."""
    count = 0
    for k in range(velocity.shape[0]):
        same = k > 0
        if same:
            for j in range(3):
                same = same and velocity[k, j] == velocity[k - 1, j]
            for j in range(9):
                same = same and covariance[k, j] == covariance[k - 1, j]
        fresh[k] = not same
        count += not same
    return count
