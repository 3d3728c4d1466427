"""The shared physics source bound to NumPy: the host's reference implementation of the same formulas.

Used for initial conditions, diagnostics on snapshots and as the reference in tests. Branch-free formulas
work on whole arrays; formulas with branches (kernels) take scalars (wrap them in ``np.vectorize``).
"""

from __future__ import annotations

import functools
import types

import numpy as np

from ..backends import codegen
from . import PHYSICS_MODULES, kernels


@functools.lru_cache(maxsize=None)
def host_physics(dim: int = 3, kernel: str = "cubic") -> types.SimpleNamespace:
    from ..backends.base import KERNEL_SHAPES

    w_name, dw_name, norm = KERNEL_SHAPES[kernel]
    binds = {
        "real": np.float64, "to_int": np.int32, "sqrt": np.sqrt, "pow": np.power, "exp": np.exp, "floor": np.floor,
        "fabs": np.abs, "fmin": np.minimum, "fmax": np.maximum, "static": bool,
        "dot": lambda a, b: np.sum(np.asarray(a) * np.asarray(b), axis=-1), "cross": np.cross,
        "DIM": dim, "DIM_REAL": float(dim), "KERNEL_NORM": float(norm[dim]),
        "UNIT_BALL_VOLUME_D": float(kernels.UNIT_BALL_VOLUME[dim]),
    }
    namespace = codegen.build_namespace(PHYSICS_MODULES, binds, "gpusph_host")
    for f in codegen.shared_functions(PHYSICS_MODULES):
        namespace[f.__name__] = codegen.rebind(f, namespace)
    namespace["kernel_w"] = namespace[w_name]
    namespace["kernel_dw"] = namespace[dw_name]
    return types.SimpleNamespace(**{f.__name__: namespace[f.__name__]
                                    for f in codegen.shared_functions(PHYSICS_MODULES)})
