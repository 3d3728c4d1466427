"""Compute backends: one interface (``base.Backend``), two frameworks (Warp, Taichi), CPU or CUDA."""

from __future__ import annotations

import os
import pickle
import subprocess
import sys
import tempfile
from typing import Callable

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

# The set-up runs that make initial conditions (a relaxed glass or star, the densities a scene is cut by) run on
# one framework, device and precision whatever the run itself is on or the environment says, so that an initial
# condition's bits (and a cached glass) are the same for every run.
SETUP = {"backend": "taichi", "device": "cpu", "precision": "f64"}


def run_setup(function: Callable, *args):
    """``function(*args)``, a module-level function of a set-up run on ``SETUP`` (its arguments and result
    picklable): in this process, unless Taichi already runs another architecture here -- it runs one per
    process, and initialising it again for the set-up would leave the other's arrays and kernels on the wrong
    one -- then in a child Python process (the same framework, device and precision: the same bits)."""
    from . import taichi_backend

    if taichi_backend.initialised_arch() in (None, SETUP["device"]):
        return function(*args)
    with tempfile.TemporaryDirectory(prefix="gpusph-setup-") as folder:
        given, returned = os.path.join(folder, "call.pickle"), os.path.join(folder, "result.pickle")
        with open(given, "wb") as f:
            pickle.dump((function, args), f)
        env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in sys.path if p)}
        subprocess.run([sys.executable, "-m", "gpusph.backends.isolated", given, returned], env=env,
                       stdout=subprocess.DEVNULL, check=False)
        if not os.path.exists(returned):
            raise RuntimeError(f"the set-up run {function.__name__} died in its child process")
        with open(returned, "rb") as f:
            ok, value = pickle.load(f)
    if not ok:
        raise value
    return value


__all__ = ["BACKENDS", "DEVICES", "PRECISIONS", "Backend", "make_backend", "DEFAULT_BACKEND", "SETUP", "run_setup"]
