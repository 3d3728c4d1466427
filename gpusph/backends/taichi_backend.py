"""Taichi backend: shared source compiled with ``ti.func``; kernels generated from the specs.

Taichi's CPU backend is multithreaded: the outermost loop of a kernel runs in parallel. Taichi is initialised
once per process for one architecture, with float64 as the default float type so that the float64 constants
of the shared source keep their precision before ``real()`` casts them.

The host costs of a launch: Taichi's own call path checks and converts every argument in Python on every call
(tens of microseconds per array argument), and copies an array to or from the host through a kernel launch of
its own. A step of individual time steps makes tens of launches and transfers, many over few particles, so
that on the CPU this host work rivalled the kernels. Two short cuts, both through Taichi 1.7.4's (its last
release's) program interface, and both checked against the plain path to the bit (tests/test_backends.py):
``FastLaunch`` fills the compiled kernel's launch context directly (the arguments' types are fixed per
configuration, so Taichi's per-call type dispatch always picks the kernel compiled first), and on the CPU the
arrays are read and written through numpy views of their host memory.
"""


import contextlib
import ctypes
import os
import sys
from typing import Any, Callable

import numpy as np

from ..errors import UserError
from ..source import codegen, fields
from .base import Backend, kernel_source

_initialised_arch = None  # the arch Taichi was initialised for in this process
F64_BLOCK = 64  # threads per block of a CUDA kernel in f64 (Taichi's default otherwise)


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


def initialised_arch() -> str | None:
    """The device Taichi runs on in this process ("cpu", "cuda"), None before any Taichi backend."""
    return _initialised_arch


class TaichiBackend(Backend):
    name = "taichi"

    def __init__(self, device: str = "cpu", precision: str = "f64"):
        super().__init__(device, precision)
        ti = self.ti = _import_taichi(device)
        self.real = ti.f64 if precision == "f64" else ti.f32
        self.vec = ti.types.vector(3, self.real)
        self._dtypes = {fields.REAL: self.real, fields.VEC: self.vec, fields.INT: ti.i32}
        # GPUSPH_TAICHI_LAUNCH=plain: every launch and transfer through Taichi's own call path
        self.fast_launch = os.environ.get("GPUSPH_TAICHI_LAUNCH", "fast") != "plain"

    def primitives(self) -> dict[str, Any]:
        ti = self.ti

        @ti.func
        def atomic_inc(array: ti.template(), index):
            return ti.atomic_add(array[index], 1)

        @ti.func
        def atomic_max(array: ti.template(), index, value):
            ti.atomic_max(array[index], value)

        return {
            "COALESCED": self.device == "cuda",
            "real": self.real, "vec3": self.vec, "vec2i": ti.types.vector(2, ti.i32),
            "vec4i": ti.types.vector(4, ti.i32), "to_int": ti.i32, "sqrt": ti.sqrt, "pow": ti.pow, "exp": ti.exp,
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
        head = "    for {i} in range(n):\n"
        if self.device == "cuda" and self.precision == "f64":
            # in f64 the passes hold so many registers that blocks of Taichi's default size leave part of an
            # SM's register file unused; blocks of F64_BLOCK threads fill it closer (more warps resident)
            head = f"    ti.loop_config(block_dim={F64_BLOCK})\n" + head
        source = kernel_source(item, kinds, head, "        ", over=over, name=name)
        kernel = self.ti.kernel(codegen.exec_generated(source, namespace, name))

        fast = FastLaunch(self.ti, kernel) if self.fast_launch else None

        def launch(n: int, *arrays):
            if n > 0:
                if fast is not None and fast.ready:
                    fast(n, arrays)
                else:
                    kernel(n, *arrays)
                    if fast is not None:
                        fast.prepare()

        launch.kernel = kernel
        launch.fast = fast
        return launch

    def compile_now(self, launch: Callable, arrays: list) -> None:
        # Taichi compiles a kernel at its first call (and, with the offline cache hot, still runs its Python
        # front end then): a call over no particles does that without touching an array
        launch.kernel(0, *arrays)
        if launch.fast is not None:
            launch.fast.prepare()

    def array(self, kind: str, n: int) -> Any:
        if _initialised_arch != self.device:  # Taichi was initialised again since: this backend's arrays, and
            # the kernels it compiled, would be on the other architecture
            raise RuntimeError(f"Taichi runs on {_initialised_arch} in this process now: this backend for "
                               f"{self.device} can no longer be used (make a new one)")
        return self.ti.ndarray(dtype=self._dtypes[kind], shape=max(n, 1))

    def from_numpy(self, kind: str, values: np.ndarray) -> Any:
        array = self.array(kind, len(values))
        self.copy_into(array, values)
        return array

    def _host_view(self, array: Any) -> np.ndarray | None:
        """A numpy view of a CPU array's memory (None on CUDA): reads and writes without a launch."""
        if self.device != "cpu" or not self.fast_launch:
            return None
        view = getattr(array, "_gpusph_host_view", None)  # kept on the array: the two go together
        if view is None:
            is_int = array.dtype == self.ti.i32
            shape = tuple(array.shape) + tuple(getattr(array, "element_shape", ()) or ())
            count = int(np.prod(shape))
            address = self.ti.lang.impl.get_runtime().prog.get_ndarray_data_ptr_as_int(array.arr)
            c_type = ctypes.c_int32 if is_int else (ctypes.c_double if self.precision == "f64" else ctypes.c_float)
            view = np.ctypeslib.as_array((c_type * count).from_address(address)).reshape(shape)
            array._gpusph_host_view = view
        return view

    def host_view(self, array: Any) -> np.ndarray | None:
        view = self._host_view(array)
        if view is not None:
            self.ti.sync()
        return view

    def to_numpy(self, array: Any) -> np.ndarray:
        view = self._host_view(array)
        if view is None:
            return array.to_numpy()
        self.ti.sync()
        return view.copy()

    def copy_into(self, target: Any, values: np.ndarray) -> None:
        dtype = np.int32 if target.dtype == self.ti.i32 else self.np_real
        view = self._host_view(target)
        if view is None:
            target.from_numpy(np.ascontiguousarray(values, dtype=dtype))
            return
        self.ti.sync()
        view[...] = np.asarray(values, dtype=dtype).reshape(view.shape)

    def synchronize(self) -> None:
        self.ti.sync()

    def nbytes(self, array: Any) -> int:
        item = 4 if array.dtype == self.ti.i32 else np.dtype(self.np_real).itemsize
        return int(np.prod(array.shape)) * int(np.prod(getattr(array, "element_shape", ()) or (1,))) * item


class FastLaunch:
    """A kernel's launches past Taichi's Python call path: once the kernel is compiled (its first call), every
    launch fills a launch context with n and the arrays and hands it to the program, as Taichi's own
    ``Kernel.launch_kernel`` does for these argument types (an int, then ndarrays without gradients)."""

    def __init__(self, ti, kernel):
        self.ti, self.kernel = ti, kernel
        self.ready = False

    def prepare(self) -> None:
        if self.ready:
            return
        compiled = getattr(getattr(self.kernel, "_primal", None), "compiled_kernels", {})
        if len(compiled) != 1:  # not compiled yet, or for several argument types: keep the plain path
            return
        self.program = self.ti.lang.impl.get_runtime().prog
        self.t_kernel = next(iter(compiled.values()))
        self.data = self.program.compile_kernel(self.program.config(), self.program.get_device_caps(), self.t_kernel)
        self.ready = True

    def __call__(self, n: int, arrays) -> None:
        context = self.t_kernel.make_launch_context()
        context.set_arg_int((0,), n)
        for k, array in enumerate(arrays, start=1):
            context.set_arg_ndarray((k,), array.arr)
        self.program.launch_kernel(self.data, context)
