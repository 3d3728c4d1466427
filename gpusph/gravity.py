"""Building the gravity tree (host side): the tree cube, the sort's stages, the levels' bookkeeping.

The loop bodies are ``gpusph.source.tree``; this drives them. Per build the host reads one int per level (the
next level's node count) and uploads the level's bounds in the int parameter row; every node array lives on
the device and grows (by half again) when a level would overflow it.
"""

from __future__ import annotations

import numpy as np

from .configuration import TREE_KEY_BITS
from .source import fields as table
from .source.tree import TREE_BLOCK

NODE_ARRAYS = [name for name, f in table.FIELDS.items() if f.role == table.TREE and name.startswith("node_")]
CUBE_MARGIN = 1e-4  # the cube's edge is the bounding box's longest side times 1 + this, so no key is clamped


class GravityTree:
    """The octree of ``gpusph.source.tree`` over the simulation's particles, rebuilt by ``build``."""

    def __init__(self, backend, launches, arrays: dict, rows, n: int, dim: int, leaf: int):
        self.backend, self.launches, self.arrays, self.rows, self.n, self.dim = backend, launches, arrays, rows, n, dim
        self.bits = TREE_KEY_BITS // dim
        self.size = 1 << max(1, (n - 1).bit_length())  # the bitonic sort's power of two
        self.blocks = -(-n // TREE_BLOCK)
        for name in ("tree_key", "tree_order"):
            arrays[name] = backend.array(table.INT, self.size)
        arrays["tree_pos"] = backend.array(table.VEC, n)
        arrays["tree_mass"] = backend.array(table.REAL, n)
        arrays["tree_node"] = backend.array(table.INT, n)
        arrays["tree_block"] = backend.array(table.INT, self.blocks + 1)
        arrays["tree_stage"] = backend.array(table.INT, 2)
        self.capacity = 0
        self._grow(max(64, n // 2))
        rows.set_int(tree_leaf=leaf, tree_blocks=self.blocks)
        self.levels: list[tuple[int, int]] = []  # (first node, nodes) of each level of the last build
        self.nodes = 0

    def _grow(self, needed: int) -> None:
        if needed <= self.capacity:
            return
        capacity = max(needed, int(self.capacity * 1.5))
        for name in NODE_ARRAYS:
            kind = table.FIELDS[name].kind
            fresh = self.backend.array(kind, capacity)
            if self.capacity:
                old = self.backend.to_numpy(self.arrays[name])
                values = np.zeros((capacity, *old.shape[1:]), dtype=old.dtype)
                values[: len(old)] = old
                self.backend.copy_into(fresh, values)
            self.arrays[name] = fresh
        self.capacity = capacity

    def _level(self, level: int, start: int, nodes: int, **more) -> None:
        self.rows.set_int(tree_level=level, tree_level_start=start, tree_level_nodes=nodes, **more)
        self.rows.upload(ints_only=True)

    def build(self, bbox) -> None:
        """The tree of the particles' current positions, inside the cube around ``bbox`` (lower, upper)."""
        lower = np.asarray(bbox[0], dtype=np.float64)[: self.dim]
        upper = np.asarray(bbox[1], dtype=np.float64)[: self.dim]
        edge = float(np.max(upper - lower)) * (1 + CUBE_MARGIN) or 1.0
        centre = 0.5 * (lower + upper)
        corner = np.zeros(3)
        corner[: self.dim] = centre - 0.5 * edge
        rows, launch, be = self.rows, self.launches, self.backend
        rows.set(tree_lo=corner, tree_edge=edge, tree_scale=2.0 ** self.bits / edge)
        rows.upload()
        # phase 1: keys, the bitonic sort, the particles in tree order
        launch("tree_keys", self.size)
        be.copy_into(self.arrays["tree_stage"], np.array([2, 1]))
        log_size = self.size.bit_length() - 1
        for _ in range(log_size * (log_size + 1) // 2):
            launch("tree_sort_stage", self.size)
            launch("tree_sort_advance", 1)
        launch("tree_gather", self.n)
        # phases 2 and 3, top down
        self.levels = [(0, 1)]
        start, nodes = 0, 1
        for level in range(self.bits + 1):
            self._level(level, start, nodes, tree_divisor=2 ** (self.dim * max(self.bits - level - 1, 0)),
                        tree_next_start=start + nodes)
            launch("tree_split", nodes)
            if level == self.bits:
                break
            launch("tree_count_blocks", self.blocks)
            launch("tree_scan", 1)
            below = int(be.to_numpy(self.arrays["tree_block"])[self.blocks])
            if below == 0:
                break
            self._grow(start + nodes + below)
            launch("tree_place", self.blocks)
            launch("tree_ends", self.n)
            start, nodes = start + nodes, below
            self._level(level + 1, start, nodes)
            launch("tree_link", nodes)
            self.levels.append((start, nodes))
        self.nodes = start + nodes
        rows.set_int(tree_nodes=self.nodes)
        self._moments()

    def _moments(self) -> None:
        """Phase 4, bottom up."""
        for level in reversed(range(len(self.levels))):
            start, nodes = self.levels[level]
            self._level(level, start, nodes)
            self.launches("tree_moments", nodes)

    def refresh(self) -> None:
        """The last build's nodes with the particles' current positions (the same particles in the same order:
        no reorder since): their moments and radii anew, bottom up. A drifted particle may leave its node's
        cube; the walk's convergence test uses the node's radius, which holds it."""
        self.launches("tree_gather", self.n)
        self._moments()
