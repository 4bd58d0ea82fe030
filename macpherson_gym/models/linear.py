"""Helpers shared by the models' linearisations."""

from __future__ import annotations

import numpy as np

__all__ = ["modes_from_state_matrix"]


def modes_from_state_matrix(a: np.ndarray) -> dict[str, np.ndarray]:
    """Natural frequencies and damping ratios of a second-order system's state matrix.

    Eigenvalues are sorted by magnitude and taken in pairs (a complex-conjugate pair, or two real
    roots of an overdamped mode); each pair gives ``wn = sqrt(l1 l2)`` and
    ``zeta = -(l1 + l2) / (2 wn)``, which equal ``|l| / 2 pi`` and ``-Re l / |l|`` for a complex
    pair.

    Parameters
    ----------
    a : ndarray, shape (2m, 2m)
        Continuous-time state matrix of a passive mechanical system with m modes.

    Returns
    -------
    dict
        ``frequency_hz`` and ``damping_ratio``, arrays of shape (m,), lowest frequency first.
    """
    lam = np.linalg.eigvals(np.asarray(a, dtype=float))
    lam = lam[np.argsort(np.abs(lam), kind="stable")]
    if lam.size % 2:
        raise ValueError("state matrix must have an even number of eigenvalues")
    pairs = lam.reshape(-1, 2)
    wn = np.sqrt(np.real(pairs[:, 0] * pairs[:, 1]))
    zeta = -np.real(pairs.sum(axis=1)) / (2.0 * wn)
    return {"frequency_hz": wn / (2.0 * np.pi), "damping_ratio": zeta}
