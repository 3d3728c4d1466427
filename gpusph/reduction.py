"""The reduction tree: every global sum and extremum of a step, in a fixed order (deterministic).

The first level (``source.reduce.reduce``) sums every T-th particle into one of T rows; combine passes merge
``COMBINE`` rows into one on the device, level by level, until a few hundred rows are left, which the host
merges. Each level is padded with neutral rows so a combine thread never needs to know where the data end.
"""

from __future__ import annotations

import numpy as np

from .source import fields
from .source.reduce import COMBINE

R = fields.REDUCED_INDEX
SLOTS = R["N_REDUCED"]


class ReductionTree:
    def __init__(self, backend, launches, arrays: dict, n: int, block: int):
        self.backend, self.launches = backend, launches
        self.blocks = (n + block - 1) // block  # rows of the first level
        neutral = np.array(fields.neutral_row())
        self.levels = []
        rows = self.blocks
        while True:
            padded = -(-rows // COMBINE) * COMBINE
            self.levels.append((rows, backend.from_numpy(fields.REAL, np.tile(neutral, padded))))
            if rows <= 4 * COMBINE:
                break
            rows = -(-rows // COMBINE)
        arrays["partials"] = self.levels[0][1]

    @property
    def last_rows(self) -> int:
        """Rows of the last level, which the host merges."""
        return self.levels[-1][0]

    @property
    def last(self):
        """The last level's device array."""
        return self.levels[-1][1]

    def launch(self, first: str = "reduce") -> None:
        """The tree's launches down to its last level: the first level by ``first`` (``reduce``: every slot;
        ``reduce_smoothing``: the density pass's), then the combine passes."""
        self.launches(first, self.blocks)
        for (_, source), (rows, target) in zip(self.levels[:-1], self.levels[1:]):
            self.launches("combine", rows * SLOTS, source=source, target=target)

    def read(self) -> np.ndarray:
        """The last level's rows (a few hundred at most), as float64 on the host."""
        rows, last = self.levels[-1]
        flat = self.backend.to_numpy(last).astype(np.float64)
        return flat[: rows * SLOTS].reshape(rows, -1)

    def rows(self, first: str = "reduce") -> np.ndarray:
        """Rows of partial results over all particles: ``launch`` then ``read``."""
        self.launch(first)
        return self.read()

    @staticmethod
    def merge(rows: np.ndarray) -> dict:
        """The last merge, on the host: each slot by its operation (fields.REDUCED)."""
        merged = {fields.SUM: rows.sum(axis=0), fields.MAX: rows.max(axis=0), fields.MIN: rows.min(axis=0)}
        out = {}
        for name, entries, op in fields.REDUCED:
            k = R[f"R_{name.upper()}"]
            value = merged[op][k:k + entries]
            out[name] = value if entries > 1 else float(value[0])
        return out
