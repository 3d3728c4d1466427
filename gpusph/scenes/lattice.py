"""Lattice initial conditions."""

from __future__ import annotations

import numpy as np


def cubic_lattice(lower, upper, spacing, dim: int) -> np.ndarray:
    """Cell-centred points of a cubic lattice filling [lower, upper) on the first ``dim`` axes, (N, 3)."""
    axes = []
    for axis in range(3):
        if axis < dim:
            count = int(round((upper[axis] - lower[axis]) / spacing))
            axes.append(lower[axis] + spacing * (np.arange(count) + 0.5))
        else:
            axes.append(np.zeros(1))
    grid = np.meshgrid(*axes, indexing="ij")
    return np.stack([g.ravel() for g in grid], axis=1)
