"""Taichi backend: shared source compiled with ``ti.func``; kernels generated from the specs.

Taichi's CPU backend is multithreaded: the outermost loop of a kernel runs in parallel. Taichi is initialised
once per process for one architecture, with float64 as the default float type so that the float64 constants
of the shared source keep their precision before ``real()`` casts them.
"""


import contextlib
import os
import sys
from typing import Any, Callable

import numpy as np

from ..errors import UserError
from ..source import codegen, fields
from .base import Backend, kernel_source

_initialised_arch = None  # the arch Taichi was initialised for in this process


def _import_taichi(device: str):
    global _initialised_arch
    os.environ.setdefault("ENABLE_TAICHI_HEADER_PRINT", "0")
    os.environ.setdefault("TI_LOG_LEVEL", "warn")
    import taichi as ti

    if _initialised_arch != device:
        arch = ti.cuda if device == "cuda" else ti.cpu
        threads = {}
        if os.environ.get("GPUSPH_THREADS"):  # --threads: the CPU backend's worker threads
            threads["cpu_max_num_threads"] = int(os.environ["GPUSPH_THREADS"])
        # ti.init prints "[Taichi] Starting on arch=..." to stdout: to stderr instead, so that stdout holds only
        # what gpusph prints (``--json`` output parses)
        with contextlib.redirect_stdout(sys.stderr):
            ti.init(arch=arch, default_fp=ti.f64, default_ip=ti.i32, offline_cache=True, enable_fallback=True,
                    **threads)
        if device == "cuda" and ti.lang.impl.current_cfg().arch != ti.cuda:
            _initialised_arch = None
            raise UserError("--device cuda: Taichi finds no CUDA device on this machine (use --device cpu)")
        _initialised_arch = device
    return ti


class TaichiBackend(Backend):
    name = "taichi"

    def __init__(self, device: str = "cpu", precision: str = "f64"):
        super().__init__(device, precision)
        ti = self.ti = _import_taichi(device)
        self.real = ti.f64 if precision == "f64" else ti.f32
        self.vec = ti.types.vector(3, self.real)
        self._dtypes = {fields.REAL: self.real, fields.VEC: self.vec, fields.INT: ti.i32}

    def primitives(self) -> dict[str, Any]:
        ti = self.ti

        @ti.func
        def atomic_inc(array: ti.template(), index):
            return ti.atomic_add(array[index], 1)

        @ti.func
        def atomic_max(array: ti.template(), index, value):
            ti.atomic_max(array[index], value)

        return {
            "real": self.real, "vec3": self.vec, "vec2i": ti.types.vector(2, ti.i32), "to_int": ti.i32, "sqrt": ti.sqrt, "pow": ti.pow, "exp": ti.exp,
            "floor": ti.floor, "fabs": ti.abs, "fmin": ti.min, "fmax": ti.max, "dot": ti.math.dot,
            "cross": ti.math.cross, "static": ti.static, "atomic_inc": atomic_inc, "atomic_max": atomic_max, "ti": ti,
            "A_real": ti.types.ndarray(dtype=self.real, ndim=1), "A_vec": ti.types.ndarray(dtype=self.vec, ndim=1),
            "A_int": ti.types.ndarray(dtype=ti.i32, ndim=1), "A_n": ti.i32,
        }

    def device_function(self, f: Callable, namespace: dict) -> Callable:
        annotations = {arg: self.ti.template() for arg in codegen.array_arguments(f)}
        return self.ti.func(codegen.rebind(f, namespace, annotations))

    def make_kernel(self, item: Callable, kinds: dict[str, str], namespace: dict, over: str | None = None) -> Callable:
        name = item.__name__ + ("_active_kernel" if over else "_kernel")
        source = kernel_source(item, kinds, "    for {i} in range(n):\n", "        ", over=over, name=name)
        kernel = self.ti.kernel(codegen.exec_generated(source, namespace, name))

        def launch(n: int, *arrays):
            if n > 0:
                kernel(n, *arrays)

        return launch

    def array(self, kind: str, n: int) -> Any:
        return self.ti.ndarray(dtype=self._dtypes[kind], shape=max(n, 1))

    def from_numpy(self, kind: str, values: np.ndarray) -> Any:
        array = self.array(kind, len(values))
        self.copy_into(array, values)
        return array

    def to_numpy(self, array: Any) -> np.ndarray:
        return array.to_numpy()

    def copy_into(self, target: Any, values: np.ndarray) -> None:
        dtype = np.int32 if target.dtype == self.ti.i32 else self.np_real
        target.from_numpy(np.ascontiguousarray(values, dtype=dtype))

    def synchronize(self) -> None:
        self.ti.sync()

    def nbytes(self, array: Any) -> int:
        item = 4 if array.dtype == self.ti.i32 else np.dtype(self.np_real).itemsize
        return int(np.prod(array.shape)) * int(np.prod(getattr(array, "element_shape", ()) or (1,))) * item
