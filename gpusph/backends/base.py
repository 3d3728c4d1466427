"""The backend interface: what the step loop (``gpusph.simulation``) needs from a compute framework.

A backend owns device memory and compiled kernels and knows nothing of physics: it binds the shared-source
vocabulary (``gpusph.source.codegen.VOCABULARY``) to its framework, compiles a shared function
(``device_function``) and wraps a loop body into a kernel (``make_kernel``); ``gpusph.configuration``
assembles what is compiled for one configuration.
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np

from ..errors import UserError
from ..source import codegen

BACKENDS = ("taichi", "warp")
DEVICES = ("cpu", "cuda")
PRECISIONS = ("f32", "f64")


class Backend:
    """Device memory, kernel compilation and launches of one framework on one device."""

    name: str = "?"

    def __init__(self, device: str, precision: str):
        if device not in DEVICES:
            raise UserError(f"unknown device '{device}' (choose from {', '.join(DEVICES)})")
        if precision not in PRECISIONS:
            raise UserError(f"unknown precision '{precision}' (choose from {', '.join(PRECISIONS)})")
        self.device = device
        self.precision = precision
        self.np_real = np.float64 if precision == "f64" else np.float32
        self.compiled: dict[str, dict] = {}  # configuration key -> its launches (gpusph.configuration)

    # ---- what a framework provides ----
    def primitives(self) -> dict[str, Any]:
        """The shared-source vocabulary bound to this framework (real, vec3, sqrt, static, ...), and the
        annotations ``A_real``, ``A_vec``, ``A_int``, ``A_n`` of a kernel's arguments."""
        raise NotImplementedError

    def device_function(self, f: Callable, namespace: dict) -> Callable:
        raise NotImplementedError

    def make_kernel(self, item: Callable, kinds: dict[str, str], namespace: dict, over: str | None = None) -> Callable:
        """A callable launch(n, *arrays) running item(i, *arrays) for i < n; ``kinds`` gives each array's kind.
        With ``over`` the kernel takes that index array first and runs item(over[k], *arrays) for k < n."""
        raise NotImplementedError

    def compile_now(self, launch: Callable, arrays: list) -> None:
        """Compile one launch of ``make_kernel`` now, ``arrays`` of its arguments' kinds standing in for the
        real ones, where the framework would compile it only at its first launch. By default nothing: Warp
        builds a configuration's whole module at the first launch of any of its kernels."""

    def configure_module(self, name: str) -> None:
        """Framework options for the compiled module of one configuration (none by default)."""

    def constant(self, value: float) -> Any:
        """A float compile-time constant as the framework reads it at full (float64) precision."""
        return value

    def array(self, kind: str, n: int) -> Any:
        """A zeroed device array of n reals, vec3s or int32s."""
        raise NotImplementedError

    def from_numpy(self, kind: str, values: np.ndarray) -> Any:
        raise NotImplementedError

    def to_numpy(self, array: Any) -> np.ndarray:
        raise NotImplementedError

    def copy_into(self, target: Any, values: np.ndarray) -> None:
        """Overwrite a device array with host values of the same length."""
        raise NotImplementedError

    def host_view(self, array: Any) -> np.ndarray | None:
        """A writable NumPy view of an array's memory where the host can reach it (the CPU), after every
        launch so far has finished; None where it cannot (CUDA: copy with ``to_numpy`` / ``copy_into``)."""
        return None

    def synchronize(self) -> None:
        pass

    def sequence_runner(self) -> "SequenceRunner":
        """A runner of collected launch sequences (``Launches.collecting``) for one caller: by default each
        launch in turn; a framework that can capture a sequence as one graph replays it (Warp on CUDA)."""
        return SequenceRunner()

    def nbytes(self, array: Any) -> int:
        """Device bytes of an array."""
        raise NotImplementedError


class SequenceRunner:
    """Runs a collected sequence of launches (launch, n, arrays) in order."""

    # whether a step's launches are collected and handed over as one sequence (to capture it as a graph); if
    # not, they are made as they are asked for, so the device starts on the first while the host issues the rest
    collects = False

    def __call__(self, calls: list) -> None:
        for launch, n, arrays in calls:
            launch(n, *arrays)


def kernel_source(item: Callable, kinds: dict[str, str], head: str, call_indent: str, over: str | None = None,
                  name: str | None = None) -> str:
    """The kernel of ``item`` with arguments annotated ``A_<kind>`` (bound by ``primitives``)."""
    return codegen.kernel_source(item, kinds, lambda kind: f"A_{kind}", head, call_indent, name=name, over=over)
