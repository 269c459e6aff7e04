"""Outputs of a free linear structure, O (K + i w D - w^2 M)^-1 B, on many frequencies from one
eigen-decomposition instead of one LU per frequency.

The free vehicle has rigid-body modes (K phi = D phi = 0): in first-order form they are a
defective (Jordan) eigenvalue at 0, which no eigenvector basis resolves.  They are split off
exactly: with Phi_r an M-orthonormal basis of the null space of K and Phi_f an M-orthogonal
complement, the blocks decouple (K, D, M symmetric) and

    q = Phi_r Phi_r^T B F / (-w^2) + Phi_f (K_f + i w D_f - w^2 M_f)^-1 Phi_f^T B F.

The flexible part is diagonalised in first-order form, x = [q_f; q_f'], A = [[0, I],
[-M_f^-1 K_f, -M_f^-1 D_f]] = V diag(lambda) V^-1, so that each frequency costs one diagonal
scaling:  O_f (i w - A)^-1 b  =  L diag(1 / (i w - lambda)) R.  A complex (hysteretic) K is
allowed: the pencil is constant, so the resolvent is exact at every frequency (Tisseur &
Meerbergen, SIAM Review 43(2) 2001, §3).

:func:`spectral_outputs` checks itself against direct solves at three frequencies and returns
None when the decomposition is not accurate (singular M, non-decoupling damping,
ill-conditioned eigenvectors): the caller then solves frequency by frequency.
"""
from __future__ import annotations

import numpy as np
import scipy.linalg as sla

CHECK_TOLERANCE = 1e-8        # relative: largest output error over the largest output
NULL_RCOND = 1e-10            # singular values of K below this times the largest are rigid-body modes


def direct_outputs(M, D, K, B, O, w: np.ndarray) -> np.ndarray:
    """O (K + i w D - w^2 M)^-1 B at each circular frequency w [rad/s]: [len(w), n_out, n_in]."""
    Z = K[None] + 1j * w[:, None, None] * D[None] - (w ** 2)[:, None, None] * M[None]
    return O @ np.linalg.solve(Z, np.broadcast_to(B, (len(w),) + B.shape))


class SpectralOutputs:
    """The decomposition of one structure for outputs O and inputs B (see the module text)."""

    def __init__(self, M, D, K, B, O):
        n = M.shape[0]
        real_K = np.vstack([K.real, K.imag]) if np.iscomplexobj(K) else K
        Phi_r = sla.null_space(real_K, rcond=NULL_RCOND)
        if Phi_r.shape[1]:
            Phi_r = Phi_r @ np.linalg.inv(np.linalg.cholesky(Phi_r.T @ M @ Phi_r)).T   # M-orthonormal
            Phi_f = sla.null_space(Phi_r.T @ M)
        else:
            Phi_f = np.eye(n)
        self.rigid_modes = Phi_r.shape[1]
        self.decoupled = bool(np.abs(D @ Phi_r).max(initial=0.0) <= 1e-8 * np.abs(D).max(initial=1.0))
        m = Phi_f.shape[1]
        Mf, Df, Kf = (Phi_f.T @ X @ Phi_f for X in (M, D, K))
        Minv = np.linalg.inv(Mf)
        A = np.block([[np.zeros((m, m)), np.eye(m)], [-Minv @ Kf, -Minv @ Df]])
        self.eigenvalues, V = np.linalg.eig(A)
        self._L = (O @ Phi_f) @ V[:m]                                    # n_out x 2m
        self._R = np.linalg.solve(V, np.vstack([np.zeros((m, B.shape[1])), Minv @ (Phi_f.T @ B)]))
        self._rigid = (O @ Phi_r) @ (Phi_r.T @ B)                        # times 1 / (-w^2)

    def outputs(self, w: np.ndarray) -> np.ndarray:
        """O Z(w)^-1 B for each circular frequency w > 0 [rad/s]: [len(w), n_out, n_in]."""
        w = np.asarray(w, dtype=float)
        G = 1.0 / (1j * w[:, None] - self.eigenvalues[None, :])         # len(w) x 2m
        H = np.stack([(G * self._R[:, i]) @ self._L.T for i in range(self._R.shape[1])], axis=-1)
        return H - self._rigid[None] / (w ** 2)[:, None, None]


def spectral_outputs(M, D, K, B, O, w_check: np.ndarray) -> SpectralOutputs | None:
    """The decomposition, or None when it does not reproduce direct solves at ``w_check``."""
    try:
        s = SpectralOutputs(M, D, K, B, O)
    except np.linalg.LinAlgError:
        return None
    if not s.decoupled:
        return None
    w_check = np.asarray(w_check, dtype=float)
    ref = direct_outputs(M, D, K, B, O, w_check)
    err = np.abs(s.outputs(w_check) - ref).max(axis=(1, 2)) / np.abs(ref).max(axis=(1, 2))
    return s if np.all(err <= CHECK_TOLERANCE) else None
