"""Stability of a harmonic-balance solution from Hill's matrix.

A perturbation ``dz`` of the periodic solution obeys ``dz/dtheta = A(theta) dz`` with
``A = G / w`` (``G = df/dz`` along the orbit). On ``2 pi``-periodic fields of
perturbations ``g(phi)`` the operator ``L g = A(phi) g - g'`` generates their
propagation along the orbit, ``(U(theta) g)(phi) = Phi(phi, phi - theta) g(phi - theta)``
(``Phi`` the state-transition matrix); in the retained harmonics ``L`` is Hill's
matrix ``H = P A E - D``, the negative of the harmonic-balance Jacobian
(:meth:`~freepiston.harmonic.core.HarmonicBalance.harmonic_jacobian`). After one period,
``U(2 pi)`` maps a constant field ``v`` to ``M(phi) v``, the monodromy matrix of the
orbit started at phase ``phi``; at ``phi = 0``::

    M = W exp(2 pi H) V,

``V`` placing ``v`` in the mean coefficients, ``W`` summing a field's series at
``phi = 0`` (``c_0 + sum_k a_k``). This is the Koopman-Hill projection of Bayer and Leine
(Nonlinear Dynamics 111, 2023): the ``n`` Floquet multipliers follow as the eigenvalues
of ``M``, with no sorting of the ``n (2N + 1)`` eigenvalues of ``H`` into the exponents
and their copies ``lambda + i k`` (a sorting that fails on a stiff model, whose fast
flow modes leave many eigenvectors centred on harmonic 0 at moderate ``N``). Its error
falls with ``N`` like the solution's.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg import expm


def hill_monodromy(jacobian: np.ndarray, n: int, harmonics: int) -> np.ndarray:
    """Monodromy matrix (``n x n``, at ``theta = 0``) from the harmonic-balance Jacobian
    ``dR/dC`` (``n (2N + 1)`` square, state-major) of ``n`` states and ``N`` harmonics."""
    k = 2 * harmonics + 1
    if jacobian.shape != (n * k, n * k):
        raise ValueError(f"the Jacobian must be {n * k} square for n = {n}, N = {harmonics}")
    propagator = expm(-2.0 * math.pi * np.asarray(jacobian, dtype=float))
    evaluate = np.zeros(k)
    evaluate[0], evaluate[1::2] = 1.0, 1.0  # c_0 + sum_k a_k: the series at theta = 0
    p = propagator.reshape(n, k, n, k)[:, :, :, 0]  # columns of the mean coefficients
    return np.einsum("k,ikl->il", evaluate, p)
