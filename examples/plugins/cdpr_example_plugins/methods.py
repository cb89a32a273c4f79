"""The two example plugins. Each is a plain ``numba.njit`` function of the signature
cdpr documents for its family (``cdpr_cli.plugins``)."""

import numba
import numpy as np

# status bits of cdpr_cli.allocation.status
STATUS_RESIDUAL = 1  # the wrench is not met
STATUS_OUT_OF_BOUNDS = 4  # a tension lies outside [lo, hi]
STATUS_SINGULAR = 16  # W lost rank


@numba.njit(cache=True)
def nullspace(W, U, lo, hi, ref, out):
    """tau_ref + W^T (W W^T)^-1 (U - W tau_ref), the paper's null-space baseline (bounds
    not enforced), through a Cholesky factorisation of the n x n Gram matrix."""
    n, m = W.shape
    G = np.empty((n, n))
    r = np.empty(n)
    for a in range(n):
        s = U[a]
        for j in range(m):
            s -= W[a, j] * ref[j]
        r[a] = s
        for b in range(a + 1):
            g = 0.0
            for j in range(m):
                g += W[a, j] * W[b, j]
            G[a, b] = g
    for a in range(n):  # G = L L^T in place (lower triangle)
        for b in range(a + 1):
            s = G[a, b]
            for c in range(b):
                s -= G[a, c] * G[b, c]
            if a == b:
                if s <= 0.0:
                    return STATUS_RESIDUAL | STATUS_SINGULAR  # no answer from this method
                G[a, a] = np.sqrt(s)
            else:
                G[a, b] = s / G[b, b]
    for a in range(n):  # solve L y = r, then L^T x = y
        s = r[a]
        for c in range(a):
            s -= G[a, c] * r[c]
        r[a] = s / G[a, a]
    for a in range(n - 1, -1, -1):
        s = r[a]
        for c in range(a + 1, n):
            s -= G[c, a] * r[c]
        r[a] = s / G[a, a]
    status = 0
    for j in range(m):
        t = ref[j]
        for a in range(n):
            t += W[a, j] * r[a]
        out[j] = t
        if not lo[j] <= t <= hi[j]:
            status = STATUS_OUT_OF_BOUNDS
    return status


@numba.njit(cache=True)
def pd(pose, vel, ref_pose, ref_vel, ref_acc, params, a_out):
    """Feed-forward plus PD on every DOF: a = Xdd_d - Kd e_dot - Kp e (params = [Kp, Kd])."""
    kp, kd = params[0], params[1]
    for i in range(pose.shape[0]):
        a_out[i] = ref_acc[i] - kd * (vel[i] - ref_vel[i]) - kp * (pose[i] - ref_pose[i])
