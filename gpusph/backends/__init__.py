"""Compute backends: one interface (``base.Backend``), two frameworks (Warp, Taichi), CPU or CUDA."""

from __future__ import annotations

import os

from ..errors import UserError
from .base import BACKENDS, DEVICES, PRECISIONS, Backend

# The CPU default is the faster framework on the CPU: Taichi's CPU backend is multithreaded, Warp's runs a
# kernel on one thread (measured by `gpusph bench`, see the README).
DEFAULT_BACKEND = "taichi"
DEFAULT_DEVICE = "cpu"


def make_backend(backend: str | None = None, device: str | None = None, precision: str = "f64") -> Backend:
    """The backend named by the arguments, else by GPUSPH_BACKEND / GPUSPH_DEVICE, else the CPU default."""
    backend = backend or os.environ.get("GPUSPH_BACKEND") or DEFAULT_BACKEND
    device = device or os.environ.get("GPUSPH_DEVICE") or DEFAULT_DEVICE
    if backend not in BACKENDS:
        raise UserError(f"unknown backend '{backend}' (choose from {', '.join(BACKENDS)})")
    if device not in DEVICES:
        raise UserError(f"unknown device '{device}' (choose from {', '.join(DEVICES)})")
    key = (backend, device, precision)
    if backend == "taichi":  # Taichi runs one architecture per process: switching it invalidates the others
        for other in [k for k in _INSTANCES if k[0] == "taichi" and k[1] != device]:
            del _INSTANCES[other]
    if key not in _INSTANCES:  # one per process: compiled kernels are reused by every simulation
        if backend == "warp":
            from .warp_backend import WarpBackend as backend_class
        else:
            from .taichi_backend import TaichiBackend as backend_class
        _INSTANCES[key] = backend_class(device, precision)
    return _INSTANCES[key]


_INSTANCES: dict = {}


__all__ = ["BACKENDS", "DEVICES", "PRECISIONS", "Backend", "make_backend", "DEFAULT_BACKEND"]
