"""The shared source bound to NumPy: the host's reference implementation of the same formulas and loops.

Used for initial conditions, diagnostics on snapshots and as the reference in tests. Formulas without branches
work on whole arrays; formulas with branches (kernels) take scalars (wrap them in ``np.vectorize``). Every
function of a configuration is there, the loop bodies too, with the neighbour walk expanded to a brute-force
loop over all particles: ``run_item`` runs a loop body for each particle, a pair formula is one call.
"""

from __future__ import annotations

import functools
import types

import numpy as np

from .configuration import KernelConfig, assemble
from .source import codegen


def _atomic_inc(array, index):
    old = array[index]
    array[index] += 1
    return old


def _atomic_max(array, index, value):
    array[index] = max(array[index], value)


NUMPY_VOCABULARY = {
    "real": np.float64, "to_int": np.int32, "vec3": lambda x, y, z: np.array([x, y, z], dtype=np.float64),
    "vec2i": lambda a, b: np.array([a, b], dtype=np.int64), "vec4i": lambda *v: np.array(v, dtype=np.int64),
    "sqrt": np.sqrt, "pow": np.power, "exp": np.exp,
    "floor": np.floor, "fabs": np.abs, "fmin": np.minimum, "fmax": np.maximum, "static": bool,
    "dot": lambda a, b: np.sum(np.asarray(a) * np.asarray(b), axis=-1), "cross": np.cross,
    "atomic_inc": _atomic_inc, "atomic_max": _atomic_max, "COALESCED": False,
}


@functools.lru_cache(maxsize=None)
def host_binding(config: KernelConfig) -> types.SimpleNamespace:
    """Every shared function and constant of ``config``, bound to NumPy (float64)."""
    namespace, _ = assemble(config, NUMPY_VOCABULARY, lambda f, ns: codegen.rebind(f, ns), "gpusph_host",
                            walk=codegen.BRUTE_FORCE_WALK)
    return types.SimpleNamespace(**{k: v for k, v in namespace.items() if not k.startswith("__")})


def host_physics(dim: int = 3, kernel: str = "cubic", formulation: str = "entropy") -> types.SimpleNamespace:
    """The NumPy binding of an open box's configuration with the given dimension, kernel and formulation."""
    return host_binding(KernelConfig(dim=dim, periodic=(False, False, False), kernel=kernel, formulation=formulation))


def run_item(item, n: int, *arrays) -> None:
    """A loop body for every i < n: the NumPy analogue of a kernel launch."""
    for i in range(n):
        item(i, *arrays)
